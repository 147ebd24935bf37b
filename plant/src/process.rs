//! `quadloop plant`: the simulated world, and the owner of time.
//!
//! Real time: tick k starts at t0 + k · dt (absolute sleep); the plant publishes state_k (for
//! foreign controllers, just before sensor_k so that it is there when sensor_k wakes one),
//! sensor_k and truth_k, waits for command_k until shortly before tick k+1 is due, integrates
//! [t_k, t_k+1] with it, or holds the last command and counts a deadline miss. When the
//! plant itself wakes more than a tick late (a stall, a host pause), it integrates the
//! elapsed ticks with the held command so that physics keeps to wall time, publishing their
//! truth flagged as overruns, and stops at the first that diverges. Lockstep: the plant waits for command_k with a wall-clock
//! timeout, and keeps within half the logger's buffer of the logger's progress.

use crate::failsafe::{Mode, Rejection};
use crate::replay_pacing::{ReplayPacing, REPLAY_BUFFER};
use crate::{Plant, StepOutcome};
use bus::clock::{monotonic_ns, ClockMode, TickClock, DT_NS};
use bus::names::roles;
use bus::ports::{Bus, BusError, TopicPublisher, TopicSubscriber, WaitStrategy};
use bus::rt::RtPolicy;
use bus::topics::{StatusSample, TRUTH_FLAG_MISS, TRUTH_FLAG_OVERRUN};
use bus::{CommandSample, SensorSample, StateSample, TruthSample};
use reference::start_pose;
use reference::ReferenceGenerator;
use replay::TickEvents;
use role::{linger, print_stats, read_stdin_line, stop_requested, RoleArgs, RoleSetup, RoleStats};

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

/// The plant process: opens its ports, says `ready`, steps the vehicle tick by tick until
/// the run's end, a stop or a divergence, then prints its stats and lingers.
pub fn run(args: &RoleArgs) -> Result<(), String> {
    let setup = args.setup(bus::rt::FIFO_PRIORITY)?;
    let s = &setup.scenario;
    let plant = Plant::new(s, start_pose(s, &ReferenceGenerator::new(&s.reference)));
    let bus = Bus::open_with(setup.names.clone(), roles::PLANT, setup.transport)
        .map_err(|e| e.to_string())?;
    let replay =
        replay::TimingScript::load_if(args.replay_timing.as_deref())?.map(ReplayPacing::new);
    let ports = PlantPorts::open(&bus, &setup, args)?;
    let clock = args.ready_then_t0()?;
    let (cpu0, wall0) = (bus::rt::cpu_time_s(), monotonic_ns());
    let mut plant_loop = PlantLoop::new(args, &setup, plant, ports, clock);
    plant_loop.replay = replay;
    if plant_loop.replay.is_some() {
        // the recording's timing has the process faults' effects: none is hit again
        plant_loop.pauses = Vec::new().into_iter().peekable();
    }
    plant_loop.run()?;
    plant_loop.print_stats(&setup, cpu0, wall0);
    if let Some(reason) = &plant_loop.diverged {
        // tells the launcher at once; the plant lingers so the logger can read the rest
        println!("event diverged: {reason}");
        eprintln!("quadloop plant: diverged: {reason}");
        linger();
        std::process::exit(role::EXIT_DIVERGED);
    }
    linger();
    Ok(())
}

/// A failed send, as one line.
fn send_err(e: BusError) -> String {
    e.to_string()
}

/// The plant's ports. Declared in the reverse of their opening, so that they close in the
/// order they did as locals of `run`.
struct PlantPorts {
    /// The logger's progress, for the lockstep throttle.
    status_sub: TopicSubscriber<StatusSample>,
    command_sub: TopicSubscriber<CommandSample>,
    /// For foreign controllers.
    state_pub: TopicPublisher<StateSample>,
    truth_pub: TopicPublisher<TruthSample>,
    sensor_pub: TopicPublisher<SensorSample>,
}

