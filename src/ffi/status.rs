//! Status codes, versions, the last-error message and the panic boundary.

use std::cell::RefCell;
use std::ffi::{CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

use crate::error::{Error, ErrorKind};

/// Result of every fallible call; 0 is success. Values are never reused.
pub type vp4d_status = i32;

/// Success.
pub const VP4D_STATUS_OK: vp4d_status = 0;
/// A required pointer argument was NULL.
pub const VP4D_STATUS_NULL_ARGUMENT: vp4d_status = 1;
/// An argument is out of its domain; the message names it.
pub const VP4D_STATUS_INVALID_ARGUMENT: vp4d_status = 2;
/// A file or text could not be parsed.
pub const VP4D_STATUS_PARSE: vp4d_status = 3;
/// A file could not be read or written.
pub const VP4D_STATUS_IO: vp4d_status = 4;
/// An output buffer is too small; the required length was written.
pub const VP4D_STATUS_BUFFER_TOO_SMALL: vp4d_status = 5;
/// An index (drone, step) is out of range.
pub const VP4D_STATUS_OUT_OF_RANGE: vp4d_status = 6;
/// No valid plan exists.
pub const VP4D_STATUS_INFEASIBLE: vp4d_status = 7;
/// Valid, but not available in this build (e.g. a GPU backend).
pub const VP4D_STATUS_UNSUPPORTED: vp4d_status = 8;
/// Cancelled by the caller's callback.
pub const VP4D_STATUS_CANCELLED: vp4d_status = 9;
/// Not an error: the work is not finished yet.
pub const VP4D_STATUS_IN_PROGRESS: vp4d_status = 10;
/// A bug inside vp4d was caught at the boundary; the message has details.
pub const VP4D_STATUS_PANIC: vp4d_status = 11;

/// Major version of this header (checked against Cargo.toml by the tests).
pub const VP4D_VERSION_MAJOR: u32 = 0;
/// Minor version.
pub const VP4D_VERSION_MINOR: u32 = 1;
/// Patch version.
pub const VP4D_VERSION_PATCH: u32 = 0;
/// Version of the binary interface: bumped on any incompatible change.
pub const VP4D_ABI_VERSION: u32 = 1;

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn set_last_error(message: &str) {
    let c = CString::new(message.replace('\0', " ")).expect("NULs replaced");
    LAST_ERROR.with(|e| *e.borrow_mut() = c);
}

/// A failure on its way out: a status and its message.
pub(crate) struct Failure(pub vp4d_status, pub String);

impl From<Error> for Failure {
    fn from(e: Error) -> Failure {
        let status = match e.kind() {
            ErrorKind::Io => VP4D_STATUS_IO,
            ErrorKind::Parse => VP4D_STATUS_PARSE,
            ErrorKind::Invalid => VP4D_STATUS_INVALID_ARGUMENT,
            ErrorKind::Unsupported => VP4D_STATUS_UNSUPPORTED,
            ErrorKind::Infeasible => VP4D_STATUS_INFEASIBLE,
        };
        Failure(status, e.to_string())
    }
}

pub(crate) type FfiResult = Result<(), Failure>;

pub(crate) fn null(name: &str) -> Failure {
    Failure(VP4D_STATUS_NULL_ARGUMENT, format!("{name} is NULL"))
}

pub(crate) fn invalid(message: String) -> Failure {
    Failure(VP4D_STATUS_INVALID_ARGUMENT, message)
}

pub(crate) fn out_of_range(message: String) -> Failure {
    Failure(VP4D_STATUS_OUT_OF_RANGE, message)
}

/// Runs an exported body: maps failures and panics to statuses and records
/// the message; clears the message on success.
pub(crate) fn guard(body: impl FnOnce() -> FfiResult) -> vp4d_status {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => {
            set_last_error("");
            VP4D_STATUS_OK
        }
        Ok(Err(Failure(status, message))) => {
            set_last_error(&message);
            status
        }
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            set_last_error(&format!("internal error (panic): {what}"));
            VP4D_STATUS_PANIC
        }
    }
}

/// Copies `bytes` plus a NUL into `(buf, cap)`, reporting the required
/// length (including the NUL) in `*len`; BUFFER_TOO_SMALL when it does not fit.
pub(crate) unsafe fn copy_out_str(bytes: &[u8], buf: *mut c_char, cap: usize, len: *mut usize) -> FfiResult {
    if len.is_null() {
        return Err(null("len"));
    }
    let need = bytes.len() + 1;
    // SAFETY: len is non-null and points to a caller-owned size_t.
    unsafe { *len = need };
    if buf.is_null() || cap < need {
        return Err(Failure(VP4D_STATUS_BUFFER_TOO_SMALL, format!("the buffer needs {need} bytes, has {cap}")));
    }
    // SAFETY: buf has at least cap >= need writable bytes (caller contract).
    unsafe {
        std::ptr::copy_nonoverlapping(bytes.as_ptr(), buf as *mut u8, bytes.len());
        *buf.add(bytes.len()) = 0;
    }
    Ok(())
}

