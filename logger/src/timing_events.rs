//! `timing.csv`: the logger writes each tick's timing events ([`replay::events`]) as it
//! hands the tick out, so that the run can be replayed in lockstep with the same timing
//! (docs/replay.md).

use crate::assembler::{AssembledTick, Assembler};
use replay::events::{events_of, held_before};
use replay::timing::{TickEvents, TimingLog};
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

pub type TimingFile = TimingLog<BufWriter<File>>;

/// Tick k's events, and the miss of tick k−1 its truth flags; `gap_until`: the ticks before
/// it that are incomplete went by while the logger was down.
#[inline]
pub fn record(
    timing: &mut TimingFile,
    tick: &AssembledTick,
    gap_until: u64,
) -> std::io::Result<()> {
    let in_gap = tick.k < gap_until && tick.complete().is_none();
    let truth = tick.truth.as_ref();
    timing.record(
        tick.k,
        events_of(tick.k, truth, tick.command.as_ref(), in_gap),
    )?;
    if let Some(k) = truth.and_then(held_before) {
        timing.record(k, TickEvents::HELD)?;
    }
    Ok(())
}

/// Closes `timing.csv`: the miss of the last tick, which the closing truth (or, for a run
/// that stopped before it, the assembler) says, then the `end` row.
pub fn finish(mut timing: TimingFile, assembler: &Assembler) -> std::io::Result<()> {
    let last_held = assembler
        .closing
        .as_ref()
        .and_then(held_before)
        .or(assembler.unflagged_miss);
    if let Some(k) = last_held {
        timing.record(k, TickEvents::HELD)?;
    }
    timing.finish(assembler.next_tick())?;
    Ok(())
}

/// `timing.csv` in `dir`: new, or continued by a restarted logger (whose gap makes the run
/// one that cannot be replayed: its ticks are `unknown`).
pub fn open(dir: &Path, restarted: bool) -> Result<TimingFile, String> {
    let path = dir.join(replay::recording::TIMING_FILE);
    let err = |e: std::io::Error| format!("{}: {e}", path.display());
    if restarted {
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .map_err(err)?;
        Ok(TimingLog::resume(BufWriter::new(file)))
    } else {
        let file = File::create(&path).map_err(err)?;
        TimingLog::new(BufWriter::new(file)).map_err(err)
    }
}
