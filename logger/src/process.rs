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

use crate::assembler::{AssembledTick, Assembler};
use crate::latency::LatencyFigures;
use crate::misses::{MissCause, MissLog, MissRecord, MissTiming};
use crate::recorder::TickRecorder;
use crate::recording::Recording;
use crate::report::{Measurements, MissCauses};
use crate::timeseries::TimeseriesWriter;
use bus::clock::{monotonic_ns, ClockMode};
use bus::names::roles;
use bus::ports::Bus;
use bus::topics::{
    StatusSample, COMMAND_FLAG_PREVIOUS_SENT_LATE, COMMAND_FLAG_SKIPPED_LATE, TRUTH_FLAG_MISS,
    TRUTH_FLAG_OVERRUN,
};
use bus::{CommandSample, ReferenceSample, SensorSample, StateSample, TruthSample};
use role::{
    pause_off_critical_path, print_stats, stop_requested, RoleArgs, HOST_STALL_THRESHOLD_NS,
};
use std::borrow::Cow;
use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;

/// Recorded ticks between two snapshots of the logger's state (about a second).
pub const SNAPSHOT_TICKS: u64 = 1000;

/// The state file in the run directory.
pub const STATE_FILE: &str = "logger.state";

/// What a restarted logger needs to continue a run (postcard: exact f64s, NaN included).
/// The large parts are borrowed when a snapshot is written: a copy of the seven latency
/// histograms alone took 1.1–1.4 ms here, which, on the plant's core, made the plant late
/// once a snapshot (tick 1000, 2000, …).
#[derive(serde::Serialize, serde::Deserialize)]
struct LoggerState<'a> {
    next_tick: u64,
    ticks_recorded: u64,
    metrics: Cow<'a, crate::Metrics>,
    counters: crate::report::Counters,
    faults: Cow<'a, crate::faults::FaultTracker>,
    latency: Cow<'a, LatencyFigures>,
    deadline_misses: u64,
    host_stall_ticks: u64,
    overruns: u64,
    causes: MissCauses,
    lost: crate::assembler::LostSamples,
    accounting: crate::assembler::TickAccounting,
    late_or_duplicate: u64,
    gap_ticks: u64,
    restarts: u64,
    /// [bytes] of `timeseries.csv` that hold the ticks before `next_tick`.
    timeseries_len: u64,
    /// [bytes] of `misses.csv` that hold the misses before `next_tick`.
    misses_len: u64,
}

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

/// What the logger keeps of the previous tick.
#[derive(Debug, Clone, Copy)]
struct PreviousTick {
    seq: u64,
    sensor_stamp: u64,
    command_stamp: u64,
    jitter: u64,
    /// The controller received the sensor sample or computed half a tick late.
    controller_stalled: bool,
    /// The plant integrated this tick as an overrun.
    overrun: bool,
    /// No command for this tick reached the logger (skipped by the controller, or lost).
    command_missing: bool,
    /// Where this tick's time went, should its command turn out to have missed.
    timing: MissTiming,
}

/// [ticks] The most misses that wait for an answer: a controller that stays silent longer
/// (killed for good, stalled) has them stand as classified, "never came", so that the list
/// stays within what it was given when built and a tick never allocates.
const MAX_UNANSWERED: usize = 1024;

/// Latency, misses and stalls from the ticks as they come.
struct LoopFigures {
    latency: LatencyFigures,
    deadline_misses: u64,
    host_stall_ticks: u64,
    overruns: u64,
    causes: MissCauses,
    previous: Option<PreviousTick>,
    /// Misses waiting for the controller's next command to say whether they were its stall:
    /// commands that never came (did it skip them, [`COMMAND_FLAG_SKIPPED_LATE`]?) and a
    /// command that came late for no reason seen (was it stalled between stamping and
    /// sending it, [`COMMAND_FLAG_PREVIOUS_SENT_LATE`]?). At most [`MAX_UNANSWERED`].
    unanswered: Vec<MissRecord>,
    /// Misses classified, for `misses.csv`; the caller takes them.
    misses: Vec<MissRecord>,
}

