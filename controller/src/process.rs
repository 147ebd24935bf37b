//! `quadloop controller`: command_k from sensor_k and reference_k only (it never subscribes
//! to `truth`, so it cannot see velocities).
//!
//! It answers the newest sensor sample; skipped ones are counted, and the compensators are
//! advanced over them with the held inputs ([`Controller::coast`]). The reference is published
//! ahead; if reference_k has not come, the last one is held and counted.

use crate::Controller;
use bus::clock::{monotonic_ns, sleep_until, ClockMode, TickClock, DT_NS};
use bus::names::roles;
use bus::ports::{Bus, TopicPublisher, TopicSubscriber, WaitStrategy};
use bus::rt::RtPolicy;
use bus::topics::{CheckpointSample, COMMAND_FLAG_PREVIOUS_SENT_LATE, COMMAND_FLAG_SKIPPED_LATE};
use bus::{CommandSample, ReferenceSample, SensorSample};
use replay::{TickEvents, TimingScript};
use role::{
    linger, parse_checkpoint_line, print_stats, read_stdin_line, stop_requested, RoleArgs,
    RoleSetup, RoleStats, LOCKSTEP_TIMEOUT_NS,
};

/// [ns] The longest a real-time controller waits for a reference that has not come.
const REFERENCE_WAIT_NS: u64 = 200_000;

/// The controller process: opens its ports, says `ready`, takes up a killed controller's
/// checkpoint when restarted, answers every sensor sample it gets until the run's end or a
/// stop, then prints its stats and lingers.
pub fn run(args: &RoleArgs) -> Result<(), String> {
    let setup = args.setup(bus::rt::FIFO_PRIORITY)?;
    let s = &setup.scenario;
    let mut controller = Controller::new(s, s.gains);
    let bus = Bus::open_with(setup.names.clone(), roles::CONTROLLER, setup.transport)
        .map_err(|e| e.to_string())?;
    let replay = replay::TimingScript::load_if(args.replay_timing.as_deref())?;
    let ports = ControllerPorts::open(&bus, &setup, args)?;
    let clock = args.ready_then_t0()?;
    if args.restarted && args.t0_stdin {
        resume_from_checkpoint(&mut controller, &ports.command_pub)?;
    }
    let (cpu0, wall0) = (bus::rt::cpu_time_s(), monotonic_ns());
    let mut controller_loop = ControllerLoop::new(args, &setup, controller, ports, clock);
    controller_loop.replay = replay;
    controller_loop.run()?;
    controller_loop.print_stats(&setup, cpu0, wall0);
    linger();
    Ok(())
}

/// A restarted controller's start (the launcher hands it a line on stdin): the killed
/// controller's last state if it had one, else none, and an event line that says which.
fn resume_from_checkpoint(
    controller: &mut Controller,
    command_pub: &TopicPublisher<CommandSample>,
) -> Result<(), String> {
    // the launcher's copy of the killed controller's last state, if it had one
    match parse_checkpoint_line(&read_stdin_line()?)? {
        Some((seq, values)) => {
            // the killed life checkpointed each tick after its command: its faults on
            // `command` go on from there (a fault's count is the run's, not a life's)
            command_pub.resume_faults(seq);
            match crate::checkpoint::restore(controller, &values) {
                Ok(()) => println!("event resumed from the checkpoint of tick {seq}"),
                Err(e) => println!(
                    "event started from zero: the checkpoint of tick {seq} was refused: {e}"
                ),
            }
        }
        None => println!("event started from zero: no checkpoint"),
    }
    Ok(())
}

/// The controller's ports. Declared in the reverse of their opening, so that they close in
/// the order they did as locals of `run`.
struct ControllerPorts {
    /// The controller's state after each tick, for the launcher to restart it from.
    checkpoint_pub: TopicPublisher<CheckpointSample>,
    command_pub: TopicPublisher<CommandSample>,
    reference_sub: TopicSubscriber<ReferenceSample>,
    sensor_sub: TopicSubscriber<SensorSample>,
}

