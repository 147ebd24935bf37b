//! The performance figures of a run: the `metrics` object of `report.json` (docs/design.md,
//! "`report.json`: the stable contract").
//!
//! Implements, from Section 4.3 of the paper:
//!
//! - eq. (7), the tracking errors e_μ = μ − μ*, here from the true state ([`tracking_errors`]);
//! - eq. (41), the objective f_o = ε (M_p + ITAE) + κ ISCI ([`MetricsSummary::f_o`]);
//! - eq. (42), ITAE = ∫ t |e| dt, as docs/paper-notes.md 5 reads it and not the t |e|² of
//!   Algorithm 1, line 11 ([`MetricsSummary::itae`]); ITSE = ∫ t e² dt is reported beside it
//!   ([`MetricsSummary::itse`]);
//! - eq. (43), ISCI = ∫ u² dt, and the same integral of each torque ([`MetricsSummary::isci`]);
//! - M_p of Algorithm 1, line 10, as MATLAB's `stepinfo` gives it ([`MetricsSummary::overshoot_z`]).
//!
//! The integrals are Algorithm 1's sums, Σ_k f(t_k) Δt with Δt = [`bus::DT`] and
//! t_k = [`bus::tick_time`]`(k)`, taken over the ticks recorded; they are kept with
//! compensated (Neumaier) summation, so that a long run loses no digits. Everything is
//! accumulated tick by tick in fixed-size state: [`Metrics::record`] runs in the hot path and
//! never allocates, prints or locks.
//!
//! A NaN anywhere in an axis's errors stays visible: it makes that axis's integrals and
//! maximum NaN rather than being skipped.
//!
//! # References
//!
//! Yañez-Badillo et al., "Adaptive Robust Motion Control of Quadrotor Systems Using
//! Artificial Neural Networks and Particle Swarm Optimization", Mathematics 2021, 9(19),
//! 2367, Section 4.3, eqs. (41)–(43) and Algorithm 1.

use crate::compensated::CompensatedSums;
use bus::{Axis, CommandSample, ReferenceSample, TruthSample, NUM_AXES};
use scenario::Objective;
use serde::{Deserialize, Serialize};

/// Number of control inputs: u, τ_φ, τ_θ, τ_ψ.
const NUM_INPUTS: usize = 4;

/// [m] Reference spans below this count as no step: the overshoot is then 0.
const MIN_STEP_SPAN: f64 = 1e-9;

/// A figure read back from JSON: serde_json writes a NaN figure as null (the report's
/// contract: "a NaN or null figure meets no bound"), so null reads back as NaN and a run
/// whose figure was NaN (a foreign controller's NaN attitude reference) still reads.
fn nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// One figure per controlled coordinate, in the order of eq. (2); serialised with the axis
/// names as keys.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AxisFigures {
    /// [m or derived] along x.
    #[serde(deserialize_with = "nan_if_null")]
    pub x: f64,
    /// [m or derived] along y.
    #[serde(deserialize_with = "nan_if_null")]
    pub y: f64,
    /// [m or derived] along z.
    #[serde(deserialize_with = "nan_if_null")]
    pub z: f64,
    /// [rad or derived] about roll φ.
    #[serde(deserialize_with = "nan_if_null")]
    pub phi: f64,
    /// [rad or derived] about pitch θ.
    #[serde(deserialize_with = "nan_if_null")]
    pub theta: f64,
    /// [rad or derived] about yaw ψ.
    #[serde(deserialize_with = "nan_if_null")]
    pub psi: f64,
}

impl AxisFigures {
    /// The figures from an array in the order of eq. (2).
    pub const fn from_array(a: [f64; NUM_AXES]) -> Self {
        Self {
            x: a[0],
            y: a[1],
            z: a[2],
            phi: a[3],
            theta: a[4],
            psi: a[5],
        }
    }

    /// The figures as an array in the order of eq. (2).
    pub const fn to_array(&self) -> [f64; NUM_AXES] {
        [self.x, self.y, self.z, self.phi, self.theta, self.psi]
    }