impl LoopFigures {
    fn record(&mut self, tick: &AssembledTick) {
        let mut jitter = 0;
        let mut overrun = false;
        if let Some(truth) = &tick.truth {
            if truth.tick_deadline_ns > 0 {
                jitter = truth.tick_start_ns.saturating_sub(truth.tick_deadline_ns);
                self.latency.tick_jitter.record(jitter);
            }
            overrun = truth.flags & TRUTH_FLAG_OVERRUN != 0;
            if overrun {
                self.overruns += 1;
            }
            if truth.flags & TRUTH_FLAG_MISS != 0 {
                self.deadline_misses += 1;
                self.classify_miss(tick.k, jitter);
            } else if let Some(p) = self.previous {
                // truth_k carries the receive stamp of command_{k-1}
                if truth.applied_command_seq == p.seq
                    && p.seq + 1 == tick.k
                    && truth.command_received_ns > 0
                {
                    if p.sensor_stamp > 0 {
                        self.latency
                            .sense_to_actuate
                            .record(truth.command_received_ns.saturating_sub(p.sensor_stamp));
                    }
                    if p.command_stamp > 0 {
                        self.latency
                            .hop_command
                            .record(truth.command_received_ns.saturating_sub(p.command_stamp));
                    }
                }
            }
        }
        if let (Some(sensor), Some(command)) = (&tick.sensor, &tick.command) {
            self.latency
                .hop_sensor
                .record(command.sensor_received_ns.saturating_sub(sensor.stamp_ns));
            self.latency
                .controller_compute
                .record(command.stamp_ns.saturating_sub(command.sensor_received_ns));
            if command.reference_received_ns > 0 {
                self.latency.hop_reference.record(
                    command
                        .reference_received_ns
                        .saturating_sub(command.reference_stamp_ns),
                );
            }
        }
        if let Some(command) = &tick.command {
            self.resolve_unanswered(Some(command));
        }
        let timing = MissTiming {
            plant_late_ns: tick
                .truth
                .filter(|t| t.tick_deadline_ns > 0)
                .map(|_| jitter),
            sensor_hop_ns: tick.sensor.zip(tick.command).map(|(sensor, command)| {
                command.sensor_received_ns.saturating_sub(sensor.stamp_ns)
            }),
            compute_ns: tick
                .command
                .map(|c| c.stamp_ns.saturating_sub(c.sensor_received_ns)),
            command_sent_ns: tick.command.zip(tick.truth).and_then(|(c, t)| {
                (t.tick_deadline_ns > 0).then(|| c.stamp_ns.saturating_sub(t.tick_deadline_ns))
            }),
            next_plant_late_ns: None,
        };
        let controller_stalled = timing.sensor_hop_ns.unwrap_or(0) > HOST_STALL_THRESHOLD_NS
            || timing.compute_ns.unwrap_or(0) > HOST_STALL_THRESHOLD_NS;
        self.previous = Some(PreviousTick {
            seq: tick.k,
            sensor_stamp: tick.truth.map_or(0, |t| t.sensor_stamp_ns),
            command_stamp: tick.command.map_or(0, |c| c.stamp_ns),
            jitter,
            controller_stalled,
            overrun,
            command_missing: tick.command.is_none(),
            timing,
        });
    }

    /// The misses waiting in `unanswered`, once a command came: the controller's stall when
    /// that command says it skipped samples (or sent the previous command late), else they
    /// stand as classified (commands that never came, or late). `None` at the end of the
    /// run: they stand.
    fn resolve_unanswered(&mut self, command: Option<&CommandSample>) {
        let flags = command.map_or(0, |c| c.flags);
        for i in 0..self.unanswered.len() {
            let miss = self.unanswered[i];
            let cause = match miss.cause {
                MissCause::CommandSkipped if flags & COMMAND_FLAG_SKIPPED_LATE != 0 => {
                    MissCause::ControllerSkipped
                }
                MissCause::CommandLate if flags & COMMAND_FLAG_PREVIOUS_SENT_LATE != 0 => {
                    MissCause::ControllerLate
                }
                provisional => provisional,
            };
            self.count(MissRecord { cause, ..miss });
        }
        self.unanswered.clear();
    }

