//! References for one coordinate (z* or ψ*): a constant, a chain of smooth transitions
//! (eqs. (29) and (52)), or a step (Exp. 3, Algorithm 1).
//!
//! - (29): take-off and landing of Exp. 1, a profile of two moves;
//! - (52): take-off of Exps. 4 and 5, a profile of one move;
//! - each move uses the transition B of eq. (30) ([`crate::transition`]).
//!
//! # References
//!
//! Yañez-Badillo et al., "Adaptive Robust Motion Control of Quadrotor Systems Using
//! Artificial Neural Networks and Particle Swarm Optimization", Mathematics 2021, 9(19),
//! 2367, sections 4.1, 4.3–4.5, eqs. (29), (30), (52).

use crate::bezier::{transition, unit_parameter};
use scenario::{Move, ScalarReference};

/// \[m or rad\] The value of `reference` at time `t` \[s\].
///
/// - `Constant`: `value` at all times;
/// - `Profile`: see [`profile_at`];
/// - `Step`: `from` for t < `at`, `to` for t ≥ `at`.
#[inline]
pub fn scalar_at(reference: &ScalarReference, t: f64) -> f64 {
    match reference {
        ScalarReference::Constant { value } => *value,
        ScalarReference::Profile { start, moves } => profile_at(*start, moves, t),
        ScalarReference::Step { from, to, at } => {
            if t < *at {
                *from
            } else {
                *to
            }
        }
    }
}

/// Eqs. (29) and (52), generalised to any number of moves: holds `start` until the first
/// move's t1; during move i, value_prev + (to − value_prev) B((t − t1)/(t2 − t1)), where
/// value_prev is `start` or the previous move's `to`; from t2 on, `to` exactly, until the
/// next move. Eq. (29) is two moves (Γ₀ → Γ_m over [T₁, T₂], back over [T₃, T₄]),
/// eq. (52) one.
///
/// \[m or rad\] Moves must be in time order without overlap (`Scenario::validate` checks
/// it). Walks the moves up to the active one; no allocation.
pub fn profile_at(start: f64, moves: &[Move], t: f64) -> f64 {
    let mut value = start;
    for m in moves {
        if t < m.t1 {
            return value;
        }
        if t < m.t2 {
            return value + (m.to - value) * transition(unit_parameter(t, m.t1, m.t2));
        }
        value = m.to;
    }
    value
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Eq. (29) with Exp. 1's numbers: Γ₀ = 0, Γ_m = 2 m (docs/paper-notes.md 6), T = 1, 3, 37, 40 s.
    fn exp1_profile() -> ScalarReference {
        ScalarReference::Profile {
            start: 0.0,
            moves: vec![
                Move {
                    to: 2.0,
                    t1: 1.0,
                    t2: 3.0,
                },
                Move {
                    to: 0.0,
                    t1: 37.0,
                    t2: 40.0,
                },
            ],
        }
    }

    /// Midway through a move the value is value_prev + (to − value_prev) · 319/512, since
    /// B(½) = 319/512 (not ½: B is not symmetric, see [`crate::bezier`]). All values
    /// below are exact in f64.
    #[test]
    fn eq29_exp1_profile() {
        let z = exp1_profile();
        assert_eq!(scalar_at(&z, 0.0), 0.0);
        assert_eq!(scalar_at(&z, 0.5), 0.0);
        assert_eq!(scalar_at(&z, 1.0), 0.0);
        assert_eq!(scalar_at(&z, 2.0), 2.0 * 319.0 / 512.0);
        assert_eq!(scalar_at(&z, 3.0), 2.0);
        assert_eq!(scalar_at(&z, 10.0), 2.0);
        assert_eq!(scalar_at(&z, 37.0), 2.0);
        assert_eq!(scalar_at(&z, 38.5), 2.0 - 2.0 * 319.0 / 512.0);
        assert_eq!(scalar_at(&z, 40.0), 0.0);
        assert_eq!(scalar_at(&z, 41.0), 0.0);
    }

    #[test]
    fn eq29_profile_is_continuous_and_within_bounds() {
        let z = exp1_profile();
        let mut previous = scalar_at(&z, 0.0);
        for k in 1..=45_000_u64 {
            let value = scalar_at(&z, bus::tick_time(k));
            assert!((0.0..=2.0).contains(&value), "tick {k}: {value}");
            // |dz/dt| ≤ 2 m · max B′ / 2 s ≈ 2.60 m/s (max B′ = B′(4/9) ≈ 2.602), so one
            // 1 ms tick moves less than 3 mm.
            assert!((value - previous).abs() < 3e-3, "jump at tick {k}");
            previous = value;
        }
    }

    /// Eq. (52) with Exps. 4–5's numbers: Γ₀ = 0, Γ_f = 5 m, T₁ = 2 s, T₂ = 10 s.
    #[test]
    fn eq52_single_move() {
        let z = ScalarReference::Profile {
            start: 0.0,
            moves: vec![Move {
                to: 5.0,
                t1: 2.0,
                t2: 10.0,
            }],
        };
        assert_eq!(scalar_at(&z, 0.0), 0.0);
        assert_eq!(scalar_at(&z, 1.999), 0.0);
        assert_eq!(scalar_at(&z, 6.0), 5.0 * 319.0 / 512.0);
        assert_eq!(scalar_at(&z, 10.0), 5.0);
        assert_eq!(scalar_at(&z, 100.0), 5.0);
    }

    #[test]
    fn profile_without_moves_holds_start() {
        let z = ScalarReference::Profile {
            start: 1.5,
            moves: vec![],
        };
        for t in [0.0, 1.0, 1e3] {
            assert_eq!(scalar_at(&z, t), 1.5);
        }
    }

    #[test]
    fn constant_and_step() {
        let c = ScalarReference::Constant { value: -0.25 };
        assert_eq!(scalar_at(&c, 0.0), -0.25);
        assert_eq!(scalar_at(&c, 99.0), -0.25);

        let s = ScalarReference::Step {
            from: 0.0,
            to: 1.0,
            at: 2.0,
        };
        assert_eq!(scalar_at(&s, 0.0), 0.0);
        assert_eq!(scalar_at(&s, 1.999), 0.0);
        assert_eq!(scalar_at(&s, 2.0), 1.0);
        assert_eq!(scalar_at(&s, 5.0), 1.0);
    }
}
