//! Checked access to what the caller hands in: handles, output slots, versioned
//! structs, strided vertex streams and paths. Every raw pointer of the C API is read
//! through one of these helpers, which turn NULL and bad sizes into a [`Failure`].

use super::status::{Failure, FfiResult};
use std::ffi::{c_char, CStr};
use std::path::PathBuf;

/// Borrows a handle, failing on NULL.
///
/// # Safety
/// `p` must be NULL or point to a live `T` created by this library that no other
/// thread mutates during the call.
pub(crate) unsafe fn borrow<'a, T>(p: *const T, name: &str) -> FfiResult<&'a T> {
    // SAFETY: the caller guarantees `p` is NULL or valid; `as_ref` checks NULL.
    unsafe { p.as_ref() }.ok_or_else(|| Failure::null(name))
}

/// Checks that an output slot is not NULL (before any work is done, so that a NULL
/// output fails fast).
pub(crate) fn check_out<T>(p: *mut T, name: &str) -> FfiResult {
    if p.is_null() {
        Err(Failure::null(name))
    } else {
        Ok(())
    }
}

/// Writes an output. Call only after the operation succeeded.
///
/// # Safety
/// `p` must be non-NULL (checked by [`check_out`]) and valid for writing a `T`.
pub(crate) unsafe fn write_out<T>(p: *mut T, value: T) {
    // SAFETY: the caller guarantees `p` is valid for writes; `write` does not drop
    // the (possibly uninitialised) old value.
    unsafe { p.write(value) }
}

/// Moves a Rust value into a heap handle for C.
pub(crate) fn into_handle<T>(value: T) -> *mut T {
    Box::into_raw(Box::new(value))
}

/// Frees a handle made by [`into_handle`]; NULL is a no-op.
///
/// # Safety
/// `p` must be NULL or a pointer returned by [`into_handle`] for the same `T` and not
/// freed before.
pub(crate) unsafe fn free_handle<T>(p: *mut T) {
    if !p.is_null() {
        // SAFETY: the caller guarantees `p` came from `Box::into_raw` and is live.
        drop(unsafe { Box::from_raw(p) });
    }
}

/// A `#[repr(C)]` struct whose first field is `size: usize`, set by the caller to
/// `sizeof` the struct as its header declares it.
///
/// # Safety
/// Implementors must be `#[repr(C)]` with `size: usize` as the first field, and every
/// bit pattern that an old caller may leave in a field's bytes must be valid for it
/// (plain numbers, pointers, `Option<fn>`; no Rust enums or `bool`s read from C).
pub(crate) unsafe trait Versioned: Copy {
    /// The value of `T_default()`: every field at its documented default.
    fn default_value() -> Self;
}

fn check_size(size: usize, full: usize, name: &str) -> FfiResult {
    let us = std::mem::size_of::<usize>();
    let hint = if size > full {
        " (the caller was built against a newer header than this library)"
    } else {
        " (set it to sizeof the struct, or start from the _default() function)"
    };
    if size < us || size > full {
        return Err(Failure::new(
            super::densify_status::DENSIFY_ERROR_STRUCT_SIZE,
            format!("`{name}->size` is {size}; this library accepts {us}..={full}{hint}"),
        ));
    }
    Ok(())
}

/// Reads a caller's versioned struct: the leading `size` bytes are taken from the
/// caller and fields past them keep their defaults. NULL gives the defaults.
///
/// Fields are only ever appended, each at an offset at or beyond the previous
/// version's `sizeof`, so a prefix of `size` bytes holds whole fields.
///
/// # Safety
/// `p` must be NULL or point to at least `(*p).size` readable bytes.
pub(crate) unsafe fn read_versioned<T: Versioned>(p: *const T, name: &str) -> FfiResult<T> {
    let mut value = T::default_value();
    if p.is_null() {
        return Ok(value);
    }
    // SAFETY: `p` is non-NULL and points to a struct whose first field is a usize.
    let size = unsafe { (p as *const usize).read_unaligned() };
    let full = std::mem::size_of::<T>();
    check_size(size, full, name)?;
    // SAFETY: the caller guarantees `size` readable bytes at `p`; `value` has `full`
    // >= `size` bytes; the regions do not overlap; by the `Versioned` contract any
    // byte pattern is valid for the fields involved.
    unsafe { std::ptr::copy_nonoverlapping(p as *const u8, &mut value as *mut T as *mut u8, size) };
    Ok(value)
}

