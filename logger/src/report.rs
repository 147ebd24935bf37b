//! The run's report: `report.json` (the stable contract of DESIGN.md) and `report.md`.

use crate::metrics::MetricsSummary;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// Version of the `report.json` layout.
pub const SCHEMA_VERSION: u32 = 1;

/// How a run ended; each variant has one sentence.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Every tick ran.
    Completed,
    /// The closed loop went unstable and the run stopped early.
    Diverged,
    /// The plant process died: the simulated world is gone.
    PlantLost,
    /// Stopped by the user or by a failure of the run itself.
    Aborted,
}

impl Outcome {
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Completed => "completed",
            Outcome::Diverged => "diverged",
            Outcome::PlantLost => "plant_lost",
            Outcome::Aborted => "aborted",
        }
    }

    /// The default sentence; a run may give a more precise one.
    pub fn sentence(self) -> &'static str {
        match self {
            Outcome::Completed => "every tick of the scenario ran",
            Outcome::Diverged => "the closed loop diverged and the run stopped early",
            Outcome::PlantLost => "the plant process died, so the simulated world ended",
            Outcome::Aborted => "the run was stopped before its end",
        }
    }
}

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
}

/// `report.json`. Keys are a contract (DESIGN.md): add, never rename.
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
    /// [s] simulated time that ran.
    pub duration_s: f64,
    pub ticks: u64,
    /// [s] wall-clock time of the loop.
    pub wall_time_s: f64,
    pub outcome: Outcome,
    pub outcome_reason: String,
    pub metrics: MetricsSummary,
    pub counters: Counters,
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
        md
    }
}
