// densify.hpp: header-only C++17 RAII wrapper over the densify C API (densify.h).
//
// Error model: exceptions. Every failing C call throws densify::error, which carries
// the densify_status and the library's message. Reasons: constructors (loading or
// creating a mesh) cannot return a status, C++17 has no std::expected, and a failed
// mesh operation is exceptional in engine pipelines. Code built without exceptions
// uses the C API directly; this header adds nothing the C API lacks.
//
// Handles are move-only; destructors free them. Buffers returned by const accessors
// are views into the owning object and live as long as it does.
#ifndef DENSIFY_HPP
#define DENSIFY_HPP

#include "densify.h"

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace densify {

/// A failed densify call: the status and the library's message.
class error : public std::runtime_error {
public:
    error(densify_status status, const std::string &message)
        : std::runtime_error(message), status_(status) {}
    /// The C status code.
    densify_status status() const noexcept { return status_; }

private:
    densify_status status_;
};

/// Throws densify::error for a non-OK status.
inline void check(densify_status status) {
    if (status != DENSIFY_OK) {
        throw error(status, std::string(densify_status_name(status)) + ": " +
                                densify_last_error_message());
    }
}

/// A read-only view of a contiguous array owned by a densify object.
template <typename T>
struct span {
    const T *data = nullptr;
    std::size_t size = 0;
    const T *begin() const noexcept { return data; }
    const T *end() const noexcept { return data + size; }
    const T &operator[](std::size_t i) const noexcept { return data[i]; }
    bool empty() const noexcept { return size == 0; }
};

namespace detail {
/// Unique ownership of a C handle with its free function.
template <typename T, void (*Free)(T *)>
class handle {
public:
    handle() noexcept = default;
    explicit handle(T *p) noexcept : p_(p) {}
    handle(handle &&o) noexcept : p_(std::exchange(o.p_, nullptr)) {}
    handle &operator=(handle &&o) noexcept {
        if (this != &o) {
            Free(p_);
            p_ = std::exchange(o.p_, nullptr);
        }
        return *this;
    }
    handle(const handle &) = delete;
    handle &operator=(const handle &) = delete;
    ~handle() { Free(p_); }
    T *get() const noexcept { return p_; }
    explicit operator bool() const noexcept { return p_ != nullptr; }

private:
    T *p_ = nullptr;
};
}  // namespace detail

/// An indexed triangle mesh owned by the library.
class mesh {
public:
    /// Copies caller buffers (see densify_mesh_desc); throws on invalid data.
    explicit mesh(const densify_mesh_desc &desc) {
        densify_mesh *m = nullptr;
        check(densify_mesh_new(&desc, &m));
        h_ = handle_t(m);
    }

    /// Copies packed positions (xyz per vertex) and indices (three per triangle).
    mesh(const std::vector<float> &positions, const std::vector<std::uint32_t> &indices)
        : mesh(make_desc(positions, indices)) {}

    /// Takes ownership of a C handle (non-NULL).
    explicit mesh(densify_mesh *owned) noexcept : h_(owned) {}

    /// Reads a mesh file (OBJ, glTF/GLB, PLY, OFF, STL).
    static mesh load(const std::string &path) {
        densify_mesh *m = nullptr;
        check(densify_mesh_load(path.c_str(), &m));
        return mesh(m);
    }

    /// Writes the mesh in the format its extension names, atomically.
    void save(const std::string &path) const { check(densify_mesh_save(h_.get(), path.c_str())); }

    /// A deep copy.
    mesh clone() const {
        densify_mesh *m = nullptr;
        check(densify_mesh_clone(h_.get(), &m));
        return mesh(m);
    }

    std::size_t vertex_count() const noexcept { return densify_mesh_vertex_count(h_.get()); }
    std::size_t face_count() const noexcept { return densify_mesh_face_count(h_.get()); }

    /// Packed positions, 3 floats per vertex.
    span<float> positions() const { return buffer(DENSIFY_BUFFER_POSITIONS); }
    /// Packed normals, 3 floats per vertex; empty if the mesh has none.
    span<float> normals() const { return buffer(DENSIFY_BUFFER_NORMALS); }
    /// Packed texture coordinates, 2 floats per vertex; empty if none.
    span<float> uvs() const { return buffer(DENSIFY_BUFFER_UVS); }
    /// Triangle indices, three per face.
    span<std::uint32_t> indices() const {
        span<std::uint32_t> s;
        check(densify_mesh_indices(h_.get(), &s.data, &s.size));
        return s;
    }

    /// Counts, topology and extent.
    densify_mesh_info info() const {
        densify_mesh_info i{};
        i.size = sizeof i;
        check(densify_mesh_get_info(h_.get(), &i));
        return i;
    }

    /// Non-fatal findings (zero-area, duplicate faces, unreferenced vertices...) as
    /// (finding, message) pairs.
    std::vector<std::pair<densify_finding, std::string>> validate() const {
        densify_report *r = nullptr;
        check(densify_mesh_validate(h_.get(), &r));
        detail::handle<densify_report, densify_report_free> owned(r);
        std::vector<std::pair<densify_finding, std::string>> out;
        for (std::size_t i = 0; i < densify_report_count(r); i++) {
            densify_finding f{};
            check(densify_report_get(r, i, &f));
            out.emplace_back(f, densify_report_message(r, i));
        }
        return out;
    }

    /// The C handle, still owned by this object.
    const densify_mesh *get() const noexcept { return h_.get(); }
    densify_mesh *get() noexcept { return h_.get(); }

private:
    using handle_t = detail::handle<densify_mesh, densify_mesh_free>;
    handle_t h_;

    static densify_mesh_desc make_desc(const std::vector<float> &positions,
                                       const std::vector<std::uint32_t> &indices) {
        if (positions.size() % 3 != 0) {
            throw error(DENSIFY_ERROR_INVALID_ARGUMENT,
                        "positions: size is not a multiple of 3");
        }
        densify_mesh_desc d = densify_mesh_desc_default();
        d.positions = positions.data();
        d.vertex_count = positions.size() / 3;
        d.indices = indices.data();
        d.index_count = indices.size();
        return d;
    }

    span<float> buffer(densify_buffer which) const {
        span<float> s;
        check(densify_mesh_buffer(h_.get(), static_cast<std::uint32_t>(which), &s.data, &s.size));
        return s;
    }
};

/// Interest points found by densify::detect.
class detection {
public:
    explicit detection(densify_detection *owned) noexcept : h_(owned) {}
    /// Interest vertices (indices into the mesh's file vertices), ascending.
    span<std::uint32_t> vertices() const {
        span<std::uint32_t> s;
        check(densify_detection_vertices(h_.get(), &s.data, &s.size));
        return s;
    }
    /// Their positions, 3 floats each.
    span<float> points() const {
        span<float> s;
        check(densify_detection_points(h_.get(), &s.data, &s.size));
        s.size *= 3;
        return s;
    }
    /// Per-vertex importance in [0, 1], one per mesh vertex; empty for detectors
    /// without a field (neural gas, random).
    span<float> field() const {
        span<float> s;
        check(densify_detection_field(h_.get(), &s.data, &s.size));
        return s;
    }
    std::size_t size() const noexcept { return densify_detection_count(h_.get()); }
    const densify_detection *get() const noexcept { return h_.get(); }

private:
    detail::handle<densify_detection, densify_detection_free> h_;
};

/// Runs a detector (defaults: the neural gas).
inline detection detect(const mesh &m, const densify_detect_options &options = densify_detect_options_default()) {
    densify_detection *d = nullptr;
    check(densify_detect(m.get(), &options, &d));
    return detection(d);
}

/// Runs the given detector with its default options (seed 0).
inline detection detect(const mesh &m, densify_detector which) {
    densify_detect_options o = densify_detect_options_default();
    o.detector = static_cast<std::uint32_t>(which);
    return detect(m, o);
}

/// Faces of one mesh that simplification keeps bit-identical.
class frozen {
public:
    explicit frozen(densify_frozen *owned) noexcept : h_(owned) {}
    /// The n-ring faces around seed vertices.
    static frozen around_vertices(const mesh &m, const std::vector<std::uint32_t> &vertices, unsigned rings) {
        densify_frozen *f = nullptr;
        check(densify_frozen_from_vertices(m.get(), vertices.data(), vertices.size(), rings, &f));
        return frozen(f);
    }
    /// The n-ring faces around a detection's interest points.
    static frozen around(const mesh &m, const detection &d, unsigned rings) {
        densify_frozen *f = nullptr;
        check(densify_frozen_from_detection(m.get(), d.get(), rings, &f));
        return frozen(f);
    }
    /// Explicit faces.
    static frozen faces(const mesh &m, const std::vector<std::uint32_t> &faces) {
        densify_frozen *f = nullptr;
        check(densify_frozen_from_faces(m.get(), faces.data(), faces.size(), &f));
        return frozen(f);
    }
    /// The frozen faces, ascending.
    span<std::uint32_t> face_indices() const {
        span<std::uint32_t> s;
        check(densify_frozen_faces(h_.get(), &s.data, &s.size));
        return s;
    }
    std::size_t size() const noexcept { return densify_frozen_count(h_.get()); }
    const densify_frozen *get() const noexcept { return h_.get(); }

private:
    detail::handle<densify_frozen, densify_frozen_free> h_;
};

/// The result of densify::simplify. The mesh it holds lives as long as it does.
class simplified {
public:
    explicit simplified(densify_simplified *owned) noexcept : h_(owned) {}
    /// A copy of the simplified mesh, owned by the caller.
    densify::mesh mesh() const {
        densify_mesh *m = nullptr;
        check(densify_mesh_clone(densify_simplified_mesh(h_.get()), &m));
        return densify::mesh(m);
    }
    /// The simplified mesh, owned by this result.
    const densify_mesh *mesh_handle() const noexcept { return densify_simplified_mesh(h_.get()); }
    densify_simplify_stats stats() const {
        densify_simplify_stats s{};
        s.size = sizeof s;
        check(densify_simplified_stats(h_.get(), &s));
        return s;
    }
    /// Why the budget was not reached; empty when it was.
    std::string reason() const {
        const char *r = densify_simplified_reason(h_.get());
        return r ? r : "";
    }
    /// Output vertex -> input vertex, output face -> input face, or the frozen output faces.
    span<std::uint32_t> origin(densify_origin which) const {
        span<std::uint32_t> s;
        check(densify_simplified_origin(h_.get(), static_cast<std::uint32_t>(which), &s.data, &s.size));
        return s;
    }

private:
    detail::handle<densify_simplified, densify_simplified_free> h_;
};

/// Simplifies to the options' budget keeping `keep` (may be null) bit-identical.
inline simplified simplify(const mesh &m, const frozen *keep,
                           const densify_simplify_options &options = densify_simplify_options_default()) {
    densify_simplified *s = nullptr;
    check(densify_simplify(m.get(), keep ? keep->get() : nullptr, &options, &s));
    return simplified(s);
}

/// Simplifies to `target_faces` faces keeping `keep` (may be null).
inline simplified simplify(const mesh &m, const frozen *keep, std::size_t target_faces) {
    densify_simplify_options o = densify_simplify_options_default();
    o.target_faces = target_faces;
    return simplify(m, keep, o);
}

/// Metro error of `approximation` against `reference` (C handles, e.g. a result's mesh).
inline densify_metro_result metro(const densify_mesh *reference, const densify_mesh *approximation,
                                  const densify_metro_options &options = densify_metro_options_default()) {
    densify_metro_result r{};
    r.size = sizeof r;
    check(densify_metro(reference, approximation, &options, &r));
    return r;
}

/// Metro error of two meshes.
inline densify_metro_result metro(const mesh &reference, const mesh &approximation,
                                  const densify_metro_options &options = densify_metro_options_default()) {
    return metro(reference.get(), approximation.get(), options);
}

/// A picture of a mesh: `width * height` RGBA8 pixels (sRGB, straight alpha), rows from
/// the top.
struct image {
    std::uint32_t width = 0;
    std::uint32_t height = 0;
    std::vector<std::uint8_t> pixels;
};

/// Renders a mesh (C handle) with the software rasteriser (e.g. for a thumbnail).
inline image render(const densify_mesh *m,
                    const densify_render_options &options = densify_render_options_default()) {
    std::size_t bytes = 0;
    check(densify_render_buffer_size(&options, &bytes));
    image img;
    img.width = options.width;
    img.height = options.height;
    img.pixels.resize(bytes);
    check(densify_render_rgba(m, &options, img.pixels.data(), img.pixels.size()));
    return img;
}

/// Renders a mesh `width` x `height` from the front.
inline image render(const mesh &m, std::uint32_t width, std::uint32_t height) {
    densify_render_options o = densify_render_options_default();
    o.width = width;
    o.height = height;
    return render(m.get(), o);
}

/// Renders a mesh with the given options.
inline image render(const mesh &m,
                    const densify_render_options &options = densify_render_options_default()) {
    return render(m.get(), options);
}

/// A built LOD set (finest level first); level meshes live as long as the set.
class lod_set {
public:
    explicit lod_set(densify_lod_set *owned) noexcept : h_(owned) {}
    std::size_t size() const noexcept { return densify_lod_set_level_count(h_.get()); }
    /// Counts and errors of level `i`.
    densify_lod_level level(std::size_t i) const {
        densify_lod_level l{};
        l.size = sizeof l;
        check(densify_lod_set_level(h_.get(), i, &l));
        return l;
    }
    /// A copy of level `i`'s mesh.
    densify::mesh mesh(std::size_t i) const {
        const densify_mesh *m = densify_lod_set_level_mesh(h_.get(), i);
        if (!m) throw error(DENSIFY_ERROR_INVALID_ARGUMENT, "LOD level out of range");
        densify_mesh *copy = nullptr;
        check(densify_mesh_clone(m, &copy));
        return densify::mesh(copy);
    }
    /// Writes all levels as one glTF MSFT_lod chain (.glb or .gltf).
    void save_gltf(const std::string &path) const { check(densify_lod_set_save_gltf(h_.get(), path.c_str())); }

private:
    detail::handle<densify_lod_set, densify_lod_set_free> h_;
};

/// Builds the LOD set of a mesh (defaults: 4 predicted levels).
inline lod_set build_lods(const mesh &m, const densify_lod_options &options = densify_lod_options_default()) {
    densify_lod_set *s = nullptr;
    check(densify_lod_build(m.get(), &options, &s));
    return lod_set(s);
}

/// The library's version string.
inline std::string version() { return densify_version(); }

}  // namespace densify

#endif  // DENSIFY_HPP