impl PlantPorts {
    /// Opens the ports, with the plan's sample faults on `sensor` and `truth` (and on
    /// `command` as received, for an external controller).
    fn open(bus: &Bus, setup: &RoleSetup, args: &RoleArgs) -> Result<Self, String> {
        let s = &setup.scenario;
        let (command_faults_on_receipt, replaying) =
            (args.command_faults_on_receipt, args.replay_timing.is_some());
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
            .subscriber::<CommandSample>(
                if replaying { REPLAY_BUFFER } else { 16 },
                setup.wait.wakes(),
            )
            .map_err(|e| e.to_string())?;
        if command_faults_on_receipt {
            command_sub = command_sub.with_faults_on_receipt(&s.faults, s.seed);
        }
        let status_sub = bus
            .subscriber::<StatusSample>(8, false)
            .map_err(|e| e.to_string())?;
        Ok(Self {
            status_sub,
            command_sub,
            state_pub,
            truth_pub,
            sensor_pub,
        })
    }

    /// Adds the ports' sample-fault and transport counters and refused peers to the stats
    /// line.
    fn add_counters_to(&self, stats: &mut RoleStats) {
        stats.add_fault_counters(&self.sensor_pub.fault_counters());
        stats.add_fault_counters(&self.truth_pub.fault_counters());
        stats.add_fault_counters(&self.command_sub.fault_counters());
        stats.add_transport(
            self.sensor_pub.transport_counters(),
            self.sensor_pub.refused_peers(),
        );
        stats.add_transport(
            self.truth_pub.transport_counters(),
            self.truth_pub.refused_peers(),
        );
        stats.add_transport(
            self.state_pub.transport_counters(),
            self.state_pub.refused_peers(),
        );
        stats.add_transport(
            self.command_sub.transport_counters(),
            self.command_sub.refused_peers(),
        );
        stats.add_transport(
            self.status_sub.transport_counters(),
            self.status_sub.refused_peers(),
        );
    }
}

/// The plant's loop: the vehicle, its samples, clock and counters, and its ports, built
/// once before the first tick.
struct PlantLoop {
    plant: Plant,
    clock: TickClock,
    wait: WaitStrategy,
    realtime: bool,
    /// Under SCHED_FIFO: wait for the deadline by polling the clock for the wait's margin.
    pre_spin: bool,
    /// [ticks] The run's last tick: its truth closes the run.
    end: u64,
    /// [ticks] Lockstep: how far ahead of the logger's progress the plant may run.
    throttle_ticks: u64,
    /// [µs] Lockstep: how long to wait for each command.
    command_timeout_us: u64,
    sensor: SensorSample,
    truth: TruthSample,
    /// Truth flags for the next truth sample (the miss of this tick's command).
    flags: u64,
    /// Ticks integrated without their command (deadline misses).
    misses: u64,
    /// Ticks integrated with the held command to keep to wall time.
    overruns: u64,
    /// Lockstep: the sleeps spent waiting for the logger.
    throttled: u64,
    /// Commands received for a later tick than the one waited for (a wrong seq).
    out_of_sequence: u64,
    /// Commands received for an earlier tick than the one waited for: answers that came
    /// after the plant gave up on them (late).
    late_answers: u64,
    counters: CommandCounters,
    /// Lockstep: the logger's last word on its progress (ticks recorded).
    logger_progress: Option<u64>,
    /// Why the vehicle diverged, if it did.
    diverged: Option<String>,
    /// The ticks to pause before ([`lockstep_pauses`]), the next first.
    pauses: std::iter::Peekable<std::vec::IntoIter<u64>>,
    /// A lockstep replay's timing ([`crate::replay_pacing`]).
    replay: Option<ReplayPacing>,
    ports: PlantPorts,
}

impl PlantLoop {
    /// The loop at tick 0 of a run set up by `setup`.
    fn new(
        args: &RoleArgs,
        setup: &RoleSetup,
        plant: Plant,
        ports: PlantPorts,
        clock: TickClock,
    ) -> Self {
        let s = &setup.scenario;
        let realtime = setup.clock == ClockMode::Realtime;
        Self {
            plant,
            clock,
            wait: setup.wait,
            realtime,
            pre_spin: setup.rt.policy == RtPolicy::Fifo,
            end: s.ticks(),
            // lockstep: keep within half the logger's buffer of its progress
            throttle_ticks: (setup.transport.logger_buffer() as u64) / 2,
            command_timeout_us: args.command_timeout_us,
            sensor: SensorSample::default(),
            truth: TruthSample::default(),
            flags: 0,
            misses: 0,
            overruns: 0,
            throttled: 0,
            out_of_sequence: 0,
            late_answers: 0,
            counters: CommandCounters::default(),
            logger_progress: None,
            diverged: None,
            pauses: lockstep_pauses(s, realtime, args.t0_stdin)
                .into_iter()
                .peekable(),
            replay: None,
            ports,
        }
    }

