//! A vehicle that falls is a crash (docs/design.md, "Crashes"): the outcomes `crashed` and
//! `left_safety_box`, watched tick by tick from the true state, in `quadloop sim` and in the
//! logger process alike (`logger::recorder::TickRecorder`).
//!
//! - **crashed**: the vehicle touched the ground (the truth's `TRUTH_FLAG_ON_GROUND` set
//!   after a tick in the air) sinking faster than [`LANDING_SPEED_LIMIT`]; where the
//!   scenario has no ground (`plant.ground = false`), it passed more than
//!   [`NO_GROUND_MARGIN`] below its take-off height (its z at t = 0). The paper's landings
//!   touch down at under 0.8 m/s, and its experiments without a ground dip 3.4 cm below the
//!   take-off height: they stay `completed`;
//! - **left_safety_box**: the vehicle was more than [`SAFETY_BOX_HALF_WIDTH`] from its
//!   reference position along x, y or z: the box that moves with the planned path. The
//!   paper's experiments stay within 0.12 m of it.
//!
//! The first such event is kept; the run flies on (a crashed vehicle rests, or falls on)
//! and its outcome says what happened, and when. Hot path: a few comparisons a tick.

use crate::outcome::Outcome;
use bus::topics::TRUTH_FLAG_ON_GROUND;
use bus::{ReferenceSample, TruthSample};
use serde::{Deserialize, Serialize};

/// [m/s] The fastest touchdown that is a landing, not a crash.
pub const LANDING_SPEED_LIMIT: f64 = 2.0;

/// [m] Without a ground: how far below its take-off height the vehicle may pass.
pub const NO_GROUND_MARGIN: f64 = 0.5;

/// [m] The safety box's half-width along each axis, around the reference position.
pub const SAFETY_BOX_HALF_WIDTH: f64 = 5.0;

/// What the watch saw first.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CrashKind {
    /// Touched the ground faster than the landing speed.
    HitGround,
    /// Without a ground: below the take-off height by more than the margin.
    BelowTakeOff,
    /// Out of the safety box.
    LeftSafetyBox,
}

/// The first crash of a flight: what, when, and its figure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Crash {
    pub kind: CrashKind,
    /// The tick it happened at.
    pub tick: u64,
    /// [m/s] the touchdown's sinking speed, [m] how far below the take-off height, or [m]
    /// how far from the reference.
    pub figure: f64,
}

impl Crash {
    /// The outcome it makes.
    pub fn outcome(&self) -> Outcome {
        match self.kind {
            CrashKind::HitGround | CrashKind::BelowTakeOff => Outcome::Crashed,
            CrashKind::LeftSafetyBox => Outcome::LeftSafetyBox,
        }
    }

    /// One sentence, for `outcome_reason`.
    pub fn describe(&self) -> String {
        let t = bus::tick_time(self.tick);
        match self.kind {
            CrashKind::HitGround => format!(
                "the vehicle hit the ground at {:.2} m/s at t = {t:.3} s (a landing is at most {LANDING_SPEED_LIMIT} m/s)",
                self.figure
            ),
            CrashKind::BelowTakeOff => format!(
                "the vehicle fell {:.2} m below its take-off height at t = {t:.3} s (no ground; at most {NO_GROUND_MARGIN} m)",
                self.figure
            ),
            CrashKind::LeftSafetyBox => format!(
                "the vehicle was {:.2} m from its reference at t = {t:.3} s, out of the ±{SAFETY_BOX_HALF_WIDTH} m safety box",
                self.figure
            ),
        }
    }
}

/// Watches each tick's true state for the first crash.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct CrashWatch {
    ground: bool,
    /// [m] z at the first tick.
    take_off_z: Option<f64>,
    /// The previous tick rested on the ground.
    was_on_ground: bool,
    /// [m/s] the previous tick's ż.
    last_z_dot: f64,
    pub first: Option<Crash>,
}

