//! `quadloop logger`: subscribes to every topic, never blocks the loop (its subscribers
//! lose their oldest samples if it falls a buffer behind, and every loss is counted by
//! sequence number), and measures: metrics, time series, latency histograms, misses.
//!
//! It streams `timeseries.csv` as the run goes, and at its end writes
//! `latency/<figure>.hgrm` and `measurements.json` (with the faults' figures of
//! `logger::faults`, from the ticks it recorded), from which the launcher composes
//! `report.json`.
//!
//! Before t0 and every [`SNAPSHOT_TICKS`] recorded ticks it flushes the time series and
//! writes its state (metrics, faults' figures, histograms, counters, the length of
//! `timeseries.csv`) to `logger.state`, atomically. A restarted logger (`--restarted`) loads it, cuts the time
//! series back to that length and continues the same run from the snapshot's tick; the
//! ticks it was down for reach it as gaps, counted per topic and as `logger_gap_ticks`.

mod snapshot;

use crate::assembler::{AssembledTick, Assembler};
use crate::loop_figures::LoopFigures;
use crate::misses::MissLog;
use crate::plan_windows::PlanWindows;
use crate::recorder::TickRecorder;
use crate::recording::Recording;
use crate::report::Measurements;
use crate::timeseries::TimeseriesWriter;
use bus::clock::{monotonic_ns, ClockMode, TickClock};
use bus::names::roles;
use bus::ports::{Bus, TopicPublisher, TopicSubscriber};
use bus::topics::StatusSample;
use bus::{CommandSample, ReferenceSample, SensorSample, StateSample, TruthSample};
use role::{
    pause_off_critical_path, print_stats, stop_requested, RoleArgs, RoleSetup, RoleStats,
    HOST_STALL_THRESHOLD_NS,
};
use scenario::Scenario;
use snapshot::{load_state, LoggerState};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// Recorded ticks between two snapshots of the logger's state (about a second).
pub const SNAPSHOT_TICKS: u64 = 1000;

/// The state file in the run directory.
pub const STATE_FILE: &str = "logger.state";

/// The logger's arguments: the role's plus the run directory.
#[derive(clap::Args, Debug, Clone)]
pub struct LoggerArgs {
    #[command(flatten)]
    pub role: RoleArgs,
    /// The run directory to write.
    #[arg(long)]
    pub out: PathBuf,
    /// What goes into `timeseries.csv` (`quadloop run --record`).
    #[arg(long, default_value = "all")]
    pub record: Recording,
}

/// The logger process: opens its ports and files, says `ready`, records the run's ticks
/// until it ends or a stop is requested, then writes the run's measurements.
pub fn run(args: &LoggerArgs) -> Result<(), String> {
    let setup = args.role.setup(bus::rt::FIFO_PRIORITY - 20)?;
    let bus = Bus::open_with(setup.names.clone(), roles::LOGGER, setup.transport)
        .map_err(|e| e.to_string())?;
    let buffer = setup.transport.logger_buffer();
    let ports = LoggerPorts::open(&bus, &setup, buffer, args.role.command_faults_on_receipt)?;
    let restored = if args.role.restarted {
        Some(load_state(&args.out)?)
    } else {
        None
    };
    let mut logger = LoggerLoop::start(args, &setup.scenario, ports, buffer, restored)?;
    let steal_start = bus::rt::steal_ticks();
    let clock = args.role.ready_then_t0()?;
    let (cpu0, wall0) = (bus::rt::cpu_time_s(), monotonic_ns());
    let realtime = setup.clock == ClockMode::Realtime;
    logger.run(realtime.then_some(&clock))?;
    logger.finish(&setup, steal_start, (cpu0, wall0))
}

/// The recorder of the logger's ticks, with its time series in a file.
type Recorder = TickRecorder<BufWriter<File>>;

/// `misses.csv` as the logger writes it.
type MissFile = MissLog<BufWriter<File>>;

/// The error of a file in the run directory `dir`, as one line.
fn io_error(dir: &Path) -> impl Fn(std::io::Error) -> String + Copy + '_ {
    move |e| format!("{}: {e}", dir.display())
}

/// The logger's subscribers of every topic and its status publisher. Declared in the
/// reverse of their opening, so that they close in the order they did as locals of `run`.
struct LoggerPorts {
    status_pub: TopicPublisher<StatusSample>,
    command_sub: TopicSubscriber<CommandSample>,
    state_sub: TopicSubscriber<StateSample>,
    reference_sub: TopicSubscriber<ReferenceSample>,
    truth_sub: TopicSubscriber<TruthSample>,
    sensor_sub: TopicSubscriber<SensorSample>,
}

