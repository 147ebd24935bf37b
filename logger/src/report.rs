//! The run's report: `report.json` (the stable contract of docs/design.md) and `report.md`.

pub use crate::assembler::{LostSamples, TickAccounting};
use crate::faults::FaultOutcome;
use crate::latency::{LatencySummary, Summary};
use crate::metrics::MetricsSummary;
pub use crate::outcome::Outcome;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// Version of the `report.json` layout.
pub const SCHEMA_VERSION: u32 = 1;

/// Ticks with a notable condition.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Counters {
    /// Ticks whose attitude references eq. (8) clipped to the tilt limit.
    pub tilt_limited_ticks: u64,
    /// Ticks where at least one rotor speed command saturated (matters in `rotors` fidelity).
    pub rotor_saturated_ticks: u64,
    /// Ticks the controller idled on the ground.
    pub idle_ticks: u64,
    /// Ticks the vehicle rested on the ground.
    pub on_ground_ticks: u64,
    /// Ticks whose command carried a NaN or infinite u or τ (a corrupt sample: left out of
    /// ISCI).
    #[serde(default)]
    pub nonfinite_command_ticks: u64,
    /// Ticks whose command the plant rejected (not finite, out of range: `plant.failsafe`),
    /// holding the last valid one.
    #[serde(default)]
    pub rejected_command_ticks: u64,
    /// Ticks the plant's failsafe ramped the motors down.
    #[serde(default)]
    pub failsafe_ticks: u64,
}

/// `report.json`. Keys are a contract (docs/design.md): add, never rename.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    pub schema_version: u32,
    pub quadloop_version: String,
    pub scenario: String,
    /// "sim" or "run".
    pub mode: String,
    /// "sim", "lockstep" or "realtime".
    pub clock: String,
    pub gains: String,
    pub fidelity: String,
    /// The plant's equations of motion: "paper" or "rigid-body" (reports from before the
    /// key: paper).
    #[serde(default = "paper")]
    pub model: String,
    /// [s] simulated time that ran.
    pub duration_s: f64,
    pub ticks: u64,
    /// [s] wall-clock time of the loop.
    pub wall_time_s: f64,
    pub outcome: Outcome,
    pub outcome_reason: String,
    /// What the vehicle did, whatever the verdict: `completed`, `diverged`, ... (reports from
    /// before the key: the outcome). `outcome` differs when the host or the controller is
    /// to blame (`host_unfit`, `controller_failed`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicle_outcome: Option<Outcome>,
    /// Real-time runs only: whether the host kept the loop's time ([`host::fitness`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub host: Option<host::HostReport>,
    /// Runs only: the commands judged tick by tick ([`crate::commands`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub commands: Option<crate::commands::CommandReport>,
    pub metrics: MetricsSummary,
    pub counters: Counters,
    /// Runs only: how the processes ran.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settings: Option<Settings>,
    /// Runs only: HdrHistogram summaries of the loop's latency figures.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub latency: Option<LatencySummary>,
    /// Runs only: ticks whose command arrived after the next tick started.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deadline_misses: Option<u64>,
    /// Runs only: the deadline misses that fell inside host stalls, outside the fault plan's
    /// windows (counted in `deadline_misses` too).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub host_stall_ticks: Option<u64>,
    /// Runs only: the deadline misses inside the fault plan's windows, the plan's doing
    /// ([`crate::plan_windows`]; counted in `deadline_misses` too).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plan_stall_ticks: Option<u64>,
    /// Runs only: where the time went for each deadline miss.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub miss_causes: Option<MissCauses>,
    /// Runs only: ticks the plant itself was late for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub overruns: Option<u64>,
    /// Runs only: samples lost per topic (sequence gaps at the logger).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lost_samples: Option<LostSamples>,
    /// Runs only: the ticks a restarted logger was down for, 0 when it ran throughout
    /// (their samples are in `lost_samples` too).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub logger_gap_ticks: Option<u64>,
    /// Runs only: the ticks `metrics` leaves out, 0 when it covers every tick: those whose
    /// true state never reached the logger (`tick_accounting.lost` with a lost `truth`,
    /// `logger_gap`) or whose command only the logger lost (docs/design.md, "Every tick
    /// accounted for").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub metrics_ticks_left_out: Option<u64>,
    /// `--record`: `all`, `every=N` or `none` (what `timeseries.csv` holds).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub recording: Option<String>,
    /// Where every tick went: recorded, overrun, without a command, lost, in a logger gap;
    /// the fields add up to `ticks` (runs: from the logger; sim: every tick recorded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tick_accounting: Option<TickAccounting>,
    /// Runs on `--transport uds` only: connections refused because the process on the other
    /// end was not of the run (each role's `uds_refused.<topic>` counters, and the first
    /// peers by pid and uid in `events.log`). iceoryx2 leaves this to file permissions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refused_peers: Option<u64>,
    /// `quadloop run --replay-timing` only: the replay against its recording
    /// (docs/replay.md, "Drift").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub replay: Option<replay::compare::ReplayReport>,
    /// Runs only: CPU, steal time and other figures of the processes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub processes: Option<ProcessFigures>,
    /// One entry per fault of the plan as flown, in plan order ([`crate::faults`]); `[]`
    /// without faults (`quadloop sim` flies only the plant's faults).
    #[serde(default)]
    pub faults: Vec<FaultOutcome>,
}

