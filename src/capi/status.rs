//! Status codes, the thread-local last-error message and the panic boundary.
//!
//! Every export runs its body through `guard` (or `guard_value` for the few
//! exports that return a plain value): a Rust panic is caught there and turned into
//! [`densify_status::DENSIFY_ERROR_PANIC`], so no unwind ever crosses into C.

use crate::Error;
use std::cell::RefCell;
use std::ffi::{c_char, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// What a fallible call returns. Numbers are part of the ABI: they are never reused
/// or renumbered, new codes get new numbers.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum densify_status {
    /// Success. Outputs have been written.
    DENSIFY_OK = 0,
    /// A required pointer argument was NULL.
    DENSIFY_ERROR_NULL_POINTER = 1,
    /// An argument is out of its range: a zero or inconsistent size, a stride too
    /// small, an option value that is not allowed, an index past the end.
    DENSIFY_ERROR_INVALID_ARGUMENT = 2,
    /// The mesh data cannot be used: a face index out of range, a NaN or infinite
    /// coordinate, no faces.
    DENSIFY_ERROR_INVALID_MESH = 3,
    /// A file could not be read or written (see the message for the OS error).
    DENSIFY_ERROR_IO = 4,
    /// A file's content is malformed.
    DENSIFY_ERROR_PARSE = 5,
    /// The progress callback asked to stop.
    DENSIFY_ERROR_CANCELLED = 6,
    /// An internal error was caught at the library boundary (a bug in densify;
    /// please report it with the message).
    DENSIFY_ERROR_PANIC = 7,
    /// The options struct's `size` field is smaller than its first field or larger
    /// than this version of the library knows (built against a newer header).
    DENSIFY_ERROR_STRUCT_SIZE = 8,
}

use densify_status::*;

/// A failed call: the status to return and the message for
/// [`densify_last_error_message`].
#[derive(Debug)]
pub(crate) struct Failure {
    pub(crate) status: densify_status,
    pub(crate) message: String,
}

impl Failure {
    pub(crate) fn new(status: densify_status, message: impl Into<String>) -> Failure {
        Failure {
            status,
            message: message.into(),
        }
    }

    /// A NULL required argument, naming it.
    pub(crate) fn null(what: &str) -> Failure {
        Failure::new(DENSIFY_ERROR_NULL_POINTER, format!("`{what}` is NULL"))
    }

    /// An out-of-range argument.
    pub(crate) fn arg(message: impl Into<String>) -> Failure {
        Failure::new(DENSIFY_ERROR_INVALID_ARGUMENT, message)
    }

    /// Unusable mesh data.
    pub(crate) fn mesh(message: impl Into<String>) -> Failure {
        Failure::new(DENSIFY_ERROR_INVALID_MESH, message)
    }
}

impl From<Error> for Failure {
    fn from(e: Error) -> Failure {
        let status = match &e {
            Error::Io { .. } => DENSIFY_ERROR_IO,
            Error::Parse { .. } => DENSIFY_ERROR_PARSE,
            Error::Input(_) => DENSIFY_ERROR_INVALID_ARGUMENT,
            Error::Cancelled => DENSIFY_ERROR_CANCELLED,
        };
        Failure::new(status, e.to_string())
    }
}

/// Result type of export bodies.
pub(crate) type FfiResult<T = ()> = std::result::Result<T, Failure>;

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn set_last_error(message: &str) {
    // Interior NULs would truncate the C string; replace them.
    let c = CString::new(message.replace('\0', "\\0")).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = c);
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_string()
    }
}

/// The panic boundary of every status-returning export: runs `body`, records the
/// message of a failure or a caught panic for this thread, and returns the status.
pub(crate) fn guard(fn_name: &str, body: impl FnOnce() -> FfiResult) -> densify_status {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => DENSIFY_OK,
        Ok(Err(f)) => {
            set_last_error(&format!("{fn_name}: {}", f.message));
            f.status
        }
        Err(payload) => {
            set_last_error(&format!(
                "{fn_name}: internal error: {}",
                panic_message(payload.as_ref())
            ));
            DENSIFY_ERROR_PANIC
        }
    }
}