impl LoggerPorts {
    /// Opens the ports, each topic's subscriber holding `buffer` unread samples.
    fn open(
        bus: &Bus,
        setup: &RoleSetup,
        buffer: usize,
        command_faults_on_receipt: bool,
    ) -> Result<Self, String> {
        let s = &setup.scenario;
        let sensor_sub = bus
            .subscriber::<SensorSample>(buffer, false)
            .map_err(|e| e.to_string())?;
        let truth_sub = bus
            .subscriber::<TruthSample>(buffer, false)
            .map_err(|e| e.to_string())?;
        let reference_sub = bus
            .subscriber::<ReferenceSample>(buffer, false)
            .map_err(|e| e.to_string())?;
        let state_sub = bus
            .subscriber::<StateSample>(buffer, false)
            .map_err(|e| e.to_string())?;
        let mut command_sub = bus
            .subscriber::<CommandSample>(buffer, false)
            .map_err(|e| e.to_string())?;
        if command_faults_on_receipt {
            // the stream the plant flies: the same faults, plan and seed (counted by the plant)
            command_sub = command_sub.with_faults_on_receipt(&s.faults, s.seed);
        }
        let status_pub = bus.publisher::<StatusSample>().map_err(|e| e.to_string())?;
        Ok(Self {
            status_pub,
            command_sub,
            state_sub,
            reference_sub,
            truth_sub,
            sensor_sub,
        })
    }

    /// Adds the ports' transport counters and refused peers to the stats line.
    fn add_transport_to(&self, stats: &mut RoleStats) {
        stats.add_transport(
            self.status_pub.transport_counters(),
            self.status_pub.refused_peers(),
        );
        stats.add_transport(
            self.sensor_sub.transport_counters(),
            self.sensor_sub.refused_peers(),
        );
        stats.add_transport(
            self.truth_sub.transport_counters(),
            self.truth_sub.refused_peers(),
        );
        stats.add_transport(
            self.reference_sub.transport_counters(),
            self.reference_sub.refused_peers(),
        );
        stats.add_transport(
            self.command_sub.transport_counters(),
            self.command_sub.refused_peers(),
        );
        stats.add_transport(
            self.state_sub.transport_counters(),
            self.state_sub.refused_peers(),
        );
    }
}

/// What the run's ticks added up to, across the lives of a restarted logger.
#[derive(Debug, Clone, Copy, Default)]
struct RunCounts {
    /// Ticks recorded into the metrics (all four samples of the loop came).
    ticks_recorded: u64,
    /// Ticks a restarted logger was down for (`logger_gap_ticks`).
    gap_ticks: u64,
    /// Times the logger was restarted (`logger_restarts`).
    restarts: u64,
}

/// The logger's loop: its files, figures and ports, built once before t0. The files come
/// before the ports, so that they are flushed and closed first, as they were as locals of
/// `run`.
struct LoggerLoop<'a> {
    /// The run directory.
    out: &'a Path,
    /// Metrics, counters, the faults' figures and `timeseries.csv`.
    recorder: Recorder,
    /// `misses.csv`.
    miss_log: MissFile,
    /// `timing.csv`, what a replay needs ([`crate::timing_events`]).
    timing: crate::timing_events::TimingFile,
    figures: LoopFigures,
    assembler: Assembler,
    counts: RunCounts,
    /// [ticks] The last tick of the run (`Scenario::ticks`).
    end: u64,
    /// [samples] What each subscriber holds unread.
    buffer: usize,
    /// A restarted logger's tick to count the gap from, until the first truth sample says
    /// where the run is.
    awaiting_first_truth: Option<u64>,
    /// `counts.ticks_recorded` at the last snapshot.
    last_snapshot: u64,
    /// The status sample last sent.
    status: StatusSample,
    /// [ns] When it was sent.
    last_status: u64,
    /// A stop was requested: one more drain, then the rest is given up as lost.
    stopping: bool,
    /// [ns] When the plant's closing truth came.
    closed_at: Option<u64>,
    ports: LoggerPorts,
}

