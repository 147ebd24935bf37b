//! The mixer: the inverse of eq. (1), from thrust u and generalised torques τ_η to four
//! rotor speed commands, with saturation.
//!
//! The generalised torques of eq. (26) become body torques τ_b = W(η)⁻ᵀ τ_η (the plant
//! applies τ_η = Wᵀ τ_b), then, with F_i = k_f ω_i² and τ_Mi = s_i k_m ω_i²:
//! F₁ + F₃ = (u + τ_ψ k_f/k_m) / 2, F₂ + F₄ = (u − τ_ψ k_f/k_m) / 2,
//! F₃ − F₁ = τ_θ / l, F₂ − F₄ = τ_φ / l.
//!
//! References: Yañez-Badillo et al., Mathematics 2021, 9(19), 2367, eq. (1).

use bus::kinematics::euler_rate_matrix_inverse;
use bus::{RotorParams, NUM_ROTORS};
use nalgebra::Vector3;

/// Rotor speeds for u [N] and generalised torques τ_η [N m] at roll φ, pitch θ, clipped
/// to [ω_min, ω_max]. Returns the speeds and whether any was clipped.
pub fn rotor_speeds(
    thrust: f64,
    torque: &[f64; 3],
    roll: f64,
    pitch: f64,
    rotors: &RotorParams,
    arm: f64,
) -> ([f64; NUM_ROTORS], bool) {
    let (sphi, cphi) = roll.sin_cos();
    let (stheta, ctheta) = pitch.sin_cos();
    rotor_speeds_at(thrust, torque, [sphi, cphi, stheta, ctheta], rotors, arm)
}

/// [`rotor_speeds`] with (sin φ, cos φ, sin θ, cos θ) already at hand.
#[inline]
pub fn rotor_speeds_at(
    thrust: f64,
    torque: &[f64; 3],
    [sphi, cphi, stheta, ctheta]: [f64; 4],
    rotors: &RotorParams,
    arm: f64,
) -> ([f64; NUM_ROTORS], bool) {
    let w_inv = euler_rate_matrix_inverse(sphi, cphi, stheta, ctheta.max(1e-3));
    let body = w_inv.transpose() * Vector3::from(*torque);
    let yaw_as_force = body.z * rotors.k_thrust / rotors.k_drag;
    let pair13 = 0.5 * (thrust + yaw_as_force);
    let pair24 = 0.5 * (thrust - yaw_as_force);
    let force = [
        0.5 * (pair13 - body.y / arm),
        0.5 * (pair24 + body.x / arm),
        0.5 * (pair13 + body.y / arm),
        0.5 * (pair24 - body.x / arm),
    ];
    let mut speed = [0.0; NUM_ROTORS];
    let mut saturated = false;
    for i in 0..NUM_ROTORS {
        let wanted = (force[i].max(0.0) / rotors.k_thrust).sqrt();
        let clipped = if wanted.is_nan() {
            rotors.omega_min
        } else {
            wanted.clamp(rotors.omega_min, rotors.omega_max)
        };
        saturated |= clipped != wanted || force[i] < 0.0;
        speed[i] = clipped;
    }
    (speed, saturated)
}
