//! When a run cannot go on: the bounds on the plant state past which the vehicle counts as
//! diverged (docs/design.md, `report.json`'s `diverged`).
//!
//! The plant checks them as it integrates ([`crate::Plant::step`]): the Euler-angle rates
//! and the speed after every RK4 sub-step, the tilt and the distance at the end of each tick
//! (after ground contact, which levels a vehicle that lands). A plant past a bound is
//! diverged for good and integrates no further, so the ticks of an overrun stop at the first
//! one past a bound, and no state is ever NaN or infinite: a sub-step whose result is not
//! finite is not kept, and is named by the bound it left (a NaN is past every bound).
//!
//! Why bounds beyond finiteness: the plant accepts u up to 50 m g and each τ up to that
//! force at the arm ([`crate::failsafe::CommandLimits`]), 120 N m on Table 1's vehicle, or
//! 10⁴ rad/s² of η̈ (eq. 5) on I = 0.0125 kg m². A few ticks of that spin the body at
//! thousands of rad/s; the Euler angles then turn by radians a tick, the tilt check sees
//! them at random, and C(η, η̇)η̇ (eq. 6, quadratic in η̇) and W(η)⁻¹ (singular at 90°)
//! carry the state to infinity. [`MAX_ANGLE_RATE`] ends such a run while the state is
//! still meaningful, and keeps a tick's turn (at most about `MAX_ANGLE_RATE` × dt = 5.7°)
//! inside the 10° between [`COS_MAX_TILT`]'s 80° and the singularity.
//!
//! References: Yañez-Badillo et al., Mathematics 2021, 9(19), 2367, eqs. (4)–(6).

use nalgebra::Vector3;

/// [-] cos 80°: the tilt acos(cos φ cos θ) beyond which a run counts as diverged.
pub const COS_MAX_TILT: f64 = 0.173_648_177_666_930_33;

/// [m] The distance from the origin beyond which a run counts as diverged.
pub const MAX_DISTANCE: f64 = 1000.0;

/// [rad/s] The largest |φ̇|, |θ̇|, |ψ̇| of a vehicle still flying. The paper's experiments
/// stay below 10 rad/s (Exp. 4's gusts: 9.3), but Exp. 1 with a stalled controller on a
/// loaded host (`launch/tests/tick_accounting.rs`) swings to 69° and 55 rad/s and
/// recovers, so the bound is well above that. At this rate a tick turns the vehicle 5.7°:
/// a tick that ends past 80° ends before 86°, so the tilt check cannot be jumped over on
/// the way to W(η)'s singularity at 90°, and the state is still far from overflowing.
pub const MAX_ANGLE_RATE: f64 = 100.0;

/// [m/s] The largest speed |λ̇| of a vehicle still flying: the speed of sound in air at
/// 20 °C, which no rotorcraft reaches (eq. 1's F = k_f ω² means nothing there). A fall from
/// rest reaches 1 km ([`MAX_DISTANCE`]) first, at 140 m/s; only a net acceleration of more
/// than 6 g reaches this first.
pub const MAX_SPEED: f64 = 343.0;

/// Why a run cannot go on: the bound the plant state left.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Divergence {
    /// A state variable the bounds do not cover (a rotor speed) is NaN or infinite; not kept.
    NotFinite,
    /// Tilt beyond 80°: eq. (8) and eq. (26) lose their meaning, and J(η) nears its singularity.
    Tilt,
    /// More than 1 km from the origin.
    Distance,
    /// An Euler-angle rate beyond [`MAX_ANGLE_RATE`]: the body tumbles.
    Rate,
    /// A speed beyond [`MAX_SPEED`].
    Speed,
}