impl ControllerPorts {
    /// Opens the ports, with the plan's faults on `command` unless they are applied where
    /// it is received (an external controller's run).
    fn open(bus: &Bus, setup: &RoleSetup, args: &RoleArgs) -> Result<Self, String> {
        let s = &setup.scenario;
        let (command_faults_on_receipt, replaying) =
            (args.command_faults_on_receipt, args.replay_timing.is_some());
        // a replay's plant may run ahead over the recording's misses (replay::LEAD)
        let sensor_buffer = if replaying { replay::REPLAY_BUFFER } else { 8 };
        let sensor_sub = bus
            .subscriber::<SensorSample>(sensor_buffer, setup.wait.wakes())
            .map_err(|e| e.to_string())?;
        let reference_sub = bus
            .subscriber::<ReferenceSample>(256, false)
            .map_err(|e| e.to_string())?;
        let mut command_pub = bus
            .publisher::<CommandSample>()
            .map_err(|e| e.to_string())?;
        if !command_faults_on_receipt {
            command_pub = command_pub.with_faults(&s.faults, s.seed);
        }
        let checkpoint_pub = bus
            .publisher::<CheckpointSample>()
            .map_err(|e| e.to_string())?;
        Ok(Self {
            checkpoint_pub,
            command_pub,
            reference_sub,
            sensor_sub,
        })
    }

    /// Adds the ports' sample-fault and transport counters and refused peers to the stats
    /// line.
    fn add_counters_to(&self, stats: &mut RoleStats) {
        stats.add_fault_counters(&self.command_pub.fault_counters());
        stats.add_transport(
            self.command_pub.transport_counters(),
            self.command_pub.refused_peers(),
        );
        stats.add_transport(
            self.checkpoint_pub.transport_counters(),
            self.checkpoint_pub.refused_peers(),
        );
        stats.add_transport(
            self.sensor_sub.transport_counters(),
            self.sensor_sub.refused_peers(),
        );
        stats.add_transport(
            self.reference_sub.transport_counters(),
            self.reference_sub.refused_peers(),
        );
    }
}

/// The controller's loop: the controller and its rehearsal copy, the samples, clock and
/// counters, and its ports, built once before the first tick.
struct ControllerLoop {
    controller: Controller,
    /// A copy to rehearse the step on while waiting (no heap: a copy of plain data).
    rehearsal: Controller,
    rehearsal_command: CommandSample,
    command: CommandSample,
    /// The last sensor sample answered (the rehearsal's input).
    last_sensor: SensorSample,
    checkpoint: CheckpointSample,
    /// The reference the last command followed, and when it was received [ns].
    reference: ReferenceSample,
    reference_received: u64,
    /// A reference taken off the queue ahead of its tick, and when it was received [ns].
    pending: Option<(ReferenceSample, u64)>,
    /// The tick of the next sensor sample to answer.
    expected: u64,
    /// Sensor samples skipped for a newer one.
    skipped: u64,
    /// Ticks that held the last reference (reference_k had not come).
    references_held: u64,
    /// Sensor samples older than one answered.
    stale: u64,
    /// Ticks the compensators coasted over ([`Controller::coast`]).
    coasted: u64,
    /// The last command was sent half a tick after it was stamped.
    previous_sent_late: bool,
    clock: TickClock,
    wait: WaitStrategy,
    realtime: bool,
    /// [ticks] The run's length.
    end: u64,
    /// Joining a run under way (`--restarted`).
    restarted: bool,
    /// A spin under SCHED_FIFO, which must give time back every tick.
    spin_duty_bound: bool,
    /// A lockstep replay's timing: the sensor samples to skip and the references to hold,
    /// as the recording's controller did (docs/replay.md).
    replay: Option<TimingScript>,
    ports: ControllerPorts,
}

impl ControllerLoop {
    /// The loop at the run's start, or a restarted controller's (`controller` as resumed).
    fn new(
        args: &RoleArgs,
        setup: &RoleSetup,
        controller: Controller,
        ports: ControllerPorts,
        clock: TickClock,
    ) -> Self {
        let spin_duty_bound = setup.wait == WaitStrategy::Spin && setup.rt.policy == RtPolicy::Fifo;
        Self {
            rehearsal: controller.clone(),
            controller,
            rehearsal_command: CommandSample::default(),
            command: CommandSample::default(),
            last_sensor: SensorSample::default(),
            checkpoint: CheckpointSample::default(),
            reference: ReferenceSample::default(),
            reference_received: 0,
            pending: None,
            expected: 0,
            skipped: 0,
            references_held: 0,
            stale: 0,
            coasted: 0,
            previous_sent_late: false,
            clock,
            wait: setup.wait,
            realtime: setup.clock == ClockMode::Realtime,
            end: setup.scenario.ticks(),
            restarted: args.restarted,
            replay: None,
            spin_duty_bound,
            ports,
        }
    }

    /// Answers sensor samples until the run's last tick is answered or a stop is requested.
    fn run(&mut self) -> Result<(), String> {
        while self.expected < self.end && !stop_requested() {
            self.tick()?;
        }
        Ok(())
    }