    /// Ticks until the closing truth is sent, the vehicle diverges or a stop is requested.
    fn run(&mut self) -> Result<(), String> {
        while self.plant.tick() <= self.end && !stop_requested() {
            if !self.tick()? {
                break;
            }
        }
        Ok(())
    }

    /// Tick k: state_k, sensor_k and truth_k out on time, command_k in, [t_k, t_k+1]
    /// integrated. False once the run is over (truth_N sent, or the vehicle diverged).
    fn tick(&mut self) -> Result<bool, String> {
        let k = self.plant.tick();
        self.pause_if_due(k)?;
        if let Some(d) = self.plant.divergence() {
            self.diverged = Some(format!(
                "{} at t = {:.3} s",
                d.sentence(),
                bus::tick_time(k)
            ));
            return Ok(false);
        }
        let recorded = self.replay.as_ref().map(|r| r.events(k));
        if recorded.is_some_and(|e| e.has(TickEvents::OVERRUN)) && k < self.end {
            // the real-time plant integrated this tick late, without a sensor sample
            self.throttle_to_logger(k);
            self.integrate_overrun()?;
            return Ok(true);
        }
        if recorded.is_some() {
            self.keep_within_lead(k);
        }
        // sample k is the state at t_k, known since step k-1 ended: computed before the
        // deadline, so that the tick's critical path is a stamp and a send
        self.plant.sense(&mut self.sensor);
        self.plant.truth(&mut self.truth);
        let mut state = StateSample::from_truth(&self.truth, 0); // stamped when sent
        let (tick_start, deadline) = if self.realtime {
            self.sleep_until_deadline(k)
        } else {
            self.throttle_to_logger(k);
            (0, 0)
        };
        if k < self.end {
            // state_k before sensor_k: a foreign controller woken by sensor_k finds it there
            state.stamp_ns = monotonic_ns();
            self.ports.state_pub.send(&state).map_err(send_err)?;
        }
        let (sensor, truth) = (&mut self.sensor, &mut self.truth);
        sensor.stamp_ns = monotonic_ns();
        truth.sensor_stamp_ns = sensor.stamp_ns;
        truth.flags |= self.flags;
        truth.tick_start_ns = tick_start;
        truth.tick_deadline_ns = deadline;
        truth.stamp_ns = sensor.stamp_ns;
        if k == self.end {
            self.ports.truth_pub.send(truth).map_err(send_err)?;
            return Ok(false); // truth_N closes the run: the state after the last tick
        }
        let held = recorded.is_some_and(|e| e.has(TickEvents::HELD));
        let command = self.exchange(k, tick_start, deadline, !held)?;
        // a replay flies a recorded miss on the held command, whatever came
        self.step(command.filter(|_| !held));
        if self.realtime {
            self.catch_up()?;
        }
        Ok(true)
    }

    /// Lockstep under the launcher: before a tick of the plan's process faults, says
    /// `paused <k>` and waits for the launcher's line.
    #[inline]
    fn pause_if_due(&mut self, k: u64) -> Result<(), String> {
        if self.pauses.next_if(|p| *p <= k).is_some() {
            // the launcher hits the processes due now, then answers: the fault lands on
            // its tick in lockstep, whatever the host's speed
            println!("paused {k}");
            let _ = std::io::Write::flush(&mut std::io::stdout());
            read_stdin_line()?;
        }
        Ok(())
    }

