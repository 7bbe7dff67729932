# CMake package config of densify: find_package(densify) defines
#   densify::densify         the shared library with include/densify.h (and densify.hpp)
#   densify::densify_static  the static library (links Threads, dl, m)
# Installed by scripts/install into PREFIX/lib/cmake/densify/.
get_filename_component(_densify_prefix "${CMAKE_CURRENT_LIST_DIR}/../../.." ABSOLUTE)

if(NOT TARGET densify::densify)
  add_library(densify::densify SHARED IMPORTED)
  set_target_properties(densify::densify PROPERTIES
    IMPORTED_LOCATION "${_densify_prefix}/lib/libdensify.so"
    IMPORTED_SONAME "libdensify.so"
    INTERFACE_INCLUDE_DIRECTORIES "${_densify_prefix}/include")
endif()

if(NOT TARGET densify::densify_static)
  include(CMakeFindDependencyMacro)
  find_dependency(Threads)
  add_library(densify::densify_static STATIC IMPORTED)
  set_target_properties(densify::densify_static PROPERTIES
    IMPORTED_LOCATION "${_densify_prefix}/lib/libdensify.a"
    INTERFACE_INCLUDE_DIRECTORIES "${_densify_prefix}/include"
    INTERFACE_LINK_LIBRARIES "Threads::Threads;${CMAKE_DL_LIBS};m")
endif()

set(densify_INCLUDE_DIRS "${_densify_prefix}/include")
set(densify_LIBRARIES densify::densify)
unset(_densify_prefix)