    /// A miss flagged on tick k (command_{k-1} late): where the time went. The first three
    /// causes are host stalls (either side half a tick late, or the aftermath of an overrun).
    fn classify_miss(&mut self, k: u64, jitter: u64) {
        let p = self.previous.filter(|p| p.seq + 1 == k);
        let miss = |cause| MissRecord {
            tick: k.saturating_sub(1),
            cause,
            timing: MissTiming {
                next_plant_late_ns: Some(jitter),
                ..p.map(|p| p.timing).unwrap_or_default()
            },
        };
        if self.unanswered.len() >= MAX_UNANSWERED {
            self.resolve_unanswered(None);
        }
        let cause = if jitter.max(p.map_or(0, |p| p.jitter)) > HOST_STALL_THRESHOLD_NS {
            MissCause::PlantLate
        } else if p.is_some_and(|p| p.controller_stalled) {
            MissCause::ControllerLate
        } else if p.is_some_and(|p| p.overrun) {
            MissCause::AfterOverrun
        } else if p.is_some_and(|p| p.command_missing) {
            // a stall or not: the controller's next command tells (`resolve_unanswered`)
            self.unanswered.push(miss(MissCause::CommandSkipped));
            return;
        } else {
            // the pipeline's own, unless the controller's next command says it was stalled
            // between stamping and sending this one
            self.unanswered.push(miss(MissCause::CommandLate));
            return;
        };
        self.count(miss(cause));
    }

    /// The last tick's miss, which no tick's truth carries: the closing truth's flag (a run
    /// that ended), or the assembler's unflagged miss (a run that stopped), so that
    /// `deadline_misses` counts what the plant counted.
    fn close(&mut self, closing: Option<&TruthSample>, unflagged_miss: Option<u64>) {
        let (k, jitter) = match (closing, unflagged_miss) {
            (Some(t), _) if t.flags & TRUTH_FLAG_MISS != 0 => (
                t.seq,
                if t.tick_deadline_ns > 0 {
                    t.tick_start_ns.saturating_sub(t.tick_deadline_ns)
                } else {
                    0
                },
            ),
            (None, Some(k)) => (k + 1, 0),
            _ => return,
        };
        self.deadline_misses += 1;
        self.classify_miss(k, jitter);
    }

    fn count(&mut self, miss: MissRecord) {
        self.causes.count(miss.cause);
        if miss.cause.is_host_stall() {
            self.host_stall_ticks += 1;
        }
        self.misses.push(miss);
    }
}

