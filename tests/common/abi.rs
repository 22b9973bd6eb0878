//! Calling the C ABI from Rust tests as a C caller does.

/// A descriptor filled by its `_desc_init`, the way a C caller fills one:
/// `struct_size` set to the struct's size first (the init fills up to it).
///
/// `T` must be one of the ABI's descriptors: `#[repr(C)]`, starting with
/// its `u32` struct_size, every field valid when all bytes are zero.
pub fn desc_init<T>(init: unsafe extern "C" fn(*mut T) -> vp4d::ffi::vp4d_status) -> T {
    let mut d = std::mem::MaybeUninit::<T>::zeroed();
    // SAFETY: the descriptors of the C ABI start with their u32 struct_size
    // (the ABI's own const assertions), and `d` is aligned for T.
    unsafe { d.as_mut_ptr().cast::<u32>().write(std::mem::size_of::<T>() as u32) };
    // SAFETY: `d` is a writable T whose struct_size is set (header rule "struct_size").
    let status = unsafe { init(d.as_mut_ptr()) };
    assert_eq!(status, vp4d::ffi::VP4D_STATUS_OK, "a _desc_init failed");
    // SAFETY: all-zero bytes are a valid value of every field of the ABI's
    // descriptors (integers, floats, nullable pointers), and init wrote the rest.
    unsafe { d.assume_init() }
}
