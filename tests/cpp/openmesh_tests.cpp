// Cross-checks of densify (through its C API and the C++ wrapper) against OpenMesh:
// meshes are loaded or generated with OpenMesh, handed to densify from OpenMesh's
// buffers, and densify's results are checked with OpenMesh.
#include "check.hpp"
#include "densify.hpp"
#include "meshgen.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

using omtest::TriMesh;

static std::vector<omtest::named_mesh> test_meshes() {
    std::vector<omtest::named_mesh> out;
    TriMesh spot;
    OpenMesh::IO::Options opt;
    if (!OpenMesh::IO::read_mesh(spot, std::string(DENSIFY_TEST_DATA) + "/spot.obj", opt)) {
        std::fprintf(stderr, "cannot read spot.obj from %s\n", DENSIFY_TEST_DATA);
        std::exit(1);
    }
    out.push_back({"spot", spot});
    out.push_back({"icosphere", omtest::icosphere(4, 0.0f)});
    out.push_back({"bumpy-sphere", omtest::icosphere(4, 0.12f)});
    out.push_back({"torus", omtest::torus(64, 32)});
    out.push_back({"terrain", omtest::terrain(48)});
    out.push_back({"rounded-cube", omtest::rounded_cube(20)});
    return out;
}

static densify::mesh to_densify(const TriMesh &m) {
    std::vector<float> pos;
    std::vector<std::uint32_t> idx;
    omtest::to_buffers(m, pos, idx);
    return densify::mesh(pos, idx);
}

/// OpenMesh's view of densify's output: rebuilt from densify's buffers. Returns the
/// number of faces OpenMesh refused (non-manifold configurations).
static std::size_t to_openmesh(const densify::mesh &d, TriMesh &out) {
    auto pos = d.positions();
    auto idx = d.indices();
    std::vector<TriMesh::VertexHandle> vh;
    for (std::size_t i = 0; i < pos.size; i += 3) vh.push_back(out.add_vertex({pos[i], pos[i + 1], pos[i + 2]}));
    std::size_t refused = 0;
    for (std::size_t i = 0; i < idx.size; i += 3) {
        if (!out.add_face(vh[idx[i]], vh[idx[i + 1]], vh[idx[i + 2]]).is_valid()) refused++;
    }
    return refused;
}

/// densify's topology agrees with OpenMesh's on the same data.
static void check_info(const omtest::named_mesh &nm) {
    const TriMesh &m = nm.mesh;
    densify::mesh d = to_densify(m);
    auto info = d.info();
    std::size_t boundary = 0;
    for (auto e : m.edges()) boundary += m.is_boundary(e);
    long euler = long(m.n_vertices()) - long(m.n_edges()) + long(m.n_faces());
    bool ok = info.vertex_count == m.n_vertices() && info.face_count == m.n_faces() &&
              info.edge_count == m.n_edges() && info.boundary_edge_count == boundary &&
              info.euler_characteristic == euler && info.is_manifold;
    std::printf("info %-13s V %6zu F %6zu E %6zu boundary %4zu euler %3ld  %s\n", nm.name.c_str(),
                info.vertex_count, info.face_count, info.edge_count, info.boundary_edge_count,
                long(info.euler_characteristic), ok ? "agrees with OpenMesh" : "DIFFERS from OpenMesh");
    CHECK(ok);
    // The round trip through densify's buffers is exact and manifold for OpenMesh.
    TriMesh back;
    CHECK(to_openmesh(d, back) == 0);
    CHECK(back.n_faces() == m.n_faces());
}

/// OpenMesh's verdict on a densify result: every face accepted by the halfedge
/// structure, every vertex manifold.
static bool openmesh_manifold(const densify::mesh &d, TriMesh &om) {
    if (to_openmesh(d, om) != 0) return false;
    for (auto v : om.vertices()) {
        if (!om.is_isolated(v) && !om.is_manifold(v)) return false;
    }
    return true;
}

using Tri = std::array<float, 9>;

/// A face as its corner positions, rotated so the smallest corner comes first
/// (orientation kept).
static Tri canonical(const float *a, const float *b, const float *c) {
    const float *p[3] = {a, b, c};
    int k = 0;
    for (int i = 1; i < 3; i++) {
        if (std::lexicographical_compare(p[i], p[i] + 3, p[k], p[k] + 3)) k = i;
    }
    Tri t;
    for (int i = 0; i < 3; i++) std::copy(p[(k + i) % 3], p[(k + i) % 3] + 3, t.begin() + 3 * i);
    return t;
}

/// Every frozen input face appears in OpenMesh's copy of the output with the same
/// corner positions (bit for bit) and orientation.
static bool frozen_faces_kept(const densify::mesh &in, const densify::frozen &fz, const TriMesh &out) {
    std::set<Tri> have;
    for (auto f : out.faces()) {
        std::vector<TriMesh::Point> c;
        for (auto v : out.fv_range(f)) c.push_back(out.point(v));
        have.insert(canonical(c[0].data(), c[1].data(), c[2].data()));
    }
    auto pos = in.positions();
    auto idx = in.indices();
    for (auto f : fz.face_indices()) {
        Tri t = canonical(&pos[3 * idx[3 * f]], &pos[3 * idx[3 * f + 1]], &pos[3 * idx[3 * f + 2]]);
        if (!have.count(t)) return false;
    }
    return true;
}

