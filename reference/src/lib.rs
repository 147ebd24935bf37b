//! The planned trajectory: turns a tick into a [`bus::ReferenceSample`] (x*, y*, z*, ψ*),
//! without derivatives (the paper's controller does without them).
//!
//! A [`ReferenceGenerator`] is built once from the scenario's [`ReferenceSpec`] and then
//! evaluated at t = [`bus::tick_time`]`(k)` on the 1 kHz hot path, without allocating;
//! [`start_pose`] is where the vehicle starts from it; [`process`] is the reference process of
//! a run (`quadloop reference`).
//!
//! Equations (section 4 of the paper):
//!
//! - (29), (52): take-off and landing profiles for z* ([`scalar`]);
//! - (30): the smooth transition B(τ), in the form `docs/paper-notes.md` item 1 corrects it to,
//!   with its derivatives ([`bezier`]);
//! - (31) with Table 2: Exp. 1's cubic Bézier path on the plane ([`bezier`], [`plane`]);
//!   its last segment's end point is held (docs/paper-notes.md, "Table 2, segment 4");
//! - (47), (50)–(51): the polar curves of Exps. 4 and 5 ([`plane`]);
//! - the plane path's own clock, eased in and out with eq. (30) ([`path_clock`]).
//!
//! # References
//!
//! Yañez-Badillo et al., "Adaptive Robust Motion Control of Quadrotor Systems Using
//! Artificial Neural Networks and Particle Swarm Optimization", Mathematics 2021, 9(19),
//! 2367, sections 4.1–4.5.

pub mod bezier;
pub mod path_clock;
pub mod plane;
pub mod process;
pub mod scalar;

pub use bezier::{
    bezier_point, transition, transition_derivative, transition_integral, unit_parameter,
};
pub use path_clock::path_time;
pub use plane::{path_point, plane_at, polar_point};
pub use scalar::{profile_at, scalar_at};

use scenario::{PathClock, PlaneReference, ReferenceSpec, ScalarReference};

/// The reference of one run: (x*, y*) on the plane, z* and ψ*.
///
/// Owns copies of the spec's pieces (the segment and move lists are allocated once, in
/// [`ReferenceGenerator::new`]); [`at`](Self::at) and [`fill`](Self::fill) only read them.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceGenerator {
    /// (x*, y*).
    xy: PlaneReference,
    /// z*.
    z: ScalarReference,
    /// ψ*.
    psi: ScalarReference,
    /// The plane path's clock, if it has its own.
    path_clock: Option<PathClock>,
}

impl ReferenceGenerator {
    /// Builds the generator from a spec that `Scenario::validate` has accepted.
    ///
    /// # Panics
    ///
    /// If `spec.xy` is a Bézier path without segments (validation rejects it).
    pub fn new(spec: &ReferenceSpec) -> Self {
        if let PlaneReference::BezierPath { segments } = &spec.xy {
            assert!(
                !segments.is_empty(),
                "reference.xy.segments: a bezier-path needs at least one segment (Scenario::validate rejects [])"
            );
        }
        Self {
            xy: spec.xy.clone(),
            z: spec.z.clone(),
            psi: spec.psi.clone(),
            path_clock: spec.path_clock,
        }
    }

    /// \[m\] (x*, y*, z*) in the world frame and \[rad\] ψ* at time `t` \[s\].
    #[inline]
    pub fn at(&self, t: f64) -> ([f64; 3], f64) {
        let path_t = self.path_clock.as_ref().map_or(t, |c| path_time(c, t));
        let [x, y] = plane_at(&self.xy, path_t);
        let z = scalar_at(&self.z, t);
        let psi = scalar_at(&self.psi, t);
        ([x, y, z], psi)
    }

    /// Writes tick k's sample: `seq` = k, `position` and `yaw` at t = [`bus::tick_time`]`(k)`.
    /// Leaves `stamp_ns` untouched (the publisher stamps it).
    #[inline]
    pub fn fill(&self, k: u64, out: &mut bus::ReferenceSample) {
        let (position, yaw) = self.at(bus::tick_time(k));
        out.seq = k;
        out.position = position;
        out.yaw = yaw;
    }
}

