//! Status codes, versions, the last-error message, the panic boundary and
//! the checks every argument passes through.
//!
//! The argument helpers (`not_null`, `ref_arg`, `mut_arg`, `out_arg`,
//! `slice_arg`, `out_buf_arg`, `cstr_arg`, `read_desc`, `opt_read_desc`,
//! `read_desc_array`, `check_out`, `write_out`) are the only places in the C layer
//! that turn a raw pointer into a reference. Each checks NULL (and
//! alignment and length limits) and names the argument in its message;
//! what it cannot check, the pointer rules in the header's preamble (quoted
//! in their `# Safety` sections) promise.

use std::cell::RefCell;
use std::ffi::{CStr, CString, c_char};
use std::mem::{MaybeUninit, align_of, size_of};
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
/// An index (a drone, an actor, a step, a group) is out of range.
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
/// The work would need more memory than the budget
/// (`vp4d_set_memory_budget`) allows; the message names the field that
/// drives the estimate, the estimate and the budget. Nothing was allocated.
/// (ABI 1 returned OUT_OF_RANGE for this.)
pub const VP4D_STATUS_TOO_LARGE: vp4d_status = 12;

/// Major version of this header (checked against Cargo.toml by the tests).
pub const VP4D_VERSION_MAJOR: u32 = 0;
/// Minor version.
pub const VP4D_VERSION_MINOR: u32 = 5;
/// Patch version.
pub const VP4D_VERSION_PATCH: u32 = 0;
/// Version of the binary interface: bumped on any incompatible change.
pub const VP4D_ABI_VERSION: u32 = 2;

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn set_last_error(message: &str) {
    let c = CString::new(message.replace('\0', " ")).expect("NULs replaced");
    // During thread teardown (a host calling from a TLS destructor) the
    // slot may be gone: the message is lost, nothing panics.
    let _ = LAST_ERROR.try_with(|e| *e.borrow_mut() = c);
}

/// A failure on its way out: a status and its message.
pub(crate) struct Failure(pub vp4d_status, pub String);

/// The C status a Rust error leaves the C ABI with.
pub fn status_of(kind: ErrorKind) -> vp4d_status {
    match kind {
        ErrorKind::Io => VP4D_STATUS_IO,
        ErrorKind::Parse => VP4D_STATUS_PARSE,
        ErrorKind::Invalid => VP4D_STATUS_INVALID_ARGUMENT,
        ErrorKind::Unsupported => VP4D_STATUS_UNSUPPORTED,
        ErrorKind::Infeasible => VP4D_STATUS_INFEASIBLE,
        ErrorKind::TooLarge => VP4D_STATUS_TOO_LARGE,
    }
}

