//! The mixer: the inverse of eq. (1), from thrust u and generalised torques τ_η to four
//! rotor speed commands, with saturation.
//!
//! The generalised torques of eq. (26) become body torques τ_b = W(η)⁻ᵀ τ_η (the plant
//! applies τ_η = Wᵀ τ_b, with the W of its model: [`TorqueFrame`]), then, with F_i = k_f ω_i² and τ_Mi = s_i k_m ω_i²:
//! F₁ + F₃ = (u + τ_ψ k_f/k_m) / 2, F₂ + F₄ = (u − τ_ψ k_f/k_m) / 2,
//! F₃ − F₁ = τ_θ / l, F₂ − F₄ = τ_φ / l.
//!
//! Beyond the rotors' range the demand is reduced by priority, never by clipping rotors one
//! by one (see [`rotor_forces_at`]); [`mix_at`] also returns the thrust and torques the
//! reduced demand realises, for a controller's anti-windup.
//!
//! References: Yañez-Badillo et al., Mathematics 2021, 9(19), 2367, eq. (1).

use bus::{RotorParams, NUM_ROTORS};
use frames::kinematics::TiltTrig;
use nalgebra::Vector3;
use scenario::PlantModel;

/// Where generalised torques τ_η and body torques τ_b convert: the plant model's W(η) at
/// the measured roll and pitch. The cosine that makes W singular (cos θ under `paper`,
/// cos φ under `rigid-body`) is kept at least 1e-3, so that a vehicle near the singularity
/// gets finite torques.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorqueFrame {
    model: PlantModel,
    trig: TiltTrig,
}

impl TorqueFrame {
    #[inline]
    pub fn new(model: PlantModel, trig: TiltTrig) -> Self {
        let mut trig = trig;
        match model {
            PlantModel::Paper => trig.ctheta = trig.ctheta.max(1e-3),
            PlantModel::RigidBody => trig.cphi = trig.cphi.max(1e-3),
        }
        Self { model, trig }
    }

    /// τ_b = W⁻ᵀ τ_η.
    #[inline]
    pub fn body(&self, generalised: &[f64; 3]) -> Vector3<f64> {
        self.trig.rate_matrix_inverse(self.model).transpose() * Vector3::from(*generalised)
    }

    /// τ_η = Wᵀ τ_b.
    #[inline]
    pub fn generalised(&self, body: &Vector3<f64>) -> Vector3<f64> {
        self.trig.rate_matrix(self.model).transpose() * body
    }
}

/// Rotor speeds for u [N] and generalised torques τ_η [N m] of `model` at roll φ, pitch θ,
/// inside [ω_min, ω_max]. Returns the speeds and whether the demand had to be reduced.
pub fn rotor_speeds(
    thrust: f64,
    torque: &[f64; 3],
    model: PlantModel,
    roll: f64,
    pitch: f64,
    rotors: &RotorParams,
    arm: f64,
) -> ([f64; NUM_ROTORS], bool) {
    let frame = TorqueFrame::new(model, TiltTrig::of(roll, pitch));
    rotor_speeds_at(thrust, torque, &frame, rotors, arm)
}

/// What the mixer commands and what eq. (1) makes of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mixed {
    /// [rad/s] rotor speed commands, inside [ω_min, ω_max].
    pub speed: [f64; NUM_ROTORS],
    /// Whether the demand had to be reduced to fit the rotors.
    pub saturated: bool,
    /// [N] the thrust u these speeds give (eq. 1), the demand where it was not reduced.
    pub thrust: f64,
    /// [N m] the generalised torques τ_η = Wᵀ τ_b these speeds give at this attitude.
    pub torque: [f64; 3],
}

