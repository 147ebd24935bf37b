//! The logger's snapshots: its state written to [`STATE_FILE`] before t0 and every
//! [`SNAPSHOT_TICKS`](super::SNAPSHOT_TICKS) recorded ticks, and read back by a restarted
//! logger to continue the run.

use super::{io_error, LoggerLoop, MissFile, Recorder, RunCounts, STATE_FILE};
use crate::assembler::Assembler;
use crate::latency::LatencyFigures;
use crate::report::MissCauses;
use std::borrow::Cow;
use std::path::Path;

/// What a restarted logger needs to continue a run (postcard: exact f64s, NaN included).
/// The large parts are borrowed when a snapshot is written: a copy of the seven latency
/// histograms alone took 1.1–1.4 ms here, which, on the plant's core, made the plant late
/// once a snapshot (tick 1000, 2000, …).
#[derive(serde::Serialize, serde::Deserialize)]
pub(super) struct LoggerState<'a> {
    next_tick: u64,
    ticks_recorded: u64,
    metrics: Cow<'a, crate::Metrics>,
    counters: crate::report::Counters,
    faults: Cow<'a, crate::faults::FaultTracker>,
    crash: crate::crash::CrashWatch,
    latency: Cow<'a, LatencyFigures>,
    deadline_misses: u64,
    host_stall_ticks: u64,
    plant_stall_ticks: u64,
    plan_stall_ticks: u64,
    host_overrun_ticks: u64,
    longest_stall_ns: u64,
    commands: crate::commands::CommandCounts,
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

impl LoggerState<'_> {
    /// [bytes] of `timeseries.csv` and of `misses.csv` that the snapshot covers.
    pub(super) fn file_lengths(&self) -> (u64, u64) {
        (self.timeseries_len, self.misses_len)
    }
}

impl LoggerLoop<'_> {
    /// Flushes the logs and writes the logger's state, atomically.
    pub(super) fn snapshot(&mut self) -> Result<(), String> {
        let lengths = flush_logs(self.out, &mut self.recorder, &mut self.miss_log)?;
        let state = self.state_now(lengths);
        write_state(self.out, &state)?;
        self.last_snapshot = self.counts.ticks_recorded;
        Ok(())
    }

    /// Takes up a dead logger's figures and counts from its last snapshot, and says so.
    pub(super) fn restore(&mut self, state: LoggerState<'static>) {
        self.recorder.metrics = state.metrics.into_owned();
        self.recorder.counters = state.counters;
        self.recorder.faults = state.faults.into_owned();
        self.recorder.crash = state.crash;
        self.figures.latency = state.latency.into_owned();
        self.figures.deadline_misses = state.deadline_misses;
        self.figures.host_stall_ticks = state.host_stall_ticks;
        self.figures.plant_stall_ticks = state.plant_stall_ticks;
        self.figures.plan_stall_ticks = state.plan_stall_ticks;
        self.figures.host_overrun_ticks = state.host_overrun_ticks;
        self.figures.longest_stall_ns = state.longest_stall_ns;
        self.figures.commands = state.commands;
        self.figures.overruns = state.overruns;
        self.figures.causes = state.causes;
        self.assembler = Assembler::new(state.next_tick, self.end);
        self.assembler.lost = state.lost;
        self.assembler.accounting = state.accounting;
        self.assembler.late_or_duplicate = state.late_or_duplicate;
        self.counts = RunCounts {
            ticks_recorded: state.ticks_recorded,
            gap_ticks: state.gap_ticks,
            restarts: state.restarts + 1,
        };
        self.awaiting_first_truth = Some(state.next_tick);
        println!("event resumed the run at tick {}", state.next_tick);
    }

    /// The state of a logger that has seen the ticks before `assembler.next_tick()`,
    /// borrowing its large parts; `lengths` are the flushed files' ([`flush_logs`]).
    fn state_now(&self, (timeseries_len, misses_len): (u64, u64)) -> LoggerState<'_> {
        let (recorder, figures, assembler) = (&self.recorder, &self.figures, &self.assembler);
        LoggerState {
            next_tick: assembler.next_tick(),
            ticks_recorded: self.counts.ticks_recorded,
            metrics: Cow::Borrowed(&recorder.metrics),
            counters: recorder.counters,
            faults: Cow::Borrowed(&recorder.faults),
            crash: recorder.crash.clone(),
            latency: Cow::Borrowed(&figures.latency),
            deadline_misses: figures.deadline_misses,
            host_stall_ticks: figures.host_stall_ticks,
            plant_stall_ticks: figures.plant_stall_ticks,
            plan_stall_ticks: figures.plan_stall_ticks,
            host_overrun_ticks: figures.host_overrun_ticks,
            longest_stall_ns: figures.longest_stall_ns,
            commands: figures.commands,
            overruns: figures.overruns,
            // a restarted logger cannot learn what the unanswered ones were: as they stand
            causes: figures.causes_as_they_stand(),
            lost: assembler.lost,
            accounting: assembler.accounting,
            late_or_duplicate: assembler.late_or_duplicate,
            gap_ticks: self.counts.gap_ticks,
            restarts: self.counts.restarts,
            timeseries_len,
            misses_len,
        }
    }
}

/// Flushes the time series and the miss log; returns their lengths [bytes], which a
/// snapshot records.
fn flush_logs(
    dir: &Path,
    recorder: &mut Recorder,
    miss_log: &mut MissFile,
) -> Result<(u64, u64), String> {
    let io = io_error(dir);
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
fn write_state(dir: &Path, state: &LoggerState<'_>) -> Result<(), String> {
    let io = io_error(dir);
    let bytes = postcard::to_stdvec(state).map_err(|e| format!("{STATE_FILE}: {e}"))?;
    let tmp = dir.join(format!("{STATE_FILE}.tmp"));
    std::fs::write(&tmp, bytes).map_err(io)?;
    std::fs::rename(&tmp, dir.join(STATE_FILE)).map_err(io)
}

/// The last snapshot a logger of this run wrote.
pub(super) fn load_state(dir: &Path) -> Result<LoggerState<'static>, String> {
    let path = dir.join(STATE_FILE);
    let bytes = std::fs::read(&path)
        .map_err(|e| format!("{}: cannot continue the run: {e}", path.display()))?;
    postcard::from_bytes(&bytes).map_err(|e| format!("{}: not a logger state: {e}", path.display()))
}
