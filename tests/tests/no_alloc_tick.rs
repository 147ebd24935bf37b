//! The hot path does not allocate: 10 000 ticks of the closed loop (plant step + controller
//! step + reference), counted by a global allocator.

use launch::closed_loop::{ClosedLoop, Samples};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn ten_thousand_ticks_allocate_nothing() {
    for name in ["exp1", "exp4"] {
        let s = launch::scenarios::built_in(name).unwrap().unwrap();
        let mut lp = ClosedLoop::new(&s, s.gains);
        let mut samples = Samples::default();
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        for _ in 0..10_000 {
            lp.sense_and_control(&mut samples);
            lp.actuate(&samples);
        }
        let after = ALLOCATIONS.load(Ordering::Relaxed);
        assert_eq!(
            after - before,
            0,
            "{name}: {} allocations in 10 000 ticks",
            after - before
        );
        assert_eq!(lp.plant.tick(), 10_000);
    }
}
