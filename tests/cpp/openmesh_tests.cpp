// Cross-checks of densify (through its C API and the C++ wrapper) against OpenMesh:
// meshes are loaded or generated with OpenMesh, handed to densify from OpenMesh's
// buffers, and densify's results are checked with OpenMesh.
#include "check.hpp"
#include "densify.hpp"
#include "meshgen.hpp"

#include <cstdio>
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

int main() {
    auto meshes = test_meshes();
    for (const auto &nm : meshes) check_info(nm);
    return REPORT("openmesh_tests");
}
