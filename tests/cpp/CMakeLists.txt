# C++ consumers of the installed densify package (find_package(densify)) and OpenMesh.
# Built and run by scripts/test-capi:
#   cmake -S tests/cpp -B BUILD -DCMAKE_PREFIX_PATH=INSTALL_PREFIX && cmake --build BUILD
cmake_minimum_required(VERSION 3.16)
project(densify_cpp_tests CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(densify 0.1 REQUIRED)
find_package(OpenMesh REQUIRED)

# OpenMesh's own headers are not -Wextra clean; our code is.
set(warn -Wall -Wextra -Werror)

add_executable(openmesh_bench openmesh_bench.cpp)
target_link_libraries(openmesh_bench PRIVATE OpenMeshCore OpenMeshTools)

add_executable(openmesh_tests openmesh_tests.cpp)
target_link_libraries(openmesh_tests PRIVATE densify::densify OpenMeshCore OpenMeshTools)
target_compile_definitions(openmesh_tests PRIVATE DENSIFY_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/../data/capi")

add_executable(wrapper_tests wrapper_tests.cpp)
target_link_libraries(wrapper_tests PRIVATE densify::densify)
target_compile_options(wrapper_tests PRIVATE ${warn})

# The static library links too.
add_executable(wrapper_tests_static wrapper_tests.cpp)
target_link_libraries(wrapper_tests_static PRIVATE densify::densify_static)
target_compile_options(wrapper_tests_static PRIVATE ${warn})
target_compile_definitions(wrapper_tests_static PRIVATE WRAPPER_TESTS_STATIC=1)
