// OpenMesh's Decimater with ModQuadric + ModNormalFlipping: the peer that densify's
// simplifier is compared with (tests/cpp/openmesh_tests.cpp) and benchmarked against
// (tests/cpp/openmesh_bench.cpp).
#ifndef DENSIFY_TESTS_OPENMESH_DECIMATE_HPP
#define DENSIFY_TESTS_OPENMESH_DECIMATE_HPP

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include <cstdint>
#include <vector>

namespace omtest {

using TriMesh = OpenMesh::TriMesh_ArrayKernelT<>;

/// Decimates `mesh` in place to at most `target_faces` faces; returns the face count
/// reached (OpenMesh stops earlier when no legal collapse is left).
inline std::size_t decimate(TriMesh &mesh, std::size_t target_faces) {
    mesh.request_face_normals();
    mesh.request_vertex_status();
    mesh.request_edge_status();
    mesh.request_face_status();
    mesh.update_face_normals();
    OpenMesh::Decimater::DecimaterT<TriMesh> dec(mesh);
    OpenMesh::Decimater::ModQuadricT<TriMesh>::Handle quadric;
    OpenMesh::Decimater::ModNormalFlippingT<TriMesh>::Handle flip;
    dec.add(quadric);
    dec.add(flip);
    dec.module(quadric).unset_max_err();  // pure priority, no error bound
    dec.initialize();
    dec.decimate_to_faces(0, target_faces);
    mesh.garbage_collection();
    return mesh.n_faces();
}

/// Packed positions and triangle indices of an OpenMesh mesh.
inline void to_buffers(const TriMesh &mesh, std::vector<float> &pos, std::vector<std::uint32_t> &idx) {
    pos.clear();
    idx.clear();
    for (auto v : mesh.vertices()) {
        auto p = mesh.point(v);
        pos.insert(pos.end(), {p[0], p[1], p[2]});
    }
    for (auto f : mesh.faces()) {
        for (auto v : mesh.fv_range(f)) idx.push_back(static_cast<std::uint32_t>(v.idx()));
    }
}

}  // namespace omtest

#endif