    /// The figure of one axis.
    pub const fn get(&self, axis: Axis) -> f64 {
        match axis {
            Axis::X => self.x,
            Axis::Y => self.y,
            Axis::Z => self.z,
            Axis::Phi => self.phi,
            Axis::Theta => self.theta,
            Axis::Psi => self.psi,
        }
    }
}

/// One figure per control input of eq. (26): main thrust u and the torques of eq. (5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EffortFigures {
    /// [N² s] for the integrals: main thrust u.
    #[serde(deserialize_with = "nan_if_null")]
    pub u: f64,
    /// [N² m² s] for the integrals: roll torque τ_φ.
    #[serde(deserialize_with = "nan_if_null")]
    pub tau_phi: f64,
    /// [N² m² s] for the integrals: pitch torque τ_θ.
    #[serde(deserialize_with = "nan_if_null")]
    pub tau_theta: f64,
    /// [N² m² s] for the integrals: yaw torque τ_ψ.
    #[serde(deserialize_with = "nan_if_null")]
    pub tau_psi: f64,
}

impl EffortFigures {
    /// The figures from an array (u, τ_φ, τ_θ, τ_ψ).
    pub const fn from_array(a: [f64; NUM_INPUTS]) -> Self {
        Self {
            u: a[0],
            tau_phi: a[1],
            tau_theta: a[2],
            tau_psi: a[3],
        }
    }

    /// The figures as an array (u, τ_φ, τ_θ, τ_ψ).
    pub const fn to_array(&self) -> [f64; NUM_INPUTS] {
        [self.u, self.tau_phi, self.tau_theta, self.tau_psi]
    }
}

/// The `metrics` object of `report.json`; the field names are its keys and never change.
///
/// With no tick recorded every figure is 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MetricsSummary {
    /// Eq. (42): ITAE = ∫ t |e_μ| dt per axis [m s² or rad s²]; docs/paper-notes.md 5 keeps the
    /// |e| of eq. (42) over the |e|² of Algorithm 1, line 11.
    pub itae: AxisFigures,
    /// [m² s² or rad² s²] ITSE = ∫ t e_μ² dt per axis: Algorithm 1, line 11's index, under
    /// its own name (docs/paper-notes.md 5).
    pub itse: AxisFigures,
    /// [m or rad] √(mean over ticks of e_μ²) per axis.
    pub rms_error: AxisFigures,
    /// [m or rad] max over ticks of |e_μ| per axis.
    pub max_error: AxisFigures,
    /// Eq. (43): ISCI = ∫ u² dt [N² s], and ∫ τ² dt per torque [N² m² s].
    pub isci: EffortFigures,
    /// [%] M_p of Algorithm 1, line 10: the overshoot of z in percent of the step height,
    /// as MATLAB's `stepinfo` gives it, generalised to any z*:
    /// 100 · max(0, max_k z_k − max_k z*_k) / |max_k z*_k − z_0|, with z_0 the vehicle's
    /// height at the first recorded tick (stepinfo's initial value, so a step at t = 0
    /// counts from where the vehicle stood). 0 when z* never rises above z_0 by 1e-9 m or
    /// more (a hover, a landing).
    #[serde(deserialize_with = "nan_if_null")]
    pub overshoot_z: f64,
    /// Eq. (41): f_o = ε (M_p + ITAE) + κ ISCI = ε (`overshoot_z` + `itae.z`) + κ `isci.u`,
    /// with ε, κ from the scenario's `objective`.
    #[serde(deserialize_with = "nan_if_null")]
    pub f_o: f64,
    /// [rad] max over ticks of the true tilt acos(cos φ cos θ), the angle between the body
    /// and world z axes.
    #[serde(deserialize_with = "nan_if_null")]
    pub max_tilt: f64,
}

/// Eq. (7): the tracking errors e_μ = μ − μ* of a tick, in the order of eq. (2), from the
/// true q: x, y, z and ψ against the planned reference, φ and θ against the attitude
/// references (φ*, θ*) the controller computed online with eq. (8).
///
/// The angle errors are plain differences, as eq. (7) writes them (no wrapping).
#[inline]
pub fn tracking_errors(
    truth: &TruthSample,
    reference: &ReferenceSample,
    command: &CommandSample,
) -> [f64; NUM_AXES] {
    let q = &truth.position;
    [
        q[0] - reference.position[0],
        q[1] - reference.position[1],
        q[2] - reference.position[2],
        q[3] - command.attitude_ref[0],
        q[4] - command.attitude_ref[1],
        q[5] - reference.yaw,
    ]
}

