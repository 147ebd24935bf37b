//! The disturbances of Section 4, each active over its window [start, end) of the scenario:
//! vibrating forces eq. (32), ground effect eqs. (35)–(40), wind-gust torques eq. (46) with
//! Table 5, and the mass variation eqs. (48)–(49).
//!
//! A disturbance depends on (t, state, applied thrust) and acts in the world frame (forces)
//! or in generalised coordinates (torques). Time-dependent terms use absolute time t, as the
//! paper writes them.
//!
//! References: Yañez-Badillo et al., Mathematics 2021, 9(19), 2367, Sections 4.1–4.5.

use nalgebra::Vector3;
use scenario::{Disturbance, GustAxis, MAX_GUST_TERMS};
use std::f64::consts::PI;

/// What the disturbances apply at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Applied {
    /// [N] world-frame ζ of eq. (4), ground effect included.
    pub force: Vector3<f64>,
    /// [N] the ground-effect part ξ_z of eq. (40).
    pub ground_effect: f64,
    /// [N m] generalised ξ_η of eq. (5).
    pub torque: Vector3<f64>,
    /// [kg] true mass, eq. (48).
    pub mass: f64,
}

/// Eq. (46) for one axis, in fixed-size storage.
#[derive(Debug, Clone, Copy)]
struct GustTerms {
    static_torque: f64,
    len: usize,
    amplitude: [f64; MAX_GUST_TERMS],
    omega: [f64; MAX_GUST_TERMS],
    phase: [f64; MAX_GUST_TERMS],
}

impl GustTerms {
    fn new(spec: &GustAxis) -> Self {
        let mut terms = GustTerms {
            static_torque: spec.static_torque,
            len: spec.amplitude.len().min(MAX_GUST_TERMS),
            amplitude: [0.0; MAX_GUST_TERMS],
            omega: [0.0; MAX_GUST_TERMS],
            phase: [0.0; MAX_GUST_TERMS],
        };
        for i in 0..terms.len {
            terms.amplitude[i] = spec.amplitude[i];
            terms.omega[i] = PI * spec.omega_over_pi[i];
            terms.phase[i] = spec.phase[i];
        }
        terms
    }

    /// Eq. (46): ξ_η(t) = d_w^s + Σ_σ A_σ sin(ω_σ t + φ_σ).
    fn at(&self, t: f64) -> f64 {
        let mut sum = self.static_torque;
        for i in 0..self.len {
            sum += self.amplitude[i] * (self.omega[i] * t + self.phase[i]).sin();
        }
        sum
    }
}

#[derive(Debug, Clone)]
enum Kind {
    Vibration {
        amplitude: [f64; 3],
        omega: [f64; 3],
        phase: [f64; 3],
        /// The axis whose sine each axis takes: itself, or an earlier one with the same ω
        /// and phase (Exp. 1 shakes all three at one frequency), whose sine is the same.
        sine_of: [usize; 3],
    },
    GroundEffect {
        rho: f64,
        rotor_radius: f64,
        rotor_height: f64,
    },
    /// Boxed: three axes of fixed-size terms are large beside the other kinds.
    WindGust { axes: Box<[GustTerms; 3]> },
    MassVariation {
        a: f64,
        b: f64,
        c: f64,
        d: f64,
        sigma: f64,
        switch_time: f64,
    },
}

#[derive(Debug, Clone)]
struct Active {
    start: f64,
    end: f64,
    kind: Kind,
}

/// The time-only part of [`Applied`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeTerms {
    /// [N] world-frame forces (vibration).
    pub force: Vector3<f64>,
    /// [N m] generalised torques (gusts).
    pub torque: Vector3<f64>,
    /// [kg] true mass.
    pub mass: f64,
}

impl TimeTerms {
    /// Adds the ground effect ξ_z.
    #[inline]
    pub fn with_ground_effect(self, ground_effect: f64) -> Applied {
        Applied {
            force: self.force + Vector3::new(0.0, 0.0, ground_effect),
            ground_effect,
            torque: self.torque,
            mass: self.mass,
        }
    }
}

/// Every disturbance of a scenario, built once; evaluation does not allocate.
#[derive(Debug, Clone, Default)]
pub struct Disturbances {
    active: Vec<Active>,
}