    /// One pass: the reference ahead, then the newest sensor sample, sensor_k, answered with
    /// command_k, and the checkpoint after. A pass that gets no sample, or a stale one,
    /// answers nothing.
    fn tick(&mut self) -> Result<(), String> {
        self.take_reference_ahead();
        let Some((sensor, received)) = self.wait_for_sensor() else {
            return Ok(());
        };
        let k = sensor.seq;
        if k < self.expected {
            // stale: a repeated (frozen, duplicated) or reordered sample, never answered
            self.stale += 1;
            return Ok(());
        }
        let skipped_now = if self.restarted && self.expected == 0 {
            // joining a run under way: the ticks before this one were not ours to answer
            println!("event joined at tick {k}");
            0
        } else {
            k - self.expected
        };
        self.skipped += skipped_now;
        self.expected = k + 1;
        self.take_reference(k);
        self.send_command(sensor, received, skipped_now)?;
        self.send_checkpoint(k)?;
        if self.spin_duty_bound {
            // SCHED_FIFO that never sleeps is throttled for 50 ms a second
            // (sched_rt_runtime_us = 950000): give 50 µs back every tick
            sleep_until(monotonic_ns() + 50_000);
        }
        Ok(())
    }

    /// Takes the next reference off the queue, unless one for this tick or later is there.
    #[inline]
    fn take_reference_ahead(&mut self) {
        // the reference is published ahead: take reference_k off the queue before sensor_k
        // is due, so that the critical path only reads the sensor
        if !matches!(self.pending, Some((r, _)) if r.seq >= self.expected) {
            while let Ok(Some(r)) = self.ports.reference_sub.try_recv() {
                if r.seq >= self.expected {
                    self.pending = Some((r, monotonic_ns()));
                    break;
                }
            }
        }
    }

    /// Waits for the next sensor sample, rehearsing the step shortly before it is due;
    /// returns the newest one and when it was received [ns], or None at the give-up.
    #[inline]
    fn wait_for_sensor(&mut self) -> Option<(SensorSample, u64)> {
        let (replay, expected) = (&self.replay, self.expected);
        let (due, give_up) = if self.realtime {
            let due = self.clock.deadline(self.expected);
            (Some(due), due + 3 * DT_NS)
        } else {
            (None, monotonic_ns() + LOCKSTEP_TIMEOUT_NS)
        };
        self.ports.sensor_sub.wait_then(
            self.wait,
            due,
            give_up,
            |sub| match replay {
                // in order, past the samples the recording's controller never answered
                Some(script) => loop {
                    match sub.try_recv() {
                        Ok(Some(s)) if s.seq < expected || !script.at(s.seq).answered() => {}
                        Ok(Some(s)) => break Some((s, monotonic_ns())),
                        _ => break None,
                    }
                },
                None => {
                    let mut newest = None;
                    while let Ok(Some(s)) = sub.try_recv() {
                        newest = Some((s, monotonic_ns()));
                    }
                    newest
                }
            },
            || {
                // shortly before the sample is due (after the hybrid sleep, or within the
                // spin), the host's other work has evicted the step's code and data: a
                // rehearsal on a copy with the last inputs brings them back (hybrid compute
                // p50 / p90 1.3 / 3.0 µs without, 0.6 / 0.9 with)
                self.rehearsal.clone_from(&self.controller);
                self.rehearsal.step(
                    &self.last_sensor,
                    &self.reference,
                    &mut self.rehearsal_command,
                );
                self.ports.command_pub.warm();
            },
            || {},
        )
    }

    /// reference_k: what came before, then what is queued; without it the last one is
    /// held, and counted.
    #[inline]
    fn take_reference(&mut self, k: u64) {
        // reference_k: what came before, then what is queued
        let mut found = matches!(self.pending, Some((r, _)) if r.seq == k);
        if let Some(script) = &self.replay {
            // the recording's controller held the last reference here
            if script.at(k).has(TickEvents::REFERENCE_HELD) {
                self.references_held += 1;
                return;
            }
        }
        if !found {
            found = self.wait_for_reference(k);
        }
        if found {
            let (r, at) = self.pending.take().expect("found implies pending");
            self.reference = r;
            self.reference_received = at;
        } else {
            self.references_held += 1;
        }
    }

