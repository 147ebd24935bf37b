//! `quadloop plant`: the simulated world, and the owner of time.
//!
//! Real time: tick k starts at t0 + k · dt (absolute sleep); the plant publishes state_k (for
//! foreign controllers, just before sensor_k so that it is there when sensor_k wakes one),
//! sensor_k and truth_k, waits for command_k until shortly before tick k+1 is due, integrates
//! [t_k, t_k+1] with it, or holds the last command and counts a deadline miss. When the
//! plant itself wakes more than a tick late (a stall, a host pause), it integrates the
//! elapsed ticks with the held command so that physics keeps to wall time, publishing their
//! truth flagged as overruns. Lockstep: the plant waits for command_k with a wall-clock
//! timeout, and keeps within half the logger's buffer of the logger's progress.

use crate::failsafe::{Mode, Rejection};
use crate::{Plant, StepOutcome};
use bus::clock::{monotonic_ns, ClockMode, DT_NS};
use bus::names::roles;
use bus::ports::{Bus, WaitStrategy};
use bus::rt::RtPolicy;
use bus::topics::{StatusSample, TRUTH_FLAG_MISS, TRUTH_FLAG_OVERRUN};
use bus::{CommandSample, SensorSample, StateSample, TruthSample};
use reference::start_pose;
use reference::ReferenceGenerator;
use role::{linger, print_stats, read_stdin_line, stop_requested, RoleArgs};

/// [ns] The plant stops waiting for command_k this long before tick k+1 is due, to
/// integrate and publish on time.
pub const COMMAND_GUARD_NS: u64 = 20_000;

/// The ticks a lockstep plant started by the launcher pauses before (`paused <k>`, then a
/// line on stdin): those of the plan's process faults, so that the launcher hits each on
/// its own tick however fast the loop runs (docs/scenarios.md, "[[faults]]"). None in real
/// time, whose clock does not wait, nor for a plant started by hand, with no launcher to
/// answer.
fn lockstep_pauses(s: &scenario::Scenario, realtime: bool, launched: bool) -> Vec<u64> {
    if realtime || !launched {
        return Vec::new();
    }
    let mut ticks: Vec<u64> = s
        .faults
        .iter()
        .filter(|f| f.process().is_some())
        .map(|f| f.at_tick())
        .collect();
    ticks.sort_unstable();
    ticks.dedup();
    ticks
}