/// The panic boundary of exports that return a plain value: `fallback` on panic.
pub(crate) fn guard_value<T>(fn_name: &str, fallback: T, body: impl FnOnce() -> T) -> T {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(v) => v,
        Err(payload) => {
            set_last_error(&format!(
                "{fn_name}: internal error: {}",
                panic_message(payload.as_ref())
            ));
            fallback
        }
    }
}

/// The message of the last failed call on the calling thread, or an empty string if
/// no call on this thread has failed yet. Never NULL.
///
/// The string belongs to the library and stays valid until the next failing densify
/// call on the same thread; copy it to keep it.
#[no_mangle]
pub extern "C" fn densify_last_error_message() -> *const c_char {
    guard_value("densify_last_error_message", c"".as_ptr(), || {
        LAST_ERROR.with(|e| e.borrow().as_ptr())
    })
}

/// A static, human-readable name of a status code ("DENSIFY_OK",
/// "DENSIFY_ERROR_IO", ...), or "DENSIFY_UNKNOWN_STATUS" for a number this version
/// does not define. Never NULL; the string is static.
#[no_mangle]
pub extern "C" fn densify_status_name(status: i32) -> *const c_char {
    let s: &'static std::ffi::CStr = match status {
        0 => c"DENSIFY_OK",
        1 => c"DENSIFY_ERROR_NULL_POINTER",
        2 => c"DENSIFY_ERROR_INVALID_ARGUMENT",
        3 => c"DENSIFY_ERROR_INVALID_MESH",
        4 => c"DENSIFY_ERROR_IO",
        5 => c"DENSIFY_ERROR_PARSE",
        6 => c"DENSIFY_ERROR_CANCELLED",
        7 => c"DENSIFY_ERROR_PANIC",
        8 => c"DENSIFY_ERROR_STRUCT_SIZE",
        _ => c"DENSIFY_UNKNOWN_STATUS",
    };
    s.as_ptr()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CStr;

    fn last() -> String {
        // SAFETY: densify_last_error_message never returns NULL and the string lives
        // until the next failing call on this thread.
        unsafe { CStr::from_ptr(densify_last_error_message()) }
            .to_string_lossy()
            .into_owned()
    }

    #[test]
    fn guard_turns_panic_into_status_and_message() {
        let st = guard("f", || panic!("boom {}", 7));
        assert_eq!(st, DENSIFY_ERROR_PANIC);
        assert_eq!(last(), "f: internal error: boom 7");
    }

    #[test]
    fn guard_keeps_message_per_thread() {
        assert_eq!(
            guard("g", || Err(Failure::null("out"))),
            DENSIFY_ERROR_NULL_POINTER
        );
        assert_eq!(last(), "g: `out` is NULL");
        std::thread::spawn(|| assert_eq!(last(), ""))
            .join()
            .unwrap();
        // Success leaves the previous message alone.
        assert_eq!(guard("h", || Ok(())), DENSIFY_OK);
        assert_eq!(last(), "g: `out` is NULL");
    }

    #[test]
    fn status_names_match_numbers() {
        for (st, name) in [
            (DENSIFY_OK, "DENSIFY_OK"),
            (DENSIFY_ERROR_IO, "DENSIFY_ERROR_IO"),
            (DENSIFY_ERROR_STRUCT_SIZE, "DENSIFY_ERROR_STRUCT_SIZE"),
        ] {
            // SAFETY: the returned string is static and NUL-terminated.
            let got = unsafe { CStr::from_ptr(densify_status_name(st as i32)) };
            assert_eq!(got.to_str().unwrap(), name);
        }
        // SAFETY: as above.
        let unknown = unsafe { CStr::from_ptr(densify_status_name(999)) };
        assert_eq!(unknown.to_str().unwrap(), "DENSIFY_UNKNOWN_STATUS");
    }
}
