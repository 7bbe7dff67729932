//! The C ABI: the only module with `unsafe` code. The header `include/densify.h` is
//! generated from it by cbindgen (`scripts/gen-header`).
//!
//! Conventions (after rustls-ffi and the wasmtime C API):
//!
//! - Every exported symbol and type has the `densify_` / `DENSIFY_` prefix.
//! - Objects are opaque handles (`densify_mesh *`, ...) created by the library and
//!   freed only by it, with `_free` functions that accept NULL. A `const` handle
//!   parameter means the call does not modify it.
//! - Fallible calls return [`densify_status`]; the message of the last failure on the
//!   calling thread is at [`densify_last_error_message`]. Outputs are written only on
//!   success. NULL pointers, bad sizes and bad indices give a status, never a crash.
//! - Every export runs through one panic boundary (`status::guard`): no Rust panic
//!   crosses into C.
//! - Options and output structs are `#[repr(C)]` with a leading `size` field and a
//!   `_default()` function. New fields are only appended, each at an offset at or
//!   beyond the previous version's `sizeof`, so older callers keep working: the
//!   library reads and writes only the first `size` bytes.
//! - Long calls take a [`densify_progress_fn`] that can cancel.
//! - Buffers borrowed from a handle (`densify_mesh_indices`, ...) stay valid until the
//!   handle is freed.
//!
//! Each unsafe block carries a `// SAFETY:` comment, each export a `# Safety` section.
#![allow(non_camel_case_types)]
#![deny(unsafe_op_in_unsafe_fn)]
#![deny(clippy::undocumented_unsafe_blocks)]

pub mod detect;
mod ffi;
pub mod lod;
pub mod mesh;
pub mod metro;
pub mod render;
pub mod simplify;
pub mod status;

pub use detect::*;
pub use lod::*;
pub use mesh::*;
pub use metro::*;
pub use render::*;
pub use simplify::*;
pub use status::*;

use std::ffi::{c_char, c_void};

/// The library's version as "MAJOR.MINOR.PATCH" (static string, never NULL). Compare
/// with the header's `DENSIFY_VERSION_STRING` (and `DENSIFY_VERSION_MAJOR`/`_MINOR`/
/// `_PATCH`) to detect a header/library mismatch. The header's macros are written from
/// Cargo.toml by `scripts/gen-header`.
#[no_mangle]
pub extern "C" fn densify_version() -> *const c_char {
    const V: &str = concat!(env!("CARGO_PKG_VERSION"), "\0");
    V.as_ptr() as *const c_char
}

/// Progress callback of long calls. `fraction` rises from 0 to 1; return `true` to
/// continue and `false` to cancel, which makes the call return
/// `DENSIFY_ERROR_CANCELLED` (outputs untouched). Called on the calling thread. It
/// must not unwind (C++ exceptions, longjmp) through the library.
pub type densify_progress_fn =
    Option<unsafe extern "C" fn(user_data: *mut c_void, fraction: f64) -> bool>;

/// A progress callback with its user data, callable from safe code.
#[derive(Clone, Copy)]
pub(crate) struct Progress {
    f: densify_progress_fn,
    user: *mut c_void,
}

impl Progress {
    /// # Safety
    /// `f`, if set, must be safe to call with `user` for the duration of the call.
    pub(crate) unsafe fn new(f: densify_progress_fn, user: *mut c_void) -> Progress {
        Progress { f, user }
    }

    /// Reports progress; `false` means the caller asked to cancel.
    pub(crate) fn report(&self, fraction: f64) -> bool {
        match self.f {
            None => true,
            // SAFETY: `new`'s contract makes the callback callable with `user`.
            Some(f) => unsafe { f(self.user, fraction.clamp(0.0, 1.0)) },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn version_matches_cargo_toml() {
        // SAFETY: densify_version returns a static NUL-terminated string.
        let s = unsafe { std::ffi::CStr::from_ptr(densify_version()) };
        assert_eq!(s.to_str().unwrap(), env!("CARGO_PKG_VERSION"));
    }
}
