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

/// The library's version string.
inline std::string version() { return densify_version(); }

}  // namespace densify

#endif  // DENSIFY_HPP