/// The mixer with what its rotor speeds realise in steady state (no motor lag): the
/// thrust and generalised torques a controller can integrate for anti-windup.
#[inline]
pub fn mix_at(
    thrust: f64,
    torque: &[f64; 3],
    frame: &TorqueFrame,
    rotors: &RotorParams,
    arm: f64,
) -> Mixed {
    let (force, saturated) = rotor_forces_at(thrust, torque, frame, rotors, arm);
    let speed = speeds_of(&force, rotors);
    if !saturated {
        return Mixed {
            speed,
            saturated,
            thrust,
            torque: *torque,
        };
    }
    let yaw: f64 = (0..NUM_ROTORS)
        .map(|i| RotorParams::SPIN[i] * force[i])
        .sum();
    let body = Vector3::new(
        (force[1] - force[3]) * arm,
        (force[2] - force[0]) * arm,
        yaw * rotors.k_drag / rotors.k_thrust,
    );
    let generalised = frame.generalised(&body);
    Mixed {
        speed,
        saturated,
        thrust: force.iter().sum(),
        torque: generalised.into(),
    }
}

/// [`rotor_speeds`] with the torque frame already at hand.
#[inline]
pub fn rotor_speeds_at(
    thrust: f64,
    torque: &[f64; 3],
    frame: &TorqueFrame,
    rotors: &RotorParams,
    arm: f64,
) -> ([f64; NUM_ROTORS], bool) {
    let (force, saturated) = rotor_forces_at(thrust, torque, frame, rotors, arm);
    (speeds_of(&force, rotors), saturated)
}

/// ω_i = √(F_i / k_f); the allocation keeps every F_i inside [F_min, F_max], the clamp
/// only guards against rounding at the ends.
#[inline]
fn speeds_of(force: &[f64; NUM_ROTORS], rotors: &RotorParams) -> [f64; NUM_ROTORS] {
    // one division for the four, not one each
    let per_k_thrust = 1.0 / rotors.k_thrust;
    force.map(|f| {
        (f.max(0.0) * per_k_thrust)
            .sqrt()
            .clamp(rotors.omega_min, rotors.omega_max)
    })
}