/// What the logger process measured over a run: written to `measurements.json` in the run
/// directory, from which the launcher composes `report.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measurements {
    /// Ticks handed out by the assembler (complete or not).
    pub ticks_seen: u64,
    /// Ticks recorded into the metrics and the time series (all four samples present).
    pub ticks_recorded: u64,
    /// Ticks in the metrics: the recorded ones and those the plant flew on a held command
    /// (absent from measurements written before the key: `ticks_recorded`).
    #[serde(default)]
    pub metrics_ticks: Option<u64>,
    pub metrics: MetricsSummary,
    pub counters: Counters,
    pub latency: LatencySummary,
    pub deadline_misses: u64,
    /// Host stalls outside the fault plan's windows.
    pub host_stall_ticks: u64,
    /// Of those, the plant's side ([`crate::misses::MissCause::is_plant_side`]).
    #[serde(default)]
    pub plant_stall_ticks: u64,
    /// Misses inside the fault plan's windows ([`crate::plan_windows`]).
    #[serde(default)]
    pub plan_stall_ticks: u64,
    /// Overruns outside the plan's windows.
    #[serde(default)]
    pub host_overrun_ticks: u64,
    /// [ns] the latest start of a tick outside the plan's windows.
    #[serde(default)]
    pub longest_stall_ns: u64,
    /// The commands judged tick by tick ([`crate::commands`]).
    #[serde(default)]
    pub commands: crate::commands::CommandCounts,
    pub miss_causes: MissCauses,
    pub overruns: u64,
    pub lost_samples: LostSamples,
    pub late_or_duplicate_samples: u64,
    pub host_stall_threshold_ns: u64,
    /// [s] steal time over the logger's life, if /proc/stat was readable.
    pub steal_s: Option<f64>,
    /// Per fault of the plan, from the ticks this logger recorded ([`crate::faults`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub faults: Vec<FaultOutcome>,
    /// Times the logger was restarted during the run.
    #[serde(default)]
    pub logger_restarts: u64,
    /// Ticks the restarted logger was down for.
    #[serde(default)]
    pub logger_gap_ticks: u64,
    /// Where each tick handed out went.
    #[serde(default)]
    pub tick_accounting: TickAccounting,
    /// The flight's first crash, if it had one ([`crate::crash`]).
    #[serde(default)]
    pub crash: Option<crate::crash::Crash>,
}

impl Measurements {
    /// The ticks handed out that the metrics leave out (`report.json`'s
    /// `metrics_ticks_left_out`).
    pub fn metrics_ticks_left_out(&self) -> u64 {
        let in_metrics = self.metrics_ticks.unwrap_or(self.ticks_recorded);
        self.ticks_seen.saturating_sub(in_metrics)
    }
}

