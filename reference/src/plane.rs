//! References on the plane (x*, y*): a fixed point, the piecewise cubic Bézier path of
//! Table 2, or a polar curve (eqs. (47) and (50)–(51)).
//!
//! - (31) with Table 2: Exp. 1's navigation path, four segments, the last one held at its
//!   end point (docs/paper-notes.md, "Table 2, segment 4") ([`path_point`]);
//! - (47): Exp. 4's curve, x* = 5 cos T + cos 3T cos T, y* = 5 sin T + cos 3T sin T,
//!   T = 0.1 t ([`polar_point`]);
//! - (50)–(51): Exp. 5's curve, r = 5 + 0.2 cos t, T = t/6 ([`polar_point`]).
//!
//! # References
//!
//! Yañez-Badillo et al., "Adaptive Robust Motion Control of Quadrotor Systems Using
//! Artificial Neural Networks and Particle Swarm Optimization", Mathematics 2021, 9(19),
//! 2367, sections 4.1, 4.4, 4.5, eq. (31) and Table 2, eqs. (47), (50), (51).

use crate::bezier::{bezier_point, unit_parameter};
use scenario::{BezierSegment, PlaneReference};

/// \[m\] (x*, y*) of `reference` at time `t` \[s\].
///
/// A `BezierPath` must hold at least one segment (`Scenario::validate` checks it;
/// [`crate::ReferenceGenerator::new`] asserts it).
#[inline]
pub fn plane_at(reference: &PlaneReference, t: f64) -> [f64; 2] {
    match reference {
        PlaneReference::Hold { x, y } => [*x, *y],
        PlaneReference::BezierPath { segments } => path_point(segments, t),
        PlaneReference::Polar {
            center,
            radius,
            ripple,
            ripple_rate,
            rate,
        } => polar_point(*center, *radius, *ripple, *ripple_rate, *rate, t),
    }
}

/// Table 2 (docs/paper-notes.md, "Table 2, segment 4"): a chain of eq. (31) segments. Segment i is
/// active for t in [t1_i, t1_{i+1}) with 𝒯 = clamp((t − t1_i)/(t2_i − t1_i), 0, 1), so a
/// segment's end point is held until the next one starts and the last one's end point is
/// held for ever; before the first segment, its start point.
///
/// \[m\] Segments must be non-empty and in time order (`Scenario::validate` checks both).
/// Walks the segments up to the active one; no allocation.
///
/// # Panics
///
/// If `segments` is empty.
pub fn path_point(segments: &[BezierSegment], t: f64) -> [f64; 2] {
    let mut active = &segments[0];
    for segment in &segments[1..] {
        if t < segment.t1 {
            break;
        }
        active = segment;
    }
    bezier_point(&active.points, unit_parameter(t, active.t1, active.t2))
}