impl From<Error> for Failure {
    fn from(e: Error) -> Failure {
        Failure(status_of(e.kind()), e.to_string())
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

// ---------------------------------------------------------------------------
// Argument checks. The lifetime `'a` of a returned reference is the call:
// nothing here keeps a reference past the exported function that made it.

/// Rejects NULL; for pointers whose extent a later check decides.
pub(crate) fn not_null<T>(p: *const T, name: &str) -> FfiResult {
    if p.is_null() { Err(null(name)) } else { Ok(()) }
}

/// Rejects NULL and a pointer not aligned for `T` (dereferencing it would
/// be undefined behaviour, so the call fails instead).
fn checked<T>(p: *const T, name: &str) -> FfiResult {
    not_null(p, name)?;
    if !p.is_aligned() {
        return Err(invalid(format!("{name} = {p:p}: not aligned to {} bytes", align_of::<T>())));
    }
    Ok(())
}

/// Rejects `len` elements of `T` that no buffer can hold: a slice may span
/// at most `isize::MAX` bytes.
fn check_extent<T>(len: usize, name: &str) -> FfiResult {
    if size_of::<T>() != 0 && len > isize::MAX as usize / size_of::<T>() {
        return Err(invalid(format!("{name}: {len} elements of {} bytes exceed any buffer", size_of::<T>())));
    }
    Ok(())
}

/// A shared reference to the input (or handle) `p`.
///
/// # Safety
///
/// `p` is NULL or points to an initialised `T` that nothing writes during
/// `'a` (header rules "handle" and "in").
pub(crate) unsafe fn ref_arg<'a, T>(p: *const T, name: &str) -> Result<&'a T, Failure> {
    checked(p, name)?;
    // SAFETY: `checked` rejected NULL and misalignment; the caller promises
    // the rest: `p` points to an initialised T nothing writes during 'a.
    Ok(unsafe { &*p })
}

/// An exclusive reference to the handle `p`.
///
/// # Safety
///
/// `p` is NULL or points to an initialised `T` that nothing else reads or
/// writes during `'a` (header rule "handle": a builder needs exclusive access).
pub(crate) unsafe fn mut_arg<'a, T>(p: *mut T, name: &str) -> Result<&'a mut T, Failure> {
    checked(p, name)?;
    // SAFETY: `checked` rejected NULL and misalignment; the caller promises
    // an initialised T that no one else uses during 'a.
    Ok(unsafe { &mut *p })
}

/// The output slot `p` (`*out`, `*len`), to be written only on success.
/// It may hold garbage: it is never read.
///
/// # Safety
///
/// `p` is NULL or valid for writing one `T`, and nothing else reads or
/// writes it during `'a` (header rule "out").
pub(crate) unsafe fn out_arg<'a, T>(p: *mut T, name: &str) -> Result<&'a mut MaybeUninit<T>, Failure> {
    checked(p, name)?;
    // SAFETY: `checked` rejected NULL and misalignment; MaybeUninit<T> has
    // T's layout and accepts any bytes, so the caller's promise that `p` is
    // writable and not used by anything else during 'a is all it needs.
    Ok(unsafe { &mut *p.cast::<MaybeUninit<T>>() })
}

/// The input array `(p, len)`. NULL is accepted when `len` is 0 (and any
/// pointer then gives the empty slice).
///
/// # Safety
///
/// When `len > 0`, `p` is NULL or points to `len` initialised `T` that
/// nothing writes during `'a` (header rule "in").
pub(crate) unsafe fn slice_arg<'a, T>(p: *const T, len: usize, name: &str) -> Result<&'a [T], Failure> {
    if len == 0 {
        return Ok(&[]);
    }
    checked(p, name)?;
    check_extent::<T>(len, name)?;
    // SAFETY: `p` is non-NULL and aligned (`checked`), `len` elements fit
    // in isize::MAX bytes (`check_extent`), and the caller promises `len`
    // initialised elements nothing writes during 'a.
    Ok(unsafe { std::slice::from_raw_parts(p, len) })
}

/// The first `need` slots of the output buffer `(p, cap)`. A NULL `p` is a
/// buffer of capacity 0 (so asking only for the length works); when `need`
/// does not fit, BUFFER_TOO_SMALL names the buffer, its capacity and the
/// need, and nothing is written. The slots are uninitialised to Rust: they
/// are written, never read.
///
/// # Safety
///
/// `p` is NULL or valid for writing `cap` elements of `T`, and nothing else
/// reads or writes them during `'a` (header rule "out"). Only the first
/// `need <= cap` are ever touched.
pub(crate) unsafe fn out_buf_arg<'a, T>(
    p: *mut T,
    cap: usize,
    need: usize,
    name: &str,
    unit: &str,
) -> Result<&'a mut [MaybeUninit<T>], Failure> {
    if need == 0 {
        return Ok(&mut []);
    }
    if p.is_null() || cap < need {
        return Err(Failure(VP4D_STATUS_BUFFER_TOO_SMALL, format!("{name} holds {cap} {unit}, {need} are needed")));
    }
    checked(p, name)?;
    check_extent::<T>(need, name)?;
    // SAFETY: `p` is non-NULL and aligned, `need` elements fit in isize::MAX
    // bytes, and need <= cap elements are writable and unshared during 'a
    // by the caller's promise; MaybeUninit accepts whatever they hold.
    Ok(unsafe { std::slice::from_raw_parts_mut(p.cast::<MaybeUninit<T>>(), need) })
}