/// Copies `items` into `(out, cap)`, reporting the count in `*len`;
/// BUFFER_TOO_SMALL (with `*len` set) when it does not fit.
pub(crate) unsafe fn copy_out<T: Copy>(items: &[T], out: *mut T, cap: usize, len: *mut usize) -> FfiResult {
    if len.is_null() {
        return Err(null("len"));
    }
    // SAFETY: len is non-null and points to a caller-owned size_t.
    unsafe { *len = items.len() };
    if items.len() > cap || (out.is_null() && !items.is_empty()) {
        return Err(Failure(
            VP4D_STATUS_BUFFER_TOO_SMALL,
            format!("the buffer holds {cap} records, {} are needed", items.len()),
        ));
    }
    if !items.is_empty() {
        // SAFETY: out has room for cap >= items.len() records (caller contract).
        unsafe { std::ptr::copy_nonoverlapping(items.as_ptr(), out, items.len()) };
    }
    Ok(())
}

/// The ABI version of the loaded library; compare with `VP4D_ABI_VERSION`.
///
/// Thread-safe; never fails.
#[unsafe(no_mangle)]
pub extern "C" fn vp4d_abi_version() -> u32 {
    VP4D_ABI_VERSION
}

/// The library version as a static NUL-terminated string ("0.1.0").
///
/// The pointer is valid for the life of the process; do not free it. Thread-safe.
#[unsafe(no_mangle)]
pub extern "C" fn vp4d_version_string() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr() as *const c_char
}

/// A static NUL-terminated name for a status ("VP4D_STATUS_PARSE"), or
/// "VP4D_STATUS_UNKNOWN". Valid for the life of the process; thread-safe.
#[unsafe(no_mangle)]
pub extern "C" fn vp4d_status_str(status: vp4d_status) -> *const c_char {
    let s: &'static str = match status {
        VP4D_STATUS_OK => "VP4D_STATUS_OK\0",
        VP4D_STATUS_NULL_ARGUMENT => "VP4D_STATUS_NULL_ARGUMENT\0",
        VP4D_STATUS_INVALID_ARGUMENT => "VP4D_STATUS_INVALID_ARGUMENT\0",
        VP4D_STATUS_PARSE => "VP4D_STATUS_PARSE\0",
        VP4D_STATUS_IO => "VP4D_STATUS_IO\0",
        VP4D_STATUS_BUFFER_TOO_SMALL => "VP4D_STATUS_BUFFER_TOO_SMALL\0",
        VP4D_STATUS_OUT_OF_RANGE => "VP4D_STATUS_OUT_OF_RANGE\0",
        VP4D_STATUS_INFEASIBLE => "VP4D_STATUS_INFEASIBLE\0",
        VP4D_STATUS_UNSUPPORTED => "VP4D_STATUS_UNSUPPORTED\0",
        VP4D_STATUS_CANCELLED => "VP4D_STATUS_CANCELLED\0",
        VP4D_STATUS_IN_PROGRESS => "VP4D_STATUS_IN_PROGRESS\0",
        VP4D_STATUS_PANIC => "VP4D_STATUS_PANIC\0",
        _ => "VP4D_STATUS_UNKNOWN\0",
    };
    s.as_ptr() as *const c_char
}

/// The message of the last failed call on this thread ("" after a success).
///
/// Valid until the next vp4d call on this thread; owned by vp4d, do not
/// free. Hosts that hop threads should use `vp4d_last_error_copy`.
#[unsafe(no_mangle)]
pub extern "C" fn vp4d_last_error_message() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

/// Copies the last error message of this thread (NUL-terminated) into
/// `buf`. `*len` receives the required size including the NUL; returns
/// BUFFER_TOO_SMALL when `cap` is less. Does not change the last error.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_last_error_copy(buf: *mut c_char, cap: usize, len: *mut usize) -> vp4d_status {
    let message = LAST_ERROR.with(|e| e.borrow().as_bytes().to_vec());
    match catch_unwind(AssertUnwindSafe(|| unsafe { copy_out_str(&message, buf, cap, len) })) {
        Ok(Ok(())) => VP4D_STATUS_OK,
        Ok(Err(Failure(status, _))) => status,
        Err(_) => VP4D_STATUS_PANIC,
    }
}

/// Test hook, deliberately not in `include/vp4d.h` (cbindgen.toml lists it
/// under `[export] exclude`): panics inside the boundary and returns
/// VP4D_STATUS_PANIC, so that tests/c/harness.c, which declares it itself,
/// can show that no panic crosses into the host. The symbol stays in the
/// library (a separate test-only build of the C library would not be the
/// library the harness checks); it is harmless to call, and not part of the
/// API: it may change or go without an ABI bump.
#[doc(hidden)]
#[unsafe(no_mangle)]
pub extern "C" fn vp4d_test_panic() -> vp4d_status {
    guard(|| panic!("vp4d_test_panic was called"))
}
