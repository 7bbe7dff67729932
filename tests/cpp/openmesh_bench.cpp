// OpenMesh Decimater harness for benchmarks: decimates a mesh file with ModQuadric +
// ModNormalFlipping to a face count and prints one JSON line with the time.
//
//   openmesh_bench IN TARGET_FACES [OUT.off] [--repeat N]
//
// TARGET_FACES may be a fraction of the input (e.g. 0.1). The time is the median of
// N runs (default 1) of initialise + decimate, excluding file I/O.
#include "openmesh_decimate.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

int main(int argc, char **argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: %s IN TARGET_FACES [OUT.off] [--repeat N]\n", argv[0]);
        return 2;
    }
    const char *in = argv[1];
    double target_arg = std::atof(argv[2]);
    const char *out = nullptr;
    int repeat = 1;
    for (int i = 3; i < argc; i++) {
        if (std::strcmp(argv[i], "--repeat") == 0 && i + 1 < argc) {
            repeat = std::max(1, std::atoi(argv[++i]));
        } else {
            out = argv[i];
        }
    }
    omtest::TriMesh original;
    if (!OpenMesh::IO::read_mesh(original, in)) {
        std::fprintf(stderr, "openmesh_bench: cannot read %s\n", in);
        return 1;
    }
    std::size_t faces_in = original.n_faces();
    std::size_t target = target_arg < 1.0 ? static_cast<std::size_t>(target_arg * faces_in + 0.5)
                                          : static_cast<std::size_t>(target_arg);
    std::vector<double> ms;
    omtest::TriMesh result;
    for (int r = 0; r < repeat; r++) {
        omtest::TriMesh m = original;
        auto t0 = std::chrono::steady_clock::now();
        omtest::decimate(m, target);
        auto t1 = std::chrono::steady_clock::now();
        ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
        if (r == 0) result = m;
    }
    std::sort(ms.begin(), ms.end());
    if (out && !OpenMesh::IO::write_mesh(result, out)) {
        std::fprintf(stderr, "openmesh_bench: cannot write %s\n", out);
        return 1;
    }
    std::printf("{\"tool\":\"openmesh\",\"mesh\":\"%s\",\"faces_in\":%zu,\"target\":%zu,"
                "\"faces_out\":%zu,\"ms\":%.3f,\"repeat\":%d}\n",
                in, faces_in, target, static_cast<std::size_t>(result.n_faces()), ms[ms.size() / 2],
                repeat);
    return 0;
}
