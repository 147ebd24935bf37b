//! Eq. (26): from the virtual controls v_μ to thrust u and generalised torques τ_η.
//!
//! The torques are in the generalised (Euler-angle) coordinates of eq. (5), as the plant's
//! torque input (docs/paper-notes.md 9).
//!
//! References: Yañez-Badillo et al., Mathematics 2021, 9(19), 2367, eq. (26).

/// cos φ cos θ is not allowed below this in eq. (26)'s division.
pub const MIN_TILT_FACTOR: f64 = 0.2;

/// Eq. (26): u = (m v_z + m g) / (cos φ cos θ), never negative (rotors only push).
/// Returns u, the v_z it realises (v_z itself, or −g when u had to be clipped at 0), and
/// whether it was clipped.
#[inline]
pub fn thrust(v_z: f64, mass: f64, tilt_factor: f64) -> (f64, f64, bool) {
    let tilt_factor = tilt_factor.max(MIN_TILT_FACTOR);
    let u = mass * (v_z + bus::GRAVITY) / tilt_factor;
    if u < 0.0 {
        (0.0, -bus::GRAVITY, true)
    } else {
        (u, v_z, false)
    }
}

/// Eq. (26) read backwards: the v_z that thrust u gives at tilt factor cos φ cos θ (kept at
/// least [`MIN_TILT_FACTOR`], as in [`thrust`]), for the anti-windup of a thrust that was
/// reduced after [`thrust`] asked it.
#[inline]
pub fn realised_v_z(thrust: f64, mass: f64, tilt_factor: f64) -> f64 {
    thrust * tilt_factor.max(MIN_TILT_FACTOR) / mass - bus::GRAVITY
}

/// Eq. (26): τ_φ = I_x v_φ, τ_θ = I_y v_θ, τ_ψ = I_z v_ψ.
#[inline]
pub fn torques(v_attitude: [f64; 3], inertia: &[f64; 3]) -> [f64; 3] {
    [
        inertia[0] * v_attitude[0],
        inertia[1] * v_attitude[1],
        inertia[2] * v_attitude[2],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hover_needs_the_weight() {
        let (u, realised, clipped) = thrust(0.0, 0.98, 1.0);
        assert!((u - 0.98 * bus::GRAVITY).abs() < 1e-12);
        assert_eq!((realised, clipped), (0.0, false));
    }

    #[test]
    fn realised_v_z_inverts_thrust() {
        for (v_z, tilt) in [(0.0, 1.0), (3.5, 0.9), (-2.0, 0.1)] {
            let (u, _, _) = thrust(v_z, 0.98, tilt);
            assert!((realised_v_z(u, 0.98, tilt) - v_z).abs() < 1e-12);
        }
    }

    #[test]
    fn thrust_never_pulls() {
        let (u, realised, clipped) = thrust(-20.0, 0.98, 1.0);
        assert_eq!((u, realised, clipped), (0.0, -bus::GRAVITY, true));
    }
}