/// Writes a versioned output struct: the first `(*p).size` bytes of `value` (the
/// caller's `size` field is kept).
///
/// # Safety
/// `p` must be non-NULL and point to at least `(*p).size` writable bytes.
pub(crate) unsafe fn write_versioned<T: Versioned>(p: *mut T, value: &T, name: &str) -> FfiResult {
    // SAFETY: `p` is non-NULL (checked by the caller) and starts with a usize.
    let size = unsafe { (p as *const usize).read_unaligned() };
    let full = std::mem::size_of::<T>();
    let us = std::mem::size_of::<usize>();
    check_size(size, full, name)?;
    // SAFETY: the caller guarantees `size` writable bytes at `p`; we copy the bytes
    // after the size field, `size - us` of them, from a valid `T`.
    unsafe {
        std::ptr::copy_nonoverlapping(
            (value as *const T as *const u8).add(us),
            (p as *mut u8).add(us),
            size - us,
        )
    };
    Ok(())
}

/// Reads `count` items of `N` floats each, `stride` bytes apart (0 means tightly
/// packed). Unaligned data is fine.
///
/// # Safety
/// `data` must be NULL or point to `(count - 1) * stride + N * 4` readable bytes.
pub(crate) unsafe fn read_strided<const N: usize>(
    data: *const f32,
    count: usize,
    stride: usize,
    name: &str,
) -> FfiResult<Vec<[f32; N]>> {
    let item = N * std::mem::size_of::<f32>();
    let stride = if stride == 0 { item } else { stride };
    if stride < item {
        return Err(Failure::arg(format!(
            "`{name}` stride is {stride} bytes, less than one element ({item} bytes)"
        )));
    }
    if count == 0 {
        return Ok(Vec::new());
    }
    if data.is_null() {
        return Err(Failure::null(name));
    }
    if (count - 1)
        .checked_mul(stride)
        .and_then(|b| b.checked_add(item))
        .is_none()
        || count > isize::MAX as usize / item
    {
        return Err(Failure::arg(format!(
            "`{name}`: {count} elements of stride {stride} overflow the address space"
        )));
    }
    let base = data as *const u8;
    let mut out = Vec::with_capacity(count);
    for i in 0..count {
        let mut v = [0f32; N];
        for (k, c) in v.iter_mut().enumerate() {
            // SAFETY: i * stride + 4k + 4 <= (count-1) * stride + item, which the
            // caller guarantees readable; read_unaligned tolerates any alignment.
            *c = unsafe { (base.add(i * stride + 4 * k) as *const f32).read_unaligned() };
        }
        out.push(v);
    }
    Ok(out)
}

/// Copies `data` into a caller's buffer of `capacity` bytes, failing (before writing
/// anything) when it is too small.
///
/// # Safety
/// `dst` must be non-NULL and valid for writing `capacity` bytes.
pub(crate) unsafe fn write_bytes(
    dst: *mut u8,
    capacity: usize,
    data: &[u8],
    name: &str,
) -> FfiResult {
    if capacity < data.len() {
        return Err(Failure::arg(format!(
            "`{name}` holds {capacity} bytes; {} are needed",
            data.len()
        )));
    }
    // SAFETY: the caller guarantees `capacity` >= `data.len()` writable bytes at
    // `dst`; `data` is a separate Rust allocation, so they do not overlap.
    unsafe { std::ptr::copy_nonoverlapping(data.as_ptr(), dst, data.len()) };
    Ok(())
}

/// Reads a caller's array of `count` u32 values.
///
/// # Safety
/// `data` must be NULL or point to `count` readable u32s (any alignment).
pub(crate) unsafe fn read_u32s(data: *const u32, count: usize, name: &str) -> FfiResult<Vec<u32>> {
    if count == 0 {
        return Ok(Vec::new());
    }
    if data.is_null() {
        return Err(Failure::null(name));
    }
    if count > isize::MAX as usize / 4 {
        return Err(Failure::arg(format!(
            "`{name}`: count {count} is too large"
        )));
    }
    // SAFETY: the caller guarantees `count` readable u32s; read_unaligned tolerates
    // any alignment.
    Ok((0..count)
        .map(|i| unsafe { data.add(i).read_unaligned() })
        .collect())
}

/// A path from a NUL-terminated C string (bytes, as the OS takes them).
///
/// # Safety
/// `p` must be NULL or point to a NUL-terminated string.
pub(crate) unsafe fn path(p: *const c_char, name: &str) -> FfiResult<PathBuf> {
    if p.is_null() {
        return Err(Failure::null(name));
    }
    // SAFETY: non-NULL and NUL-terminated by the caller's contract.
    let bytes = unsafe { CStr::from_ptr(p) }.to_bytes();
    if bytes.is_empty() {
        return Err(Failure::arg(format!("`{name}` is an empty string")));
    }
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        Ok(PathBuf::from(std::ffi::OsStr::from_bytes(bytes)))
    }
    #[cfg(not(unix))]
    {
        std::str::from_utf8(bytes)
            .map(PathBuf::from)
            .map_err(|_| Failure::arg(format!("`{name}` is not valid UTF-8")))
    }
}
