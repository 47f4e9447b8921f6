//! Memory hand-back: after a large load (a checkpoint's or a packing's state) or a
//! neighbour-list rebuild frees big buffers, the allocator is asked to return the free pages
//! to the system, so that the resident set is what the run holds; and what a buffer holds,
//! for the memory budget of `unjam bench`. Reads and writes nothing.

/// Heap bytes a vector holds: its capacity, not its length (what the allocator gave it).
pub fn held<T>(v: &Vec<T>) -> usize {
    v.capacity() * std::mem::size_of::<T>()
}

/// Hands back to the system the memory that a large load freed (a checkpoint's or a
/// packing's state, decoded, restored and then dropped), so that the resident set is what
/// the run holds. glibc keeps freed blocks below its mmap threshold for reuse, and after
/// the load of a 10⁶-sphere state that was about 0.9 KB a sphere held and never used again;
/// `malloc_trim` returns them. Nothing elsewhere.
pub fn return_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    #[allow(unsafe_code)]
    // SAFETY: malloc_trim only releases free heap pages; it touches no live allocation and
    // is safe to call from any thread at any time.
    unsafe {
        libc::malloc_trim(0);
    }
}