/// The NUL-terminated string `p` (its UTF-8 is checked by the caller, so
/// that the NULL checks of later arguments come first).
///
/// # Safety
///
/// `p` is NULL or points to a NUL-terminated string, readable up to and
/// including the NUL, that nothing writes during `'a` (header rule "string").
pub(crate) unsafe fn cstr_arg<'a>(p: *const c_char, name: &str) -> Result<&'a CStr, Failure> {
    not_null(p, name)?;
    // SAFETY: `p` is non-NULL; the caller promises a NUL within readable,
    // unchanging memory. c_char has alignment 1.
    Ok(unsafe { CStr::from_ptr(p) })
}

/// Structs that hosts pass with `uint32_t struct_size` first, so that
/// fields can be added without breaking old callers.
///
/// # Safety
///
/// The implementor is `#[repr(C)]`, its first field, at offset 0, is
/// `struct_size: u32` (each impl is next to a const assertion of that), and
/// every field is valid for any bytes a host writes into it (integers,
/// floats, nullable function and data pointers), so that a prefix of the
/// struct copied over a default value is a valid value.
pub(crate) unsafe trait StructSize: Sized + Copy {
    /// The C type name, for the message ("set it to sizeof(NAME)").
    const NAME: &'static str;
    /// The smallest `struct_size` accepted: the size of the struct's first
    /// version (`VP4D_*_SIZE_V1` for the structs that grew).
    const FIRST_SIZE: usize = size_of::<Self>();
}

/// Most bytes a caller's `struct_size` may claim: no vp4d struct comes near
/// it, so a larger value is garbage, refused before anything past the
/// struct's own size is read.
pub const VP4D_MAX_STRUCT_SIZE: u32 = 4096;

/// Fails unless `given` (a `struct_size` field) is within
/// [`first`, `VP4D_MAX_STRUCT_SIZE`]; the message names the argument, the
/// value and the C type.
fn check_struct_size(given: u32, first: usize, arg: &str, type_name: &str) -> FfiResult {
    if (given as usize) < first {
        return Err(invalid(format!(
            "{arg}.struct_size = {given}: expected at least {first} (set it to sizeof({type_name}))"
        )));
    }
    if given > VP4D_MAX_STRUCT_SIZE {
        return Err(invalid(format!(
            "{arg}.struct_size = {given}: larger than any struct could be (at most {VP4D_MAX_STRUCT_SIZE}; set it to \
             sizeof({type_name}))"
        )));
    }
    Ok(())
}

/// Reads and checks the `struct_size` of `*p` alone (the rest may be
/// uninitialised, or, from an older caller, shorter than `T`).
///
/// # Safety
///
/// `p` is non-NULL, aligned, and its first 4 bytes are readable and hold
/// the caller-set `struct_size`.
unsafe fn struct_size_of<T: StructSize>(p: *const T, arg: &str) -> Result<usize, Failure> {
    // SAFETY: T: StructSize puts `struct_size: u32` at offset 0, and p is
    // aligned for T, so for u32; the caller promises those 4 bytes readable.
    let given = unsafe { p.cast::<u32>().read() };
    check_struct_size(given, T::FIRST_SIZE, arg, T::NAME)?;
    Ok(given as usize)
}

/// Copies an input struct of `given` bytes at `p`: the first
/// `min(given, sizeof(T))` over `defaults` (an older caller's struct lacks
/// the newer fields, which keep their defaults); bytes past `sizeof(T)`
/// (a newer caller's fields this library does not know) must be zero.
///
/// # Safety
///
/// `p` is non-NULL, aligned for `T` and valid for reading `given` bytes,
/// unchanged during the call.
unsafe fn copy_in<T: StructSize>(p: *const T, given: usize, arg: &str, defaults: T) -> Result<T, Failure> {
    let own = size_of::<T>();
    if given > own {
        // SAFETY: the caller promises `given` readable bytes at p, of which
        // these are the last given - own.
        let extra = unsafe { std::slice::from_raw_parts(p.cast::<u8>().add(own), given - own) };
        if let Some(k) = extra.iter().position(|&b| b != 0) {
            return Err(invalid(format!(
                "{arg}.struct_size = {given}: this library's {} has {own} bytes, and byte {} past them is {:#04x}, \
                 not 0 (a field of a newer header that this library does not know)",
                T::NAME,
                own + k,
                extra[k]
            )));
        }
    }
    let n = given.min(own);
    let mut out = defaults;
    // SAFETY: `given >= n` bytes are readable at p (caller contract); `out`
    // is a local T of own >= n bytes, so they do not overlap; any bytes are
    // a valid value of every field (T: StructSize).
    unsafe { std::ptr::copy_nonoverlapping(p.cast::<u8>(), (&raw mut out).cast::<u8>(), n) };
    Ok(out)
}

