//! STYLE 6: [`logger::Metrics::record`] is in the hot path and must not allocate; a counting
//! allocator sees zero allocations over 10 000 ticks.

use bus::scenario::Objective;
use bus::{CommandSample, ReferenceSample, TruthSample};
use logger::Metrics;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

/// Counts allocations made on a thread while its `COUNTING` flag is set.
struct CountingAllocator;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` above, i.e. from the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: `ptr` came from the system allocator with `layout`.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn record_and_summary_do_not_allocate_over_10000_ticks() {
    let mut metrics = Metrics::new(Objective::default());
    let mut truth = TruthSample::default();
    let mut reference = ReferenceSample::default();
    let mut command = CommandSample {
        thrust: 9.6,
        ..CommandSample::default()
    };

    COUNTING.with(|c| c.set(true));
    for k in 0..10_000_u64 {
        let t = bus::tick_time(k);
        truth.position = [t.sin(), t.cos(), t, 0.1 * t.sin(), -0.1 * t.cos(), 0.01 * t];
        reference.position = [0.0, 1.0, t.min(2.0)];
        reference.yaw = 0.0;
        command.attitude_ref = [0.05, -0.05];
        command.torque = [0.01 * t, 0.0, -0.01];
        metrics.record(k, &truth, &reference, &command);
    }
    let summary = metrics.summary();
    COUNTING.with(|c| c.set(false));

    assert_eq!(ALLOCATIONS.load(Ordering::Relaxed), 0);
    assert_eq!(metrics.ticks(), 10_000);
    assert!(summary.itae.z > 0.0);
}