    /// Real time: waits until tick k is due, the tick's ports warmed shortly before; returns
    /// when the tick started and its deadline [ns].
    #[inline]
    fn sleep_until_deadline(&self, k: u64) -> (u64, u64) {
        let deadline = self.clock.deadline(k);
        // the send and the command's queue back in the cache before the deadline. Under
        // SCHED_FIFO by polling the clock for the wait's margin: sensor hop p50 / p90
        // 2.4 / 5.5 µs without, 1.1 / 1.7 with (spin). Under SCHED_OTHER the time spun
        // before the deadline is taken back from the plant as whole slices beside other
        // work (exp1 for 4 s beside two CPU hogs tipped over in 3 of 21 runs with it, in
        // none of 16 without), so it sleeps twice instead (`sleep_until_warmed`), as it
        // does on `event`, which never polls
        let ports = &self.ports;
        let warm_up = || {
            ports.state_pub.warm();
            ports.sensor_pub.warm();
            ports.command_sub.warm();
        };
        if self.pre_spin && self.wait != WaitStrategy::Event {
            self.wait.wait_until(deadline, warm_up);
        } else {
            bus::ports::sleep_until_warmed(deadline, warm_up);
        }
        (monotonic_ns(), deadline)
    }

    /// Lockstep: waits (2 s at most) while tick k is half the logger's buffer ahead of the
    /// logger's progress, as its status samples tell it.
    #[inline]
    fn throttle_to_logger(&mut self, k: u64) {
        let status_sub = &self.ports.status_sub;
        while let Ok(Some(st)) = status_sub.try_recv() {
            self.logger_progress = Some(st.ticks_recorded);
        }
        if let Some(progress) = self.logger_progress {
            let give_up = monotonic_ns() + 2_000_000_000;
            while k >= progress + self.throttle_ticks
                && monotonic_ns() < give_up
                && !stop_requested()
            {
                self.throttled += 1;
                std::thread::sleep(std::time::Duration::from_micros(100));
                if let Ok(Some(st)) = status_sub.try_recv() {
                    self.logger_progress = Some(st.ticks_recorded);
                    if k < st.ticks_recorded + self.throttle_ticks {
                        break;
                    }
                }
            }
        }
    }

    /// The tick's critical path: sensor_k out, command_k in until the give-up, truth_k out
    /// after. Returns command_k and when it was received [ns], or None: a miss.
    #[inline]
    fn exchange(
        &mut self,
        k: u64,
        tick_start: u64,
        deadline: u64,
        wait: bool,
    ) -> Result<Option<(CommandSample, u64)>, String> {
        let ports = &self.ports;
        // the critical path: sensor out (the controller's wake-up deferred while it is
        // expected to poll), command in; truth, for the logger only, after
        let mut woke = false;
        // a tick that started later than the hybrid margin finds the controller past its
        // poll window, blocked on the event: wake it at once
        let late = match self.wait {
            WaitStrategy::Hybrid { margin_ns } => {
                self.realtime && tick_start > deadline + margin_ns
            }
            _ => false,
        };
        if self.wait == WaitStrategy::Event || late {
            ports.sensor_pub.send(&self.sensor).map_err(send_err)?;
            woke = true;
        } else {
            ports
                .sensor_pub
                .send_silently(&self.sensor)
                .map_err(send_err)?;
        }
        let give_up = if self.realtime {
            self.clock.deadline(k + 1).saturating_sub(COMMAND_GUARD_NS)
        } else if wait {
            monotonic_ns() + self.command_timeout_us * 1000
        } else {
            monotonic_ns()
        };
        let (out_of_sequence, late_answers) = (&mut self.out_of_sequence, &mut self.late_answers);
        let replay = &mut self.replay;
        let command = ports.command_sub.wait_then(
            self.wait,
            Some(monotonic_ns()),
            give_up,
            |sub| {
                while let Ok(Some(c)) = sub.try_recv() {
                    if let Some(r) = replay.as_mut() {
                        r.heard(c.seq);
                    }
                    if c.seq == k {
                        return Some((c, monotonic_ns()));
                    }
                    if c.seq < k {
                        *late_answers += 1;
                    } else {
                        *out_of_sequence += 1;
                    }
                }
                None
            },
            || {}, // warmed before the tick
            || {
                if !woke {
                    let _ = ports.sensor_pub.wake();
                    woke = true;
                }
            },
        );
        if !woke && command.is_none() {
            ports.sensor_pub.wake().map_err(send_err)?;
        }
        ports
            .truth_pub
            .send_silently(&self.truth)
            .map_err(send_err)?;
        if self.wait.wakes() {
            ports.command_sub.drain_wake_ups();
        }
        Ok(command)
    }

