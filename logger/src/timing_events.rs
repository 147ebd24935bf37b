//! `timing.csv`: the logger writes each tick's timing events as it hands the tick out, so
//! that the run can be replayed in lockstep with the same timing ([`replay::timing`],
//! docs/replay.md).

use crate::assembler::{AssembledTick, Assembler};
use bus::topics::{TRUTH_FLAG_MISS, TRUTH_FLAG_OVERRUN};
use bus::TruthSample;
use replay::timing::{TickEvents, TimingLog};
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

pub type TimingFile = TimingLog<BufWriter<File>>;

/// What tick k did to the plant and the controller, from its samples: an overrun (truth_k
/// says so), a sensor sample the controller never answered, a reference it held; unknown
/// where the truth is missing or the logger was down (`in_logger_gap`). Whether the plant
/// flew tick k on the held command is truth_{k+1}'s to say ([`held_before`]).
#[inline]
pub fn events_of(tick: &AssembledTick, in_logger_gap: bool) -> TickEvents {
    let Some(truth) = tick.truth.as_ref().filter(|_| !in_logger_gap) else {
        return TickEvents::UNKNOWN;
    };
    if truth.flags & TRUTH_FLAG_OVERRUN != 0 {
        // no sensor sample went out: the controller had nothing to answer
        return TickEvents::OVERRUN;
    }
    match &tick.command {
        None => TickEvents::SKIPPED,
        Some(c) if c.reference_seq != tick.k => TickEvents::REFERENCE_HELD,
        Some(_) => TickEvents::NONE,
    }
}

/// The tick before `truth`'s was flown on the held command: its command had not come when
/// this tick started (a deadline miss, `TRUTH_FLAG_MISS`). Of the closing truth too.
#[inline]
pub fn held_before(truth: &TruthSample) -> Option<u64> {
    (truth.flags & TRUTH_FLAG_MISS != 0 && truth.seq > 0).then(|| truth.seq - 1)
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

#[cfg(test)]
mod tests {
    use super::*;
    use bus::{CommandSample, TruthSample};

    fn tick(k: u64, flags: u64, command: Option<u64>, held: bool) -> AssembledTick {
        AssembledTick {
            k,
            truth: Some(TruthSample {
                seq: k,
                flags,
                ..TruthSample::default()
            }),
            command: command.map(|r| CommandSample {
                seq: k,
                reference_seq: r,
                ..CommandSample::default()
            }),
            plant_held: held,
            ..AssembledTick::default()
        }
    }

    #[test]
    fn each_tick_says_what_its_samples_show() {
        assert_eq!(
            events_of(&tick(5, 0, Some(5), false), false),
            TickEvents::NONE
        );
        assert_eq!(
            events_of(&tick(5, TRUTH_FLAG_OVERRUN, None, true), false),
            TickEvents::OVERRUN
        );
        assert_eq!(
            events_of(&tick(5, 0, None, true), false),
            TickEvents::SKIPPED
        );
        let truth = |seq, flags| TruthSample {
            seq,
            flags,
            ..TruthSample::default()
        };
        assert_eq!(held_before(&truth(6, TRUTH_FLAG_MISS)), Some(5));
        assert_eq!(
            held_before(&truth(6, TRUTH_FLAG_MISS | TRUTH_FLAG_OVERRUN)),
            Some(5)
        );
        assert_eq!(held_before(&truth(6, 0)), None);
        assert_eq!(
            events_of(&tick(5, 0, Some(4), false), false),
            TickEvents::REFERENCE_HELD
        );
        assert_eq!(
            events_of(&tick(5, 0, Some(5), false), true),
            TickEvents::UNKNOWN
        );
        let lost_truth = AssembledTick {
            k: 5,
            ..AssembledTick::default()
        };
        assert_eq!(events_of(&lost_truth, false), TickEvents::UNKNOWN);
    }
}