/// The rotor thrusts F_i [N] of [`rotor_speeds_at`], each inside
/// [F_min, F_max] = [k_f ω_min², k_f ω_max²], and whether the demand had to be reduced.
///
/// Inside the limits this is the exact inverse of eq. (1). Beyond them the demand is
/// reduced by priority. Clipping each rotor's speed alone, as this mixer once did, throws
/// the torques away exactly when they matter: at a take-off demand above the rotors'
/// total thrust all four sit at ω_max and τ_φ = τ_θ = 0, and a yaw demand (worth
/// k_f/k_m = 62.5 N of pair difference per N m) drove the rotors to [ω_max, 0, ω_max, 0],
/// which keeps only yaw. The priorities, in order:
///
/// 1. roll and pitch, scaled down together (keeping their direction) if their spread
///    exceeds F_max − F_min: the attitude is what keeps the vehicle flying;
/// 2. the collective thrust u/4, lowered where the differential would push a rotor past
///    F_max (near full power the thrust gives way), but never raised where it would push
///    one below F_min: there roll and pitch shrink instead, because thrust added for
///    attitude lifts the vehicle against its height loop;
/// 3. yaw, scaled down to what the rotors have left (yaw enters eq. 4's translation not
///    at all).
///
/// The speeds are never clipped after this, so eq. (1) realises exactly the reduced
/// demand. A non-finite demand gives every rotor F_min (and counts as saturated).
#[inline]
pub fn rotor_forces_at(
    thrust: f64,
    torque: &[f64; 3],
    frame: &TorqueFrame,
    rotors: &RotorParams,
    arm: f64,
) -> ([f64; NUM_ROTORS], bool) {
    let f_min = rotors.k_thrust * rotors.omega_min * rotors.omega_min;
    let f_max = rotors.k_thrust * rotors.omega_max * rotors.omega_max;
    let body = frame.body(torque);
    if !(thrust.is_finite() && body.iter().all(|t| t.is_finite())) {
        return ([f_min; NUM_ROTORS], true);
    }
    let mut saturated = false;

    // roll and pitch: F₂ − F₄ = τ_φ / l, F₃ − F₁ = τ_θ / l, split evenly about the collective
    let half_per_arm = 0.5 / arm;
    let mut roll = body.x * half_per_arm;
    let mut pitch = body.y * half_per_arm;
    let range = f_max - f_min;
    let spread = 2.0 * roll.abs().max(pitch.abs());
    if spread > range {
        let scale = range / spread;
        roll *= scale;
        pitch *= scale;
        saturated = true;
    }
    let mut differential = [-pitch, roll, pitch, -roll];

    // collective u / 4: lowered where the differential would push a rotor past F_max (the
    // thrust gives way to roll and pitch near full power), kept where it would push one
    // below F_min (roll and pitch give way: raising the thrust for them lifts the vehicle)
    let (lowest, highest) = differential
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &d| {
            (lo.min(d), hi.max(d))
        });
    let wanted = 0.25 * thrust;
    let mut collective = wanted.min(f_max - highest);
    if collective + lowest < f_min {
        collective = collective.max(f_min);
        if lowest < 0.0 {
            // the differential is symmetric (lowest = −highest): shrink it to fit above F_min
            let scale = (collective - f_min) / -lowest;
            for d in differential.iter_mut() {
                *d *= scale;
            }
        }
        saturated = true;
    }
    saturated |= collective != wanted;

    // yaw: Σ s_i F_i = τ_ψ k_f / k_m, as much of it as fits
    let yaw = 0.25 * body.z * rotors.k_thrust / rotors.k_drag;
    let mut share: f64 = 1.0;
    for (d, s) in differential.iter().zip(RotorParams::SPIN) {
        let (base, y) = (collective + d, s * yaw);
        if y == 0.0 {
            continue;
        }
        if base + y > f_max {
            share = share.min((f_max - base) / y);
        } else if base + y < f_min {
            share = share.min((f_min - base) / y);
        }
    }
    let share = share.max(0.0);
    if share < 1.0 {
        saturated = true;
    }
    // in range by construction; the clamp only removes rounding at the ends
    let mut force = [0.0; NUM_ROTORS];
    for ((f, d), s) in force.iter_mut().zip(differential).zip(RotorParams::SPIN) {
        *f = (collective + d + share * s * yaw).clamp(f_min, f_max);
    }
    (force, saturated)
}

#[cfg(test)]
mod tests {
    use super::*;

    const ARM: f64 = 0.25;

    /// Thrust and body torques of eq. (1) for rotor thrusts F_i.
    fn eq_1(force: &[f64; NUM_ROTORS], rotors: &RotorParams) -> (f64, Vector3<f64>) {
        let yaw: f64 = (0..NUM_ROTORS)
            .map(|i| RotorParams::SPIN[i] * force[i])
            .sum();
        (
            force.iter().sum(),
            Vector3::new(
                (force[1] - force[3]) * ARM,
                (force[2] - force[0]) * ARM,
                yaw * rotors.k_drag / rotors.k_thrust,
            ),
        )
    }

    fn level() -> TorqueFrame {
        TorqueFrame::new(PlantModel::Paper, TiltTrig::of(0.0, 0.0))
    }