/// An input struct (`vp4d_*_desc`) as the caller's `struct_size` gives it:
/// a size below the first version's fails before the rest is read; an
/// older, smaller struct is read up to its size (newer fields take their
/// values in `defaults`); a larger one is accepted only when the bytes past
/// this library's size are zero.
///
/// # Safety
///
/// `p` is NULL, or aligned and valid for reading its `struct_size` bytes,
/// unchanged during the call (header rules "in" and "struct_size").
pub(crate) unsafe fn read_desc<T: StructSize>(p: *const T, arg: &str, defaults: T) -> Result<T, Failure> {
    checked(p, arg)?;
    // SAFETY: p is non-NULL and aligned; its struct_size is readable (caller contract).
    let given = unsafe { struct_size_of(p, arg) }?;
    // SAFETY: the caller promises `given` readable bytes at p.
    unsafe { copy_in(p, given, arg, defaults) }
}

/// An optional input struct: `defaults` for NULL, else as `read_desc`.
///
/// # Safety
///
/// As `read_desc`.
pub(crate) unsafe fn opt_read_desc<T: StructSize>(p: *const T, arg: &str, defaults: T) -> Result<T, Failure> {
    if p.is_null() {
        return Ok(defaults);
    }
    // SAFETY: the caller's promise for `p` is read_desc's contract.
    unsafe { read_desc(p, arg, defaults) }
}

/// An array of `count` input structs: their stride is the first one's
/// `struct_size` (the caller's `sizeof`), which every element must repeat;
/// each is read as `read_desc` reads one.
///
/// # Safety
///
/// When `count > 0`, `p` is NULL or aligned and valid for reading `count`
/// structs of the caller's size, unchanged during the call (header rules
/// "in" and "struct_size").
pub(crate) unsafe fn read_desc_array<T: StructSize>(
    p: *const T,
    count: usize,
    arg: &str,
    defaults: T,
) -> Result<Vec<T>, Failure> {
    if count == 0 {
        return Ok(Vec::new());
    }
    checked(p, arg)?;
    let first = format!("{arg}[0]");
    // SAFETY: p is non-NULL and aligned; element 0's struct_size is readable.
    let stride = unsafe { struct_size_of(p, &first) }?;
    if stride % std::mem::align_of::<T>() != 0 {
        return Err(invalid(format!(
            "{first}.struct_size = {stride}: not a multiple of {}'s alignment {} (an array of them cannot have \
             this stride)",
            T::NAME,
            std::mem::align_of::<T>()
        )));
    }
    check_extent::<u8>(count.saturating_mul(stride), arg)?;
    crate::budget::check_one(
        "copying the descriptors",
        "count",
        count,
        "of descriptors",
        (count * size_of::<T>()) as f64,
    )?;
    let mut out = Vec::with_capacity(count);
    for k in 0..count {
        let name = format!("{arg}[{k}]");
        // SAFETY: k * stride is within the count * stride bytes the caller
        // promises (checked to fit isize above), and stride keeps alignment.
        let q = unsafe { p.cast::<u8>().add(k * stride) }.cast::<T>();
        // SAFETY: q is aligned and its struct_size readable (inside the array).
        let given = unsafe { struct_size_of(q, &name) }?;
        if given != stride {
            return Err(invalid(format!(
                "{name}.struct_size = {given}: every element must have the same size as {first} ({stride})"
            )));
        }
        // SAFETY: q has `given = stride` readable bytes inside the array.
        out.push(unsafe { copy_in(q, given, &name, defaults) }?);
    }
    Ok(out)
}

