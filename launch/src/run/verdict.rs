//! The verdict of a run (docs/design.md, "Verdicts"): what the vehicle did, judged against
//! the host that ran it and the commands the device under test sent.
//!
//! In this order: a run that failed as a run (`plant_lost`, `aborted`, `restart_limit`)
//! keeps that outcome; a
//! host found unfit ([`host::fitness`]) turns a run that did not complete, or whose
//! controller seemed not to fly it, into `host_unfit` (no verdict on the device under test);
//! a controller that did not fly the vehicle ([`logger::commands`]) is `controller_failed`;
//! else the vehicle's outcome stands. `vehicle_outcome` keeps what the vehicle did.

use host::{HostFigures, HostReport, THRESHOLDS};
use logger::commands::{CommandReport, MIN_VALID_PERCENT};
use logger::report::{Measurements, Outcome};

/// The verdict and the figures it rests on.
pub(super) struct Verdict {
    pub outcome: Outcome,
    pub reason: String,
    pub host: Option<HostReport>,
    pub commands: CommandReport,
}

/// The host's figures of a real-time run from the logger's measurements `m` over
/// `wall_s`: with an external controller only the plant's side of the host stalls counts,
/// as a slow device under test looks like a stalled one.
pub(super) fn host_figures(m: &Measurements, wall_s: f64, external: bool) -> HostFigures {
    HostFigures {
        ticks: m.ticks_seen,
        host_stall_ticks: if external {
            m.plant_stall_ticks
        } else {
            m.host_stall_ticks
        },
        plan_stall_ticks: m.plan_stall_ticks,
        overrun_ticks: m.host_overrun_ticks,
        longest_stall_ns: m.longest_stall_ns,
        steal_s: m.steal_s,
        wall_s,
        cpus: std::thread::available_parallelism().map_or(1, |n| n.get()),
    }
}

/// The verdict on the vehicle's `(outcome, reason)`, with the host judged from `host`
/// (real-time runs) and the commands counted in `m`.
pub(super) fn judge(
    vehicle: (Outcome, String),
    host: Option<HostFigures>,
    m: Option<&Measurements>,
) -> Verdict {
    let host = host.map(|h| h.judge(&THRESHOLDS));
    let commands = m
        .map(|m| m.commands)
        .unwrap_or_default()
        .judge(MIN_VALID_PERCENT);
    let (vehicle_outcome, vehicle_reason) = vehicle;
    let unfit = host.as_ref().filter(|h| !h.fit);
    let (outcome, reason) = match (vehicle_outcome, unfit) {
        (Outcome::PlantLost | Outcome::Aborted | Outcome::RestartLimit, _) => {
            (vehicle_outcome, vehicle_reason)
        }
        (_, Some(h)) if vehicle_outcome != Outcome::Completed || !commands.flew => (
            Outcome::HostUnfit,
            format!(
                "the host could not keep the loop's time ({}); the vehicle {}: {vehicle_reason}",
                h.reason,
                vehicle_outcome.name()
            ),
        ),
        _ if !commands.flew => (
            Outcome::ControllerFailed,
            format!(
                "the controller did not fly the vehicle: {}",
                commands.describe()
            ),
        ),
        _ => (vehicle_outcome, vehicle_reason),
    };
    Verdict {
        outcome,
        reason,
        host,
        commands,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use logger::commands::CommandCounts;

    fn measurements(commands: CommandCounts) -> Measurements {
        let json = serde_json::json!({
            "ticks_seen": 1000, "ticks_recorded": 1000,
            "metrics": logger::Metrics::new(scenario::Objective::default()).summary(),
            "counters": logger::report::Counters::default(),
            "latency": logger::latency::LatencySummary::default(),
            "deadline_misses": 0, "host_stall_ticks": 0,
            "miss_causes": logger::report::MissCauses::default(), "overruns": 0,
            "lost_samples": logger::report::LostSamples::default(),
            "late_or_duplicate_samples": 0, "host_stall_threshold_ns": 500000,
            "steal_s": 0.0, "commands": commands,
        });
        serde_json::from_value(json).unwrap()
    }

    fn unfit() -> HostFigures {
        HostFigures {
            ticks: 790,
            host_stall_ticks: 220,
            steal_s: Some(1.0),
            wall_s: 0.8,
            cpus: 2,
            ..HostFigures::default()
        }
    }

    fn flying() -> CommandCounts {
        CommandCounts {
            judged_ticks: 1000,
            ..CommandCounts::default()
        }
    }

    fn garbage() -> CommandCounts {
        CommandCounts {
            judged_ticks: 1000,
            rejected: 900,
            ..CommandCounts::default()
        }
    }

    #[test]
    fn a_run_that_diverged_on_an_unfit_host_is_the_hosts() {
        let m = measurements(flying());
        let v = judge((Outcome::Diverged, "tilt".into()), Some(unfit()), Some(&m));
        assert_eq!(v.outcome, Outcome::HostUnfit);
        assert!(v.reason.contains("diverged: tilt"), "{}", v.reason);
        // completed on an unfit host: the vehicle's outcome stands
        let v = judge((Outcome::Completed, "ok".into()), Some(unfit()), Some(&m));
        assert_eq!(v.outcome, Outcome::Completed);
        assert!(!v.host.unwrap().fit);
    }

    #[test]
    fn a_controller_that_sent_garbage_failed_even_if_the_vehicle_completed() {
        let m = measurements(garbage());
        let v = judge((Outcome::Completed, "ok".into()), None, Some(&m));
        assert_eq!(v.outcome, Outcome::ControllerFailed);
        assert!(v.reason.contains("900 rejected"), "{}", v.reason);
        // on an unfit host it is no verdict on the controller
        let v = judge((Outcome::Completed, "ok".into()), Some(unfit()), Some(&m));
        assert_eq!(v.outcome, Outcome::HostUnfit);
    }

    #[test]
    fn a_run_that_failed_as_a_run_keeps_its_outcome() {
        let m = measurements(garbage());
        for outcome in [Outcome::PlantLost, Outcome::Aborted] {
            let v = judge((outcome, "why".into()), Some(unfit()), Some(&m));
            assert_eq!((v.outcome, v.reason.as_str()), (outcome, "why"));
        }
    }
}
