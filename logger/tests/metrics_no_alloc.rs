//! docs/conventions.md, habit 6: [`logger::Metrics::record`] is in the hot path and must not allocate; a counting
//! allocator sees zero allocations over 10 000 ticks.

use bus::{CommandSample, ReferenceSample, TruthSample};
use logger::Metrics;
use scenario::Objective;

#[global_allocator]
static GLOBAL: bus::alloc_count::CountingAllocator = bus::alloc_count::CountingAllocator;

#[test]
fn record_and_summary_do_not_allocate_over_10000_ticks() {
    let mut metrics = Metrics::new(Objective::default());
    let mut truth = TruthSample::default();
    let mut reference = ReferenceSample::default();
    let mut command = CommandSample {
        thrust: 9.6,
        ..CommandSample::default()
    };

    let before = bus::alloc_count::on_this_thread();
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
    assert_eq!(bus::alloc_count::on_this_thread() - before, 0);
    assert_eq!(metrics.ticks(), 10_000);
    assert!(summary.itae.z > 0.0);
}