/// Where the time went for each deadline miss; the first three and `controller_skipped` are
/// host stalls (`host_stall_ticks`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct MissCauses {
    /// The plant started this tick or the next more than half a tick late.
    pub plant_late: u64,
    /// The controller received the sensor sample, computed, or sent the command (its next
    /// command says so) more than half a tick late.
    pub controller_late: u64,
    /// The tick after an overrun (the plant caught up with wall time; the deadline was close).
    pub after_overrun: u64,
    /// The controller came to that sensor sample more than a tick late and answered a newer
    /// one (its next command says so): a stall on the controller's side.
    #[serde(default)]
    pub controller_skipped: u64,
    /// No command ever came for that sensor sample, and the controller did not say it skipped
    /// it (a dropped command, a controller gone).
    pub command_skipped: u64,
    /// The command came late for none of the reasons above: the pipeline's own misses.
    pub command_late: u64,
}

/// `report.json`'s `settings`: how a multi-process run ran.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// What carried the samples: "iceoryx2" or "uds" (reports from before the key: iceoryx2).
    #[serde(default = "iceoryx2")]
    pub transport: String,
    /// "event", "spin" or "hybrid".
    pub wait: String,
    /// [ns] the hybrid wait's margin.
    pub hybrid_margin_ns: u64,
    /// The scheduling policy every loop process obtained: "other" or "fifo" ("mixed" if
    /// they differ).
    pub rt: String,
    /// The policy asked for.
    pub rt_requested: String,
    /// The core of each process, in the order plant, controller, reference, logger (-1:
    /// not pinned).
    pub cores: Vec<i64>,
    pub host: String,
    pub kernel: String,
    /// Warnings of the real-time set-up, one sentence each.
    pub rt_warnings: Vec<String>,
    /// The controller that flew: "built-in", or the command line of an external process
    /// (a launch file's `controller.command`, its words joined by spaces).
    #[serde(default = "built_in")]
    pub controller: String,
    /// The launch file the run named (`--launch`), as an absolute path: a replay of the run
    /// takes it from here.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub launch_file: Option<String>,
}

fn paper() -> String {
    "paper".into()
}

fn iceoryx2() -> String {
    "iceoryx2".into()
}

fn built_in() -> String {
    "built-in".into()
}

/// CPU use and host figures of a run's processes.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ProcessFigures {
    /// [% of one core] CPU time over wall time, per role.
    pub cpu_percent: CpuPercent,
    /// [s] steal time of the host over the run (all CPUs), if /proc/stat could be read.
    pub steal_s: Option<f64>,
    /// [ns] the tick-jitter threshold above which a late tick counts as a host stall.
    pub host_stall_threshold_ns: u64,
    /// Samples the logger got for ticks already handed out, or twice.
    pub late_or_duplicate_samples: u64,
    /// Each role's own counters (the plant's misses, the controller's skipped sensor
    /// samples and held references, ...).
    pub role_counters: std::collections::BTreeMap<String, std::collections::BTreeMap<String, u64>>,
}

/// CPU per role [% of one core].
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct CpuPercent {
    pub plant: f64,
    pub controller: f64,
    pub reference: f64,
    pub logger: f64,
}