pub fn run(args: &RoleArgs) -> Result<(), String> {
    let setup = args.setup(bus::rt::FIFO_PRIORITY)?;
    let s = &setup.scenario;
    let mut plant = Plant::new(s, start_pose(s, &ReferenceGenerator::new(&s.reference)));
    let bus = Bus::open_with(setup.names.clone(), roles::PLANT, setup.transport)
        .map_err(|e| e.to_string())?;
    let sensor_pub = bus
        .publisher::<SensorSample>()
        .map_err(|e| e.to_string())?
        .with_faults(&s.faults, s.seed);
    let truth_pub = bus
        .publisher::<TruthSample>()
        .map_err(|e| e.to_string())?
        .with_faults(&s.faults, s.seed);
    let state_pub = bus.publisher::<StateSample>().map_err(|e| e.to_string())?;
    let mut command_sub = bus
        .subscriber::<CommandSample>(16, setup.wait.wakes())
        .map_err(|e| e.to_string())?;
    if args.command_faults_on_receipt {
        command_sub = command_sub.with_faults_on_receipt(&s.faults, s.seed);
    }
    let status_sub = bus
        .subscriber::<StatusSample>(8, false)
        .map_err(|e| e.to_string())?;
    let clock = args.ready_then_t0()?;
    let (cpu0, wall0) = (bus::rt::cpu_time_s(), monotonic_ns());
    let realtime = setup.clock == ClockMode::Realtime;
    let pre_spin = setup.rt.policy == RtPolicy::Fifo;
    let end = s.ticks();
    // lockstep: keep within half the logger's buffer of its progress
    let throttle_ticks = (setup.transport.logger_buffer() as u64) / 2;

    let mut sensor = SensorSample::default();
    let mut truth = TruthSample::default();
    let mut flags = 0;
    let (mut misses, mut overruns, mut throttled) = (0u64, 0u64, 0u64);
    let mut logger_progress: Option<u64> = None;
    let mut diverged = None;
    let mut counters = CommandCounters::default();
    let mut out_of_sequence = 0u64;
    let send_err = |e: bus::ports::BusError| e.to_string();
    let pauses = lockstep_pauses(s, realtime, args.t0_stdin);
    let mut next_pause = pauses.iter().copied().peekable();

    while plant.tick() <= end && !stop_requested() {
        let k = plant.tick();
        if next_pause.next_if(|p| *p <= k).is_some() {
            // the launcher hits the processes due now, then answers: the fault lands on
            // its tick in lockstep, whatever the host's speed
            println!("paused {k}");
            let _ = std::io::Write::flush(&mut std::io::stdout());
            read_stdin_line()?;
        }
        if let Some(d) = plant.divergence() {
            diverged = Some(format!(
                "{} at t = {:.3} s",
                d.sentence(),
                bus::tick_time(k)
            ));
            break;
        }
        // sample k is the state at t_k, known since step k-1 ended: computed before the
        // deadline, so that the tick's critical path is a stamp and a send
        plant.sense(&mut sensor);
        plant.truth(&mut truth);
        let mut state = StateSample::from_truth(&truth, 0); // stamped when sent
        let (tick_start, deadline) = if realtime {
            let deadline = clock.deadline(k);
            // the send and the command's queue back in the cache before the deadline. Under
            // SCHED_FIFO by polling the clock for the wait's margin: sensor hop p50 / p90
            // 2.4 / 5.5 µs without, 1.1 / 1.7 with (spin). Under SCHED_OTHER the time spun
            // before the deadline is taken back from the plant as whole slices beside other
            // work (exp1 for 4 s beside two CPU hogs tipped over in 3 of 21 runs with it, in
            // none of 16 without), so it sleeps twice instead (`sleep_until_warmed`), as it
            // does on `event`, which never polls
            let warm_up = || {
                state_pub.warm();
                sensor_pub.warm();
                command_sub.warm();
            };
            if pre_spin && setup.wait != WaitStrategy::Event {
                setup.wait.wait_until(deadline, warm_up);
            } else {
                bus::ports::sleep_until_warmed(deadline, warm_up);
            }
            (monotonic_ns(), deadline)
        } else {
            while let Ok(Some(st)) = status_sub.try_recv() {
                logger_progress = Some(st.ticks_recorded);
            }
            if let Some(progress) = logger_progress {
                let give_up = monotonic_ns() + 2_000_000_000;
                while k >= progress + throttle_ticks
                    && monotonic_ns() < give_up
                    && !stop_requested()
                {
                    throttled += 1;
                    std::thread::sleep(std::time::Duration::from_micros(100));
                    if let Ok(Some(st)) = status_sub.try_recv() {
                        logger_progress = Some(st.ticks_recorded);
                        if k < st.ticks_recorded + throttle_ticks {
                            break;
                        }
                    }
                }
            }
            (0, 0)
        };
        if k < end {
            // state_k before sensor_k: a foreign controller woken by sensor_k finds it there
            state.stamp_ns = monotonic_ns();
            state_pub.send(&state).map_err(send_err)?;
        }
        sensor.stamp_ns = monotonic_ns();
        truth.sensor_stamp_ns = sensor.stamp_ns;
        truth.flags |= flags;
        truth.tick_start_ns = tick_start;
        truth.tick_deadline_ns = deadline;
        truth.stamp_ns = sensor.stamp_ns;
        if k == end {
            truth_pub.send(&truth).map_err(send_err)?;
            break; // truth_N closes the run: the state after the last tick
        }
        // the critical path: sensor out (the controller's wake-up deferred while it is
        // expected to poll), command in; truth, for the logger only, after
        let mut woke = false;
        // a tick that started later than the hybrid margin finds the controller past its
        // poll window, blocked on the event: wake it at once
        let late = match setup.wait {
            WaitStrategy::Hybrid { margin_ns } => realtime && tick_start > deadline + margin_ns,
            _ => false,
        };
        if setup.wait == WaitStrategy::Event || late {
            sensor_pub.send(&sensor).map_err(send_err)?;
            woke = true;
        } else {
            sensor_pub.send_silently(&sensor).map_err(send_err)?;
        }
        let give_up = if realtime {
            clock.deadline(k + 1).saturating_sub(COMMAND_GUARD_NS)
        } else {
            monotonic_ns() + args.command_timeout_us * 1000
        };
        let command = command_sub.wait_then(
            setup.wait,
            Some(monotonic_ns()),
            give_up,
            |sub| {
                while let Ok(Some(c)) = sub.try_recv() {
                    if c.seq == k {
                        return Some((c, monotonic_ns()));
                    }
                    out_of_sequence += 1;
                }
                None
            },
            || {}, // warmed before the tick
            || {
                if !woke {
                    let _ = sensor_pub.wake();
                    woke = true;
                }
            },
        );
        if !woke && command.is_none() {
            sensor_pub.wake().map_err(send_err)?;
        }
        truth_pub.send_silently(&truth).map_err(send_err)?;
        if setup.wait.wakes() {
            command_sub.drain_wake_ups();
        }
        flags = 0;
        let outcome = match &command {
            Some((c, received)) => plant.step(Some((c, *received))),
            None => {
                misses += 1;
                flags |= TRUTH_FLAG_MISS;
                plant.step(None)
            }
        };
        counters.count(&outcome);
        if realtime {
            // more than a tick behind: integrate the elapsed ticks with the held command
            while plant.tick() < end
                && monotonic_ns() > clock.deadline(plant.tick()) + DT_NS
                && !stop_requested()
            {
                let j = plant.tick();
                plant.truth(&mut truth);
                truth.flags |= TRUTH_FLAG_OVERRUN | flags;
                truth.tick_start_ns = monotonic_ns();
                truth.tick_deadline_ns = clock.deadline(j);
                truth.sensor_stamp_ns = 0;
                truth.stamp_ns = truth.tick_start_ns;
                truth_pub.send_silently(&truth).map_err(send_err)?;
                counters.count(&plant.step(None));
                overruns += 1;
                flags = 0;
            }
        }
    }

    let mut stats = setup.stats("plant", cpu0, wall0);
    stats.counters.insert("deadline_misses".into(), misses);
    stats.counters.insert("overruns".into(), overruns);
    stats
        .counters
        .insert("lockstep_throttle_waits".into(), throttled);
    stats.counters.insert("ticks".into(), plant.tick());
    stats
        .counters
        .insert(Rejection::WrongSequence.name().into(), out_of_sequence);
    for (why, n) in [Rejection::NotFinite, Rejection::OutOfRange]
        .iter()
        .zip(counters.rejected)
    {
        stats.counters.insert(why.name().into(), n);
    }
    stats
        .counters
        .insert("failsafe_engaged".into(), counters.failsafe_engaged);
    stats
        .counters
        .insert("failsafe_ticks".into(), counters.failsafe_ticks);
    stats.add_fault_counters(&sensor_pub.fault_counters());
    stats.add_fault_counters(&truth_pub.fault_counters());
    stats.add_fault_counters(&command_sub.fault_counters());
    stats.add_transport(sensor_pub.transport_counters(), sensor_pub.refused_peers());
    stats.add_transport(truth_pub.transport_counters(), truth_pub.refused_peers());
    stats.add_transport(state_pub.transport_counters(), state_pub.refused_peers());
    stats.add_transport(
        command_sub.transport_counters(),
        command_sub.refused_peers(),
    );
    stats.add_transport(status_sub.transport_counters(), status_sub.refused_peers());
    print_stats(&stats);
    if let Some(reason) = diverged {
        // tells the launcher at once; the plant lingers so the logger can read the rest
        println!("event diverged: {reason}");
        eprintln!("quadloop plant: diverged: {reason}");
        linger();
        std::process::exit(role::EXIT_DIVERGED);
    }
    linger();
    Ok(())
}

/// What the plant did with its commands, for its exit stats.
#[derive(Debug, Default)]
struct CommandCounters {
    /// Rejected as not finite, out of range.
    rejected: [u64; 2],
    /// Times the failsafe started ramping down.
    failsafe_engaged: u64,
    /// Ticks ramped down.
    failsafe_ticks: u64,
    ramping: bool,
}

impl CommandCounters {
    fn count(&mut self, outcome: &StepOutcome) {
        match outcome.rejected {
            Some(Rejection::NotFinite) => self.rejected[0] += 1,
            Some(Rejection::OutOfRange) => self.rejected[1] += 1,
            // the role only steps with a command of this tick
            Some(Rejection::WrongSequence) | None => {}
        }
        let ramping = matches!(outcome.mode, Mode::RampDown { .. });
        if ramping {
            self.failsafe_ticks += 1;
            if !self.ramping {
                self.failsafe_engaged += 1;
            }
        }
        self.ramping = ramping;
    }
}