pub fn run(args: &LoggerArgs) -> Result<(), String> {
    let setup = args.role.setup(bus::rt::FIFO_PRIORITY - 20)?;
    let s = &setup.scenario;
    let bus = Bus::open_with(setup.names.clone(), roles::LOGGER, setup.transport)
        .map_err(|e| e.to_string())?;
    let buffer = setup.transport.logger_buffer();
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
    if args.role.command_faults_on_receipt {
        // the stream the plant flies: the same faults, plan and seed (counted by the plant)
        command_sub = command_sub.with_faults_on_receipt(&s.faults, s.seed);
    }
    let status_pub = bus.publisher::<StatusSample>().map_err(|e| e.to_string())?;
    let io = |e: std::io::Error| format!("{}: {e}", args.out.display());
    let csv_path = args.out.join("timeseries.csv");
    let restored = if args.role.restarted {
        Some(load_state(&args.out)?)
    } else {
        None
    };
    let ts = match &restored {
        _ if !args.record.has_timeseries() => None,
        None => {
            let file = File::create(&csv_path).map_err(io)?;
            let writer = TimeseriesWriter::new(BufWriter::with_capacity(1 << 20, file), s)
                .map_err(|e| format!("timeseries.csv: {e}"))?;
            Some(writer)
        }
        Some(state) => {
            // what the dead logger wrote after its last snapshot is cut: those ticks are
            // part of the gap
            let file = std::fs::OpenOptions::new()
                .append(true)
                .open(&csv_path)
                .map_err(io)?;
            file.set_len(state.timeseries_len).map_err(io)?;
            Some(TimeseriesWriter::resume(
                BufWriter::with_capacity(1 << 20, file),
                s,
            ))
        }
    };
    let misses_path = args.out.join(crate::misses::FILE);
    let mut miss_log = match &restored {
        None => {
            let file = File::create(&misses_path).map_err(io)?;
            MissLog::new(BufWriter::new(file))
                .map_err(|e| format!("{}: {e}", crate::misses::FILE))?
        }
        Some(state) => {
            let file = std::fs::OpenOptions::new()
                .append(true)
                .open(&misses_path)
                .map_err(io)?;
            file.set_len(state.misses_len).map_err(io)?;
            MissLog::resume(BufWriter::new(file))
        }
    };
    let mut recorder = TickRecorder::new(s, ts);
    recorder.recording = args.record;
    let mut figures = LoopFigures {
        latency: LatencyFigures::default(),
        deadline_misses: 0,
        host_stall_ticks: 0,
        overruns: 0,
        causes: MissCauses::default(),
        previous: None,
        unanswered: Vec::with_capacity(MAX_UNANSWERED),
        misses: Vec::with_capacity(1024),
    };
    let end = s.ticks();
    let mut assembler = Assembler::new(0, end);
    let (mut gap_ticks, mut restarts, mut ticks_recorded) = (0u64, 0u64, 0u64);
    let mut awaiting_first_truth = None;
    if let Some(state) = restored {
        recorder.metrics = state.metrics.into_owned();
        recorder.counters = state.counters;
        recorder.faults = state.faults.into_owned();
        figures.latency = state.latency.into_owned();
        figures.deadline_misses = state.deadline_misses;
        figures.host_stall_ticks = state.host_stall_ticks;
        figures.overruns = state.overruns;
        figures.causes = state.causes;
        assembler = Assembler::new(state.next_tick, end);
        assembler.lost = state.lost;
        assembler.accounting = state.accounting;
        assembler.late_or_duplicate = state.late_or_duplicate;
        ticks_recorded = state.ticks_recorded;
        gap_ticks = state.gap_ticks;
        restarts = state.restarts + 1;
        awaiting_first_truth = Some(state.next_tick);
        println!("event resumed the run at tick {}", state.next_tick);
    }
    // a state to continue from before the first tick: a logger killed before its first
    // regular snapshot is restarted from the run's start, not refused for want of one
    let lengths = flush_logs(&args.out, &mut recorder, &mut miss_log)?;
    let state = state_now(
        &recorder,
        &figures,
        &assembler,
        gap_ticks,
        restarts,
        ticks_recorded,
        lengths,
    );
    write_state(&args.out, &state)?;
    let mut last_snapshot = ticks_recorded;
    let steal_start = bus::rt::steal_ticks();
    let clock = args.role.ready_then_t0()?;
    let (cpu0, wall0) = (bus::rt::cpu_time_s(), monotonic_ns());
    let realtime = setup.clock == ClockMode::Realtime;

    let mut status = StatusSample::default();
    let mut last_status = 0u64;
    let mut stopping = false;
    let mut closed_at: Option<u64> = None;
    loop {
        let mut got = 0usize;
        while let Ok(Some(v)) = sensor_sub.try_recv() {
            assembler.push_sensor(v);
            got += 1;
        }
        while let Ok(Some(v)) = reference_sub.try_recv() {
            assembler.push_reference(v);
            got += 1;
        }
        while let Ok(Some(v)) = command_sub.try_recv() {
            assembler.push_command(v);
            got += 1;
        }
        // before truth, which may close the run; its hop is measured here, at receipt
        while let Ok(Some(v)) = state_sub.try_recv() {
            figures
                .latency
                .hop_state
                .record(monotonic_ns().saturating_sub(v.stamp_ns));
            assembler.push_state(v);
            got += 1;
        }
        while let Ok(Some(v)) = truth_sub.try_recv() {
            if let Some(from) = awaiting_first_truth.take() {
                // the ticks this logger was down for
                gap_ticks += v.seq.saturating_sub(from);
                assembler.gap_until = v.seq;
            }
            assembler.push_truth(v);
            got += 1;
        }
        let mut position_error = status.position_error;
        // once the plant's closing truth has come, a short grace for the queues, then
        // what is still missing is lost
        if assembler.closed && closed_at.is_none() {
            closed_at = Some(monotonic_ns());
        }
        let give_up_rest = stopping || closed_at.is_some_and(|t| monotonic_ns() - t > 20_000_000);
        while let Some(tick) = assembler.pop(give_up_rest) {
            figures.record(&tick);
            for miss in figures.misses.drain(..) {
                miss_log
                    .record(&miss)
                    .map_err(|e| format!("{}: {e}", crate::misses::FILE))?;
            }
            if let Some((sensor, truth, reference, command)) = tick.complete() {
                recorder
                    .record(tick.k, sensor, truth, reference, command)
                    .map_err(|e| format!("timeseries.csv: {e}"))?;
                ticks_recorded += 1;
                position_error = (0..3)
                    .map(|i| command.error[i] * command.error[i])
                    .sum::<f64>()
                    .sqrt();
            } else if let (Some(truth), Some(reference), None) =
                (&tick.truth, &tick.reference, &tick.command)
            {
                // no command for this tick: the faults' figures still see the vehicle
                recorder
                    .faults
                    .record_without_command(tick.k, truth, reference);
            }
        }
        if ticks_recorded >= last_snapshot + SNAPSHOT_TICKS {
            let lengths = flush_logs(&args.out, &mut recorder, &mut miss_log)?;
            let state = state_now(
                &recorder,
                &figures,
                &assembler,
                gap_ticks,
                restarts,
                ticks_recorded,
                lengths,
            );
            write_state(&args.out, &state)?;
            last_snapshot = ticks_recorded;
        }
        let now = monotonic_ns();
        let done = assembler.next_tick() >= end;
        // an eighth of the buffer: a lockstep plant throttled to half of it hears in time
        if done
            || now - last_status > 100_000_000
            || ticks_recorded >= status.ticks_recorded + (buffer / 8) as u64
        {
            status.seq += 1;
            status.stamp_ns = now;
            status.ticks_recorded = assembler.next_tick();
            status.sense_to_actuate_p99_ns = figures.latency.sense_to_actuate.quantile(0.99);
            status.deadline_misses = figures.deadline_misses;
            status.lost_samples = assembler.lost.total();
            status.position_error = position_error;
            let _ = status_pub.send(&status);
            last_status = now;
        }
        if done || stopping {
            break;
        }
        if stop_requested() {
            stopping = true; // one more drain, then give up the rest as lost
            continue;
        }
        if got == 0 {
            pause_off_critical_path(
                realtime.then_some(&clock),
                std::time::Duration::from_micros(100),
            );
        }
    }

    if let Some(ts) = recorder.timeseries.take() {
        ts.finish().map_err(io)?;
    }
    let latency_dir = args.out.join("latency");
    std::fs::create_dir_all(&latency_dir).map_err(io)?;
    for (name, figure) in figures.latency.named() {
        std::fs::write(
            latency_dir.join(format!("{name}.hgrm")),
            figure.percentile_distribution(),
        )
        .map_err(io)?;
    }
    figures.close(assembler.closing.as_ref(), assembler.unflagged_miss);
    // misses still waiting for a command: none came
    figures.resolve_unanswered(None);
    for miss in figures.misses.drain(..) {
        miss_log
            .record(&miss)
            .map_err(|e| format!("{}: {e}", crate::misses::FILE))?;
    }
    std::io::Write::flush(&mut miss_log.finish().map_err(io)?).map_err(io)?;
    let user_hz = 100.0; // USER_HZ of /proc/stat
    let measurements = Measurements {
        ticks_seen: assembler.next_tick(),
        ticks_recorded,
        metrics: recorder.metrics.summary(),
        counters: recorder.counters,
        latency: figures.latency.summary(),
        deadline_misses: figures.deadline_misses,
        host_stall_ticks: figures.host_stall_ticks,
        miss_causes: figures.causes,
        overruns: figures.overruns,
        lost_samples: assembler.lost,
        late_or_duplicate_samples: assembler.late_or_duplicate,
        host_stall_threshold_ns: HOST_STALL_THRESHOLD_NS,
        steal_s: steal_start
            .zip(bus::rt::steal_ticks())
            .map(|(a, b)| (b.saturating_sub(a)) as f64 / user_hz),
        faults: recorder.faults.outcomes(),
        logger_restarts: restarts,
        logger_gap_ticks: gap_ticks,
        tick_accounting: assembler.accounting,
    };
    let json = serde_json::to_string_pretty(&measurements).map_err(|e| e.to_string())?;
    std::fs::write(args.out.join("measurements.json"), json + "\n").map_err(io)?;
    // the run's measurements are out: a snapshot has nothing left to continue
    let _ = std::fs::remove_file(args.out.join(STATE_FILE));
    let mut stats = setup.stats("logger", cpu0, wall0);
    stats
        .counters
        .insert("ticks_recorded".into(), ticks_recorded);
    stats.add_transport(status_pub.transport_counters(), status_pub.refused_peers());
    stats.add_transport(sensor_sub.transport_counters(), sensor_sub.refused_peers());
    stats.add_transport(truth_sub.transport_counters(), truth_sub.refused_peers());
    stats.add_transport(
        reference_sub.transport_counters(),
        reference_sub.refused_peers(),
    );
    stats.add_transport(
        command_sub.transport_counters(),
        command_sub.refused_peers(),
    );
    stats.add_transport(state_sub.transport_counters(), state_sub.refused_peers());
    print_stats(&stats);
    Ok(())
}