    /// Waits a little for reference_k (it must come in lockstep); whether it came.
    #[inline]
    fn wait_for_reference(&mut self, k: u64) -> bool {
        // real time: the reference is 16 ticks ahead, so a short wait, and none
        // that would take the command past half a tick after its deadline (a tick that
        // is already late holds the last reference); lockstep: it must come
        // (determinism), bounded like every lockstep wait
        let wait_until = if self.realtime {
            (monotonic_ns() + REFERENCE_WAIT_NS).min(self.clock.deadline(k) + DT_NS / 2)
        } else {
            monotonic_ns() + LOCKSTEP_TIMEOUT_NS
        };
        loop {
            // the time before the look, as in every wait (bus::ports::wait)
            let now = monotonic_ns();
            while let Ok(Some(r)) = self.ports.reference_sub.try_recv() {
                if r.seq >= k {
                    self.pending = Some((r, monotonic_ns()));
                    break;
                }
            }
            let found = matches!(self.pending, Some((r, _)) if r.seq == k);
            if found || matches!(self.pending, Some((r, _)) if r.seq > k) || now > wait_until {
                return found;
            }
            std::hint::spin_loop();
        }
    }

    /// command_k from sensor_k and the reference, the compensators first coasted over the
    /// skipped ticks; sent, then the plant woken.
    #[inline]
    fn send_command(
        &mut self,
        sensor: SensorSample,
        received: u64,
        skipped_now: u64,
    ) -> Result<(), String> {
        // the plant held the last command over the skipped ticks: the compensators keep
        // to its time (Controller::coast)
        self.coasted += self.controller.coast(skipped_now);
        let (command, reference) = (&mut self.command, &self.reference);
        self.controller.step(&sensor, reference, command);
        self.last_sensor = sensor;
        if skipped_now > 0 {
            // the logger counts the misses of the skipped ticks as this process's stall
            command.flags |= COMMAND_FLAG_SKIPPED_LATE;
        }
        if self.previous_sent_late {
            // the logger counts the previous command's miss as this process's stall
            command.flags |= COMMAND_FLAG_PREVIOUS_SENT_LATE;
        }
        command.sensor_received_ns = received;
        command.reference_seq = reference.seq;
        command.reference_stamp_ns = reference.stamp_ns;
        command.reference_received_ns = self.reference_received;
        command.stamp_ns = monotonic_ns();
        // the plant polls for the command on spin and hybrid waits: send first, wake after
        let command_pub = &self.ports.command_pub;
        command_pub
            .send_silently(command)
            .map_err(|e| e.to_string())?;
        // a send takes a µs: half a tick means this process was not running
        self.previous_sent_late = self.realtime
            && monotonic_ns().saturating_sub(command.stamp_ns) > role::HOST_STALL_THRESHOLD_NS;
        if self.wait.wakes() {
            command_pub.wake().map_err(|e| e.to_string())?;
            self.ports.sensor_sub.drain_wake_ups();
        }
        Ok(())
    }

    /// The controller's state after tick k, off the critical path (the command is out).
    #[inline]
    fn send_checkpoint(&mut self, k: u64) -> Result<(), String> {
        // the state after this tick, off the critical path (the command is out)
        let checkpoint = &mut self.checkpoint;
        checkpoint.seq = k;
        checkpoint.len = crate::checkpoint::save(&self.controller, &mut checkpoint.state)
            .map_err(|e| e.to_string())? as u64;
        checkpoint.stamp_ns = monotonic_ns();
        self.ports
            .checkpoint_pub
            .send_silently(checkpoint)
            .map_err(|e| e.to_string())
    }

    /// Prints the stats line: samples skipped, references held, stale samples, ticks
    /// coasted and answered, the input guard's counters, the ports' counters.
    fn print_stats(&self, setup: &RoleSetup, cpu0: f64, wall0: u64) {
        let mut stats = setup.stats("controller", cpu0, wall0);
        stats
            .counters
            .insert("sensor_samples_skipped".into(), self.skipped);
        stats
            .counters
            .insert("references_held".into(), self.references_held);
        stats
            .counters
            .insert("stale_sensor_samples".into(), self.stale);
        stats.counters.insert("ticks_coasted".into(), self.coasted);
        stats.counters.insert("ticks".into(), self.expected);
        let guard = self.controller.guard_counters();
        stats
            .counters
            .insert("sensor_channels_held".into(), guard.sensor_channels_held);
        stats
            .counters
            .insert("sensor_samples_held".into(), guard.sensor_samples_held);
        stats
            .counters
            .insert("references_invalid".into(), guard.references_invalid);
        self.ports.add_counters_to(&mut stats);
        print_stats(&stats);
    }
}
