//! Handing memory that a closed view freed back to the operating system.
//!
//! glibc's allocator keeps what the window's threads free (the replay view's reading and
//! replay threads each allocate in an arena of their own) for reuse instead of returning
//! it: a 10-minute recording read and closed again left 100–250 MB resident, more with
//! each file opened (issue 19 §3's soak). `malloc_trim` returns the free pages of every
//! arena. Elsewhere (another libc or OS) this does nothing.

/// Returns the allocator's free pages to the OS; call it once a view let go of its data.
pub fn freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim takes no pointers; it only releases pages the allocator holds
    // free, and is thread-safe (each arena is locked while it is trimmed).
    unsafe {
        libc::malloc_trim(0);
    }
}
