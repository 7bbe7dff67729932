// Tests of the header-only C++ wrapper (bindings/cpp/densify.hpp): RAII, moves,
// exceptions carrying the status, views of library-owned buffers.
#include "check.hpp"

#ifdef WRAPPER_TESTS_STATIC
#define WRAPPER_TESTS_NAME "wrapper_tests (static library)"
#else
#define WRAPPER_TESTS_NAME "wrapper_tests"
#endif
#include "densify.hpp"

#include <string>
#include <thread>
#include <vector>

static const std::vector<float> tet_pos = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
static const std::vector<std::uint32_t> tet_idx = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};

int main() {
    CHECK(densify::version() == densify_version());

    densify::mesh m(tet_pos, tet_idx);
    CHECK(m.vertex_count() == 4);
    CHECK(m.face_count() == 4);
    auto info = m.info();
    CHECK(info.edge_count == 6 && info.genus == 0 && info.is_manifold);
    CHECK(info.bbox_diagonal > 1.7320 && info.bbox_diagonal < 1.7321);
    auto idx = m.indices();
    CHECK(idx.size == 12 && idx[5] == 3);
    CHECK(m.positions().size == 12 && m.positions()[3] == 1.0f);
    CHECK(m.normals().empty() && m.uvs().empty());
    CHECK(m.validate().empty());

    // Moves transfer ownership; the moved-from object holds NULL and frees nothing.
    densify::mesh moved = std::move(m);
    CHECK(moved.face_count() == 4);
    CHECK(m.get() == nullptr && m.face_count() == 0);  // NOLINT(bugprone-use-after-move)
    densify::mesh copy = moved.clone();
    CHECK(copy.get() != moved.get() && copy.face_count() == 4);

    // Errors become exceptions with the status and the library's message.
    std::vector<std::uint32_t> bad = tet_idx;
    bad[4] = 9;
    try {
        densify::mesh broken(tet_pos, bad);
        CHECK(false);
    } catch (const densify::error &e) {
        CHECK(e.status() == DENSIFY_ERROR_INVALID_MESH);
        CHECK(std::string(e.what()).find("indices[4] = 9 is out of range") != std::string::npos);
    }
    try {
        densify::mesh broken(std::vector<float>{0, 0}, tet_idx);
        CHECK(false);
    } catch (const densify::error &e) {
        CHECK(e.status() == DENSIFY_ERROR_INVALID_ARGUMENT);
    }
    try {
        m.info();  // moved-from: NULL handle
        CHECK(false);
    } catch (const densify::error &e) {
        CHECK(e.status() == DENSIFY_ERROR_NULL_POINTER);
    }

    // A thumbnail: opaque background corner, the mesh in the middle; bad options throw.
    densify::image thumb = densify::render(moved, 48, 32);
    CHECK(thumb.width == 48 && thumb.height == 32 && thumb.pixels.size() == 48 * 32 * 4);
    CHECK(thumb.pixels[3] == 255);
    const std::uint8_t *mid = &thumb.pixels[(16 * 48 + 24) * 4];
    CHECK(mid[3] == 255 && (mid[0] != thumb.pixels[0] || mid[1] != thumb.pixels[1]));
    CHECK(densify::render(moved, 48, 32).pixels == thumb.pixels);
    densify_render_options ro = densify_render_options_default();
    ro.samples = 9;
    try {
        densify::render(moved, ro);
        CHECK(false);
    } catch (const densify::error &e) {
        CHECK(e.status() == DENSIFY_ERROR_INVALID_ARGUMENT);
        CHECK(std::string(e.what()).find("samples") != std::string::npos);
    }

    // Separate handles on separate threads.
    std::vector<std::thread> threads;
    std::vector<int> ok(4, 0);
    for (int t = 0; t < 4; t++) {
        threads.emplace_back([t, &ok] {
            for (int k = 0; k < 100; k++) {
                std::vector<float> p = tet_pos;
                p[5] = float(t + 1);
                densify::mesh local(p, tet_idx);
                if (local.info().bbox_max[2] == float(t + 1)) ok[t]++;
            }
        });
    }
    for (auto &th : threads) th.join();
    for (int t = 0; t < 4; t++) CHECK(ok[t] == 100);
    return REPORT(WRAPPER_TESTS_NAME);
}
