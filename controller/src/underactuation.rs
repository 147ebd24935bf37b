//! Eq. (8): the attitude references θ*, φ* that turn the virtual controls v_x, v_y into a
//! thrust direction, bounded by a tilt limit (docs/paper-notes.md: eq. (8) needs
//! |m v_x / u| ≤ 1 and |m v_y / (u cos θ)| ≤ 1).
//!
//! References: Yañez-Badillo et al., Mathematics 2021, 9(19), 2367, eq. (8).

/// Attitude references and the virtual controls they realise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeReferences {
    /// [rad] θ*.
    pub pitch: f64,
    /// [rad] φ*.
    pub roll: f64,
    /// [m/s²] the v_x and v_y that θ*, φ* deliver in eq. (4): −u sin θ* / m and
    /// u cos θ sin φ* / m. Exactly the asked ones unless limited.
    pub realised: [f64; 2],
    /// True when the tilt limit clipped either angle.
    pub limited: bool,
}

/// Eq. (8): θ* = asin(−m v_x / u), φ* = asin(m v_y / (u cos θ)), each sine clipped to
/// ±`sin_tilt_limit`, the sine of the tilt limit (a constant, taken once by the caller).
/// With no thrust (u ≤ 0) there is no direction to choose: both are 0.
#[inline]
pub fn attitude_references(
    v_x: f64,
    v_y: f64,
    thrust: f64,
    mass: f64,
    cos_theta: f64,
    sin_tilt_limit: f64,
) -> AttitudeReferences {
    if thrust <= 1e-9 || !thrust.is_finite() {
        return AttitudeReferences {
            pitch: 0.0,
            roll: 0.0,
            realised: [0.0, 0.0],
            limited: v_x != 0.0 || v_y != 0.0,
        };
    }
    let limit = sin_tilt_limit;
    let sin_pitch = -mass * v_x / thrust;
    let sin_roll = mass * v_y / (thrust * cos_theta.max(1e-3));
    let clipped_pitch = sin_pitch.clamp(-limit, limit);
    let clipped_roll = sin_roll.clamp(-limit, limit);
    let realise = |asked: f64, sine: f64, clipped: f64, gain: f64| {
        if sine == clipped {
            asked
        } else {
            gain * clipped
        }
    };
    AttitudeReferences {
        pitch: clipped_pitch.asin(),
        roll: clipped_roll.asin(),
        realised: [
            realise(v_x, sin_pitch, clipped_pitch, -thrust / mass),
            realise(
                v_y,
                sin_roll,
                clipped_roll,
                thrust * cos_theta.max(1e-3) / mass,
            ),
        ],
        limited: clipped_pitch != sin_pitch || clipped_roll != sin_roll,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverts_eq_4_inside_the_limit() {
        let (m, u) = (0.98, 10.0);
        let r = attitude_references(0.5, -0.3, u, m, 1.0, 0.6f64.sin());
        assert!(!r.limited);
        assert!((-u * r.pitch.sin() / m - 0.5).abs() < 1e-12);
        assert!((u * r.roll.sin() / m + 0.3).abs() < 1e-12);
        assert_eq!(r.realised, [0.5, -0.3]);
    }

    #[test]
    fn clips_to_the_tilt_limit() {
        let r = attitude_references(-100.0, 100.0, 10.0, 0.98, 1.0, 0.6f64.sin());
        assert!(r.limited);
        assert!((r.pitch - 0.6).abs() < 1e-12 && (r.roll - 0.6).abs() < 1e-12);
        assert!(r.realised[0] > -100.0);
    }
}
