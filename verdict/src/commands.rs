//! The device under test judged on every tick (docs/design.md, "The controller on trial"):
//! a run in which the controller did not fly the vehicle is not `completed`.
//!
//! A tick is **judged** when the plant integrated it on its own clock (not an overrun, which
//! is the plant's lateness) outside the fault plan's windows ([`crate::plan_windows`]). Its
//! command is **valid in time** unless the plant **rejected** it (not finite, out of range:
//! `TRUTH_FLAG_REJECTED`), it came **late** (after the plant gave up on it: a deadline
//! miss whose command came later) or it is **missing** (a miss for which no command ever
//! came). A run passes when at least [`MIN_VALID_PERCENT`] of its judged ticks had a valid
//! command in time; a controller that answered no tick fails whatever the share.

use serde::{Deserialize, Serialize};

/// [%] The smallest share of judged ticks with a valid command in time for a run to count
/// as flown by its controller. A fit host misses at most 1 % of its ticks
/// (`host::THRESHOLDS`), so a controller that keeps up passes with room; one that answers
/// late or with garbage on one tick in twenty does not fly the vehicle.
pub const MIN_VALID_PERCENT: f64 = 95.0;

/// What the logger counted of the commands, tick by tick (`measurements.json`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct CommandCounts {
    /// Ticks judged: integrated on the plant's clock, outside the plan's windows.
    pub judged_ticks: u64,
    /// Of those, commands the plant rejected.
    pub rejected: u64,
    /// Deadline misses whose command never came.
    pub missing: u64,
    /// Deadline misses whose command came after the plant gave up on it.
    pub late: u64,
}

/// `report.json`'s `commands`: the counts, the share and the verdict.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CommandReport {
    #[serde(flatten)]
    pub counts: CommandCounts,
    /// Judged ticks with a valid command in time.
    pub valid_ticks: u64,
    /// [%] of the judged ticks (100 when none was judged).
    pub valid_percent: f64,
    /// [%] the bound: [`MIN_VALID_PERCENT`].
    pub min_valid_percent: f64,
    /// Whether the controller flew the vehicle: the bound held and it answered a tick.
    pub flew: bool,
}

impl CommandCounts {
    /// The verdict with the bound `min_valid_percent`.
    pub fn judge(&self, min_valid_percent: f64) -> CommandReport {
        let invalid = self.rejected + self.missing + self.late;
        let valid_ticks = self.judged_ticks.saturating_sub(invalid);
        let valid_percent = if self.judged_ticks == 0 {
            100.0
        } else {
            100.0 * valid_ticks as f64 / self.judged_ticks as f64
        };
        let answered_none = self.judged_ticks > 0 && valid_ticks == 0;
        CommandReport {
            counts: *self,
            valid_ticks,
            valid_percent,
            min_valid_percent,
            flew: valid_percent >= min_valid_percent && !answered_none,
        }
    }
}

impl CommandReport {
    /// One line: the share and the counts.
    pub fn describe(&self) -> String {
        format!(
            "{:.1} % of {} judged ticks had a valid command in time (bound {} %): {} rejected, {} missing, {} late",
            self.valid_percent,
            self.counts.judged_ticks,
            self.min_valid_percent,
            self.counts.rejected,
            self.counts.missing,
            self.counts.late
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejected_missing_and_late_all_count_against_the_controller() {
        let counts = CommandCounts {
            judged_ticks: 1000,
            rejected: 20,
            missing: 20,
            late: 20,
        };
        let report = counts.judge(MIN_VALID_PERCENT);
        assert_eq!(report.valid_ticks, 940);
        assert!(!report.flew, "{}", report.describe());
        let fewer = CommandCounts {
            rejected: 10,
            ..counts
        };
        assert!(fewer.judge(MIN_VALID_PERCENT).flew);
        // a case may loosen the bound
        assert!(counts.judge(90.0).flew);
    }

    #[test]
    fn a_controller_that_answered_no_tick_never_flew() {
        let silent = CommandCounts {
            judged_ticks: 3,
            missing: 3,
            ..CommandCounts::default()
        };
        assert!(!silent.judge(0.0).flew);
        assert!(CommandCounts::default().judge(MIN_VALID_PERCENT).flew);
    }
}