/// The accumulators of a run's metrics: fixed-size, no heap. Serialisable, so that a
/// restarted logger continues them (`logger::process`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Metrics {
    /// ε, κ of eq. (41).
    objective: Objective,
    /// [-] ticks recorded.
    ticks: u64,
    /// Σ t |e| Δt per axis.
    itae: CompensatedSums<NUM_AXES>,
    /// Σ t e² Δt per axis.
    itse: CompensatedSums<NUM_AXES>,
    /// Σ e² per axis.
    square_error: CompensatedSums<NUM_AXES>,
    /// [m or rad] max |e| per axis.
    max_error: [f64; NUM_AXES],
    /// Σ u² Δt, Σ τ² Δt.
    isci: CompensatedSums<NUM_INPUTS>,
    /// [m] z_0, the true height at the first recorded tick.
    z_start: f64,
    /// [m] max z*.
    z_ref_max: f64,
    /// [m] max true z.
    z_max: f64,
    /// [-] min over ticks of cos φ cos θ (acos is monotone: the max tilt is its acos,
    /// taken once in `summary`).
    min_cos_tilt: f64,
}

impl Metrics {
    /// Empty accumulators; `objective` weighs eq. (41).
    pub fn new(objective: Objective) -> Self {
        Self {
            objective,
            ticks: 0,
            itae: CompensatedSums::ZERO,
            itse: CompensatedSums::ZERO,
            square_error: CompensatedSums::ZERO,
            max_error: [0.0; NUM_AXES],
            isci: CompensatedSums::ZERO,
            z_start: 0.0,
            z_ref_max: f64::NEG_INFINITY,
            z_max: f64::NEG_INFINITY,
            min_cos_tilt: 1.0,
        }
    }

    /// Accumulates tick k (t_k = [`bus::tick_time`]`(k)`): the tracking errors of
    /// [`tracking_errors`] (eq. 7) for x, y, z, ψ from `truth.position` against
    /// `reference.position` / `reference.yaw`, and for φ, θ against `command.attitude_ref`
    /// (the online references of eq. 8); the control inputs from `command.thrust` and
    /// `command.torque`. Rectangle rule with Δt = [`bus::DT`], as Algorithm 1 sums.
    ///
    /// Hot path: no allocation, no printing, no lock.
    #[inline]
    pub fn record(
        &mut self,
        k: u64,
        truth: &TruthSample,
        reference: &ReferenceSample,
        command: &CommandSample,
    ) {
        self.record_with_cos_tilt(k, truth, reference, command, cos_tilt(truth));
    }

    /// [`Metrics::record`] with [`cos_tilt`]`(truth)` already taken by the caller, who needs
    /// it too or has cos φ and cos θ at hand ([`cos_tilt_of`]).
    #[inline]
    pub fn record_with_cos_tilt(
        &mut self,
        k: u64,
        truth: &TruthSample,
        reference: &ReferenceSample,
        command: &CommandSample,
        cos_tilt: f64,
    ) {
        let t = bus::tick_time(k);
        let weight = t * bus::DT;
        let errors = tracking_errors(truth, reference, command);
        let abs = errors.map(f64::abs);
        let square = errors.map(|e| e * e);
        self.itae.add(abs.map(|a| weight * a));
        self.itse.add(square.map(|s| weight * s));
        self.square_error.add(square);
        for (max, a) in self.max_error.iter_mut().zip(abs) {
            *max = sticky_max(*max, a);
        }

        let inputs = [
            command.thrust,
            command.torque[0],
            command.torque[1],
            command.torque[2],
        ];
        // the recorder hands over the command the plant held in place of a corrupt one; a
        // caller that hands a non-finite one adds nothing (`nonfinite_command_ticks`)
        self.isci.add(inputs.map(|input| {
            if input.is_finite() {
                input * input * bus::DT
            } else {
                0.0
            }
        }));

        let z = truth.position[Axis::Z.index()];
        let z_ref = reference.position[Axis::Z.index()];
        if self.ticks == 0 {
            self.z_start = z;
        }
        self.z_ref_max = sticky_max(self.z_ref_max, z_ref);
        self.z_max = sticky_max(self.z_max, z);

        self.min_cos_tilt = sticky_min(self.min_cos_tilt, cos_tilt);

        self.ticks += 1;
    }

