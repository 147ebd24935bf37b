//! The rule a real-time run's host is judged by: `report.json`'s `host` object.
//!
//! A host is **unfit** when, over the run, any of these passed its threshold
//! ([`THRESHOLDS`], chosen from the measurements of docs/results.md, "The host on trial"):
//!
//! - **steal**: the hypervisor ran something else while this guest wanted to run, for more
//!   than `steal_percent` of the CPU time of the host (steal of all CPUs over wall time ×
//!   CPUs, from `/proc/stat`);
//! - **host stalls**: deadline misses with a delay of more than half a tick on either side
//!   of the loop (`role::HOST_STALL_THRESHOLD_NS`), and overruns (ticks the plant started
//!   more than a tick late and integrated without their samples), outside the windows of
//!   the fault plan (a `stall` of the plant is the plan's, not the host's), together on more
//!   than `host_stall_percent` of the ticks and at least `min_host_stall_ticks` of them;
//! - **the longest stall**: the largest delay of a tick's start, its sensor sample's hop or
//!   the controller's compute outside the plan's windows, above `longest_stall_ms`.
//!
//! A quiet host never trips it: its misses and overruns are a few in 45 s under SCHED_FIFO
//! and at most 0.6 % of the ticks under SCHED_OTHER, its delays a few milliseconds.

use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// The thresholds of the rule; `report.json` writes them beside the verdict.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Thresholds {
    /// [%] of the host's CPU time taken as steal.
    pub steal_percent: f64,
    /// [%] of the ticks that were host stalls.
    pub host_stall_percent: f64,
    /// [ticks] the fewest host stalls that can make a host unfit (a short run's few stalls
    /// are no trend).
    pub min_host_stall_ticks: u64,
    /// [ms] the longest delay of one tick.
    pub longest_stall_ms: f64,
}

/// The rule's thresholds (module docs).
pub const THRESHOLDS: Thresholds = Thresholds {
    steal_percent: 10.0,
    host_stall_percent: 1.0,
    min_host_stall_ticks: 10,
    longest_stall_ms: 50.0,
};

/// What a run's processes measured of their host, the rule's input.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HostFigures {
    /// Ticks the loop ran.
    pub ticks: u64,
    /// Deadline misses that were host stalls, outside the fault plan's windows.
    pub host_stall_ticks: u64,
    /// Deadline misses inside the plan's windows (not counted against the host).
    pub plan_stall_ticks: u64,
    /// Overruns outside the plan's windows.
    pub overrun_ticks: u64,
    /// [ns] the longest delay of one tick outside the plan's windows.
    pub longest_stall_ns: u64,
    /// [s] steal time of all CPUs over the run, if `/proc/stat` could be read.
    pub steal_s: Option<f64>,
    /// [s] wall time of the run.
    pub wall_s: f64,
    /// CPUs of the host.
    pub cpus: usize,
}

/// `report.json`'s `host` object: the verdict on the host, its figures and the thresholds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HostReport {
    /// Whether the host kept the loop's time (module docs).
    pub fit: bool,
    /// One line with the figures, each failed threshold named.
    pub reason: String,
    /// [%] steal of the host's CPU time over the run; null if `/proc/stat` was unreadable.
    pub steal_percent: Option<f64>,
    /// Host stalls outside the fault plan's windows.
    pub host_stall_ticks: u64,
    /// Overruns outside the fault plan's windows.
    #[serde(default)]
    pub overrun_ticks: u64,
    /// [%] of the ticks that were host stalls or overruns.
    pub host_stall_percent: f64,
    /// [ms] the longest delay of one tick outside the plan's windows.
    pub longest_stall_ms: f64,
    /// Deadline misses inside the fault plan's windows: the plan's, not the host's.
    pub plan_stall_ticks: u64,
    pub thresholds: Thresholds,
    /// What the preflight before the run measured, if it ran (`quadloop host check`'s short
    /// version).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preflight: Option<crate::preflight::PreflightSummary>,
}

impl HostFigures {
    /// [%] steal of the host's CPU time, if known.
    pub fn steal_percent(&self) -> Option<f64> {
        let cpu_time = self.wall_s * self.cpus.max(1) as f64;
        self.steal_s
            .filter(|_| cpu_time > 0.0)
            .map(|s| 100.0 * s / cpu_time)
    }

    /// The ticks the host took: host stalls and overruns.
    pub fn lost_to_host(&self) -> u64 {
        self.host_stall_ticks + self.overrun_ticks
    }

    /// [%] of the ticks that were host stalls or overruns.
    pub fn host_stall_percent(&self) -> f64 {
        if self.ticks == 0 {
            0.0
        } else {
            100.0 * self.lost_to_host() as f64 / self.ticks as f64
        }
    }

