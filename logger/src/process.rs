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

use crate::assembler::Assembler;
use crate::latency::LatencyFigures;
use crate::loop_figures::LoopFigures;
use crate::misses::MissLog;
use crate::recorder::TickRecorder;
use crate::recording::Recording;
use crate::report::{Measurements, MissCauses};
use crate::timeseries::TimeseriesWriter;
use bus::clock::{monotonic_ns, ClockMode};
use bus::names::roles;
use bus::ports::Bus;
use bus::topics::StatusSample;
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
    let mut figures = LoopFigures::default();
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
        causes: figures.causes_as_they_stand(),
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