impl<'a> LoggerLoop<'a> {
    /// Opens the run's files (continued from `restored`, a restarted logger's), restores the
    /// figures and writes the first snapshot.
    fn start(
        args: &'a LoggerArgs,
        s: &Scenario,
        ports: LoggerPorts,
        buffer: usize,
        restored: Option<LoggerState<'static>>,
    ) -> Result<Self, String> {
        let lengths = restored.as_ref().map(LoggerState::file_lengths);
        let timeseries = open_timeseries(args, s, lengths.map(|(ts, _)| ts))?;
        let miss_log = open_miss_log(&args.out, lengths.map(|(_, misses)| misses))?;
        let timing = crate::timing_events::open(&args.out, restored.is_some())?;
        let mut recorder = TickRecorder::new(s, timeseries);
        recorder.recording = args.record;
        let end = s.ticks();
        let mut logger = Self {
            out: &args.out,
            recorder,
            miss_log,
            timing,
            figures: LoopFigures::new(PlanWindows::new(&s.faults)),
            assembler: Assembler::new(0, end),
            counts: RunCounts::default(),
            end,
            buffer,
            awaiting_first_truth: None,
            last_snapshot: 0,
            status: StatusSample::default(),
            last_status: 0,
            stopping: false,
            closed_at: None,
            ports,
        };
        if let Some(state) = restored {
            logger.restore(state);
        }
        // a state to continue from before the first tick: a logger killed before its first
        // regular snapshot is restarted from the run's start, not refused for want of one
        logger.snapshot()?;
        Ok(logger)
    }

    /// Drains the topics and records the ticks they complete until the run is done or a
    /// stop is requested; between passes that found nothing it pauses off the critical path
    /// (`clock` in real time).
    fn run(&mut self, clock: Option<&TickClock>) -> Result<(), String> {
        loop {
            let got = self.receive();
            let position_error = self.assemble()?;
            if self.counts.ticks_recorded >= self.last_snapshot + SNAPSHOT_TICKS {
                self.snapshot()?;
            }
            let now = monotonic_ns();
            let done = self.assembler.next_tick() >= self.end;
            self.send_status_if_due(now, done, position_error);
            if done || self.stopping {
                break;
            }
            if stop_requested() {
                self.stopping = true; // one more drain, then give up the rest as lost
                continue;
            }
            if got == 0 {
                pause_off_critical_path(clock, std::time::Duration::from_micros(100));
            }
        }
        Ok(())
    }

    /// Hands every sample waiting on the five topics to the assembler; returns how many.
    #[inline]
    fn receive(&mut self) -> usize {
        let (ports, assembler) = (&self.ports, &mut self.assembler);
        let mut got = 0usize;
        while let Ok(Some(v)) = ports.sensor_sub.try_recv() {
            assembler.push_sensor(v);
            got += 1;
        }
        while let Ok(Some(v)) = ports.reference_sub.try_recv() {
            assembler.push_reference(v);
            got += 1;
        }
        while let Ok(Some(v)) = ports.command_sub.try_recv() {
            assembler.push_command(v);
            got += 1;
        }
        // before truth, which may close the run; its hop is measured here, at receipt
        while let Ok(Some(v)) = ports.state_sub.try_recv() {
            self.figures
                .latency
                .hop_state
                .record(monotonic_ns().saturating_sub(v.stamp_ns));
            assembler.push_state(v);
            got += 1;
        }
        while let Ok(Some(v)) = ports.truth_sub.try_recv() {
            if let Some(from) = self.awaiting_first_truth.take() {
                // the ticks this logger was down for
                self.counts.gap_ticks += v.seq.saturating_sub(from);
                assembler.gap_until = v.seq;
            }
            assembler.push_truth(v);
            got += 1;
        }
        got
    }

    /// Takes the ticks the assembler hands out into the figures, `misses.csv` and the
    /// recorder; returns the position error [m] for the status sample: the last recorded
    /// tick's, else the one last sent.
    #[inline]
    fn assemble(&mut self) -> Result<f64, String> {
        let mut position_error = self.status.position_error;
        // once the plant's closing truth has come, a short grace for the queues, then
        // what is still missing is lost
        if self.assembler.closed && self.closed_at.is_none() {
            self.closed_at = Some(monotonic_ns());
        }
        let give_up_rest = self.stopping
            || self
                .closed_at
                .is_some_and(|t| monotonic_ns() - t > 20_000_000);
        while let Some(tick) = self.assembler.pop(give_up_rest) {
            self.figures.record(&tick);
            log_misses(&mut self.figures, &mut self.miss_log)?;
            crate::timing_events::record(&mut self.timing, &tick, self.assembler.gap_until)
                .map_err(|e| format!("{}: {e}", replay::recording::TIMING_FILE))?;
            if let Some(error) = self.record(&tick)? {
                position_error = error;
            }
        }
        Ok(position_error)
    }