/// The state of a logger that has seen the ticks before `assembler.next_tick()`, borrowing
/// its large parts; `lengths` are the flushed files' ([`flush_logs`]).
fn state_now<'a>(
    recorder: &'a TickRecorder<BufWriter<File>>,
    figures: &'a LoopFigures,
    assembler: &Assembler,
    gap_ticks: u64,
    restarts: u64,
    ticks_recorded: u64,
    (timeseries_len, misses_len): (u64, u64),
) -> LoggerState<'a> {
    LoggerState {
        next_tick: assembler.next_tick(),
        ticks_recorded,
        metrics: Cow::Borrowed(&recorder.metrics),
        counters: recorder.counters,
        faults: Cow::Borrowed(&recorder.faults),
        latency: Cow::Borrowed(&figures.latency),
        deadline_misses: figures.deadline_misses,
        host_stall_ticks: figures.host_stall_ticks,
        overruns: figures.overruns,
        // a restarted logger cannot learn what the unanswered ones were: as they stand
        causes: figures
            .unanswered
            .iter()
            .fold(figures.causes, |mut causes, miss| {
                causes.count(miss.cause);
                causes
            }),
        lost: assembler.lost,
        accounting: assembler.accounting,
        late_or_duplicate: assembler.late_or_duplicate,
        gap_ticks,
        restarts,
        timeseries_len,
        misses_len,
    }
}