/// Checks an output struct's `struct_size` (before the work, so that a bad
/// one fails first) and returns how many bytes to write: the caller's size
/// when smaller than this library's, else this library's.
///
/// # Safety
///
/// `p` is NULL, or aligned, with its `struct_size` readable and that many
/// bytes writable, nothing else using them during the call (header rules
/// "out" and "struct_size").
pub(crate) unsafe fn check_out<T: StructSize>(p: *mut T, arg: &str) -> Result<usize, Failure> {
    checked(p, arg)?;
    // SAFETY: p is non-NULL and aligned; its struct_size is readable (caller contract).
    let given = unsafe { struct_size_of(p.cast_const(), arg) }?;
    Ok(given.min(size_of::<T>()))
}

/// Fills an output struct the caller sized: writes `min(struct_size,
/// sizeof(T))` bytes of `value`, whose `struct_size` says that many, and
/// nothing past them, so that a struct reused for the next call never
/// claims more bytes than the caller has.
///
/// # Safety
///
/// As `check_out`.
pub(crate) unsafe fn write_out<T: StructSize>(p: *mut T, arg: &str, mut value: T) -> FfiResult {
    // SAFETY: the caller's promise for `p` is check_out's contract.
    let n = unsafe { check_out(p, arg) }?;
    // SAFETY: T: StructSize puts `struct_size: u32` at offset 0 of `value`, a local.
    unsafe { (&raw mut value).cast::<u32>().write(n as u32) };
    // SAFETY: `value` is a whole T (>= n bytes); the caller promises n
    // writable bytes at p, which is caller memory and so not `value`.
    unsafe { std::ptr::copy_nonoverlapping((&raw const value).cast::<u8>(), p.cast::<u8>(), n) };
    Ok(())
}

/// Hands `value` to the host as a new handle in `*out` (owned by the host
/// until it passes the handle to `free_handle::<T>`).
pub(crate) fn new_handle<T>(out: &mut MaybeUninit<*mut T>, value: T) {
    out.write(Box::into_raw(Box::new(value)));
}

/// Frees a handle made by `new_handle::<T>`; NULL is a no-op. A panic in a
/// destructor is caught (it leaks, never unwinds into the host).
///
/// # Safety
///
/// `p` is NULL or came from `new_handle::<T>`, was not freed before, and no
/// other call uses it during or after this one (header rule "handle").
pub(crate) unsafe fn free_handle<T>(p: *mut T) {
    if !p.is_null() {
        // SAFETY: a non-NULL `p` is a Box<T> from new_handle that the host
        // gives back exactly once and never uses again (caller contract).
        let owned = unsafe { Box::from_raw(p) };
        let _ = catch_unwind(AssertUnwindSafe(|| drop(owned)));
    }
}

/// Copies `bytes` plus a NUL into `(buf, cap)`, reporting the required
/// length (including the NUL) in `*len`; BUFFER_TOO_SMALL when it does not fit.
///
/// # Safety
///
/// `len` is NULL or valid for writing a `size_t`; `buf` is NULL or valid
/// for writing `cap` bytes; they do not overlap (header rule "out").
pub(crate) unsafe fn copy_out_str(bytes: &[u8], buf: *mut c_char, cap: usize, len: *mut usize) -> FfiResult {
    // SAFETY: `len` is NULL or a writable size_t no other argument aliases
    // (this function's contract, from header rule "out").
    let len = unsafe { out_arg(len, "len") }?;
    let need = bytes.len() + 1;
    len.write(need);
    // SAFETY: `buf` is NULL or has `cap` writable bytes, apart from `len`
    // (this function's contract); c_char and u8 have the same layout.
    let dst = unsafe { out_buf_arg(buf.cast::<u8>(), cap, need, "buf", "bytes") }?;
    let (text, nul) = dst.split_at_mut(bytes.len());
    for (d, &b) in text.iter_mut().zip(bytes) {
        d.write(b);
    }
    nul[0].write(0);
    Ok(())
}