impl Divergence {
    /// One sentence for the report.
    pub fn sentence(self) -> &'static str {
        match self {
            Divergence::NotFinite => "the plant's integration gave a NaN or infinite value",
            Divergence::Tilt => "the vehicle tilted past 80 degrees",
            Divergence::Distance => "the vehicle flew more than 1 km from the origin",
            Divergence::Rate => "the vehicle spun faster than 100 rad/s about an Euler axis",
            Divergence::Speed => "the vehicle flew faster than 343 m/s",
        }
    }

    /// The bound checked after every sub-step that the Euler-angle rates η̇ [rad/s] or the
    /// velocity λ̇ [m/s] left, if any; a NaN leaves it.
    #[inline]
    pub fn of_motion(angle_rate: &Vector3<f64>, velocity: &Vector3<f64>) -> Option<Self> {
        if angle_rate.iter().any(|r| past(r.abs(), MAX_ANGLE_RATE)) {
            return Some(Divergence::Rate);
        }
        if past(velocity.norm(), MAX_SPEED) {
            return Some(Divergence::Speed);
        }
        None
    }

    /// The bound checked at the end of each tick that the position λ [m] or the tilt
    /// factor cos φ cos θ [-] left, if any; a NaN leaves it.
    #[inline]
    pub fn of_pose(position: &Vector3<f64>, tilt_factor: f64) -> Option<Self> {
        // tilt = acos(cos φ cos θ) > 80° without the acos
        if past(-tilt_factor, -COS_MAX_TILT) {
            return Some(Divergence::Tilt);
        }
        if past(position.norm(), MAX_DISTANCE) {
            return Some(Divergence::Distance);
        }
        None
    }
}

/// Whether `value` is past `bound` (above it), a NaN being past every bound.
#[inline]
fn past(value: f64, bound: f64) -> bool {
    value > bound || value.is_nan()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each bound is named at the bound's far side and not at its near side, and a NaN or
    /// an infinity in each quantity leaves the bound that covers it.
    #[test]
    fn each_bound_names_its_divergence_and_nan_leaves_it() {
        let zero = Vector3::zeros();
        let rate = |r: f64| Vector3::new(0.0, r, 0.0);
        let speed = |v: f64| Vector3::new(0.0, 0.0, -v);
        let (r_max, v_max) = (MAX_ANGLE_RATE, MAX_SPEED);
        assert_eq!(Divergence::of_motion(&rate(-r_max), &speed(v_max)), None);
        assert_eq!(Divergence::of_pose(&speed(1000.0), COS_MAX_TILT), None);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let far = [
                (r_max * 1.000_001, v_max * 1.000_001),
                (bad, 0.0),
                (0.0, bad),
            ];
            for (r, v) in far {
                let expected = Some(if r == 0.0 {
                    Divergence::Speed
                } else {
                    Divergence::Rate
                });
                assert_eq!(
                    Divergence::of_motion(&rate(r), &speed(v)),
                    expected,
                    "{r} {v}"
                );
            }
            let tilt_nan = f64::NAN * bad;
            for (p, tilt, expected) in [
                (1_000.000_01, 1.0, Divergence::Distance),
                (0.0, 0.173, Divergence::Tilt),
                (bad, 1.0, Divergence::Distance),
                (0.0, tilt_nan, Divergence::Tilt),
            ] {
                let found = Divergence::of_pose(&speed(p), tilt);
                assert_eq!(found, Some(expected), "{p} {tilt}");
            }
        }
        assert_eq!(Divergence::of_motion(&zero, &zero), None);
        assert_eq!(Divergence::of_pose(&zero, 1.0), None);
    }

    /// The sentences say the bounds' values.
    #[test]
    fn the_sentences_name_the_bounds() {
        assert!((COS_MAX_TILT - 80f64.to_radians().cos()).abs() < 1e-16);
        let says = |d: Divergence, what: String| {
            assert!(d.sentence().contains(&what), "{}: {what}", d.sentence());
        };
        says(Divergence::Tilt, "80 degrees".into());
        says(
            Divergence::Distance,
            format!("{} km", MAX_DISTANCE / 1000.0),
        );
        says(Divergence::Rate, format!("{MAX_ANGLE_RATE} rad/s"));
        says(Divergence::Speed, format!("{MAX_SPEED} m/s"));
    }
}