    /// The verdict of the rule with `thresholds`.
    pub fn judge(&self, thresholds: &Thresholds) -> HostReport {
        let steal = self.steal_percent();
        let stall_percent = self.host_stall_percent();
        let longest_ms = self.longest_stall_ns as f64 * 1e-6;
        let steal_over = steal.is_some_and(|s| s > thresholds.steal_percent);
        let stalls_over = stall_percent > thresholds.host_stall_percent
            && self.lost_to_host() >= thresholds.min_host_stall_ticks;
        let longest_over = longest_ms > thresholds.longest_stall_ms;
        let over = |failed: bool, limit: String| {
            if failed {
                format!(" (above {limit})")
            } else {
                String::new()
            }
        };
        let mut reason = String::new();
        match steal {
            Some(s) => {
                let limit = format!("{} %", thresholds.steal_percent);
                let _ = write!(
                    reason,
                    "steal {s:.1} % of the CPU time{}",
                    over(steal_over, limit)
                );
            }
            None => reason.push_str("steal unknown (/proc/stat unreadable)"),
        }
        let _ = write!(
            reason,
            ", {} host-stall ticks and {} overruns ({stall_percent:.2} % of {}){}, longest stall {longest_ms:.1} ms{}",
            self.host_stall_ticks,
            self.overrun_ticks,
            self.ticks,
            over(stalls_over, format!("{} %", thresholds.host_stall_percent)),
            over(longest_over, format!("{} ms", thresholds.longest_stall_ms)),
        );
        let fit = !(steal_over || stalls_over || longest_over);
        HostReport {
            fit,
            reason,
            steal_percent: steal,
            host_stall_ticks: self.host_stall_ticks,
            overrun_ticks: self.overrun_ticks,
            host_stall_percent: stall_percent,
            longest_stall_ms: longest_ms,
            plan_stall_ticks: self.plan_stall_ticks,
            thresholds: *thresholds,
            preflight: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quiet() -> HostFigures {
        // a 45 s run under SCHED_OTHER on a quiet host (docs/results.md)
        HostFigures {
            ticks: 45_000,
            host_stall_ticks: 151,
            plan_stall_ticks: 0,
            overrun_ticks: 89,
            longest_stall_ns: 4_000_000,
            steal_s: Some(0.03),
            wall_s: 45.0,
            cpus: 2,
        }
    }

    #[test]
    fn a_quiet_host_is_fit() {
        let report = quiet().judge(&THRESHOLDS);
        assert!(report.fit, "{}", report.reason);
        assert!(!report.reason.contains("above"), "{}", report.reason);
    }

    #[test]
    fn each_threshold_alone_makes_a_host_unfit() {
        let stolen = HostFigures {
            steal_s: Some(0.97),
            wall_s: 0.7,
            ..quiet()
        };
        let stalled = HostFigures {
            ticks: 167,
            host_stall_ticks: 24,
            ..quiet()
        };
        let frozen = HostFigures {
            longest_stall_ns: 80_000_000,
            ..quiet()
        };
        // a hog that takes the plant's core 20 ms of every 50: overruns, not misses
        let hogged = HostFigures {
            ticks: 2000,
            host_stall_ticks: 0,
            overrun_ticks: 800,
            ..quiet()
        };
        for (figures, named) in [
            (stolen, "steal"),
            (stalled, "ticks"),
            (frozen, "ms)"),
            (hogged, "overruns"),
        ] {
            let report = figures.judge(&THRESHOLDS);
            assert!(!report.fit, "{}", report.reason);
            let above = report.reason.find("above").expect("a threshold named");
            assert!(
                report.reason[..above].contains(named) || report.reason[above..].contains(named),
                "{}",
                report.reason
            );
            assert_eq!(
                report.reason.matches("above").count(),
                1,
                "{}",
                report.reason
            );
        }
    }

    #[test]
    fn a_few_stalls_of_a_short_run_are_no_trend() {
        let short = HostFigures {
            ticks: 200,
            host_stall_ticks: 5,
            overrun_ticks: 4,
            ..quiet()
        };
        assert!(short.judge(&THRESHOLDS).fit);
    }

    #[test]
    fn unknown_steal_is_said_and_does_not_judge() {
        let report = HostFigures {
            steal_s: None,
            ..quiet()
        }
        .judge(&THRESHOLDS);
        assert!(report.fit);
        assert_eq!(report.steal_percent, None);
        assert!(
            report.reason.starts_with("steal unknown"),
            "{}",
            report.reason
        );
    }
}