impl CrashWatch {
    /// A watch for a scenario with (`ground`) or without a ground.
    pub fn new(ground: bool) -> Self {
        Self {
            ground,
            was_on_ground: true,
            ..Self::default()
        }
    }

    /// Tick k's true state against its reference.
    #[inline]
    pub fn record(&mut self, k: u64, truth: &TruthSample, reference: &ReferenceSample) {
        let z = truth.position[2];
        let take_off_z = *self.take_off_z.get_or_insert(z);
        let on_ground = truth.flags & TRUTH_FLAG_ON_GROUND != 0;
        let sinking = -self.last_z_dot;
        let below = take_off_z - z;
        let off = (0..3)
            .map(|i| (truth.position[i] - reference.position[i]).abs())
            .fold(0.0, f64::max);
        let crash =
            if self.ground && on_ground && !self.was_on_ground && sinking > LANDING_SPEED_LIMIT {
                Some((CrashKind::HitGround, sinking))
            } else if !self.ground && below > NO_GROUND_MARGIN {
                Some((CrashKind::BelowTakeOff, below))
            } else if off > SAFETY_BOX_HALF_WIDTH {
                Some((CrashKind::LeftSafetyBox, off))
            } else {
                None
            };
        if let (None, Some((kind, figure))) = (self.first, crash) {
            self.first = Some(Crash {
                kind,
                tick: k,
                figure,
            });
        }
        self.was_on_ground = on_ground;
        self.last_z_dot = truth.velocity[2];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn truth(z: f64, z_dot: f64, on_ground: bool) -> TruthSample {
        let mut t = TruthSample {
            flags: if on_ground { TRUTH_FLAG_ON_GROUND } else { 0 },
            ..TruthSample::default()
        };
        t.position[2] = z;
        t.velocity[2] = z_dot;
        t
    }

    #[test]
    fn a_soft_landing_is_no_crash_and_a_fall_is() {
        let reference = ReferenceSample::default();
        let mut soft = CrashWatch::new(true);
        for (k, (z, v, g)) in [(0.0, 0.0, true), (1.0, -0.8, false), (0.0, 0.0, true)]
            .into_iter()
            .enumerate()
        {
            soft.record(k as u64, &truth(z, v, g), &reference);
        }
        assert_eq!(soft.first, None);
        let mut fall = CrashWatch::new(true);
        for (k, (z, v, g)) in [(0.0, 0.0, true), (1.0, -9.0, false), (0.0, 0.0, true)]
            .into_iter()
            .enumerate()
        {
            fall.record(k as u64, &truth(z, v, g), &reference);
        }
        let crash = fall.first.unwrap();
        assert_eq!(
            (crash.kind, crash.tick, crash.figure),
            (CrashKind::HitGround, 2, 9.0)
        );
        assert_eq!(crash.outcome(), Outcome::Crashed);
    }

    #[test]
    fn without_a_ground_a_dip_is_no_crash_and_a_fall_is() {
        let reference = ReferenceSample::default();
        let mut w = CrashWatch::new(false);
        w.record(0, &truth(0.0, 0.0, false), &reference);
        w.record(1, &truth(-0.034, -0.4, false), &reference);
        assert_eq!(w.first, None);
        w.record(2, &truth(-0.6, -3.0, false), &reference);
        assert_eq!(w.first.unwrap().kind, CrashKind::BelowTakeOff);
    }

    #[test]
    fn leaving_the_box_around_the_reference_is_its_own_outcome() {
        let mut w = CrashWatch::new(true);
        let mut far = truth(0.0, 0.0, true);
        far.position[0] = 5.5;
        w.record(0, &far, &ReferenceSample::default());
        let crash = w.first.unwrap();
        assert_eq!(crash.outcome(), Outcome::LeftSafetyBox);
        assert!(crash.describe().contains("5.50 m from its reference"));
    }
}