impl Disturbances {
    pub fn new(specs: &[Disturbance]) -> Self {
        let active = specs
            .iter()
            .map(|d| {
                let (start, end) = d.window();
                let kind = match d {
                    Disturbance::Vibration {
                        amplitude,
                        omega,
                        phase,
                        ..
                    } => Kind::Vibration {
                        amplitude: *amplitude,
                        omega: *omega,
                        phase: *phase,
                        sine_of: shared_sines(omega, phase),
                    },
                    Disturbance::GroundEffect {
                        rho,
                        rotor_radius,
                        rotor_height,
                        ..
                    } => Kind::GroundEffect {
                        rho: *rho,
                        rotor_radius: *rotor_radius,
                        rotor_height: *rotor_height,
                    },
                    Disturbance::WindGust {
                        phi, theta, psi, ..
                    } => Kind::WindGust {
                        axes: Box::new([
                            GustTerms::new(phi),
                            GustTerms::new(theta),
                            GustTerms::new(psi),
                        ]),
                    },
                    Disturbance::MassVariation {
                        a,
                        b,
                        c,
                        d,
                        sigma,
                        switch_time,
                        ..
                    } => Kind::MassVariation {
                        a: *a,
                        b: *b,
                        c: *c,
                        d: *d,
                        sigma: *sigma,
                        switch_time: *switch_time,
                    },
                };
                Active { start, end, kind }
            })
            .collect();
        Self { active }
    }

    /// Everything applied at time t for height z, tilt factor cos θ cos φ and commanded
    /// thrust u, on a vehicle of nominal mass `nominal_mass`.
    pub fn at(&self, t: f64, z: f64, tilt_factor: f64, thrust: f64, nominal_mass: f64) -> Applied {
        self.time_terms(t, nominal_mass)
            .with_ground_effect(self.ground_effect(t, z, tilt_factor, thrust))
    }

    /// The disturbances that depend on time only (vibration, gusts, mass), which the
    /// integrator evaluates once per distinct stage time.
    pub fn time_terms(&self, t: f64, nominal_mass: f64) -> TimeTerms {
        let mut terms = TimeTerms {
            force: Vector3::zeros(),
            torque: Vector3::zeros(),
            mass: nominal_mass,
        };
        for d in &self.active {
            if t < d.start || t >= d.end {
                continue;
            }
            match &d.kind {
                Kind::Vibration {
                    amplitude,
                    omega,
                    phase,
                    sine_of,
                } => {
                    let mut sine = [0.0; 3];
                    for j in 0..3 {
                        sine[j] = if sine_of[j] == j {
                            (omega[j] * t + phase[j]).sin()
                        } else {
                            sine[sine_of[j]]
                        };
                        terms.force[j] += amplitude[j] * sine[j];
                    }
                }
                Kind::WindGust { axes } => {
                    for (j, axis) in axes.iter().enumerate() {
                        terms.torque[j] += axis.at(t);
                    }
                }
                Kind::MassVariation {
                    a,
                    b,
                    c,
                    d,
                    sigma,
                    switch_time,
                } => {
                    terms.mass += mass_variation(*a, *b, *c, *d, *sigma, *switch_time, t);
                }
                Kind::GroundEffect { .. } => {}
            }
        }
        terms
    }

    /// The ground-effect force ξ_z at time t (it depends on the state and the thrust).
    #[inline]
    pub fn ground_effect(&self, t: f64, z: f64, tilt_factor: f64, thrust: f64) -> f64 {
        let mut xi = 0.0;
        for d in &self.active {
            if let Kind::GroundEffect {
                rho,
                rotor_radius,
                rotor_height,
            } = &d.kind
            {
                if t >= d.start && t < d.end {
                    xi += ground_effect(*rho, *rotor_radius, z + rotor_height, thrust, tilt_factor);
                }
            }
        }
        xi
    }
}

/// Eq. (32): ξ_j = A_j sin(ω_j t) (plus an optional phase).
#[inline]
pub fn vibration(amplitude: f64, omega: f64, phase: f64, t: f64) -> f64 {
    amplitude * (omega * t + phase).sin()
}

/// For each axis of a vibration, the first axis with bit for bit the same ω and phase: the
/// argument ω t + φ of eq. (32), and so its sine, is then the same on both.
fn shared_sines(omega: &[f64; 3], phase: &[f64; 3]) -> [usize; 3] {
    let same = |i: usize, j: usize| {
        omega[i].to_bits() == omega[j].to_bits() && phase[i].to_bits() == phase[j].to_bits()
    };
    std::array::from_fn(|j| (0..j).find(|&i| same(i, j)).unwrap_or(j))
}

