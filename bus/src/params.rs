//! Vehicle parameters: Table 1 of the paper, and the rotor constants it leaves open.
//!
//! References: Yañez-Badillo et al., "Adaptive Robust Motion Control of Quadrotor
//! Systems Using Artificial Neural Networks and Particle Swarm Optimization",
//! Mathematics 2021, 9(19), 2367, Table 1 and eq. (1).

use serde::{Deserialize, Serialize};

/// Number of rotors.
pub const NUM_ROTORS: usize = 4;

/// The rigid body of Table 1. Scenario key `[vehicle]`; every field defaults to Table 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VehicleParams {
    /// [kg] mass m; for Exp. 5 the nominal m_n of eq. (48), the only mass the controller knows.
    pub mass: f64,
    /// [m] arm length l, rotor axis to centre of mass (eq. 1).
    pub arm: f64,
    /// [kg m²] principal moments of inertia (J_x, J_y, J_z) of Table 1, I = diag(..) in PAPER-NOTES 2.
    pub inertia: [f64; 3],
}

impl Default for VehicleParams {
    /// Table 1: m = 0.98 kg, l = 0.25 m, J = (0.012450, 0.012450, 0.024752) kg m².
    fn default() -> Self {
        Self {
            mass: 0.98,
            arm: 0.25,
            inertia: [0.012450, 0.012450, 0.024752],
        }
    }
}

/// Rotor constants for eq. (1) (scenario key `[rotors]`). The paper gives none; these are
/// chosen for a 0.98 kg vehicle with l = 0.25 m (PAPER-NOTES, "Conventions"):
///
/// - thrust F_i = k_thrust ω_i², drag torque τ_Mi = spin_i k_drag ω_i²;
/// - at ω_max each rotor gives 4.8 N, so the four give 19.2 N: thrust-to-weight 2.0, and
///   hover (2.40 N a rotor) needs ω ≈ 707 rad/s, half the thrust range;
/// - k_drag / k_thrust = 0.016 m, typical of 10-inch propellers: the yaw authority is
///   2 k_drag (ω_max² − ω_min²) ≈ 0.15 N m, far below Exp. 4's 2 N m gust (PAPER-NOTES);
/// - first-order motor lag with time constant 30 ms from command to rotor speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RotorParams {
    /// [N/(rad/s)²] thrust coefficient k_f.
    pub k_thrust: f64,
    /// [N m/(rad/s)²] drag-torque coefficient k_m.
    pub k_drag: f64,
    /// [rad/s] lowest commanded speed (0: motors may stop).
    pub omega_min: f64,
    /// [rad/s] highest speed.
    pub omega_max: f64,
    /// [s] first-order motor time constant.
    pub time_constant: f64,
}

impl Default for RotorParams {
    fn default() -> Self {
        Self {
            k_thrust: 4.8e-6,
            k_drag: 7.68e-8,
            omega_min: 0.0,
            omega_max: 1000.0,
            time_constant: 0.03,
        }
    }
}

impl RotorParams {
    /// [-] Sense of each rotor's drag torque about the body z axis: rotors 1 and 3 spin one
    /// way, 2 and 4 the other (eq. 1), so τ_ψ = k_drag (ω₁² − ω₂² + ω₃² − ω₄²).
    pub const SPIN: [f64; NUM_ROTORS] = [1.0, -1.0, 1.0, -1.0];

    /// [N] The most thrust one rotor gives.
    pub fn max_rotor_thrust(&self) -> f64 {
        self.k_thrust * self.omega_max * self.omega_max
    }
}