/// Copies `items` into `(out, cap)`, reporting the count in `*len`;
/// BUFFER_TOO_SMALL (with `*len` set; `unit` names the items in its
/// message) when it does not fit.
///
/// # Safety
///
/// `len` is NULL or valid for writing a `size_t`; `out` is NULL or valid
/// for writing `cap` elements; they do not overlap (header rule "out").
pub(crate) unsafe fn copy_out<T: Copy>(items: &[T], out: *mut T, cap: usize, len: *mut usize, unit: &str) -> FfiResult {
    // SAFETY: `len` is NULL or a writable size_t no other argument aliases
    // (this function's contract).
    let len = unsafe { out_arg(len, "len") }?;
    len.write(items.len());
    // SAFETY: `out` is NULL or has `cap` writable elements, apart from `len`
    // (this function's contract).
    let dst = unsafe { out_buf_arg(out, cap, items.len(), "out", unit) }?;
    for (d, &item) in dst.iter_mut().zip(items) {
        d.write(item);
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

/// Sets the process-wide memory budget in bytes: a call whose work would
/// need more (a world, an engine, a planning run, a batch of queries, a
/// smoothing or a clustering run, estimated from its sizes before anything
/// is allocated) fails with `VP4D_STATUS_TOO_LARGE`, and its message
/// names the field that drives the estimate, the estimate and the budget.
/// 0 restores the default: the environment variable `VP4D_MEMORY_BUDGET`
/// (bytes, or a number with a K, M, G or T suffix) if set, else 4 GiB.
///
/// INVALID_ARGUMENT for a budget under 1 MiB (other than 0). Thread-safe;
/// calls already running keep the budget they were checked against.
#[unsafe(no_mangle)]
pub extern "C" fn vp4d_set_memory_budget(bytes: u64) -> vp4d_status {
    guard(|| crate::budget::set_memory_budget(bytes).map_err(Failure::from))
}

/// The memory budget in force, in bytes (see `vp4d_set_memory_budget`).
///
/// Thread-safe; never fails.
#[unsafe(no_mangle)]
pub extern "C" fn vp4d_get_memory_budget() -> u64 {
    crate::budget::memory_budget()
}

/// The library version as a static NUL-terminated string ("0.5.0").
///
/// The pointer is valid for the life of the process; do not free it. Thread-safe.
#[unsafe(no_mangle)]
pub extern "C" fn vp4d_version_string() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr() as *const c_char
}

/// A static NUL-terminated name for a status ("VP4D_STATUS_PARSE"), or
/// "VP4D_STATUS_UNKNOWN". Valid for the life of the process; do not free
/// it. Thread-safe.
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
        VP4D_STATUS_TOO_LARGE => "VP4D_STATUS_TOO_LARGE\0",
        _ => "VP4D_STATUS_UNKNOWN\0",
    };
    s.as_ptr() as *const c_char
}

/// The message of the last failed call on this thread ("" after a success).
///
/// Owned by vp4d, do not free; valid until the next vp4d call on this
/// thread (calls on other threads do not touch it). Hosts that hop threads
/// should use `vp4d_last_error_copy`. Never fails.
#[unsafe(no_mangle)]
pub extern "C" fn vp4d_last_error_message() -> *const c_char {
    // The CString's buffer stays put until set_last_error replaces it, which
    // only a later vp4d call on this thread does.
    LAST_ERROR.try_with(|e| e.borrow().as_ptr()).unwrap_or(c"".as_ptr())
}

/// Copies the last error message of this thread (NUL-terminated) into
/// `buf` (caller-owned, `cap` bytes; may be NULL when `cap` is 0). `*len`
/// receives the required size including the NUL; returns BUFFER_TOO_SMALL
/// when `cap` is less. Does not change the last error. Thread-safe: reads
/// the calling thread's message only.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_last_error_copy(buf: *mut c_char, cap: usize, len: *mut usize) -> vp4d_status {
    let message = LAST_ERROR.try_with(|e| e.borrow().as_bytes().to_vec()).unwrap_or_default();
    let copy = || {
        // SAFETY: `buf` is NULL or has `cap` writable bytes and `len` is NULL
        // or a writable size_t, not overlapping (header rule "out"): that is
        // copy_out_str's contract.
        unsafe { copy_out_str(&message, buf, cap, len) }
    };
    match catch_unwind(AssertUnwindSafe(copy)) {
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