    /// Integrates [t_k, t_k+1] with command_k, or, without it, holds the last command and
    /// counts a miss.
    #[inline]
    fn step(&mut self, command: Option<(CommandSample, u64)>) {
        self.flags = 0;
        let outcome = match &command {
            Some((c, received)) => self.plant.step(Some((c, *received))),
            None => {
                self.misses += 1;
                self.flags |= TRUTH_FLAG_MISS;
                self.plant.step(None)
            }
        };
        self.counters.count(&outcome);
    }

    /// Real time, more than a tick behind: integrates the elapsed ticks with the held
    /// command, publishing their truth flagged as overruns. Each tick is checked for a
    /// divergence as it is integrated ([`Plant::step`]); the catching up stops at the
    /// first past a bound, and the next [`PlantLoop::tick`] ends the run with its cause.
    #[inline]
    fn catch_up(&mut self) -> Result<(), String> {
        // more than a tick behind: integrate the elapsed ticks with the held command
        while self.plant.tick() < self.end
            && self.plant.divergence().is_none()
            && monotonic_ns() > self.clock.deadline(self.plant.tick()) + DT_NS
            && !stop_requested()
        {
            self.integrate_overrun()?;
        }
        Ok(())
    }

    /// One tick integrated on the held command without a sensor sample, its truth flagged
    /// as an overrun (real time behind the clock, or a replay of such a tick).
    #[inline]
    fn integrate_overrun(&mut self) -> Result<(), String> {
        let j = self.plant.tick();
        let truth = &mut self.truth;
        self.plant.truth(truth);
        truth.flags |= TRUTH_FLAG_OVERRUN | self.flags;
        truth.tick_start_ns = monotonic_ns();
        truth.tick_deadline_ns = if self.realtime {
            self.clock.deadline(j)
        } else {
            0
        };
        truth.sensor_stamp_ns = 0;
        truth.stamp_ns = truth.tick_start_ns;
        self.ports
            .truth_pub
            .send_silently(truth)
            .map_err(send_err)?;
        self.counters.count(&self.plant.step(None));
        self.overruns += 1;
        self.flags = 0;
        Ok(())
    }

    /// A replay: before sensor_k goes out, waits (a lockstep wait, bounded) until the
    /// commands heard reach the newest the controller answered [`crate::replay_pacing::LEAD`]
    /// ticks ago, so that it never falls so far behind that its queues overflow.
    #[inline]
    fn keep_within_lead(&mut self, k: u64) {
        let give_up = monotonic_ns() + self.command_timeout_us * 1000;
        let Some(replay) = self.replay.as_mut() else {
            return;
        };
        while replay.still_owed(k).is_some() && monotonic_ns() < give_up && !stop_requested() {
            match self.ports.command_sub.try_recv() {
                Ok(Some(c)) => replay.heard(c.seq),
                _ => std::hint::spin_loop(),
            }
        }
    }

    /// Prints the stats line: misses, overruns, throttle waits, ticks, the commands'
    /// rejections and failsafe, the ports' counters.
    fn print_stats(&self, setup: &RoleSetup, cpu0: f64, wall0: u64) {
        let mut stats = setup.stats("plant", cpu0, wall0);
        stats.counters.insert("deadline_misses".into(), self.misses);
        stats.counters.insert("overruns".into(), self.overruns);
        stats
            .counters
            .insert("lockstep_throttle_waits".into(), self.throttled);
        stats.counters.insert("ticks".into(), self.plant.tick());
        stats
            .counters
            .insert(Rejection::WrongSequence.name().into(), self.out_of_sequence);
        stats
            .counters
            .insert("commands_late".into(), self.late_answers);
        for (why, n) in [Rejection::NotFinite, Rejection::OutOfRange]
            .iter()
            .zip(self.counters.rejected)
        {
            stats.counters.insert(why.name().into(), n);
        }
        stats
            .counters
            .insert("failsafe_engaged".into(), self.counters.failsafe_engaged);
        stats
            .counters
            .insert("failsafe_ticks".into(), self.counters.failsafe_ticks);
        self.ports.add_counters_to(&mut stats);
        print_stats(&stats);
    }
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