/// The vehicle's initial pose (x, y, z, φ, θ, ψ): the scenario's `[start]`, defaulting to
/// the reference at t = 0 on the plane and in yaw, and to the ground (z = 0) in height
/// (docs/paper-notes.md, "Initial conditions").
pub fn start_pose(scenario: &scenario::Scenario, reference: &ReferenceGenerator) -> [f64; 6] {
    let (p, yaw) = reference.at(0.0);
    let s = &scenario.start;
    [
        s.x.unwrap_or(p[0]),
        s.y.unwrap_or(p[1]),
        s.z.unwrap_or(0.0),
        0.0,
        0.0,
        s.psi.unwrap_or(yaw),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use scenario::{BezierSegment, Move};

    /// Exp. 1: Table 2's path, eq. (29) for z*, ψ* = 0.
    fn exp1() -> ReferenceSpec {
        let segment = |t1: f64, points: [[f64; 2]; 4]| BezierSegment {
            t1,
            t2: t1 + 10.0,
            points,
        };
        ReferenceSpec {
            xy: PlaneReference::BezierPath {
                segments: vec![
                    segment(0.0, [[0.0, 0.0], [1.0, 0.0], [1.0, 2.0], [2.0, 2.0]]),
                    segment(10.0, [[2.0, 2.0], [3.0, 2.0], [3.0, 4.0], [4.0, 4.0]]),
                    segment(20.0, [[4.0, 4.0], [5.0, 4.0], [5.0, 2.0], [6.0, 2.0]]),
                    segment(30.0, [[6.0, 2.0], [7.0, 2.0], [7.0, 0.0], [8.0, 0.0]]),
                ],
            },
            z: ScalarReference::Profile {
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
            },
            psi: ScalarReference::Constant { value: 0.0 },
            path_clock: None,
        }
    }

    #[test]
    fn at_combines_the_pieces() {
        let generator = ReferenceGenerator::new(&exp1());
        assert_eq!(generator.at(0.0), ([0.0, 0.0, 0.0], 0.0));
        assert_eq!(generator.at(10.0), ([2.0, 2.0, 2.0], 0.0));
        assert_eq!(generator.at(45.0), ([8.0, 0.0, 0.0], 0.0));
    }

    #[test]
    fn fill_sets_seq_and_values_and_keeps_stamp() {
        let mut spec = exp1();
        spec.psi = ScalarReference::Step {
            from: 0.0,
            to: 0.5,
            at: 20.0,
        };
        let generator = ReferenceGenerator::new(&spec);
        let mut out = bus::ReferenceSample {
            seq: 7,
            stamp_ns: 123_456,
            position: [9.0; 3],
            yaw: 9.0,
        };
        for k in [0_u64, 1, 2_000, 10_000, 25_000, 45_000] {
            generator.fill(k, &mut out);
            let (position, yaw) = generator.at(bus::tick_time(k));
            assert_eq!(out.seq, k);
            assert_eq!(out.stamp_ns, 123_456);
            assert_eq!(out.position.map(f64::to_bits), position.map(f64::to_bits));
            assert_eq!(out.yaw.to_bits(), yaw.to_bits());
        }
        // Tick 2000 is t = 2 s: midway through take-off, B(½) = 319/512.
        generator.fill(2_000, &mut out);
        assert_eq!(out.position[2], 2.0 * 319.0 / 512.0);
        assert_eq!(out.yaw, 0.0);
        generator.fill(25_000, &mut out);
        assert_eq!(out.position, [5.0, 3.0, 2.0]);
        assert_eq!(out.yaw, 0.5);
    }

    #[test]
    #[should_panic(expected = "reference.xy.segments")]
    fn new_rejects_empty_path() {
        let mut spec = exp1();
        spec.xy = PlaneReference::BezierPath { segments: vec![] };
        let _ = ReferenceGenerator::new(&spec);
    }
}