impl Report {
    /// `report.md`: the same figures for people.
    pub fn to_markdown(&self) -> String {
        let mut md = String::new();
        let m = &self.metrics;
        let _ = writeln!(md, "# quadloop report: {}\n", self.scenario);
        let _ = writeln!(md, "| setting | value |\n| --- | --- |");
        for (k, v) in [
            ("mode", self.mode.clone()),
            ("clock", self.clock.clone()),
            ("gains", self.gains.clone()),
            ("fidelity", self.fidelity.clone()),
            (
                "simulated",
                format!("{:.3} s ({} ticks)", self.duration_s, self.ticks),
            ),
            ("wall time", format!("{:.3} s", self.wall_time_s)),
            (
                "outcome",
                format!("{}: {}", self.outcome.name(), self.outcome_reason),
            ),
            ("version", self.quadloop_version.clone()),
        ] {
            let _ = writeln!(md, "| {k} | {v} |");
        }
        self.verdict_markdown(&mut md);
        let _ = writeln!(md, "\n## Tracking (e = μ − μ*, eq. 7)\n");
        let _ = writeln!(md, "| axis | ITAE (eq. 42) | ITSE | RMS error | max error |\n| --- | ---: | ---: | ---: | ---: |");
        for axis in bus::AXES {
            let unit = if axis.is_angle() { "rad" } else { "m" };
            let _ = writeln!(
                md,
                "| {} | {:.6} | {:.6} | {:.6} {unit} | {:.6} {unit} |",
                axis.name(),
                m.itae.get(axis),
                m.itse.get(axis),
                m.rms_error.get(axis),
                m.max_error.get(axis)
            );
        }
        let _ = writeln!(md, "\n## Control effort (ISCI, eq. 43)\n");
        let _ = writeln!(md, "| input | ISCI |\n| --- | ---: |");
        for (name, v) in [
            ("u [N² s]", m.isci.u),
            ("τ_φ [N² m² s]", m.isci.tau_phi),
            ("τ_θ [N² m² s]", m.isci.tau_theta),
            ("τ_ψ [N² m² s]", m.isci.tau_psi),
        ] {
            let _ = writeln!(md, "| {name} | {v:.6} |");
        }
        let _ = writeln!(md, "\n## Indexes\n");
        let _ = writeln!(md, "| index | value |\n| --- | ---: |");
        let _ = writeln!(md, "| overshoot M_p of z | {:.3} % |", m.overshoot_z);
        let _ = writeln!(md, "| f_o (eq. 41) | {:.6} |", m.f_o);
        let _ = writeln!(
            md,
            "| max tilt | {:.4} rad ({:.2}°) |",
            m.max_tilt,
            m.max_tilt.to_degrees()
        );
        let c = &self.counters;
        let _ = writeln!(
            md,
            "| ticks tilt-limited by eq. (8) | {} |",
            c.tilt_limited_ticks
        );
        let _ = writeln!(
            md,
            "| ticks with a rotor saturated | {} |",
            c.rotor_saturated_ticks
        );
        let _ = writeln!(md, "| ticks on the ground | {} |", c.on_ground_ticks);
        if !self.faults.is_empty() {
            self.faults_markdown(&mut md);
        }
        if let Some(settings) = &self.settings {
            let _ = writeln!(md, "\n## Run\n");
            let _ = writeln!(md, "| setting | value |\n| --- | --- |");
            let _ = writeln!(md, "| controller | {} |", settings.controller);
            let _ = writeln!(md, "| transport | {} |", settings.transport);
            let _ = writeln!(
                md,
                "| wait | {} (hybrid margin {} µs) |",
                settings.wait,
                settings.hybrid_margin_ns / 1000
            );
            let _ = writeln!(
                md,
                "| RT policy | {} (asked: {}) |",
                settings.rt, settings.rt_requested
            );
            let _ = writeln!(
                md,
                "| cores (plant, controller, reference, logger) | {:?} |",
                settings.cores
            );
            let _ = writeln!(
                md,
                "| host, kernel | {}, {} |",
                settings.host, settings.kernel
            );
            for w in &settings.rt_warnings {
                let _ = writeln!(md, "| warning | {w} |");
            }
        }
        if let Some(lat) = &self.latency {
            let _ = writeln!(md, "\n## Latency (HdrHistogram, µs)\n");
            let _ = writeln!(md, "| figure | count | p50 | p90 | p99 | p99.9 | p99.99 | max |\n| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |");
            let row = |md: &mut String, name: &str, s: &Summary| {
                let us = |v: u64| v as f64 / 1000.0;
                let _ = writeln!(
                    md,
                    "| {name} | {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} |",
                    s.count,
                    us(s.p50_ns),
                    us(s.p90_ns),
                    us(s.p99_ns),
                    us(s.p999_ns),
                    us(s.p9999_ns),
                    us(s.max_ns)
                );
            };
            row(&mut md, "sense-to-actuate", &lat.sense_to_actuate);
            row(&mut md, "controller compute", &lat.controller_compute);
            row(&mut md, "tick jitter", &lat.tick_jitter);
            row(&mut md, "hop sensor", &lat.hop.sensor);
            row(&mut md, "hop reference", &lat.hop.reference);
            row(&mut md, "hop command", &lat.hop.command);
            row(&mut md, "hop state (plant → logger)", &lat.hop.state);
        }
        if let (Some(misses), Some(lost)) = (self.deadline_misses, &self.lost_samples) {
            let _ = writeln!(md, "\n## Misses and losses\n");
            let _ = writeln!(md, "| figure | value |\n| --- | ---: |");
            let _ = writeln!(md, "| deadline misses | {misses} |");
            let _ = writeln!(
                md,
                "| of which in host stalls | {} |",
                self.host_stall_ticks.unwrap_or(0)
            );
            if let Some(c) = &self.miss_causes {
                let _ = writeln!(
                    md,
                    "| misses by cause: plant late / controller late / after overrun / controller skipped / command never came / late | {} / {} / {} / {} / {} / {} |",
                    c.plant_late, c.controller_late, c.after_overrun, c.controller_skipped, c.command_skipped, c.command_late
                );
            }
            let _ = writeln!(md, "| plant overruns | {} |", self.overruns.unwrap_or(0));
            let _ = writeln!(
                md,
                "| lost sensor / truth / reference / command | {} / {} / {} / {} |",
                lost.sensor, lost.truth, lost.reference, lost.command
            );
            let _ = writeln!(md, "| lost state | {} |", lost.state);
            if let Some(left_out) = self.metrics_ticks_left_out {
                let _ = writeln!(md, "| ticks the metrics leave out | {left_out} |");
            }
        }
        if let Some(p) = &self.processes {
            let c = &p.cpu_percent;
            let _ = writeln!(
                md,
                "| CPU plant / controller / reference / logger | {:.1} / {:.1} / {:.1} / {:.1} % |",
                c.plant, c.controller, c.reference, c.logger
            );
            if let Some(steal) = p.steal_s {
                let _ = writeln!(md, "| host steal time | {steal:.3} s |");
            }
        }
        md
    }