/// densify at a target: face count, manifoldness, frozen faces, all checked by OpenMesh.
static void check_simplify_with_frozen(const omtest::named_mesh &nm) {
    densify::mesh d = to_densify(nm.mesh);
    // Seeds: every 97th vertex; the 1-ring faces around them are frozen.
    std::vector<std::uint32_t> seeds;
    for (std::uint32_t v = 0; v < d.vertex_count(); v += 97) seeds.push_back(v);
    auto fz = densify::frozen::around_vertices(d, seeds, 1);
    std::size_t target = std::max<std::size_t>(d.face_count() / 5, fz.size() + 50);
    auto s = densify::simplify(d, &fz, target);
    auto st = s.stats();
    densify::mesh out = s.mesh();
    TriMesh om;
    bool manifold = openmesh_manifold(out, om);
    bool count_ok = st.target_reached && om.n_faces() <= target && om.n_faces() + 2 >= target;
    bool kept = frozen_faces_kept(d, fz, om);
    std::printf("frozen %-13s %6zu -> %5zu faces (target %5zu, %4zu frozen): manifold %s, count %s, frozen kept %s\n",
                nm.name.c_str(), d.face_count(), std::size_t(om.n_faces()), target, fz.size(),
                manifold ? "yes" : "NO", count_ok ? "ok" : "WRONG", kept ? "yes" : "NO");
    CHECK(manifold);
    CHECK(count_ok);
    CHECK(kept);
    CHECK(st.frozen_faces == fz.size());
}

/// densify vs OpenMesh's Decimater (ModQuadric + ModNormalFlipping) at the same
/// target, both measured with densify's Metro against the original.
struct comparison {
    std::string name;
    std::size_t target, faces_densify, faces_openmesh;
    densify_metro_result densify_err, openmesh_err;
};

static comparison compare_with_decimater(const omtest::named_mesh &nm, double ratio) {
    densify::mesh d = to_densify(nm.mesh);
    std::size_t target = static_cast<std::size_t>(ratio * double(d.face_count()) + 0.5);
    auto s = densify::simplify(d, nullptr, target);
    TriMesh om = nm.mesh;
    omtest::decimate(om, target);
    densify::mesh om_as_densify = to_densify(om);
    TriMesh check;
    CHECK(openmesh_manifold(s.mesh(), check));
    comparison c{nm.name,
                 target,
                 densify_mesh_face_count(s.mesh_handle()),
                 std::size_t(om.n_faces()),
                 densify::metro(d.get(), s.mesh_handle()),
                 densify::metro(d, om_as_densify)};
    return c;
}

/// The LOD set of the C API: every level manifold for OpenMesh and at its budget, in
/// the default mode (learned detector, weighted quadrics: nothing frozen) and in the
/// paper's (neural gas, frozen 1-rings).
static void check_lod_set(const omtest::named_mesh &nm, bool paper) {
    densify::mesh d = to_densify(nm.mesh);
    densify_lod_options o = densify_lod_options_default();
    if (paper) {
        o.detector = DENSIFY_DETECTOR_NEURAL_GAS;
        o.preserve = DENSIFY_PRESERVE_FREEZE;
        o.nodes = 100;
        o.seed = 1;
        o.rings = 1;
    }
    auto set = densify::build_lods(d, o);
    CHECK(set.size() >= 1);
    for (std::size_t i = 0; i < set.size(); i++) {
        auto lv = set.level(i);
        TriMesh om;
        bool manifold = openmesh_manifold(set.mesh(i), om);
        CHECK(manifold);
        CHECK(om.n_faces() == lv.faces && lv.faces <= lv.target_faces && lv.faces + 2 >= lv.target_faces);
        CHECK(paper ? lv.frozen_faces > 0 : lv.frozen_faces == 0);
        std::printf("lod %-13s LOD%zu %5zu faces (target %5zu, ring %u, %4zu frozen) Hausdorff %.4f%% manifold %s\n",
                    nm.name.c_str(), i, lv.faces, lv.target_faces, lv.ring, lv.frozen_faces,
                    100 * lv.hausdorff / lv.bbox_diagonal, manifold ? "yes" : "NO");
    }
}

int main() {
    auto meshes = test_meshes();
    for (const auto &nm : meshes) check_info(nm);
    for (const auto &nm : meshes) check_simplify_with_frozen(nm);
    check_lod_set(meshes[0], true);
    check_lod_set(meshes[0], false);

    std::printf("\n%-13s %6s %6s %6s   %-21s %-21s\n", "mesh", "target", "F ours", "F OM",
                "Hausdorff % diag ours/OM", "mean % diag ours/OM");
    int no_higher = 0, compared = 0;
    for (double ratio : {0.25, 0.1}) {
        for (const auto &nm : meshes) {
            comparison c = compare_with_decimater(nm, ratio);
            double diag = c.densify_err.bbox_diagonal;
            std::printf("%-13s %6zu %6zu %6zu   %8.4f / %-8.4f   %8.5f / %-8.5f\n", c.name.c_str(), c.target,
                        c.faces_densify, c.faces_openmesh, 100 * c.densify_err.hausdorff / diag,
                        100 * c.openmesh_err.hausdorff / diag, 100 * c.densify_err.forward_mean / diag,
                        100 * c.openmesh_err.forward_mean / diag);
            CHECK(c.faces_densify <= c.target && c.faces_densify + 2 >= c.target);
            compared++;
            // The cross-check: densify's error is no higher than OpenMesh's, both as
            // Hausdorff distance and as mean distance.
            CHECK(c.densify_err.hausdorff <= c.openmesh_err.hausdorff);
            CHECK(c.densify_err.forward_mean <= c.openmesh_err.forward_mean);
            if (c.densify_err.hausdorff <= c.openmesh_err.hausdorff) no_higher++;
        }
    }
    std::printf("densify's Hausdorff error is no higher than OpenMesh's in %d of %d comparisons\n", no_higher,
                compared);
    return REPORT("openmesh_tests");
}