/// Eqs. (47) and (50)–(51) in one form: r(t) = `radius` + `ripple` cos(`ripple_rate` t),
/// T = `rate` t, x* = c_x + r cos T, y* = c_y + r sin T.
///
/// Eq. (47) is radius 5, ripple 1, ripple_rate 0.3, rate 0.1, since
/// 5 cos T + cos 3T cos T = (5 + cos 3T) cos T with T = 0.1 t; eqs. (50)–(51) are radius 5,
/// ripple 0.2, ripple_rate 1, rate 1/6. Centre, radius and ripple in \[m\], rates in \[rad/s\].
#[inline]
pub fn polar_point(
    center: [f64; 2],
    radius: f64,
    ripple: f64,
    ripple_rate: f64,
    rate: f64,
    t: f64,
) -> [f64; 2] {
    let r = radius + ripple * (ripple_rate * t).cos();
    let (sin, cos) = (rate * t).sin_cos();
    [center[0] + r * cos, center[1] + r * sin]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table 2 of the paper.
    fn table2() -> PlaneReference {
        let segment = |t1: f64, points: [[f64; 2]; 4]| BezierSegment {
            t1,
            t2: t1 + 10.0,
            points,
        };
        PlaneReference::BezierPath {
            segments: vec![
                segment(0.0, [[0.0, 0.0], [1.0, 0.0], [1.0, 2.0], [2.0, 2.0]]),
                segment(10.0, [[2.0, 2.0], [3.0, 2.0], [3.0, 4.0], [4.0, 4.0]]),
                segment(20.0, [[4.0, 4.0], [5.0, 4.0], [5.0, 2.0], [6.0, 2.0]]),
                segment(30.0, [[6.0, 2.0], [7.0, 2.0], [7.0, 0.0], [8.0, 0.0]]),
            ],
        }
    }

    fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
        (a[0] - b[0]).hypot(a[1] - b[1])
    }

    #[test]
    fn table2_starts_at_origin() {
        assert_eq!(plane_at(&table2(), 0.0), [0.0, 0.0]);
    }

    #[test]
    fn table2_is_continuous_at_joints() {
        let path = table2();
        for joint in [10.0, 20.0, 30.0] {
            let before = plane_at(&path, joint - 1e-9);
            let at = plane_at(&path, joint);
            assert!(
                distance(before, at) < 1e-8,
                "joint {joint}: {before:?} vs {at:?}"
            );
        }
        // Joints land exactly on the shared end points.
        assert_eq!(plane_at(&path, 10.0), [2.0, 2.0]);
        assert_eq!(plane_at(&path, 20.0), [4.0, 4.0]);
        assert_eq!(plane_at(&path, 30.0), [6.0, 2.0]);
    }

    #[test]
    fn table2_is_continuous_every_tick() {
        let path = table2();
        let mut previous = plane_at(&path, 0.0);
        for k in 1..=50_000_u64 {
            let p = plane_at(&path, bus::tick_time(k));
            // Speed stays below 0.6 m/s on Table 2's path: < 1 mm per 1 ms tick.
            assert!(
                distance(p, previous) < 1e-3,
                "jump at tick {k}: {previous:?} -> {p:?}"
            );
            previous = p;
        }
    }

    #[test]
    fn table2_ends_and_holds_at_8_0() {
        let path = table2();
        for t in [40.0, 40.001, 45.0, 100.0, 1e4] {
            assert_eq!(plane_at(&path, t), [8.0, 0.0], "t = {t}");
        }
        // Still moving just before the end.
        assert!(distance(plane_at(&path, 39.0), [8.0, 0.0]) > 1e-3);
    }

    #[test]
    fn path_holds_first_point_before_and_gaps_between_segments() {
        let path = PlaneReference::BezierPath {
            segments: vec![
                BezierSegment {
                    t1: 5.0,
                    t2: 6.0,
                    points: [[1.0, 1.0], [2.0, 1.0], [2.0, 2.0], [3.0, 2.0]],
                },
                BezierSegment {
                    t1: 8.0,
                    t2: 9.0,
                    points: [[3.0, 2.0], [4.0, 2.0], [4.0, 3.0], [5.0, 3.0]],
                },
            ],
        };
        assert_eq!(plane_at(&path, 0.0), [1.0, 1.0]);
        assert_eq!(plane_at(&path, 4.999), [1.0, 1.0]);
        assert_eq!(plane_at(&path, 7.0), [3.0, 2.0]);
        assert_eq!(plane_at(&path, 20.0), [5.0, 3.0]);
    }

    #[test]
    fn hold_is_constant() {
        let hold = PlaneReference::Hold { x: 1.5, y: -2.0 };
        assert_eq!(plane_at(&hold, 0.0), [1.5, -2.0]);
        assert_eq!(plane_at(&hold, 123.4), [1.5, -2.0]);
    }

    #[test]
    fn polar_matches_eq47_closed_form() {
        let curve = PlaneReference::Polar {
            center: [0.0, 0.0],
            radius: 5.0,
            ripple: 1.0,
            ripple_rate: 0.3,
            rate: 0.1,
        };
        for t in [0.0, 1.0, 7.3, 15.0, 31.4, 62.0] {
            let big_t: f64 = 0.1 * t;
            let x = 5.0 * big_t.cos() + (3.0 * big_t).cos() * big_t.cos();
            let y = 5.0 * big_t.sin() + (3.0 * big_t).cos() * big_t.sin();
            let p = plane_at(&curve, t);
            assert!(distance(p, [x, y]) < 1e-12, "t = {t}: {p:?} vs ({x}, {y})");
        }
        // x*(0) = 6 m (docs/paper-notes.md, "Initial conditions").
        assert_eq!(plane_at(&curve, 0.0), [6.0, 0.0]);
    }

    #[test]
    fn polar_matches_eqs50_51_and_center_offsets() {
        let center = [1.0, -2.0];
        let curve = PlaneReference::Polar {
            center,
            radius: 5.0,
            ripple: 0.2,
            ripple_rate: 1.0,
            rate: 1.0 / 6.0,
        };
        for t in [0.0, 2.0, 9.5, 40.0] {
            let r = 5.0 + 0.2 * f64::cos(t);
            let big_t = t / 6.0;
            let expected = [center[0] + r * big_t.cos(), center[1] + r * big_t.sin()];
            let p = plane_at(&curve, t);
            assert!(
                distance(p, expected) < 1e-12,
                "t = {t}: {p:?} vs {expected:?}"
            );
        }
        // x*(0) = 5.2 m about the centre (docs/paper-notes.md, "Initial conditions").
        assert_eq!(plane_at(&curve, 0.0), [6.2, -2.0]);
    }
}
