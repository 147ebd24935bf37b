//! The hot path does not allocate: 10 000 ticks of the closed loop (plant step + controller
//! step + reference), counted by a global allocator.

use launch::closed_loop::{ClosedLoop, Samples};

#[global_allocator]
static GLOBAL: bus::alloc_count::CountingAllocator = bus::alloc_count::CountingAllocator;

#[test]
fn ten_thousand_ticks_allocate_nothing() {
    for name in ["exp1", "exp4"] {
        let s = launch::scenarios::built_in(name).unwrap().unwrap();
        let mut lp = ClosedLoop::new(&s, s.gains);
        let mut samples = Samples::default();
        let before = bus::alloc_count::on_this_thread();
        for _ in 0..10_000 {
            lp.sense_and_control(&mut samples);
            lp.actuate(&samples);
        }
        let after = bus::alloc_count::on_this_thread();
        assert_eq!(
            after - before,
            0,
            "{name}: {} allocations in 10 000 ticks",
            after - before
        );
        assert_eq!(lp.plant.tick(), 10_000);
    }
}
