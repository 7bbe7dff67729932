// A minimal test harness: CHECK counts, main prints "N passed, N failed".
#ifndef DENSIFY_TESTS_CHECK_HPP
#define DENSIFY_TESTS_CHECK_HPP
#include <cstdio>

namespace testing_ {
inline int passed = 0, failed = 0;
}
#define CHECK(cond)                                                                   \
    do {                                                                              \
        if (cond) {                                                                   \
            testing_::passed++;                                                       \
        } else {                                                                      \
            testing_::failed++;                                                       \
            std::fprintf(stderr, "%s:%d: CHECK(%s) failed\n", __FILE__, __LINE__, #cond); \
        }                                                                             \
    } while (0)
#define REPORT(name)                                                                         \
    (std::printf("%s: %d passed, %d failed\n", name, testing_::passed, testing_::failed), \
     testing_::failed != 0)
#endif