    /// [-] Number of ticks recorded.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// The figures so far; see [`MetricsSummary`] for each.
    pub fn summary(&self) -> MetricsSummary {
        let itae = AxisFigures::from_array(self.itae.values());
        let itse = AxisFigures::from_array(self.itse.values());
        let rms_error = AxisFigures::from_array(self.square_error.values().map(|s| {
            if self.ticks == 0 {
                0.0
            } else {
                (s / self.ticks as f64).sqrt()
            }
        }));
        let max_error = AxisFigures::from_array(self.max_error);
        let isci = EffortFigures::from_array(self.isci.values());
        let overshoot_z = self.overshoot_z();
        let f_o = self.objective.epsilon * (overshoot_z + itae.z) + self.objective.kappa * isci.u;
        MetricsSummary {
            itae,
            itse,
            rms_error,
            max_error,
            isci,
            overshoot_z,
            f_o,
            max_tilt: self.min_cos_tilt.acos(),
        }
    }

    /// [%] M_p of [`MetricsSummary::overshoot_z`]; NaN when a z or z* was NaN.
    fn overshoot_z(&self) -> f64 {
        if self.ticks == 0 {
            return 0.0;
        }
        let span = (self.z_ref_max - self.z_start).abs();
        if span < MIN_STEP_SPAN {
            return 0.0;
        }
        let excess = self.z_max - self.z_ref_max;
        // max(0, excess) that keeps a NaN (f64::max would drop it).
        let excess = if excess > 0.0 || excess.is_nan() {
            excess
        } else {
            0.0
        };
        100.0 * excess / span
    }
}

/// [-] cos of the tilt, cos φ cos θ of the true attitude, clamped to [−1, 1]: the tilt
/// acos(cos φ cos θ) is the angle between the body z axis and the vertical, eq. (4)'s thrust
/// direction against the world z axis, and `metrics.max_tilt` is its largest value.
#[inline]
pub fn cos_tilt(truth: &TruthSample) -> f64 {
    cos_tilt_of(truth.position[Axis::Phi.index()].cos() * truth.position[Axis::Theta.index()].cos())
}

/// [`cos_tilt`] from cos φ · cos θ already taken (the in-process plant has them for its
/// state, which is the truth sample's attitude).
#[inline]
pub fn cos_tilt_of(cos_phi_cos_theta: f64) -> f64 {
    cos_phi_cos_theta.clamp(-1.0, 1.0)
}

/// max(m, v) that keeps a NaN once one is seen (f64::max would drop it).
#[inline]
fn sticky_min(m: f64, v: f64) -> f64 {
    if v < m || v.is_nan() {
        v
    } else {
        m
    }
}

