//! The hot path does not allocate: 10 000 ticks of the closed loop (plant step + controller
//! step + reference), counted by a global allocator.

use sim::closed_loop::{ClosedLoop, Samples};

#[global_allocator]
static GLOBAL: bus::alloc_count::CountingAllocator = bus::alloc_count::CountingAllocator;

#[test]
fn ten_thousand_ticks_allocate_nothing() {
    for name in ["exp1", "exp4"] {
        let s = sim::scenarios::built_in(name).unwrap().unwrap();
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

/// The plant's work on the `state` topic each tick allocates nothing: the sample made from
/// the tick's truth (`StateSample::from_truth`, the frames crate's conversions), published over
/// iceoryx2 as the plant role does, and taken by a subscriber as the logger does; and the
/// same for the sensor sample beside it, sent with its wake-up and awaited on it as the
/// controller does. iceoryx2's per-loan bookkeeping comes from
/// recycled blocks (`bus/src/ports/pooled_rc.rs`); counted after a few warm-up ticks, in
/// which iceoryx2 connects the ports and the pool gets its blocks.
#[test]
fn publishing_and_taking_the_state_sample_allocates_nothing() {
    use bus::names::{roles, ServiceNames};
    use bus::ports::{Bus, WaitStrategy};
    use bus::{SensorSample, StateSample};
    let s = sim::scenarios::built_in("exp1").unwrap().unwrap();
    let mut lp = ClosedLoop::new(&s, s.gains);
    let mut samples = Samples::default();
    let names = ServiceNames::new(&format!("noalloc-state-{}", std::process::id())).unwrap();
    let plant = Bus::open(names.clone(), roles::PLANT).unwrap();
    let logger = Bus::open(names, roles::LOGGER).unwrap();
    let state_pub = plant.publisher::<StateSample>().unwrap();
    let sensor_pub = plant.publisher::<SensorSample>().unwrap();
    let state_sub = logger.subscriber::<StateSample>(64, false).unwrap();
    let sensor_sub = logger.subscriber::<SensorSample>(64, true).unwrap();
    let count = bus::alloc_count::on_this_thread;
    // allocations: (state made and taken, state published, sensor published and taken)
    let mut counts = [0u64; 3];
    let mut received = 0u64;
    for k in 0..10_010 {
        lp.sense_and_control(&mut samples);
        let c0 = count();
        let state = StateSample::from_truth(&samples.truth, bus::clock::monotonic_ns());
        let c1 = count();
        state_pub.send(&state).unwrap();
        let c2 = count();
        sensor_pub.send(&samples.sensor).unwrap();
        let c3 = count();
        while let Ok(Some(got)) = state_sub.try_recv() {
            assert_eq!(got, state);
            received += 1;
        }
        let c4 = count();
        // as the controller takes it: woken by the sensor's event, then the wake-up drained
        let give_up = bus::clock::monotonic_ns() + 100_000_000;
        let sensed = sensor_sub.wait(WaitStrategy::Event, None, give_up, |sub| {
            sub.try_recv().ok().flatten()
        });
        sensor_sub.drain_wake_ups();
        let c5 = count();
        assert_eq!(sensed, Some(samples.sensor));
        lp.actuate(&samples);
        if k >= 10 {
            counts[0] += (c1 - c0) + (c4 - c3);
            counts[1] += c2 - c1;
            counts[2] += (c3 - c2) + (c5 - c4);
        }
    }
    eprintln!(
        "10 000 ticks: state made and taken {} allocations, state published {}, sensor published and taken {}",
        counts[0], counts[1], counts[2]
    );
    assert_eq!(
        counts,
        [0, 0, 0],
        "allocations in 10 000 ticks: (state made and taken, state published, sensor published and taken)"
    );
    assert_eq!(received, 10_010);
}
