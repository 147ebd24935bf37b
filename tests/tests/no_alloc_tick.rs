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

/// The plant's work on the `state` topic each tick allocates nothing either: the sample made
/// from the tick's truth (`StateSample::from_truth`, bus::frames' conversions), published over
/// iceoryx2 as the plant role does, and taken by a subscriber as the logger does. Counted after
/// a few warm-up ticks, in which iceoryx2 connects the ports.
#[test]
fn the_state_sample_of_each_tick_allocates_nothing() {
    use bus::names::{roles, ServiceNames};
    use bus::ports::Bus;
    use bus::StateSample;
    let s = launch::scenarios::built_in("exp1").unwrap().unwrap();
    let mut lp = ClosedLoop::new(&s, s.gains);
    let mut samples = Samples::default();
    let names = ServiceNames::new(&format!("noalloc-state-{}", std::process::id())).unwrap();
    let plant = Bus::open(names.clone(), roles::PLANT).unwrap();
    let logger = Bus::open(names, roles::LOGGER).unwrap();
    let publisher = plant.publisher::<StateSample>().unwrap();
    let subscriber = logger.subscriber::<StateSample>(64, false).unwrap();
    let mut received = 0u64;
    let tick = |lp: &mut ClosedLoop, samples: &mut Samples, received: &mut u64| {
        lp.sense_and_control(samples);
        let state = StateSample::from_truth(&samples.truth, bus::clock::monotonic_ns());
        publisher.send(&state).unwrap();
        while let Ok(Some(got)) = subscriber.try_recv() {
            assert_eq!(got, state);
            *received += 1;
        }
        lp.actuate(samples);
    };
    for _ in 0..10 {
        tick(&mut lp, &mut samples, &mut received);
    }
    let before = bus::alloc_count::on_this_thread();
    for _ in 0..10_000 {
        tick(&mut lp, &mut samples, &mut received);
    }
    let after = bus::alloc_count::on_this_thread();
    assert_eq!(
        after - before,
        0,
        "{} allocations in 10 000 ticks with their state samples",
        after - before
    );
    assert_eq!(received, 10_010);
}
