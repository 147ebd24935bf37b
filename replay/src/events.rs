//! The timing events of a tick, read from the samples the logger received
//! ([`crate::timing`]'s table): the logger writes them into `timing.csv` as it hands ticks
//! out.

use crate::timing::TickEvents;
use bus::topics::{TRUTH_FLAG_MISS, TRUTH_FLAG_OVERRUN};
use bus::{CommandSample, TruthSample};

/// What tick k did to the plant and the controller, from its truth and command samples: an
/// overrun (truth_k says so), a sensor sample the controller never answered, a reference it
/// held; unknown where the truth is missing or the logger was down (`in_logger_gap`).
/// Whether the plant flew tick k on the held command is truth_{k+1}'s to say
/// ([`held_before`]).
#[inline]
pub fn events_of(
    k: u64,
    truth: Option<&TruthSample>,
    command: Option<&CommandSample>,
    in_logger_gap: bool,
) -> TickEvents {
    let Some(truth) = truth.filter(|_| !in_logger_gap) else {
        return TickEvents::UNKNOWN;
    };
    if truth.flags & TRUTH_FLAG_OVERRUN != 0 {
        // no sensor sample went out: the controller had nothing to answer
        return TickEvents::OVERRUN;
    }
    match command {
        None => TickEvents::SKIPPED,
        Some(c) if c.reference_seq != k => TickEvents::REFERENCE_HELD,
        Some(_) => TickEvents::NONE,
    }
}

/// The tick before `truth`'s was flown on the held command: its command had not come when
/// this tick started (a deadline miss, `TRUTH_FLAG_MISS`). Of the closing truth too.
#[inline]
pub fn held_before(truth: &TruthSample) -> Option<u64> {
    (truth.flags & TRUTH_FLAG_MISS != 0 && truth.seq > 0).then(|| truth.seq - 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn truth(seq: u64, flags: u64) -> TruthSample {
        TruthSample {
            seq,
            flags,
            ..TruthSample::default()
        }
    }

    fn command(reference_seq: u64) -> CommandSample {
        CommandSample {
            seq: 5,
            reference_seq,
            ..CommandSample::default()
        }
    }

    #[test]
    fn each_tick_says_what_its_samples_show() {
        let plain = truth(5, 0);
        let events =
            |t: Option<&TruthSample>, c: Option<&CommandSample>, gap| events_of(5, t, c, gap);
        assert_eq!(
            events(Some(&plain), Some(&command(5)), false),
            TickEvents::NONE
        );
        let overrun = truth(5, TRUTH_FLAG_OVERRUN);
        assert_eq!(events(Some(&overrun), None, false), TickEvents::OVERRUN);
        assert_eq!(events(Some(&plain), None, false), TickEvents::SKIPPED);
        assert_eq!(
            events(Some(&plain), Some(&command(4)), false),
            TickEvents::REFERENCE_HELD
        );
        assert_eq!(
            events(Some(&plain), Some(&command(5)), true),
            TickEvents::UNKNOWN
        );
        assert_eq!(events(None, Some(&command(5)), false), TickEvents::UNKNOWN);
        assert_eq!(held_before(&truth(6, TRUTH_FLAG_MISS)), Some(5));
        assert_eq!(
            held_before(&truth(6, TRUTH_FLAG_MISS | TRUTH_FLAG_OVERRUN)),
            Some(5)
        );
        assert_eq!(held_before(&truth(6, 0)), None);
    }
}
