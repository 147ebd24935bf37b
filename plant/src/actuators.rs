//! The rotors of the `rotors` fidelity: eq. (1) from rotor speeds to thrust and body
//! torques, and a first-order motor lag from commanded to actual speed.
//!
//! F_i = k_f ω_i², τ_Mi = s_i k_m ω_i² with s = `RotorParams::SPIN`; rotor constants are
//! documented on [`bus::RotorParams`].
//!
//! References: Yañez-Badillo et al., Mathematics 2021, 9(19), 2367, eq. (1).

use bus::{RotorParams, NUM_ROTORS};
use nalgebra::Vector3;

/// Eq. (1): u = Σ F_i, τ_ψ = Σ τ_Mi, τ_θ = (F₃ − F₁) l, τ_φ = (F₂ − F₄) l.
/// Returns u [N] and the body torques (τ_φ, τ_θ, τ_ψ) [N m].
#[inline]
pub fn thrust_and_torques(
    speed: &[f64; NUM_ROTORS],
    rotors: &RotorParams,
    arm: f64,
) -> (f64, Vector3<f64>) {
    let mut force = [0.0; NUM_ROTORS];
    let mut yaw = 0.0;
    for i in 0..NUM_ROTORS {
        let w2 = speed[i] * speed[i];
        force[i] = rotors.k_thrust * w2;
        yaw += RotorParams::SPIN[i] * rotors.k_drag * w2;
    }
    let thrust = force.iter().sum();
    let torque = Vector3::new(
        (force[1] - force[3]) * arm,
        (force[2] - force[0]) * arm,
        yaw,
    );
    (thrust, torque)
}

/// Motor lag: dω/dt = (ω_cmd − ω) / τ_m for each rotor, the command clipped to the limits.
/// A zero time constant makes the rotors follow at once (handled by the caller).
#[inline]
pub fn speed_rate(
    speed: &[f64; NUM_ROTORS],
    command: &[f64; NUM_ROTORS],
    rotors: &RotorParams,
) -> [f64; NUM_ROTORS] {
    let mut rate = [0.0; NUM_ROTORS];
    for i in 0..NUM_ROTORS {
        let target = clip_speed(command[i], rotors);
        rate[i] = (target - speed[i]) / rotors.time_constant;
    }
    rate
}

/// A speed command clipped to [ω_min, ω_max]; NaN becomes ω_min.
#[inline]
pub fn clip_speed(command: f64, rotors: &RotorParams) -> f64 {
    if command.is_nan() {
        rotors.omega_min
    } else {
        command.clamp(rotors.omega_min, rotors.omega_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_speeds_give_pure_thrust() {
        let rotors = RotorParams::default();
        let (u, tau) = thrust_and_torques(&[707.0; 4], &rotors, 0.25);
        assert!((u - 4.0 * rotors.k_thrust * 707.0 * 707.0).abs() < 1e-12);
        assert!(tau.norm() < 1e-15);
    }

    #[test]
    fn rotor_pairs_make_the_torques_of_eq_1() {
        let rotors = RotorParams::default();
        let (_, tau) = thrust_and_torques(&[700.0, 710.0, 720.0, 690.0], &rotors, 0.25);
        let f = |w: f64| rotors.k_thrust * w * w;
        assert!((tau.x - (f(710.0) - f(690.0)) * 0.25).abs() < 1e-12);
        assert!((tau.y - (f(720.0) - f(700.0)) * 0.25).abs() < 1e-12);
        let yaw = rotors.k_drag
            * (700.0f64.powi(2) - 710.0f64.powi(2) + 720.0f64.powi(2) - 690.0f64.powi(2));
        assert!((tau.z - yaw).abs() < 1e-12);
    }
}