    /// Records a complete tick into the metrics and the time series (returning its position
    /// error [m]), a tick the plant flew on its held command into the metrics, or a tick
    /// whose command the logger lost into the faults' figures.
    #[inline]
    fn record(&mut self, tick: &AssembledTick) -> Result<Option<f64>, String> {
        if let Some((sensor, truth, reference, command)) = tick.complete() {
            self.recorder
                .record(tick.k, sensor, truth, reference, command)
                .map_err(|e| format!("timeseries.csv: {e}"))?;
            self.counts.ticks_recorded += 1;
            let position_error = (0..3)
                .map(|i| command.error[i] * command.error[i])
                .sum::<f64>()
                .sqrt();
            return Ok(Some(position_error));
        }
        match (&tick.truth, &tick.reference, &tick.command) {
            // the vehicle flew on the command the plant held: the metrics cover it
            (Some(truth), reference, _) if tick.plant_held => {
                self.recorder.record_held(tick.k, truth, reference.as_ref())
            }
            // its command only lost on the way here: the faults' figures still see the vehicle
            (Some(truth), Some(reference), None) => self
                .recorder
                .faults
                .record_without_command(tick.k, truth, reference),
            _ => {}
        }
        Ok(None)
    }

    /// Sends the status sample (the launcher's view of progress, a lockstep plant's
    /// throttle) once the run is done, every 100 ms, and every eighth of the buffer.
    #[inline]
    fn send_status_if_due(&mut self, now: u64, done: bool, position_error: f64) {
        let status = &mut self.status;
        // an eighth of the buffer: a lockstep plant throttled to half of it hears in time
        if done
            || now - self.last_status > 100_000_000
            || self.counts.ticks_recorded >= status.ticks_recorded + (self.buffer / 8) as u64
        {
            status.seq += 1;
            status.stamp_ns = now;
            status.ticks_recorded = self.assembler.next_tick();
            status.sense_to_actuate_p99_ns = self.figures.latency.sense_to_actuate.quantile(0.99);
            status.deadline_misses = self.figures.deadline_misses;
            status.lost_samples = self.assembler.lost.total();
            status.position_error = position_error;
            let _ = self.ports.status_pub.send(status);
            self.last_status = now;
        }
    }

    /// The run's end: closes `timeseries.csv`, writes the latency histograms, the last
    /// misses and `measurements.json`, removes the snapshot and prints the stats line.
    fn finish(
        self,
        setup: &RoleSetup,
        steal_start: Option<u64>,
        (cpu0, wall0): (f64, u64),
    ) -> Result<(), String> {
        let Self {
            out,
            ports,
            mut recorder,
            mut miss_log,
            timing,
            mut figures,
            assembler,
            counts,
            ..
        } = self;
        let io = io_error(out);
        crate::timing_events::finish(timing, &assembler).map_err(io)?;
        if let Some(ts) = recorder.timeseries.take() {
            ts.finish().map_err(io)?;
        }
        write_latency_files(out, &figures)?;
        figures.close(assembler.closing.as_ref(), assembler.unflagged_miss);
        // misses still waiting for a command: none came
        figures.resolve_unanswered(None);
        log_misses(&mut figures, &mut miss_log)?;
        std::io::Write::flush(&mut miss_log.finish().map_err(io)?).map_err(io)?;
        let measurements = measurements(&recorder, &figures, &assembler, counts, steal_start);
        let json = serde_json::to_string_pretty(&measurements).map_err(|e| e.to_string())?;
        std::fs::write(out.join("measurements.json"), json + "\n").map_err(io)?;
        // the run's measurements are out: a snapshot has nothing left to continue
        let _ = std::fs::remove_file(out.join(STATE_FILE));
        let mut stats = setup.stats("logger", cpu0, wall0);
        stats
            .counters
            .insert("ticks_recorded".into(), counts.ticks_recorded);
        ports.add_transport_to(&mut stats);
        print_stats(&stats);
        Ok(())
    }
}

/// Writes the misses `figures` classified to `misses.csv`.
#[inline]
fn log_misses(figures: &mut LoopFigures, miss_log: &mut MissFile) -> Result<(), String> {
    for miss in figures.misses.drain(..) {
        miss_log
            .record(&miss)
            .map_err(|e| format!("{}: {e}", crate::misses::FILE))?;
    }
    Ok(())
}