/// Eqs. (35)–(40): the extra lift near the ground, ξ_z = u_r ρ cθ cφ (r / 4 z_r)² with
/// u_r = u / (1 − ρ (r / 4 z_r)²) from eq. (36).
///
/// z_r is the rotor's height above the ground: the paper's z_r = 0.1 m is read as the rotor
/// height when the vehicle stands on the ground, so z_r = z + 0.1 m (docs/paper-notes.md). The
/// scenario check keeps ρ (r / 4 z_r)² below 0.9 at z = 0; z_r is not allowed below the
/// standing height, so the ratio never grows past that.
#[inline]
pub fn ground_effect(
    rho: f64,
    rotor_radius: f64,
    rotor_z: f64,
    thrust: f64,
    tilt_factor: f64,
) -> f64 {
    let ratio = rotor_radius / (4.0 * rotor_z);
    let k = rho * ratio * ratio;
    let real_thrust = thrust / (1.0 - k);
    real_thrust * k * tilt_factor
}

/// Eq. (49): M_Δ(t), a Gaussian bump centred at a plus b before `switch_time`, one centred at
/// c plus d after it, each with amplitude 1/√(2π σ²) and exponent −((t − centre)/(2σ))².
#[inline]
pub fn mass_variation(a: f64, b: f64, c: f64, d: f64, sigma: f64, switch_time: f64, t: f64) -> f64 {
    let peak = 1.0 / (2.0 * PI * sigma * sigma).sqrt();
    let (centre, offset) = if t < switch_time { (a, b) } else { (c, d) };
    let s = (t - centre) / (2.0 * sigma);
    peak * (-s * s).exp() + offset
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ground_effect_fades_with_height() {
        // Exp. 2 data: ρ = 10, r = 0.1 m, z_r = z + 0.1 m. On the ground ρ(r/4z_r)² = 0.625,
        // so the real thrust is u / 0.375 and ξ_z = u · 0.625 / 0.375.
        let on_ground = ground_effect(10.0, 0.1, 0.1, 9.0, 1.0);
        assert!((on_ground - 9.0 * 0.625 / 0.375).abs() < 1e-12);
        let high = ground_effect(10.0, 0.1, 2.1, 9.0, 1.0);
        assert!(high > 0.0 && high < 0.01 * on_ground);
    }

    #[test]
    fn mass_variation_follows_eq_49() {
        let m = |t| mass_variation(20.25, 0.0, 19.55, 0.7, 0.4, 20.4, t);
        assert!(m(0.0) < 1e-50);
        let peak = 1.0 / (2.0 * PI * 0.16_f64).sqrt();
        assert!((m(20.25) - peak).abs() < 1e-12);
        assert!((m(100.0) - 0.7).abs() < 1e-12);
    }

    /// Axes with the same ω and phase share one sine, and each still gets eq. (32) bit for
    /// bit.
    #[test]
    fn vibrating_axes_that_share_a_frequency_share_a_sine() {
        let (amplitude, omega, phase) = ([1.0, 1.5, 2.0], [10.0, 7.0, 10.0], [0.0, 0.5, 0.0]);
        assert_eq!(shared_sines(&omega, &phase), [0, 1, 0]);
        assert_eq!(shared_sines(&[10.0; 3], &[0.0, -0.0, 0.0]), [0, 1, 0]);
        let d = Disturbances::new(&[Disturbance::Vibration {
            start: 0.0,
            end: None,
            amplitude,
            omega,
            phase,
        }]);
        for t in [0.0, 0.0125, 12.5, 44.999] {
            let force = d.time_terms(t, 0.98).force;
            for j in 0..3 {
                let alone = 0.0 + vibration(amplitude[j], omega[j], phase[j], t);
                assert_eq!(force[j].to_bits(), alone.to_bits(), "t {t} axis {j}");
            }
        }
    }

    #[test]
    fn windows_switch_disturbances_on_and_off() {
        let d = Disturbances::new(&[Disturbance::Vibration {
            start: 12.0,
            end: Some(20.0),
            amplitude: [1.0, 1.0, 2.0],
            omega: [10.0; 3],
            phase: [0.0; 3],
        }]);
        assert_eq!(d.at(11.9, 1.0, 1.0, 9.6, 0.98).force, Vector3::zeros());
        let on = d.at(12.1, 1.0, 1.0, 9.6, 0.98).force;
        assert!((on.z - 2.0 * (10.0_f64 * 12.1).sin()).abs() < 1e-12);
        assert_eq!(d.at(20.0, 1.0, 1.0, 9.6, 0.98).force, Vector3::zeros());
    }
}
