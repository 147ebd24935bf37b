//! `quadloop reference`: publishes reference_k ahead of the plant's tick. It polls the
//! `truth` topic for the plant's progress (its sequence numbers only; no wake-up needed: it
//! is `lead` ticks ahead), which the plant sends once the tick's command is in, so that the
//! sensor sample on the loop's critical path has one subscriber fewer to reach. It keeps
//! reference_{k+lead} published once truth_k is out: 16 ticks in real time, where it polls
//! once a tick, halfway between deadlines (a plant that overran catches up several ticks at
//! once, and the controller holds the last reference if the one it needs is not there: 42
//! held in 45 s of exp1 with a lead of 3); 64 in lockstep, where that lead is the
//! back-pressure that throttles it. Restarted (`--restarted`), it starts at the tick after
//! the plant's next truth sample.

use crate::ReferenceGenerator;
use bus::clock::{monotonic_ns, ClockMode};
use bus::names::roles;
use bus::ports::{Bus, TopicPublisher, TopicSubscriber};
use bus::{ReferenceSample, TruthSample};
use role::{linger, pause_off_critical_path, print_stats, stop_requested, RoleArgs, RoleSetup};

/// The reference process: opens its ports, says `ready`, keeps the reference published
/// ahead of the plant until the run's end or a stop, then prints its stats and lingers.
pub fn run(args: &RoleArgs) -> Result<(), String> {
    let setup = args.setup(bus::rt::FIFO_PRIORITY - 10)?;
    let s = &setup.scenario;
    let generator = ReferenceGenerator::new(&s.reference);
    let bus = Bus::open_with(setup.names.clone(), roles::REFERENCE, setup.transport)
        .map_err(|e| e.to_string())?;
    let reference_pub = bus
        .publisher::<ReferenceSample>()
        .map_err(|e| e.to_string())?
        .with_faults(&s.faults, s.seed);
    let truth_sub = bus
        .subscriber::<TruthSample>(8, false)
        .map_err(|e| e.to_string())?;
    let clock = args.ready_then_t0()?;
    let (cpu0, wall0) = (bus::rt::cpu_time_s(), monotonic_ns());
    let realtime = setup.clock == ClockMode::Realtime;
    let lead = if realtime { 16 } else { 64 };
    let end = s.ticks();

    let mut sample = ReferenceSample::default();
    let mut next = if args.restarted {
        join_run_under_way(&reference_pub, &truth_sub)
    } else {
        0
    };
    let mut publish_to = (next + lead).min(end);
    while next < end && !stop_requested() {
        while next < publish_to {
            generator.fill(next, &mut sample);
            sample.stamp_ns = monotonic_ns();
            reference_pub.send(&sample).map_err(|e| e.to_string())?;
            next += 1;
        }
        pause_off_critical_path(
            realtime.then_some(&clock),
            std::time::Duration::from_micros(50),
        );
        while let Ok(Some(truth)) = truth_sub.try_recv() {
            publish_to = (truth.seq + 1 + lead).min(end).max(publish_to);
        }
    }
    print_reference_stats(&setup, (cpu0, wall0), next, &reference_pub, &truth_sub);
    linger();
    Ok(())
}

/// A restarted reference's first tick: the one after the plant's next truth sample (waited
/// for 2 s at most), its faults going on from there; 0 if none came.
fn join_run_under_way(
    reference_pub: &TopicPublisher<ReferenceSample>,
    truth_sub: &TopicSubscriber<TruthSample>,
) -> u64 {
    // joining a run under way: the plant's next truth sample says where it is
    let give_up = monotonic_ns() + 2_000_000_000;
    while monotonic_ns() < give_up && !stop_requested() {
        if let Ok(Some(truth)) = truth_sub.try_recv() {
            let next = truth.seq + 1;
            // its faults go on from what the earlier life published before this tick
            reference_pub.resume_faults(truth.seq);
            println!("event resumed at tick {next}");
            return next;
        }
        std::thread::sleep(std::time::Duration::from_micros(100));
    }
    0
}

/// Prints the stats line: the ticks published, the ports' counters.
fn print_reference_stats(
    setup: &RoleSetup,
    (cpu0, wall0): (f64, u64),
    ticks: u64,
    reference_pub: &TopicPublisher<ReferenceSample>,
    truth_sub: &TopicSubscriber<TruthSample>,
) {
    let mut stats = setup.stats("reference", cpu0, wall0);
    stats.counters.insert("ticks".into(), ticks);
    stats.add_fault_counters(&reference_pub.fault_counters());
    stats.add_transport(
        reference_pub.transport_counters(),
        reference_pub.refused_peers(),
    );
    stats.add_transport(truth_sub.transport_counters(), truth_sub.refused_peers());
    print_stats(&stats);
}
