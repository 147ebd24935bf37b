//! A counting global allocator for the tests that show a hot path allocates nothing
//! (docs/conventions.md, habit 6): a test binary installs it with
//!
//! ```ignore
//! #[global_allocator]
//! static GLOBAL: bus::alloc_count::CountingAllocator = bus::alloc_count::CountingAllocator;
//! ```
//!
//! and compares [`on_this_thread`] before and after the code under test. Counts are per
//! thread, so tests running beside each other do not disturb each other's counts.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

/// Forwards to the system allocator, counting allocations and reallocations per thread.
pub struct CountingAllocator;

// SAFETY: forwards to the system allocator; the count is a const thread-local without a
// destructor, so counting never allocates.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        // SAFETY: the caller's contract, passed on.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: the caller's contract, passed on.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        // SAFETY: the caller's contract, passed on.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Allocations made on this thread so far (0 unless [`CountingAllocator`] is installed).
pub fn on_this_thread() -> u64 {
    COUNT.with(Cell::get)
}
