//! The one place where the tensor backend is chosen.
//!
//! burn 0.22 carries the backend in the [`Device`] rather than in a type parameter, so models
//! are plain (non-generic) types and a device picks where they run: [`cpu`] (the pure-Rust Flex
//! backend, multi-threaded with rayon and SIMD), [`train_device`] (the same with autodiff), and,
//! with the `cuda` feature, [`cuda`] / [`cuda_train`].

pub use burn::tensor::Device;

/// The inference device: Flex, burn's pure-Rust CPU backend, without autodiff.
pub fn cpu() -> Device {
    Device::flex()
}

/// The CPU training device: Flex with autodiff.
pub fn train_device() -> Device {
    cpu().autodiff()
}

/// The CUDA inference device (GPU `index`).
#[cfg(feature = "cuda")]
pub fn cuda(index: usize) -> Device {
    Device::cuda(index)
}

/// The CUDA training device (GPU `index`, with autodiff).
#[cfg(feature = "cuda")]
pub fn cuda_train(index: usize) -> Device {
    Device::cuda(index).autodiff()
}

/// Tunes glibc's allocator for tensor work: freed buffers stay in the heap for the next
/// operation instead of going back to the kernel, which would zero fresh pages for each new
/// tensor. By default glibc maps every block above 128 KB (raised dynamically up to 32 MB)
/// straight from the kernel and unmaps it when freed; a training step allocates thousands of
/// such blocks (attention scores alone are 20 MB per chunk), and the page faults took a fifth
/// of the CPU time. Measured on `sasra bench train --preset quick`: see docs/results.md.
///
/// Blocks up to 32 MB (glibc's largest threshold) come from the heap, the heap is not trimmed
/// below 1 GiB of free space, and it grows 64 MiB at a time. Peak memory is unchanged (the
/// same tensors live at once); resident memory stays near the peak. It is still glibc's
/// allocator: mimalloc and jemalloc, tried, were slower. A no-op off glibc. Idempotent; call
/// it early (the `sasra` binary does, first thing).
pub fn tune_allocator() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    #[allow(unsafe_code)]
    // SAFETY: `mallopt` only sets malloc parameters (glibc takes its own lock); it has no
    // pointer arguments and is sound to call at any time from any thread.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20);
        libc::mallopt(libc::M_TRIM_THRESHOLD, 1 << 30);
        libc::mallopt(libc::M_TOP_PAD, 64 << 20);
    }
}