/// Flushes the time series and the miss log; returns their lengths [bytes], which a
/// snapshot records.
fn flush_logs(
    dir: &std::path::Path,
    recorder: &mut TickRecorder<BufWriter<File>>,
    miss_log: &mut MissLog<BufWriter<File>>,
) -> Result<(u64, u64), String> {
    let io = |e: std::io::Error| format!("{}: {e}", dir.display());
    let timeseries_len = match recorder.timeseries.as_mut() {
        Some(ts) => {
            ts.flush().map_err(io)?;
            ts.get_ref().get_ref().metadata().map_err(io)?.len()
        }
        None => 0,
    };
    miss_log.flush().map_err(io)?;
    let misses_len = miss_log.get_ref().get_ref().metadata().map_err(io)?.len();
    Ok((timeseries_len, misses_len))
}

/// Writes `state` atomically (a temporary file and a rename).
fn write_state(dir: &std::path::Path, state: &LoggerState<'_>) -> Result<(), String> {
    let io = |e: std::io::Error| format!("{}: {e}", dir.display());
    let bytes = postcard::to_stdvec(state).map_err(|e| format!("{STATE_FILE}: {e}"))?;
    let tmp = dir.join(format!("{STATE_FILE}.tmp"));
    std::fs::write(&tmp, bytes).map_err(io)?;
    std::fs::rename(&tmp, dir.join(STATE_FILE)).map_err(io)
}