/// `timeseries.csv`, if the run records one: new, or continued from a restarted logger's
/// snapshot, `cut_to` its length [bytes].
fn open_timeseries(
    args: &LoggerArgs,
    s: &Scenario,
    cut_to: Option<u64>,
) -> Result<Option<TimeseriesWriter<BufWriter<File>>>, String> {
    let io = io_error(&args.out);
    let csv_path = args.out.join("timeseries.csv");
    let ts = match cut_to {
        _ if !args.record.has_timeseries() => None,
        None => {
            let file = File::create(&csv_path).map_err(io)?;
            let writer = TimeseriesWriter::new(BufWriter::with_capacity(1 << 20, file), s)
                .map_err(|e| format!("timeseries.csv: {e}"))?;
            Some(writer)
        }
        Some(len) => {
            // what the dead logger wrote after its last snapshot is cut: those ticks are
            // part of the gap
            let file = std::fs::OpenOptions::new()
                .append(true)
                .open(&csv_path)
                .map_err(io)?;
            file.set_len(len).map_err(io)?;
            Some(TimeseriesWriter::resume(
                BufWriter::with_capacity(1 << 20, file),
                s,
            ))
        }
    };
    Ok(ts)
}

/// `misses.csv` in `dir`: new, or continued from a restarted logger's snapshot, `cut_to`
/// its length [bytes].
fn open_miss_log(dir: &Path, cut_to: Option<u64>) -> Result<MissFile, String> {
    let io = io_error(dir);
    let misses_path = dir.join(crate::misses::FILE);
    let miss_log = match cut_to {
        None => {
            let file = File::create(&misses_path).map_err(io)?;
            MissLog::new(BufWriter::new(file))
                .map_err(|e| format!("{}: {e}", crate::misses::FILE))?
        }
        Some(len) => {
            let file = std::fs::OpenOptions::new()
                .append(true)
                .open(&misses_path)
                .map_err(io)?;
            file.set_len(len).map_err(io)?;
            MissLog::resume(BufWriter::new(file))
        }
    };
    Ok(miss_log)
}

/// Writes `latency/<figure>.hgrm` in the run directory `dir`, one file a figure.
fn write_latency_files(dir: &Path, figures: &LoopFigures) -> Result<(), String> {
    let io = io_error(dir);
    let latency_dir = dir.join("latency");
    std::fs::create_dir_all(&latency_dir).map_err(io)?;
    for (name, figure) in figures.latency.named() {
        std::fs::write(
            latency_dir.join(format!("{name}.hgrm")),
            figure.percentile_distribution(),
        )
        .map_err(io)?;
    }
    Ok(())
}

/// `measurements.json` of the run: what the logger recorded and counted; the host's steal
/// time since `steal_start`.
fn measurements(
    recorder: &Recorder,
    figures: &LoopFigures,
    assembler: &Assembler,
    counts: RunCounts,
    steal_start: Option<u64>,
) -> Measurements {
    let user_hz = 100.0; // USER_HZ of /proc/stat
    Measurements {
        ticks_seen: assembler.next_tick(),
        ticks_recorded: counts.ticks_recorded,
        metrics_ticks: Some(recorder.metrics.ticks()),
        metrics: recorder.metrics.summary(),
        counters: recorder.counters,
        latency: figures.latency.summary(),
        deadline_misses: figures.deadline_misses,
        host_stall_ticks: figures.host_stall_ticks,
        plant_stall_ticks: figures.plant_stall_ticks,
        plan_stall_ticks: figures.plan_stall_ticks,
        host_overrun_ticks: figures.host_overrun_ticks,
        longest_stall_ns: figures.longest_stall_ns,
        commands: figures.commands,
        miss_causes: figures.causes,
        overruns: figures.overruns,
        lost_samples: assembler.lost,
        late_or_duplicate_samples: assembler.late_or_duplicate,
        host_stall_threshold_ns: HOST_STALL_THRESHOLD_NS,
        steal_s: steal_start
            .zip(bus::rt::steal_ticks())
            .map(|(a, b)| (b.saturating_sub(a)) as f64 / user_hz),
        faults: recorder.faults.outcomes(),
        logger_restarts: counts.restarts,
        logger_gap_ticks: counts.gap_ticks,
        tick_accounting: assembler.accounting,
        crash: recorder.crash.first,
    }
}
