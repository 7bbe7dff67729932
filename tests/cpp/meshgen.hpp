// Procedural test meshes for the C++ cross-checks, built as OpenMesh meshes so that
// OpenMesh and densify see exactly the same data.
#ifndef DENSIFY_TESTS_MESHGEN_HPP
#define DENSIFY_TESTS_MESHGEN_HPP

#include "openmesh_decimate.hpp"

#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace omtest {

inline TriMesh from_arrays(const std::vector<float> &pos, const std::vector<unsigned> &idx) {
    TriMesh m;
    std::vector<TriMesh::VertexHandle> vh;
    for (std::size_t i = 0; i + 2 < pos.size(); i += 3) vh.push_back(m.add_vertex({pos[i], pos[i + 1], pos[i + 2]}));
    for (std::size_t i = 0; i + 2 < idx.size(); i += 3) m.add_face(vh[idx[i]], vh[idx[i + 1]], vh[idx[i + 2]]);
    return m;
}

/// Icosahedron subdivided `levels` times, projected to the unit sphere; `bump`
/// modulates the radius (0 = a sphere).
inline TriMesh icosphere(int levels, float bump) {
    const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
    std::vector<float> p = {-1, t, 0, 1, t, 0, -1, -t, 0, 1, -t, 0, 0, -1, t, 0, 1, t,
                            0, -1, -t, 0, 1, -t, t, 0, -1, t, 0, 1, -t, 0, -1, -t, 0, 1};
    std::vector<unsigned> f = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4,
                               11, 10, 2, 10, 7, 6, 7, 1, 8, 3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8,
                               3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
    for (int l = 0; l < levels; l++) {
        std::map<std::pair<unsigned, unsigned>, unsigned> mid;
        auto midpoint = [&](unsigned a, unsigned b) {
            auto key = std::minmax(a, b);
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            unsigned id = static_cast<unsigned>(p.size() / 3);
            for (int k = 0; k < 3; k++) p.push_back(0.5f * (p[3 * a + k] + p[3 * b + k]));
            mid[key] = id;
            return id;
        };
        std::vector<unsigned> g;
        for (std::size_t i = 0; i < f.size(); i += 3) {
            unsigned a = f[i], b = f[i + 1], c = f[i + 2];
            unsigned ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
            g.insert(g.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
        }
        f.swap(g);
    }
    for (std::size_t v = 0; v < p.size(); v += 3) {
        float x = p[v], y = p[v + 1], z = p[v + 2];
        float len = std::sqrt(x * x + y * y + z * z);
        x /= len, y /= len, z /= len;
        float r = 1.0f + bump * std::sin(7 * x) * std::sin(5 * y) * std::sin(6 * z);
        p[v] = r * x, p[v + 1] = r * y, p[v + 2] = r * z;
    }
    return from_arrays(p, f);
}

/// A torus with major radius 1, minor radius 0.3.
inline TriMesh torus(unsigned nu, unsigned nv) {
    std::vector<float> p;
    std::vector<unsigned> f;
    for (unsigned i = 0; i < nu; i++) {
        for (unsigned j = 0; j < nv; j++) {
            float u = 6.2831853f * i / nu, v = 6.2831853f * j / nv;
            p.insert(p.end(), {(1 + 0.3f * std::cos(v)) * std::cos(u), (1 + 0.3f * std::cos(v)) * std::sin(u),
                               0.3f * std::sin(v)});
        }
    }
    for (unsigned i = 0; i < nu; i++) {
        for (unsigned j = 0; j < nv; j++) {
            unsigned a = i * nv + j, b = ((i + 1) % nu) * nv + j, c = ((i + 1) % nu) * nv + (j + 1) % nv,
                     d = i * nv + (j + 1) % nv;
            f.insert(f.end(), {a, b, c, a, c, d});
        }
    }
    return from_arrays(p, f);
}

/// An open height field over an n x n grid (one boundary loop).
inline TriMesh terrain(unsigned n) {
    std::vector<float> p;
    std::vector<unsigned> f;
    for (unsigned i = 0; i < n; i++) {
        for (unsigned j = 0; j < n; j++) {
            float x = float(i) / (n - 1), y = float(j) / (n - 1);
            p.insert(p.end(), {x, y, 0.15f * std::sin(9 * x) * std::cos(7 * y) + 0.05f * std::sin(23 * x * y)});
        }
    }
    for (unsigned i = 0; i + 1 < n; i++) {
        for (unsigned j = 0; j + 1 < n; j++) {
            unsigned a = i * n + j, b = (i + 1) * n + j, c = (i + 1) * n + j + 1, d = i * n + j + 1;
            f.insert(f.end(), {a, b, c, a, c, d});
        }
    }
    return from_arrays(p, f);
}

/// A cube with n x n quads per side pushed towards a rounded box (sharp-ish edges).
inline TriMesh rounded_cube(unsigned n) {
    std::vector<float> p;
    std::vector<unsigned> f;
    for (int axis = 0; axis < 3; axis++) {
        for (int sign = -1; sign <= 1; sign += 2) {
            unsigned base = static_cast<unsigned>(p.size() / 3);
            for (unsigned i = 0; i <= n; i++) {
                for (unsigned j = 0; j <= n; j++) {
                    float c[3];
                    c[axis] = float(sign);
                    c[(axis + 1) % 3] = -1 + 2.0f * i / n;
                    c[(axis + 2) % 3] = -1 + 2.0f * j / n;
                    // superellipsoid-like rounding: shrink towards the centre near corners
                    float len = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
                    float lmax = std::max(std::fabs(c[0]), std::max(std::fabs(c[1]), std::fabs(c[2])));
                    float s = std::pow(lmax / len, 0.35f);
                    p.insert(p.end(), {c[0] * s, c[1] * s, c[2] * s});
                }
            }
            for (unsigned i = 0; i < n; i++) {
                for (unsigned j = 0; j < n; j++) {
                    unsigned a = base + i * (n + 1) + j, b = a + (n + 1), c = b + 1, d = a + 1;
                    if (sign > 0) f.insert(f.end(), {a, b, c, a, c, d});
                    else f.insert(f.end(), {a, c, b, a, d, c});
                }
            }
        }
    }
    // Weld the shared cube edges so the surface is closed.
    std::map<std::tuple<long, long, long>, unsigned> seen;
    std::vector<unsigned> remap(p.size() / 3);
    std::vector<float> q;
    for (std::size_t v = 0; v < p.size() / 3; v++) {
        auto key = std::make_tuple(std::lround(p[3 * v] * 1e5), std::lround(p[3 * v + 1] * 1e5),
                                   std::lround(p[3 * v + 2] * 1e5));
        auto it = seen.find(key);
        if (it == seen.end()) {
            unsigned id = static_cast<unsigned>(q.size() / 3);
            seen[key] = id;
            q.insert(q.end(), {p[3 * v], p[3 * v + 1], p[3 * v + 2]});
            remap[v] = id;
        } else {
            remap[v] = it->second;
        }
    }
    for (auto &i : f) i = remap[i];
    return from_arrays(q, f);
}

struct named_mesh {
    std::string name;
    TriMesh mesh;
};

}  // namespace omtest

#endif
