// The header compiles warning-free as C++17 and can be included twice.
#include "densify.h"
#include "densify.h"

#include <cstdio>
#include <string>

int main() {
    const std::string expect = std::to_string(DENSIFY_VERSION_MAJOR) + "." +
                               std::to_string(DENSIFY_VERSION_MINOR) + "." +
                               std::to_string(DENSIFY_VERSION_PATCH);
    if (expect != densify_version()) {
        std::fprintf(stderr, "header says %s, library says %s\n", expect.c_str(), densify_version());
        return 1;
    }
    densify_mesh_desc d = densify_mesh_desc_default();
    if (d.size != sizeof d || !d.weld_by_position) return 1;
    std::printf("header_twice (C++): version %s\n", densify_version());
    return 0;
}