/// The last snapshot a logger of this run wrote.
fn load_state(dir: &std::path::Path) -> Result<LoggerState<'static>, String> {
    let path = dir.join(STATE_FILE);
    let bytes = std::fs::read(&path)
        .map_err(|e| format!("{}: cannot continue the run: {e}", path.display()))?;
    postcard::from_bytes(&bytes).map_err(|e| format!("{}: not a logger state: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn figures() -> LoopFigures {
        LoopFigures {
            latency: LatencyFigures::default(),
            deadline_misses: 0,
            host_stall_ticks: 0,
            overruns: 0,
            causes: MissCauses::default(),
            previous: None,
            unanswered: Vec::new(),
            misses: Vec::new(),
        }
    }

    /// The figures after recording `ticks` in order.
    fn fed(ticks: &[AssembledTick]) -> LoopFigures {
        let mut f = figures();
        for tick in ticks {
            f.record(tick);
        }
        f
    }

    /// Tick k as the logger assembles it: on time (1 µs jitter); `miss` flags command_{k-1}
    /// late; `command` is the flags of command_k, or no command.
    fn tick(k: u64, miss: bool, command: Option<u64>) -> AssembledTick {
        let t0 = 1_000_000_000 + k * 1_000_000;
        let truth = TruthSample {
            seq: k,
            tick_deadline_ns: t0,
            tick_start_ns: t0 + 1_000,
            sensor_stamp_ns: t0 + 2_000,
            flags: if miss { TRUTH_FLAG_MISS } else { 0 },
            ..TruthSample::default()
        };
        let sensor = SensorSample {
            seq: k,
            stamp_ns: t0 + 2_000,
            ..SensorSample::default()
        };
        AssembledTick {
            k,
            sensor: Some(sensor),
            truth: Some(truth),
            reference: None,
            command: command.map(|flags| CommandSample {
                seq: k,
                flags,
                sensor_received_ns: t0 + 3_000,
                stamp_ns: t0 + 4_000,
                ..CommandSample::default()
            }),
            state: None,
        }
    }

    /// Tick k with the plant starting `late` after its deadline and the controller
    /// receiving sensor_k `hop` after it was sent.
    fn late_tick(k: u64, miss: bool, late: u64, hop: u64) -> AssembledTick {
        let mut t = tick(k, miss, Some(0));
        let deadline = t.truth.unwrap().tick_deadline_ns;
        let sent = deadline + late;
        t.truth = t.truth.map(|truth| TruthSample {
            tick_start_ns: sent,
            sensor_stamp_ns: sent,
            ..truth
        });
        t.sensor = t.sensor.map(|sensor| SensorSample {
            stamp_ns: sent,
            ..sensor
        });
        t.command = t.command.map(|c| CommandSample {
            sensor_received_ns: sent + hop,
            stamp_ns: sent + hop + 2_000,
            ..c
        });
        t
    }

    #[test]
    fn a_plant_starting_half_a_tick_late_is_a_host_stall_and_every_miss_is_logged_with_its_timing()
    {
        let f = fed(&[
            late_tick(0, false, 1_000, 3_000),
            // tick 1: the plant woke 955 µs late; its command came after the give-up
            late_tick(1, false, 955_000, 58_000),
            late_tick(2, true, 1_000, 3_000),
            // tick 3: 490 µs late, and 489 µs to the controller: the command went out after
            // the give-up with nobody half a tick late, a miss of the pipeline's own
            late_tick(3, false, 490_000, 489_000),
            late_tick(4, true, 1_000, 3_000),
        ]);
        assert_eq!((f.deadline_misses, f.host_stall_ticks), (2, 1));
        assert_eq!((f.causes.plant_late, f.causes.command_late), (1, 1));
        let ticks: Vec<_> = f.misses.iter().map(|m| (m.tick, m.cause)).collect();
        assert_eq!(
            ticks,
            [(1, MissCause::PlantLate), (3, MissCause::CommandLate)]
        );
        let t = f.misses[0].timing;
        assert_eq!(t.plant_late_ns, Some(955_000));
        assert_eq!(t.sensor_hop_ns, Some(58_000));
        assert_eq!(t.compute_ns, Some(2_000));
        assert_eq!(t.command_sent_ns, Some(955_000 + 58_000 + 2_000));
        assert_eq!(t.next_plant_late_ns, Some(1_000));
    }

    /// The last tick's miss is counted from the closing truth, or, in a run that stopped,
    /// from the assembler's word, once; a closing truth without the flag adds nothing.
    #[test]
    fn the_last_ticks_miss_is_counted_once() {
        let closing = |miss| tick(3, miss, None).truth.unwrap();
        let ticks = [
            tick(0, false, Some(0)),
            tick(1, false, Some(0)),
            tick(2, false, None),
        ];
        for (closing, unflagged, misses) in [
            (Some(closing(true)), None, 1),
            (Some(closing(false)), None, 0),
            (None, Some(2), 1),
            (None, None, 0),
        ] {
            let mut f = fed(&ticks);
            f.close(closing.as_ref(), unflagged);
            f.resolve_unanswered(None);
            assert_eq!(f.deadline_misses, misses);
            let logged: Vec<_> = f.misses.iter().map(|m| (m.tick, m.cause)).collect();
            let want = if misses == 1 {
                vec![(2, MissCause::CommandSkipped)]
            } else {
                vec![]
            };
            assert_eq!(logged, want);
        }
    }

    #[test]
    fn a_command_the_controller_says_it_sent_late_is_its_stall() {
        let f = fed(&[
            tick(0, false, Some(0)),
            // command 1 stamped on time, yet it missed: no one was seen half a tick late
            tick(1, false, Some(0)),
            tick(2, true, Some(COMMAND_FLAG_PREVIOUS_SENT_LATE)),
        ]);
        assert_eq!((f.deadline_misses, f.host_stall_ticks), (1, 1));
        assert_eq!((f.causes.controller_late, f.causes.command_late), (1, 0));
        assert_eq!(f.misses[0].tick, 1);
        // without the flag it stays the pipeline's own
        let f = fed(&[
            tick(0, false, Some(0)),
            tick(1, false, Some(0)),
            tick(2, true, Some(0)),
        ]);
        assert_eq!((f.causes.controller_late, f.causes.command_late), (0, 1));
        assert_eq!(f.host_stall_ticks, 0);
    }

    #[test]
    fn a_skip_the_controller_owns_up_to_is_a_host_stall_and_a_lost_command_is_not() {
        // the controller came late to sample 1 and answered 2: tick 2 flags the miss
        let f = fed(&[
            tick(0, false, Some(0)),
            tick(1, false, None),
            tick(2, true, Some(COMMAND_FLAG_SKIPPED_LATE)),
            tick(3, false, Some(0)),
        ]);
        assert_eq!((f.deadline_misses, f.host_stall_ticks), (1, 1));
        assert_eq!(
            (f.causes.controller_skipped, f.causes.command_skipped),
            (1, 0)
        );

        // command 1 was lost on the way (a dropped sample): command 2 says nothing of a skip
        let f = fed(&[
            tick(0, false, Some(0)),
            tick(1, false, None),
            tick(2, true, Some(0)),
        ]);
        assert_eq!((f.deadline_misses, f.host_stall_ticks), (1, 0));
        assert_eq!(
            (f.causes.controller_skipped, f.causes.command_skipped),
            (0, 1)
        );

        // two skipped in a row, then an answer that owns up to both
        let f = fed(&[
            tick(0, false, Some(0)),
            tick(1, false, None),
            tick(2, true, None),
            tick(3, true, Some(COMMAND_FLAG_SKIPPED_LATE)),
        ]);
        assert_eq!((f.causes.controller_skipped, f.host_stall_ticks), (2, 2));
        let logged: Vec<_> = f.misses.iter().map(|m| (m.tick, m.cause)).collect();
        assert_eq!(
            logged,
            [
                (1, MissCause::ControllerSkipped),
                (2, MissCause::ControllerSkipped)
            ]
        );

        // the run ends before any answer: never came
        let mut f = fed(&[
            tick(0, false, Some(0)),
            tick(1, false, None),
            tick(2, true, None),
        ]);
        f.resolve_unanswered(None);
        assert_eq!((f.causes.command_skipped, f.host_stall_ticks), (1, 0));
    }

    /// A controller gone for good: one miss a tick, none answered. The waiting list stays
    /// within its bound, and every miss is still counted once.
    #[test]
    fn misses_without_an_answer_stay_bounded_and_every_one_is_counted() {
        let mut f = figures();
        f.record(&tick(0, false, Some(0)));
        let silent = 10 * MAX_UNANSWERED as u64;
        for k in 1..=silent {
            f.record(&tick(k, k > 1, None));
            assert!(
                f.unanswered.len() <= MAX_UNANSWERED,
                "tick {k}: {}",
                f.unanswered.len()
            );
        }
        f.resolve_unanswered(None);
        assert_eq!(f.deadline_misses, silent - 1);
        assert_eq!(f.causes.command_skipped, silent - 1);
        assert_eq!(f.misses.len() as u64, silent - 1);
        assert!(f.unanswered.is_empty());
    }
}
