//! `quadloop controller`: command_k from sensor_k and reference_k only (it never subscribes
//! to `truth`, so it cannot see velocities).
//!
//! It answers the newest sensor sample; skipped ones are counted, and the compensators are
//! advanced over them with the held inputs ([`Controller::coast`]). The reference is published
//! ahead; if reference_k has not come, the last one is held and counted.

use crate::Controller;
use bus::clock::{monotonic_ns, sleep_until, ClockMode, DT_NS};
use bus::names::roles;
use bus::ports::Bus;
use bus::ports::WaitStrategy;
use bus::rt::RtPolicy;
use bus::topics::{CheckpointSample, COMMAND_FLAG_PREVIOUS_SENT_LATE, COMMAND_FLAG_SKIPPED_LATE};
use bus::{CommandSample, ReferenceSample, SensorSample};
use role::{
    linger, parse_checkpoint_line, print_stats, read_stdin_line, stop_requested, RoleArgs,
    LOCKSTEP_TIMEOUT_NS,
};

/// [ns] The longest a real-time controller waits for a reference that has not come.
const REFERENCE_WAIT_NS: u64 = 200_000;

pub fn run(args: &RoleArgs) -> Result<(), String> {
    let setup = args.setup(bus::rt::FIFO_PRIORITY)?;
    let s = &setup.scenario;
    let mut controller = Controller::new(s, s.gains);
    let bus = Bus::open_with(setup.names.clone(), roles::CONTROLLER, setup.transport)
        .map_err(|e| e.to_string())?;
    let sensor_sub = bus
        .subscriber::<SensorSample>(8, setup.wait.wakes())
        .map_err(|e| e.to_string())?;
    let reference_sub = bus
        .subscriber::<ReferenceSample>(256, false)
        .map_err(|e| e.to_string())?;
    let mut command_pub = bus
        .publisher::<CommandSample>()
        .map_err(|e| e.to_string())?;
    if !args.command_faults_on_receipt {
        command_pub = command_pub.with_faults(&s.faults, s.seed);
    }
    let checkpoint_pub = bus
        .publisher::<CheckpointSample>()
        .map_err(|e| e.to_string())?;
    let clock = args.ready_then_t0()?;
    if args.restarted && args.t0_stdin {
        // the launcher's copy of the killed controller's last state, if it had one
        match parse_checkpoint_line(&read_stdin_line()?)? {
            Some((seq, values)) => {
                // the killed life checkpointed each tick after its command: its faults on
                // `command` go on from there (a fault's count is the run's, not a life's)
                command_pub.resume_faults(seq);
                match crate::checkpoint::restore(&mut controller, &values) {
                    Ok(()) => println!("event resumed from the checkpoint of tick {seq}"),
                    Err(e) => println!(
                        "event started from zero: the checkpoint of tick {seq} was refused: {e}"
                    ),
                }
            }
            None => println!("event started from zero: no checkpoint"),
        }
    }
    let (cpu0, wall0) = (bus::rt::cpu_time_s(), monotonic_ns());
    let realtime = setup.clock == ClockMode::Realtime;
    let end = s.ticks();
    let spin_duty_bound = setup.wait == WaitStrategy::Spin && setup.rt.policy == RtPolicy::Fifo;

    let mut command = CommandSample::default();
    // a copy to rehearse the step on while waiting (no heap: a copy of plain data)
    let mut rehearsal = controller.clone();
    let mut rehearsal_command = CommandSample::default();
    let mut last_sensor = SensorSample::default();
    let mut checkpoint = CheckpointSample::default();
    let mut reference = ReferenceSample::default();
    let mut reference_received = 0;
    let mut pending: Option<(ReferenceSample, u64)> = None;
    let mut expected = 0u64;
    let (mut skipped, mut references_held, mut stale) = (0u64, 0u64, 0u64);
    let mut coasted = 0u64;
    let mut previous_sent_late = false;

    while expected < end && !stop_requested() {
        // the reference is published ahead: take reference_k off the queue before sensor_k
        // is due, so that the critical path only reads the sensor
        if !matches!(pending, Some((r, _)) if r.seq >= expected) {
            while let Ok(Some(r)) = reference_sub.try_recv() {
                if r.seq >= expected {
                    pending = Some((r, monotonic_ns()));
                    break;
                }
            }
        }
        let (due, give_up) = if realtime {
            let due = clock.deadline(expected);
            (Some(due), due + 3 * DT_NS)
        } else {
            (None, monotonic_ns() + LOCKSTEP_TIMEOUT_NS)
        };
        let Some((sensor, received)) = sensor_sub.wait_then(
            setup.wait,
            due,
            give_up,
            |sub| {
                let mut newest = None;
                while let Ok(Some(s)) = sub.try_recv() {
                    newest = Some((s, monotonic_ns()));
                }
                newest
            },
            || {
                // shortly before the sample is due (after the hybrid sleep, or within the
                // spin), the host's other work has evicted the step's code and data: a
                // rehearsal on a copy with the last inputs brings them back (hybrid compute
                // p50 / p90 1.3 / 3.0 µs without, 0.6 / 0.9 with)
                rehearsal.clone_from(&controller);
                rehearsal.step(&last_sensor, &reference, &mut rehearsal_command);
                command_pub.warm();
            },
            || {},
        ) else {
            continue;
        };
        let k = sensor.seq;
        if k < expected {
            // stale: a repeated (frozen, duplicated) or reordered sample, never answered
            stale += 1;
            continue;
        }
        let skipped_now = if args.restarted && expected == 0 {
            // joining a run under way: the ticks before this one were not ours to answer
            println!("event joined at tick {k}");
            0
        } else {
            k - expected
        };
        skipped += skipped_now;
        expected = k + 1;

        // reference_k: what came before, then what is queued
        let mut found = matches!(pending, Some((r, _)) if r.seq == k);
        if !found {
            // real time: the reference is 16 ticks ahead, so a short wait, and none
            // that would take the command past half a tick after its deadline (a tick that
            // is already late holds the last reference); lockstep: it must come
            // (determinism), bounded like every lockstep wait
            let wait_until = if realtime {
                (monotonic_ns() + REFERENCE_WAIT_NS).min(clock.deadline(k) + DT_NS / 2)
            } else {
                monotonic_ns() + LOCKSTEP_TIMEOUT_NS
            };
            loop {
                // the time before the look, as in every wait (bus::ports::wait)
                let now = monotonic_ns();
                while let Ok(Some(r)) = reference_sub.try_recv() {
                    if r.seq >= k {
                        pending = Some((r, monotonic_ns()));
                        break;
                    }
                }
                found = matches!(pending, Some((r, _)) if r.seq == k);
                if found || matches!(pending, Some((r, _)) if r.seq > k) || now > wait_until {
                    break;
                }
                std::hint::spin_loop();
            }
        }
        if found {
            let (r, at) = pending.take().expect("found implies pending");
            reference = r;
            reference_received = at;
        } else {
            references_held += 1;
        }

        // the plant held the last command over the skipped ticks: the compensators keep
        // to its time (Controller::coast)
        coasted += controller.coast(skipped_now);
        controller.step(&sensor, &reference, &mut command);
        last_sensor = sensor;
        if skipped_now > 0 {
            // the logger counts the misses of the skipped ticks as this process's stall
            command.flags |= COMMAND_FLAG_SKIPPED_LATE;
        }
        if previous_sent_late {
            // the logger counts the previous command's miss as this process's stall
            command.flags |= COMMAND_FLAG_PREVIOUS_SENT_LATE;
        }
        command.sensor_received_ns = received;
        command.reference_seq = reference.seq;
        command.reference_stamp_ns = reference.stamp_ns;
        command.reference_received_ns = reference_received;
        command.stamp_ns = monotonic_ns();
        // the plant polls for the command on spin and hybrid waits: send first, wake after
        command_pub
            .send_silently(&command)
            .map_err(|e| e.to_string())?;
        // a send takes a µs: half a tick means this process was not running
        previous_sent_late = realtime
            && monotonic_ns().saturating_sub(command.stamp_ns) > role::HOST_STALL_THRESHOLD_NS;
        if setup.wait.wakes() {
            command_pub.wake().map_err(|e| e.to_string())?;
            sensor_sub.drain_wake_ups();
        }
        // the state after this tick, off the critical path (the command is out)
        checkpoint.seq = k;
        checkpoint.len = crate::checkpoint::save(&controller, &mut checkpoint.state)
            .map_err(|e| e.to_string())? as u64;
        checkpoint.stamp_ns = monotonic_ns();
        checkpoint_pub
            .send_silently(&checkpoint)
            .map_err(|e| e.to_string())?;
        if spin_duty_bound {
            // SCHED_FIFO that never sleeps is throttled for 50 ms a second
            // (sched_rt_runtime_us = 950000): give 50 µs back every tick
            sleep_until(monotonic_ns() + 50_000);
        }
    }

    let mut stats = setup.stats("controller", cpu0, wall0);
    stats
        .counters
        .insert("sensor_samples_skipped".into(), skipped);
    stats
        .counters
        .insert("references_held".into(), references_held);
    stats.counters.insert("stale_sensor_samples".into(), stale);
    stats.counters.insert("ticks_coasted".into(), coasted);
    stats.counters.insert("ticks".into(), expected);
    let guard = controller.guard_counters();
    stats
        .counters
        .insert("sensor_channels_held".into(), guard.sensor_channels_held);
    stats
        .counters
        .insert("sensor_samples_held".into(), guard.sensor_samples_held);
    stats
        .counters
        .insert("references_invalid".into(), guard.references_invalid);
    stats.add_fault_counters(&command_pub.fault_counters());
    stats.add_transport(
        command_pub.transport_counters(),
        command_pub.refused_peers(),
    );
    stats.add_transport(
        checkpoint_pub.transport_counters(),
        checkpoint_pub.refused_peers(),
    );
    stats.add_transport(sensor_sub.transport_counters(), sensor_sub.refused_peers());
    stats.add_transport(
        reference_sub.transport_counters(),
        reference_sub.refused_peers(),
    );
    print_stats(&stats);
    linger();
    Ok(())
}
