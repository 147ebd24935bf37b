//! The clock of the plane path: the time at which [`crate::plane_at`] is evaluated, for a
//! path that is to move only while the vehicle is in the air.
//!
//! The path's own time τ stands at 0 until `start`, then its rate ṫ_path rises from 0 to 1
//! along the transition B of eq. (30) over `ease` seconds, stays 1, falls back along
//! 1 − B over the `ease` seconds before `stop`, and τ stands from `stop` on. So the path's
//! speed, acceleration and their next two derivatives are continuous where it starts and
//! stops (B's first four derivatives vanish at both ends), and a vehicle hovering at the
//! path's first point meets no step in the reference's speed. Not part of the paper: its
//! experiments fly without a ground (`docs/paper-notes.md`, "Ground").
//!
//! # References
//!
//! Yañez-Badillo et al., Mathematics 2021, 9(19), 2367, eq. (30).

use crate::bezier::{transition_integral, unit_parameter};
use scenario::PathClock;

/// \[s\] The path's time at simulated time `t` \[s\] under `clock` (validated: `stop ≥ start +
/// 2 ease`). With `ease` = 0 the path starts and stops at once: τ = clamp(t, start, stop) −
/// start.
#[inline]
pub fn path_time(clock: &PathClock, t: f64) -> f64 {
    let PathClock { start, stop, ease } = *clock;
    if ease <= 0.0 {
        return t.clamp(start, stop) - start;
    }
    let slow_down = stop - ease;
    // time the path loses while it speeds up: ease (1 − ∫₀¹ B)
    let lag = ease * (1.0 - transition_integral(1.0));
    if t < start + ease {
        ease * transition_integral(unit_parameter(t, start, start + ease))
    } else if t < slow_down {
        t - start - lag
    } else {
        let sigma = unit_parameter(t, slow_down, stop);
        slow_down - start - lag + ease * (sigma - transition_integral(sigma))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CLOCK: PathClock = PathClock {
        start: 3.0,
        stop: 20.0,
        ease: 2.0,
    };

    #[test]
    fn stands_before_start_and_after_stop() {
        for t in [0.0, 1.0, 3.0] {
            assert_eq!(path_time(&CLOCK, t), 0.0, "t = {t}");
        }
        let end = path_time(&CLOCK, 20.0);
        for t in [20.0, 25.0, 1e4] {
            assert_eq!(path_time(&CLOCK, t), end, "t = {t}");
        }
        // the path ran for stop − start − 2 ease at full rate, and two eases at their mean rates
        let expected = 20.0 - 3.0 - 2.0 * 2.0 + 2.0 * (6.0 / 11.0) + 2.0 * (5.0 / 11.0);
        assert!((end - expected).abs() < 1e-12, "{end} vs {expected}");
    }

    /// The rate dτ/dt, by central differences: 0 → 1 → 0, continuous, never negative.
    #[test]
    fn rate_eases_in_and_out_continuously() {
        let h = 1e-5;
        let rate = |t: f64| (path_time(&CLOCK, t + h) - path_time(&CLOCK, t - h)) / (2.0 * h);
        assert!(rate(3.0 + 1e-3).abs() < 1e-9);
        assert!((rate(10.0) - 1.0).abs() < 1e-9);
        assert!(rate(20.0 - 1e-3).abs() < 1e-9);
        let mut previous = 0.0;
        for i in 0..=25_000 {
            let t = 2.0 + f64::from(i) * 1e-3;
            let r = rate(t);
            assert!((-1e-7..=1.0 + 1e-7).contains(&r), "rate {r} at t = {t}");
            assert!(
                (r - previous).abs() < 2e-3,
                "rate jumps at t = {t}: {previous} -> {r}"
            );
            previous = r;
        }
    }

    #[test]
    fn without_ease_it_is_simulated_time_clamped() {
        let abrupt = PathClock { ease: 0.0, ..CLOCK };
        assert_eq!(path_time(&abrupt, 1.0), 0.0);
        assert_eq!(path_time(&abrupt, 10.5), 7.5);
        assert_eq!(path_time(&abrupt, 30.0), 17.0);
    }
}
