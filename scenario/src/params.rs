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
    /// [kg m²] principal moments of inertia (J_x, J_y, J_z) of Table 1, I = diag(..) in docs/paper-notes.md 2.
    #[serde(deserialize_with = "crate::exact::array")]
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

/// Rotor constants for eq. (1) (scenario key `[rotors]`). The paper gives none
/// (docs/paper-notes.md, "Conventions"); these are sized for the built-in scenarios' vehicles
/// (l = 0.25 m, Table 1) and for the demands the scenarios' controllers make.
///
/// - Thrust F_i = k_thrust ω_i², drag torque τ_Mi = spin_i k_drag ω_i². From the propeller
///   laws T = C_T ρ n² D⁴ and Q = C_Q ρ n² D⁵ (n in rev/s): k_thrust = C_T ρ D⁴ / (4π²) and
///   k_drag / k_thrust = D C_Q / C_T. A 0.25 m arm puts adjacent rotors l√2 = 0.354 m apart,
///   room for 10-inch propellers (D = 0.254 m); their typical static coefficients
///   (C_T ≈ 0.1, C_P = 2π C_Q ≈ 0.04–0.05) give k_thrust ≈ 1.3e-5 N/(rad/s)² and
///   k_drag / k_thrust ≈ 0.016–0.018 m. Here k_thrust = 1.25e-5, k_drag = 2.0e-7
///   (k_drag / k_thrust = 0.016 m).
/// - ω_max = 800 rad/s (7,640 rpm): 8.0 N a rotor, 32 N for the four, about what a
///   2212-size hobby motor gives at full throttle with such a propeller. Sized so that the
///   heaviest built-in vehicle hovers at ≤ 60 % of it: Exp. 5's true mass m_n + 0.7 kg =
///   1.673 kg after t = 20.4 s (eqs. 48–49) needs 16.4 N, 51 %; its Gaussian peak of
///   1.97 kg at t = 20.25 s, 60 %. Table 1's 0.98 kg hovers at 30 % (thrust-to-weight 3.3).
///   The former 4.8 N a rotor (19.2 N in all, thrust-to-weight 2 for 0.98 kg) left Exp. 5
///   at 85 % and saturated every take-off: the `ideal` runs ask up to 17.5 N (Exp. 1),
///   37 N (Exp. 2, under the ground effect) and 48 N (Exp. 3's step).
/// - ω_min = 0: motors may stop. The authority that follows, whatever the constants: at a
///   thrust u, roll (or pitch) torque at most (u/2) l, 1.2 N m at Table 1's hover; yaw at
///   most (k_drag/k_thrust) u, 0.15 N m at that hover. Exp. 4's gusts (eq. 46, Table 5)
///   reach 1.6 N m in roll and 1.5 N m in pitch and average 2.2 N m in yaw, so Exp. 4
///   cannot be flown through rotors (docs/paper-notes.md, "Actuator authority"); it needs `ideal`.
/// - First-order motor lag, time constant 5 ms. That is faster than a hobby motor with a
///   10-inch propeller (20–50 ms), because the scenarios' attitude gains demand it: their
///   loops put the five poles of eq. (34) at −γ (γ = 24, adaptive up to 40), and a lag τ
///   turns the characteristic polynomial into τ s⁶ + (1 + 5τγ) s⁵ + 5γ s⁴ + 10γ² s³ +
///   10γ³ s² + 5γ⁴ s + γ⁵, unstable for τγ > 0.45 and with about half the lag-free decay
///   rate at τγ = 0.2; γ = 40 then asks τ ≤ 5 ms. Measured on the built-in scenarios:
///   10 ms still flies them, 15 ms loses Exp. 5 with adaptive gains, 30 ms loses Exp. 1 at
///   take-off even with unlimited rotor speed (ω_max = 3000 rad/s). A slower motor needs
///   slower attitude gains (γ ≲ 0.45 / τ).
///
/// Which built-in scenarios fly with these constants, and why the others do not, is
/// tested in `tests/tests/mixer.rs` (`quadloop-tests`).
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
            k_thrust: 1.25e-5,
            k_drag: 2.0e-7,
            omega_min: 0.0,
            omega_max: 800.0,
            time_constant: 0.005,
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