fn sticky_max(m: f64, v: f64) -> f64 {
    if v > m || v.is_nan() {
        v
    } else {
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bus::{AXES, DT};

    const PAPER_OBJECTIVE: Objective = Objective {
        epsilon: 0.5,
        kappa: 0.1,
    };

    /// One tick's samples: true q, reference (x*, y*, z*), ψ*, (φ*, θ*), u and τ.
    fn samples(
        q: [f64; 6],
        reference: [f64; 3],
        yaw: f64,
        attitude_ref: [f64; 2],
        thrust: f64,
        torque: [f64; 3],
    ) -> (TruthSample, ReferenceSample, CommandSample) {
        (
            TruthSample {
                position: q,
                ..TruthSample::default()
            },
            ReferenceSample {
                position: reference,
                yaw,
                ..ReferenceSample::default()
            },
            CommandSample {
                thrust,
                torque,
                attitude_ref,
                ..CommandSample::default()
            },
        )
    }

    fn assert_relative(actual: f64, expected: f64, tolerance: f64, what: &str) {
        let error = ((actual - expected) / expected).abs();
        assert!(
            error <= tolerance,
            "{what}: {actual} vs {expected}, relative error {error:e}"
        );
    }

    #[test]
    fn constant_error_gives_closed_form_figures_on_every_axis() {
        const N: u64 = 10_000;
        let n = N as f64;
        for axis in AXES {
            for e in [0.37, -1.25] {
                let mut q = [0.0; 6];
                q[axis.index()] = e;
                let (truth, reference, command) =
                    samples(q, [0.0; 3], 0.0, [0.0; 2], 0.0, [0.0; 3]);
                let mut metrics = Metrics::new(PAPER_OBJECTIVE);
                for k in 0..N {
                    metrics.record(k, &truth, &reference, &command);
                }
                assert_eq!(metrics.ticks(), N);
                let s = metrics.summary();
                let name = axis.name();
                // Σ_{k<N} t_k Δt = Δt² N (N − 1) / 2.
                let time_sum = DT * DT * n * (n - 1.0) / 2.0;
                assert_relative(
                    s.itae.get(axis),
                    e.abs() * time_sum,
                    1e-12,
                    &format!("itae.{name}"),
                );
                assert_relative(
                    s.itse.get(axis),
                    e * e * time_sum,
                    1e-12,
                    &format!("itse.{name}"),
                );
                assert_relative(
                    s.rms_error.get(axis),
                    e.abs(),
                    1e-12,
                    &format!("rms_error.{name}"),
                );
                assert_eq!(s.max_error.get(axis), e.abs(), "max_error.{name}");
                for other in AXES.into_iter().filter(|&a| a != axis) {
                    for figures in [s.itae, s.itse, s.rms_error, s.max_error] {
                        assert_eq!(
                            figures.get(other),
                            0.0,
                            "{} with the error on {name}",
                            other.name()
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn isci_of_constant_inputs_is_their_square_times_duration() {
        let u = 9.6138;
        let torque = [0.012, -0.034, 0.0056];
        let (truth, reference, command) = samples([0.0; 6], [0.0; 3], 0.0, [0.0; 2], u, torque);
        let mut metrics = Metrics::new(PAPER_OBJECTIVE);
        for k in 0..10_000 {
            metrics.record(k, &truth, &reference, &command);
        }
        let isci = metrics.summary().isci;
        assert_relative(isci.u, u * u * 10.0, 1e-9, "isci.u");
        assert_relative(
            isci.tau_phi,
            torque[0] * torque[0] * 10.0,
            1e-9,
            "isci.tau_phi",
        );
        assert_relative(
            isci.tau_theta,
            torque[1] * torque[1] * 10.0,
            1e-9,
            "isci.tau_theta",
        );
        assert_relative(
            isci.tau_psi,
            torque[2] * torque[2] * 10.0,
            1e-9,
            "isci.tau_psi",
        );
    }

    /// Records a z step from `from` to `to` at tick 1000, with a response that rises linearly
    /// to `peak` at tick 2000 and settles linearly back to `to` at tick 3000.
    fn step_response(from: f64, to: f64, peak: f64) -> Metrics {
        let mut metrics = Metrics::new(PAPER_OBJECTIVE);
        for k in 0..5000_u64 {
            let z_ref = if k < 1000 { from } else { to };
            let z = match k {
                0..1000 => from,
                1000..2000 => from + (peak - from) * (k - 1000) as f64 / 1000.0,
                2000..3000 => peak + (to - peak) * (k - 2000) as f64 / 1000.0,
                _ => to,
            };
            let (truth, reference, command) = samples(
                [0.0, 0.0, z, 0.0, 0.0, 0.0],
                [0.0, 0.0, z_ref],
                0.0,
                [0.0; 2],
                9.0,
                [0.0; 3],
            );
            metrics.record(k, &truth, &reference, &command);
        }
        metrics
    }

    #[test]
    fn step_at_time_zero_counts_from_where_the_vehicle_stood() {
        let mut metrics = Metrics::new(PAPER_OBJECTIVE);
        for k in 0..3000_u64 {
            let z = if k < 1000 {
                1.5 * k as f64 / 1000.0
            } else {
                1.5 - 0.5 * (k - 1000) as f64 / 2000.0
            };
            let (truth, reference, command) = samples(
                [0.0, 0.0, z, 0.0, 0.0, 0.0],
                [0.0, 0.0, 1.0],
                0.0,
                [0.0; 2],
                9.0,
                [0.0; 3],
            );
            metrics.record(k, &truth, &reference, &command);
        }
        let overshoot = metrics.summary().overshoot_z;
        assert!((overshoot - 50.0).abs() < 0.2, "{overshoot}");
    }

    #[test]
    fn overshoot_of_unit_step_peaking_at_1_25_is_25_percent() {
        let overshoot = step_response(0.0, 1.0, 1.25).summary().overshoot_z;
        assert!((overshoot - 25.0).abs() < 1e-9, "{overshoot}");
    }

    #[test]
    fn overshoot_is_percent_of_the_step_height_from_any_start() {
        let overshoot = step_response(2.0, 5.0, 5.6).summary().overshoot_z;
        assert!((overshoot - 20.0).abs() < 1e-9, "{overshoot}");
    }

    #[test]
    fn overshoot_is_zero_without_a_rise_or_without_exceeding_the_reference() {
        // No overshoot: the response stays below the reference.
        assert_eq!(step_response(0.0, 1.0, 1.0).summary().overshoot_z, 0.0);
        // A landing: z* never rises above z*_0.
        assert_eq!(step_response(2.0, 0.0, -0.1).summary().overshoot_z, 0.0);
        // Regulation about a constant height.
        assert_eq!(step_response(1.5, 1.5, 1.7).summary().overshoot_z, 0.0);
    }

    #[test]
    fn f_o_combines_as_eq_41() {
        for objective in [
            PAPER_OBJECTIVE,
            Objective {
                epsilon: 2.0,
                kappa: 0.0,
            },
            Objective {
                epsilon: 0.0,
                kappa: 3.0,
            },
        ] {
            let mut metrics = step_response(0.0, 1.0, 1.25);
            metrics.objective = objective;
            let s = metrics.summary();
            assert!(s.overshoot_z > 0.0 && s.itae.z > 0.0 && s.isci.u > 0.0);
            let expected =
                objective.epsilon * (s.overshoot_z + s.itae.z) + objective.kappa * s.isci.u;
            assert_eq!(s.f_o, expected, "{objective:?}");
        }
        let s = step_response(0.0, 1.0, 1.25).summary();
        assert_eq!(s.f_o, 0.5 * (s.overshoot_z + s.itae.z) + 0.1 * s.isci.u);
    }

    #[test]
    fn max_tilt_is_the_largest_acos_cos_phi_cos_theta() {
        let mut metrics = Metrics::new(PAPER_OBJECTIVE);
        let (truth, reference, command) = samples(
            [0.0, 0.0, 0.0, 0.3, 0.0, 0.0],
            [0.0; 3],
            0.0,
            [0.0; 2],
            0.0,
            [0.0; 3],
        );
        metrics.record(0, &truth, &reference, &command);
        assert!(
            (metrics.summary().max_tilt - 0.3).abs() < 1e-12,
            "{}",
            metrics.summary().max_tilt
        );

        // A smaller tilt afterwards leaves the maximum; a combined one raises it.
        let (truth, ..) = samples(
            [0.0, 0.0, 0.0, 0.1, -0.1, 0.0],
            [0.0; 3],
            0.0,
            [0.0; 2],
            0.0,
            [0.0; 3],
        );
        metrics.record(1, &truth, &reference, &command);
        assert!((metrics.summary().max_tilt - 0.3).abs() < 1e-12);
        let (truth, ..) = samples(
            [0.0, 0.0, 0.0, 0.3, -0.2, 0.0],
            [0.0; 3],
            0.0,
            [0.0; 2],
            0.0,
            [0.0; 3],
        );
        metrics.record(2, &truth, &reference, &command);
        let expected = (0.3_f64.cos() * 0.2_f64.cos()).acos();
        assert!((metrics.summary().max_tilt - expected).abs() < 1e-12);
    }

    #[test]
    fn level_attitude_gives_zero_tilt_not_nan() {
        let mut metrics = Metrics::new(PAPER_OBJECTIVE);
        let (truth, reference, command) = samples([0.0; 6], [0.0; 3], 0.0, [0.0; 2], 0.0, [0.0; 3]);
        metrics.record(0, &truth, &reference, &command);
        assert_eq!(metrics.summary().max_tilt, 0.0);
    }

    #[test]
    fn attitude_errors_use_the_online_attitude_references() {
        let q = [0.0, 0.0, 0.0, 0.2, -0.1, 0.0];
        // On the references: no error although φ, θ are not zero.
        let (truth, reference, command) = samples(q, [0.0; 3], 0.0, [0.2, -0.1], 0.0, [0.0; 3]);
        assert_eq!(tracking_errors(&truth, &reference, &command), [0.0; 6]);
        let mut metrics = Metrics::new(PAPER_OBJECTIVE);
        metrics.record(1, &truth, &reference, &command);
        let s = metrics.summary();
        assert_eq!(
            (s.max_error.phi, s.max_error.theta, s.itae.phi, s.itae.theta),
            (0.0, 0.0, 0.0, 0.0)
        );

        // Off the references by 0.15 and 0.05 rad.
        let (truth, reference, command) = samples(q, [0.0; 3], 0.0, [0.05, -0.15], 0.0, [0.0; 3]);
        let mut metrics = Metrics::new(PAPER_OBJECTIVE);
        metrics.record(1, &truth, &reference, &command);
        let s = metrics.summary();
        assert!(
            (s.max_error.phi - 0.15).abs() < 1e-15,
            "{}",
            s.max_error.phi
        );
        assert!(
            (s.max_error.theta - 0.05).abs() < 1e-15,
            "{}",
            s.max_error.theta
        );
    }

    #[test]
    fn position_and_yaw_errors_use_the_planned_reference() {
        let q = [1.0, 2.0, 3.0, 0.0, 0.0, 0.5];
        let (truth, reference, command) =
            samples(q, [0.5, 2.5, 3.0], 0.25, [0.0; 2], 0.0, [0.0; 3]);
        assert_eq!(
            tracking_errors(&truth, &reference, &command),
            [0.5, -0.5, 0.0, 0.0, 0.0, 0.25]
        );
    }

    /// A NaN figure is written as null and read back as NaN, so that a run whose attitude
    /// reference was NaN (the controller's to send) still gives its report.
    #[test]
    fn a_nan_figure_is_null_in_json_and_reads_back_as_nan() {
        let mut summary = step_response(0.0, 1.0, 1.25).summary();
        summary.itae.phi = f64::NAN;
        summary.f_o = f64::NAN;
        let json = serde_json::to_string(&summary).unwrap();
        assert!(json.contains("\"phi\":null"), "{json}");
        let back: MetricsSummary = serde_json::from_str(&json).unwrap();
        assert!(back.itae.phi.is_nan() && back.f_o.is_nan());
        assert_eq!(back.itae.z, summary.itae.z);
        assert_eq!(back.rms_error, summary.rms_error);
    }

    #[test]
    fn summary_json_has_exactly_the_contract_keys() {
        let summary = step_response(0.0, 1.0, 1.25).summary();
        let json = serde_json::to_value(summary).unwrap();
        let keys = |v: &serde_json::Value| {
            let mut k: Vec<String> = v.as_object().expect("an object").keys().cloned().collect();
            k.sort();
            k
        };
        let sorted = |names: &[&str]| {
            let mut k: Vec<String> = names.iter().map(|s| s.to_string()).collect();
            k.sort();
            k
        };
        assert_eq!(
            keys(&json),
            sorted(&[
                "itae",
                "itse",
                "rms_error",
                "max_error",
                "isci",
                "overshoot_z",
                "f_o",
                "max_tilt"
            ])
        );
        let axes: Vec<&str> = AXES.iter().map(|a| a.name()).collect();
        assert_eq!(
            sorted(&axes),
            sorted(&["x", "y", "z", "phi", "theta", "psi"])
        );
        for key in ["itae", "itse", "rms_error", "max_error"] {
            assert_eq!(keys(&json[key]), sorted(&axes), "{key}");
        }
        assert_eq!(
            keys(&json["isci"]),
            sorted(&["u", "tau_phi", "tau_theta", "tau_psi"])
        );
        for key in ["overshoot_z", "f_o", "max_tilt"] {
            assert!(json[key].is_f64(), "{key}");
        }
        let back: MetricsSummary = serde_json::from_value(json).unwrap();
        assert_eq!(back, summary);
    }

    #[test]
    fn no_ticks_gives_all_zero_figures() {
        let metrics = Metrics::new(PAPER_OBJECTIVE);
        assert_eq!(metrics.ticks(), 0);
        let s = metrics.summary();
        let zero = AxisFigures::from_array([0.0; 6]);
        assert_eq!(
            (s.itae, s.itse, s.rms_error, s.max_error),
            (zero, zero, zero, zero)
        );
        assert_eq!(s.isci, EffortFigures::from_array([0.0; 4]));
        assert_eq!((s.overshoot_z, s.f_o, s.max_tilt), (0.0, 0.0, 0.0));
    }

    #[test]
    fn nan_error_stays_visible() {
        let mut metrics = Metrics::new(PAPER_OBJECTIVE);
        let (truth, reference, command) =
            samples([0.0; 6], [0.0, 0.0, 1.0], 0.0, [0.0; 2], 9.0, [0.0; 3]);
        metrics.record(0, &truth, &reference, &command);
        let (bad, ..) = samples(
            [0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0],
            [0.0; 3],
            0.0,
            [0.0; 2],
            0.0,
            [0.0; 3],
        );
        let (_, step, _) = samples([0.0; 6], [0.0, 0.0, 2.0], 0.0, [0.0; 2], 0.0, [0.0; 3]);
        metrics.record(1, &bad, &step, &command);
        for k in 2..10 {
            metrics.record(k, &truth, &step, &command);
        }
        let s = metrics.summary();
        assert!(
            s.itae.z.is_nan()
                && s.itse.z.is_nan()
                && s.rms_error.z.is_nan()
                && s.max_error.z.is_nan()
        );
        assert!(s.overshoot_z.is_nan() && s.f_o.is_nan());
        assert_eq!(s.itae.x, 0.0);
    }

    #[test]
    fn non_finite_inputs_are_left_out_of_isci() {
        // a command corrupted in transit (the plant rejects it) is not control effort; the
        // recorder counts such ticks, and a controller that diverges ends the run instead
        let mut metrics = Metrics::new(PAPER_OBJECTIVE);
        for (k, u) in [1.0, f64::INFINITY, f64::NAN, 1.0].into_iter().enumerate() {
            let (truth, reference, command) =
                samples([0.0; 6], [0.0; 3], 0.0, [0.0; 2], u, [0.0; 3]);
            metrics.record(k as u64, &truth, &reference, &command);
        }
        assert_eq!(metrics.summary().isci.u, 2.0 * bus::DT);
    }

    #[test]
    fn figures_index_by_axis_in_eq_2_order() {
        let a = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let figures = AxisFigures::from_array(a);
        for axis in AXES {
            assert_eq!(figures.get(axis), a[axis.index()]);
        }
        assert_eq!(figures.to_array(), a);
        let e = EffortFigures::from_array([1.0, 2.0, 3.0, 4.0]);
        assert_eq!(
            (e.u, e.tau_phi, e.tau_theta, e.tau_psi),
            (1.0, 2.0, 3.0, 4.0)
        );
        assert_eq!(e.to_array(), [1.0, 2.0, 3.0, 4.0]);
    }

    #[test]
    fn compensated_sum_keeps_the_digits_of_a_long_run() {
        // 10⁷ terms, as a three-hour run has ticks: a naive sum of 0.1 drifts far past 1e-15.
        let mut sum = CompensatedSums::<1>::ZERO;
        for _ in 0..10_000_000 {
            sum.add([0.1]);
        }
        assert_relative(sum.values()[0], 1e6, 1e-15, "Σ 0.1");
    }
}