    /// The "Verdict" section of `report.md`: what the vehicle did, the commands judged and
    /// the host, where the run has them.
    fn verdict_markdown(&self, md: &mut String) {
        if self.commands.is_none() && self.host.is_none() {
            return;
        }
        let _ = writeln!(md, "\n## Verdict\n");
        let _ = writeln!(md, "| on trial | verdict |\n| --- | --- |");
        if let Some(v) = self.vehicle_outcome {
            let _ = writeln!(md, "| the vehicle | {} |", v.name());
        }
        if let Some(c) = &self.commands {
            let flew = if c.flew { "flew it" } else { "did not fly it" };
            let _ = writeln!(md, "| the controller | {flew}: {} |", c.describe());
        }
        if let Some(h) = &self.host {
            let fit = if h.fit { "fit" } else { "**unfit**" };
            let _ = writeln!(md, "| the host | {fit}: {} |", h.reason);
            if let Some(p) = &h.preflight {
                let _ = writeln!(
                    md,
                    "| the host before the run | {}: {} |",
                    if p.fit { "fit" } else { "unfit" },
                    p.reason
                );
            }
        }
    }

    /// The "Faults" section of `report.md`: one row per fault.
    fn faults_markdown(&self, md: &mut String) {
        let opt = |v: Option<f64>, digits: usize| {
            v.map_or_else(|| "—".to_string(), |v| format!("{v:.digits$}"))
        };
        let _ = writeln!(md, "\n## Faults\n");
        let _ = writeln!(
            md,
            "| fault | hit [s] | detected [s] | reactions [ticks] | max error during / after [m] | max tilt during / after [rad] | recovery [s] |\n| --- | ---: | ---: | --- | ---: | ---: | ---: |"
        );
        for f in &self.faults {
            let reactions = if f.reactions.is_empty() {
                "none".to_string()
            } else {
                f.reactions
                    .nonzero()
                    .map(|(name, n)| format!("{name} {n}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let recovery = match (f.recovery_time_s, f.recovered_s) {
                (Some(time), Some(at)) => format!("{time:.3} (at {at:.3})"),
                _ => "not recovered".to_string(),
            };
            let description = match &f.not_seen {
                Some(why) => format!("{} (**not seen**: {why})", f.description),
                None => f.description.clone(),
            };
            let _ = writeln!(
                md,
                "| {} | {:.3} | {} | {reactions} | {} / {} | {} / {} | {recovery} |",
                description,
                f.at_s,
                opt(f.detected_s, 3),
                opt(f.max_error_during_m, 4),
                opt(f.max_error_after_m, 4),
                opt(f.max_tilt_during_rad, 4),
                opt(f.max_tilt_after_rad, 4),
            );
        }
        let _ = writeln!(
            md,
            "\nError: ‖(x, y, z) − (x*, y*, z*)‖; during: [hit, end), after: [end, end + {} s). \
             Detected: the first tick in [hit, end + {} s) with a reaction (a deadline miss, a \
             rejected command, the failsafe, an overrun, a held measurement or reference); \
             \"—\" for a fault nothing can see, such as a sensor bias. Recovery: from the end \
             (an open-ended fault: from the hit) until the error is back within max({} m, 2 × \
             its largest value over the second before the hit) and stays there for {} s.",
            crate::faults::AFTER_S,
            crate::faults::REACTION_S,
            crate::faults::RECOVERY_TOLERANCE_M,
            crate::faults::RECOVERY_HOLD_S,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::faults::FaultTracker;
    use scenario::faults::{Channel, Fault};
    use scenario::Objective;

    fn report(faults: Vec<FaultOutcome>) -> Report {
        Report {
            schema_version: SCHEMA_VERSION,
            quadloop_version: "test".into(),
            scenario: "t".into(),
            mode: "sim".into(),
            clock: "sim".into(),
            gains: "fixed".into(),
            fidelity: "ideal".into(),
            model: "paper".into(),
            duration_s: 1.0,
            ticks: 1000,
            wall_time_s: 0.0,
            outcome: Outcome::Completed,
            outcome_reason: String::new(),
            vehicle_outcome: None,
            host: None,
            commands: None,
            metrics: crate::Metrics::new(Objective::default()).summary(),
            counters: Counters::default(),
            settings: None,
            latency: None,
            deadline_misses: None,
            host_stall_ticks: None,
            plan_stall_ticks: None,
            miss_causes: None,
            overruns: None,
            lost_samples: None,
            logger_gap_ticks: None,
            metrics_ticks_left_out: None,
            replay: None,
            recording: None,
            tick_accounting: None,
            refused_peers: None,
            processes: None,
            faults,
        }
    }

    #[test]
    fn the_faults_section_appears_only_with_faults() {
        let plain = report(Vec::new());
        assert!(!plain.to_markdown().contains("## Faults"));
        let json = serde_json::to_string(&plain).unwrap();
        // the key is in every report.json (design.md), empty without faults
        assert!(json.contains("\"faults\":[]"), "{json}");
        // an older report.json without the key still reads
        let older = json.replace(",\"faults\":[]", "");
        assert!(!older.contains("\"faults\""), "{older}");
        let back: Report = serde_json::from_str(&older).unwrap();
        assert!(back.faults.is_empty());

        let bias = Fault::SensorBias {
            channel: Channel::Z,
            at: 0.5,
            duration: Some(0.2),
            bias: 0.1,
        };
        let with = report(FaultTracker::new(&[bias]).outcomes());
        let md = with.to_markdown();
        assert!(md.contains("## Faults"), "{md}");
        assert!(
            md.contains("| sensor-bias z at 0.5 s for 0.2 s | 0.500 | — | none | — / — | — / — | not recovered |"),
            "{md}"
        );
    }
}
