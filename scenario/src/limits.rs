//! The largest command the plant accepts: the plant checks every command against these
//! (`plant::failsafe::check_command`), and the built-in controller keeps its u and τ inside
//! them in `ideal` fidelity, so that a demand beyond them is bounded rather than refused.

use crate::experiment::{Fidelity, Scenario};
use crate::GRAVITY;

/// [-] The thrust limit in vehicle weights.
pub const LIMIT_WEIGHTS: f64 = 50.0;

/// The largest magnitudes a command may carry: thrust up to [`LIMIT_WEIGHTS`] times the
/// vehicle's weight m g, each torque up to that force at the arm l, rotor speed commands in
/// [0, ω_max]. The paper's ideal actuators are not bounded by rotors, so the rotors'
/// maximum cannot be the test; a command beyond these is corrupt (a large value written
/// into a field), or a loop that has lost the vehicle, not a hard manoeuvre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CommandLimits {
    /// Which fields drive the plant: u and τ (`ideal`) or the rotor speeds (`rotors`); the
    /// others are not checked and may be NaN.
    pub fidelity: Fidelity,
    /// [N]
    pub thrust: f64,
    /// [N m] each of τ_φ, τ_θ, τ_ψ
    pub torque: f64,
    /// [rad/s]
    pub rotor_speed: f64,
}

impl CommandLimits {
    /// The limits of the scenario's vehicle (its nominal mass `vehicle.mass`) and rotors.
    pub fn new(scenario: &Scenario) -> Self {
        let thrust = LIMIT_WEIGHTS * scenario.vehicle.mass * GRAVITY;
        Self {
            fidelity: scenario.fidelity,
            thrust,
            torque: thrust * scenario.vehicle.arm,
            rotor_speed: scenario.rotors.omega_max,
        }
    }
}