    #[test]
    fn the_allocation_stays_in_range_and_never_reverses_or_grows_a_torque() {
        let rotors = RotorParams::default();
        let f_max = rotors.max_rotor_thrust();
        let f_min = rotors.k_thrust * rotors.omega_min * rotors.omega_min;
        let grid = [-3.0, -0.4, 0.0, 0.05, 2.0];
        let mut reduced = 0;
        for &u in &[0.0, 2.0, 9.6, 20.0, 31.0, 45.0] {
            for &tx in &grid {
                for &ty in &grid {
                    for &tz in &[-1.0, -0.05, 0.0, 0.1] {
                        let (force, saturated) =
                            rotor_forces_at(u, &[tx, ty, tz], &level(), &rotors, ARM);
                        assert!(
                            force.iter().all(|f| (f_min..=f_max + 1e-12).contains(f)),
                            "u {u} τ {tx} {ty} {tz}: {force:?}"
                        );
                        let (thrust, body) = eq_1(&force, &rotors);
                        let asked = Vector3::new(tx, ty, tz);
                        for j in 0..3 {
                            let (r, a) = (body[j], asked[j]);
                            assert!(
                                r * a >= -1e-12 && r.abs() <= a.abs() + 1e-9,
                                "u {u} τ {asked:?}: axis {j} realised {r}"
                            );
                        }
                        // the thrust only gives way near full power, never grows
                        assert!(thrust <= u.max(4.0 * f_min) + 1e-9, "u {u} → {thrust}");
                        let exact = (thrust - u).abs() < 1e-9 && (body - asked).norm() < 1e-9;
                        assert_eq!(saturated, !exact, "u {u} τ {asked:?}");
                        reduced += usize::from(saturated);
                    }
                }
            }
        }
        assert!(reduced > 100);
    }

    #[test]
    fn at_low_thrust_roll_and_pitch_shrink_instead_of_lifting_the_vehicle() {
        let rotors = RotorParams::default();
        let (force, saturated) = rotor_forces_at(2.0, &[1.0, 0.0, 0.0], &level(), &rotors, ARM);
        assert!(saturated);
        let (thrust, body) = eq_1(&force, &rotors);
        assert!((thrust - 2.0).abs() < 1e-12);
        // all of pair 2-4's 1 N on rotor 2: (u/2) l
        assert!((body.x - 0.25).abs() < 1e-12, "τ_φ {}", body.x);
    }

    #[test]
    fn yaw_gives_way_to_thrust_roll_and_pitch() {
        let rotors = RotorParams::default();
        let (force, saturated) = rotor_forces_at(9.6, &[0.2, -0.1, 2.0], &level(), &rotors, ARM);
        assert!(saturated);
        let (thrust, body) = eq_1(&force, &rotors);
        assert!((thrust - 9.6).abs() < 1e-12);
        assert!((body.x - 0.2).abs() < 1e-12 && (body.y + 0.1).abs() < 1e-12);
        assert!(body.z > 0.0 && body.z < 0.16, "τ_ψ {}", body.z);
    }

    #[test]
    fn mix_at_reports_what_eq_1_makes_of_its_speeds() {
        for model in [PlantModel::Paper, PlantModel::RigidBody] {
            mix_at_reports_what_eq_1_makes_of_its_speeds_under(model);
        }
    }

    fn mix_at_reports_what_eq_1_makes_of_its_speeds_under(model: PlantModel) {
        let rotors = RotorParams::default();
        let trig = TiltTrig::of(0.2, -0.3);
        let at = TorqueFrame::new(model, trig);
        for (u, torque) in [(9.6, [0.05, -0.02, 0.01]), (40.0, [0.6, -1.5, 0.3])] {
            let m = mix_at(u, &torque, &at, &rotors, ARM);
            let force = m.speed.map(|w| rotors.k_thrust * w * w);
            let (thrust, body) = eq_1(&force, &rotors);
            let tau = trig.rate_matrix(model).transpose() * body;
            assert!(
                (m.thrust - thrust).abs() < 1e-9,
                "u {u}: {} vs {thrust}",
                m.thrust
            );
            assert!(
                (Vector3::from(m.torque) - tau).norm() < 1e-9,
                "τ {torque:?}"
            );
            assert_eq!(m.saturated, u > 20.0);
        }
    }

    #[test]
    fn a_non_finite_demand_stops_the_rotors() {
        let rotors = RotorParams::default();
        for (u, torque) in [(f64::NAN, [0.0; 3]), (9.6, [0.0, f64::INFINITY, 0.0])] {
            let (speed, saturated) = rotor_speeds_at(u, &torque, &level(), &rotors, ARM);
            assert!(saturated);
            assert_eq!(speed, [rotors.omega_min; NUM_ROTORS]);
        }
    }
}
