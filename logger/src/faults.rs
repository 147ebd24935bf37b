//! The `faults` section of `report.json` and `report.md`: for each fault of the scenario's
//! plan (`[[faults]]`, [`scenario::faults`]), when it hit, when the system showed it noticed,
//! what it did, how far the vehicle strayed during and after it, and how long it took to
//! recover.
//!
//! [`FaultTracker`] is fed every recorded tick by [`crate::recorder::TickRecorder`], in
//! `quadloop sim` and in the logger process alike; [`FaultTracker::record`] is in the hot
//! path and never allocates, prints or locks (one fixed-size accumulator per fault, made at
//! construction). [`FaultTracker::outcomes`] gives one [`FaultOutcome`] per fault, in plan
//! order.
//!
//! # Definitions
//!
//! Times are simulated seconds, t_k = [`bus::tick_time`]`(k)`. A fault's window is
//! [at, end) with end = at + duration ([`scenario::faults::Window`], the same test the plant and
//! the shim apply); a `kill` has a zero-length window (end = at); an open-ended fault has
//! end = ∞ (`end_s` null). A sample fault limited by `count` may stop before its window
//! ends: the window is still what is reported on.
//!
//! - **Tracking error** e = ‖(x, y, z) − (x*, y*, z*)‖, the 3-D distance [m] between the
//!   true position and the planned reference, from eq. (7)'s
//!   [`crate::metrics::tracking_errors`]. **Tilt** = acos(cos φ cos θ) [rad] from the true
//!   attitude, as `metrics.max_tilt`.
//! - **Reactions** ([`FaultReactions`]): the ticks in [at, end + [`REACTION_S`]), cut short
//!   at the `at` of the next fault that hits after this one's end (its reactions are the
//!   next fault's), whose truth carries `TRUTH_FLAG_MISS`, `TRUTH_FLAG_REJECTED`, `TRUTH_FLAG_FAILSAFE` or
//!   `TRUTH_FLAG_OVERRUN`, or whose command carries `COMMAND_FLAG_SENSOR_HELD` or
//!   `COMMAND_FLAG_REFERENCE_HELD`, counted per flag.
//! - **Detected** (`detected_s`): the first tick of that same interval on which any of those
//!   flags is set; null if none is. A reaction outside the interval is not attributed to the
//!   fault, so `detected_s` is set exactly when some reaction count is non-zero. Some faults
//!   are undetectable by design: a `sensor-drift`, a `sensor-noise` or a `sensor-bias` gives
//!   finite, plausible measurements that no guard can tell from real ones, and a rotor fault
//!   changes only the dynamics; they show in the errors, not in `detected_s` (null). Only a
//!   bias step larger than the controller's plausible change per tick (its input guard's
//!   rate bound, 0.1 m or 0.1 rad a tick) is held for the few ticks it takes the bound to
//!   grow past it, and so shows as `sensor_held_ticks`. In real time a
//!   deadline miss or overrun unrelated to the fault (a host stall) inside the interval also
//!   counts: read `detected_s` next to `deadline_misses` of the whole run. Overlapping faults
//!   (one hits while the other's window is open) each count every flag in their own
//!   interval.
//! - **During** (`max_error_during_m`, `max_tilt_during_rad`): the maxima over [at, end);
//!   null for a zero-length window. **After** (`max_error_after_m`, `max_tilt_after_rad`):
//!   over [end, end + [`AFTER_S`]); null for an open-ended fault.
//! - **Baseline** (`baseline_error_m`): the largest error over [at − [`BASELINE_S`], at);
//!   null when at < 1 s (the take-off is no baseline) or no tick was recorded there.
//! - **Recovery**: the tolerance is `tolerance_m` = max([`RECOVERY_TOLERANCE_M`],
//!   2 × baseline), or [`RECOVERY_TOLERANCE_M`] without a baseline: a vehicle that was
//!   tracking to within 2 cm is recovered at 5 cm, one already 10 cm off (in a gust) at
//!   20 cm. `recovered_s` is the first tick t ≥ end from which the error stays within the
//!   tolerance (e ≤ tolerance; a NaN error is outside) on every recorded tick up to
//!   t + [`RECOVERY_HOLD_S`] (1 s); `recovery_time_s` = recovered − end, 0 when the error
//!   never left the tolerance. For an open-ended fault, which never ends, the search starts
//!   at `at` instead, and `recovery_time_s` = recovered − at: the time the system took to
//!   settle while the fault went on (an adaptive controller taking up a weak rotor). Both are
//!   null when the error was not back within the tolerance for a full second before the run
//!   ended.
//!
//! Every maximum keeps a NaN once one is seen, as [`crate::metrics`] does (a diverged run
//! shows NaN, not a small number); `report.json` writes a NaN as null.
//!
//! Only recorded ticks are seen: a tick the logger could not assemble (a lost sample, a
//! dropped or frozen topic, a logger restart) adds nothing to the maxima, counts no
//! reaction, and neither starts nor breaks a recovery; a window in which no tick was
//! recorded has null maxima.

use crate::metrics::tracking_errors;
use bus::topics::{
    COMMAND_FLAG_REFERENCE_HELD, COMMAND_FLAG_SENSOR_HELD, TRUTH_FLAG_FAILSAFE, TRUTH_FLAG_MISS,
    TRUTH_FLAG_OVERRUN, TRUTH_FLAG_REJECTED,
};
use bus::{CommandSample, ReferenceSample, TruthSample};
use scenario::faults::Fault;
use serde::{Deserialize, Serialize};

/// [s] How long after a fault's end its "after" maxima are taken.
pub const AFTER_S: f64 = 5.0;

/// [s] How long after a fault's end a reaction is still attributed to it.
pub use verdict::REACTION_S;

/// [s] The interval before a fault whose largest error is its baseline.
pub const BASELINE_S: f64 = 1.0;

/// [m] The smallest recovery tolerance (the tolerance is the larger of this and twice the
/// baseline error).
pub const RECOVERY_TOLERANCE_M: f64 = 0.05;

/// [s] How long the error must stay within the tolerance to count as recovered.
pub const RECOVERY_HOLD_S: f64 = 1.0;

/// The truth flags that show a reaction.
const TRUTH_REACTIONS: u64 =
    TRUTH_FLAG_MISS | TRUTH_FLAG_REJECTED | TRUTH_FLAG_FAILSAFE | TRUTH_FLAG_OVERRUN;
/// The command flags that show a reaction.
const COMMAND_REACTIONS: u64 = COMMAND_FLAG_SENSOR_HELD | COMMAND_FLAG_REFERENCE_HELD;

/// Ticks with each reaction in [at, end + 1 s) (cut at the next fault, module docs); the
/// field names are `report.json` keys.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct FaultReactions {
    /// Ticks whose truth carries `TRUTH_FLAG_MISS`: the plant held the last command because
    /// the next had not come.
    pub deadline_misses: u64,
    /// `TRUTH_FLAG_REJECTED`: the plant rejected an invalid command.
    pub commands_rejected: u64,
    /// `TRUTH_FLAG_FAILSAFE`: the plant's failsafe ramped the motors down.
    pub failsafe_ticks: u64,
    /// `TRUTH_FLAG_OVERRUN`: the real-time plant started the tick more than a tick late.
    pub overruns: u64,
    /// `COMMAND_FLAG_SENSOR_HELD`: the controller held an invalid measurement.
    pub sensor_held_ticks: u64,
    /// `COMMAND_FLAG_REFERENCE_HELD`: the controller held an invalid reference.
    pub reference_held_ticks: u64,
}

impl FaultReactions {
    /// The non-zero counts as (name, count), in field order, for `report.md`.
    pub fn nonzero(&self) -> impl Iterator<Item = (&'static str, u64)> {
        [
            ("misses", self.deadline_misses),
            ("rejected", self.commands_rejected),
            ("failsafe", self.failsafe_ticks),
            ("overruns", self.overruns),
            ("sensor held", self.sensor_held_ticks),
            ("reference held", self.reference_held_ticks),
        ]
        .into_iter()
        .filter(|(_, n)| *n > 0)
    }

    /// True if no reaction was counted.
    pub fn is_empty(&self) -> bool {
        self.nonzero().next().is_none()
    }

    #[inline]
    fn count(&mut self, truth_flags: u64, command_flags: u64) {
        self.deadline_misses += u64::from(truth_flags & TRUTH_FLAG_MISS != 0);
        self.commands_rejected += u64::from(truth_flags & TRUTH_FLAG_REJECTED != 0);
        self.failsafe_ticks += u64::from(truth_flags & TRUTH_FLAG_FAILSAFE != 0);
        self.overruns += u64::from(truth_flags & TRUTH_FLAG_OVERRUN != 0);
        self.sensor_held_ticks += u64::from(command_flags & COMMAND_FLAG_SENSOR_HELD != 0);
        self.reference_held_ticks += u64::from(command_flags & COMMAND_FLAG_REFERENCE_HELD != 0);
    }
}

/// One entry of `report.json`'s `faults` array; the field names are its keys and never
/// change. Definitions in the module documentation; null where a figure has no ticks or
/// does not apply.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FaultOutcome {
    /// The plan's `kind` ("sensor-dropout", "kill", ...).
    pub kind: String,
    /// One line: kind, target, window ([`Fault::describe`]).
    pub description: String,
    /// [s] when it hit.
    pub at_s: f64,
    /// [s] when its window ended (= `at_s` for a kill); null: open-ended.
    pub end_s: Option<f64>,
    /// [s] the first tick in [at, end + 1 s) with a reaction; null: none showed.
    pub detected_s: Option<f64>,
    /// What the system did: ticks per reaction in [at, end + 1 s).
    pub reactions: FaultReactions,
    /// [m] largest tracking error over the second before `at_s`.
    pub baseline_error_m: Option<f64>,
    /// [m] the recovery tolerance: max(0.05, 2 × baseline).
    pub tolerance_m: f64,
    /// [m] largest tracking error over [at, end).
    pub max_error_during_m: Option<f64>,
    /// [rad] largest tilt over [at, end).
    pub max_tilt_during_rad: Option<f64>,
    /// [m] largest tracking error over [end, end + 5 s).
    pub max_error_after_m: Option<f64>,
    /// [rad] largest tilt over [end, end + 5 s).
    pub max_tilt_after_rad: Option<f64>,
    /// [s] the first tick from which the error stayed within the tolerance for 1 s, at or
    /// after the end (open-ended: at or after `at_s`); null: not recovered by the run's end.
    pub recovered_s: Option<f64>,
    /// [s] `recovered_s` − `end_s` (open-ended: − `at_s`).
    pub recovery_time_s: Option<f64>,
    /// Why the device under test may not have seen this fault, when it acts on `sensor` and
    /// the controller reads `state`, the true state, which no fault touches (docs/faults.md,
    /// "What a fault reaches"); absent when what the controller reads carried it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub not_seen: Option<String>,
}

/// A running maximum of the error and the tilt over one interval; the tilt is kept as the
/// minimum of cos φ cos θ (acos is decreasing), taken once at the end, as
/// [`crate::Metrics`] does.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct Extremes {
    seen: bool,
    max_error: f64,
    min_cos_tilt: f64,
}

impl Extremes {
    const EMPTY: Self = Self {
        seen: false,
        max_error: 0.0,
        min_cos_tilt: 1.0,
    };

    #[inline]
    fn add(&mut self, error: f64, cos_tilt: f64) {
        self.seen = true;
        self.max_error = sticky_max(self.max_error, error);
        // min that keeps a NaN
        if cos_tilt < self.min_cos_tilt || cos_tilt.is_nan() {
            self.min_cos_tilt = cos_tilt;
        }
    }

    fn error(&self) -> Option<f64> {
        self.seen.then_some(self.max_error)
    }

    fn tilt(&self) -> Option<f64> {
        self.seen.then(|| self.min_cos_tilt.acos())
    }
}

/// max(m, v) that keeps a NaN once one is seen (f64::max would drop it).
#[inline]
fn sticky_max(m: f64, v: f64) -> f64 {
    if v > m || v.is_nan() {
        v
    } else {
        m
    }
}

/// The fixed-size state of one fault.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Accumulator {
    /// [s]
    at: f64,
    /// [s] ∞ when open-ended.
    end: f64,
    open_ended: bool,
    /// [s] where the recovery search starts: `end`, or `at` when open-ended.
    recovery_from: f64,
    /// [s] the end of the interval whose reactions are this fault's: end + [`REACTION_S`],
    /// or the next fault's `at` if that comes first, after this fault's end.
    reactions_until: f64,
    baseline: Extremes,
    during: Extremes,
    after: Extremes,
    reactions: FaultReactions,
    /// [s]
    detected: Option<f64>,
    /// [s] the first tick of the current run of ticks within the tolerance.
    within_since: Option<f64>,
    /// [s]
    recovered: Option<f64>,
}

impl Accumulator {
    /// `next_at`: the earliest `at` of the plan's other faults that hit after this one has
    /// ended (∞ if none does).
    fn new(fault: &Fault, next_at: f64) -> Self {
        let window = fault.window();
        let end = window.end();
        let open_ended = end.is_infinite();
        Self {
            at: window.at,
            end,
            open_ended,
            recovery_from: if open_ended { window.at } else { end },
            reactions_until: (end + REACTION_S).min(next_at),
            baseline: Extremes::EMPTY,
            during: Extremes::EMPTY,
            after: Extremes::EMPTY,
            reactions: FaultReactions::default(),
            detected: None,
            within_since: None,
            recovered: None,
        }
    }

    /// [m] The baseline: the largest error over [at − 1 s, at), if at ≥ 1 s.
    fn baseline(&self) -> Option<f64> {
        if self.at < BASELINE_S {
            None
        } else {
            self.baseline.error()
        }
    }

    /// [m] max(0.05, 2 × baseline); f64::max drops a NaN baseline.
    fn tolerance(&self) -> f64 {
        self.baseline()
            .map_or(RECOVERY_TOLERANCE_M, |b| RECOVERY_TOLERANCE_M.max(2.0 * b))
    }

    #[inline]
    fn record(&mut self, t: f64, error: f64, cos_tilt: f64, truth_flags: u64, command_flags: u64) {
        if t < self.at {
            if t >= self.at - BASELINE_S {
                self.baseline.add(error, cos_tilt);
            }
            return;
        }
        if t < self.end {
            self.during.add(error, cos_tilt);
        } else if t < self.end + AFTER_S {
            self.after.add(error, cos_tilt);
        }
        if t < self.reactions_until
            && (truth_flags & TRUTH_REACTIONS != 0 || command_flags & COMMAND_REACTIONS != 0)
        {
            self.reactions.count(truth_flags, command_flags);
            if self.detected.is_none() {
                self.detected = Some(t);
            }
        }
        if self.recovered.is_none() && t >= self.recovery_from {
            if error <= self.tolerance() {
                let since = *self.within_since.get_or_insert(t);
                // half a tick of slack for the rounding of t_k
                if t - since >= RECOVERY_HOLD_S - 0.5 * bus::DT {
                    self.recovered = Some(since);
                }
            } else {
                self.within_since = None;
            }
        }
    }
}

/// The per-fault accumulators of a run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FaultTracker {
    #[serde(with = "faults_as_json")]
    faults: Vec<(Fault, Accumulator)>,
}

/// The plan's faults as JSON text inside any serde format: binary formats such as postcard
/// cannot read an internally tagged enum back.
mod faults_as_json {
    use super::{Accumulator, Fault};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &[(Fault, Accumulator)], s: S) -> Result<S::Ok, S::Error> {
        let as_text: Result<Vec<(String, &Accumulator)>, _> = v
            .iter()
            .map(|(f, a)| serde_json::to_string(f).map(|t| (t, a)))
            .collect();
        as_text.map_err(serde::ser::Error::custom)?.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Vec<(Fault, Accumulator)>, D::Error> {
        let as_text: Vec<(String, Accumulator)> = Vec::deserialize(d)?;
        as_text
            .into_iter()
            .map(|(t, a)| serde_json::from_str(&t).map(|f| (f, a)))
            .collect::<Result<_, _>>()
            .map_err(serde::de::Error::custom)
    }
}

impl FaultTracker {
    /// One accumulator per fault of the plan, allocated here and never again.
    pub fn new(faults: &[Fault]) -> Self {
        let next_at = |fault: &Fault| {
            let own = fault.window();
            faults
                .iter()
                .map(|other| other.window().at)
                .filter(|&at| at > own.at && at >= own.end())
                .fold(f64::INFINITY, f64::min)
        };
        Self {
            faults: faults
                .iter()
                .map(|f| (f.clone(), Accumulator::new(f, next_at(f))))
                .collect(),
        }
    }

    /// True if the plan has no fault.
    pub fn is_empty(&self) -> bool {
        self.faults.is_empty()
    }

    /// Records tick k (t_k = [`bus::tick_time`]`(k)`) into every fault's accumulator.
    /// Ticks must come in increasing k (the assembler hands them out so).
    ///
    /// Hot path: no allocation, no printing, no lock; nothing at all without faults.
    #[inline]
    pub fn record(
        &mut self,
        k: u64,
        truth: &TruthSample,
        reference: &ReferenceSample,
        command: &CommandSample,
    ) {
        if self.faults.is_empty() {
            return;
        }
        let cos_tilt = crate::metrics::cos_tilt(truth);
        self.record_with_cos_tilt(k, truth, reference, command, cos_tilt);
    }

    /// [`FaultTracker::record`] with [`crate::metrics::cos_tilt`]`(truth)` already taken.
    #[inline]
    pub fn record_with_cos_tilt(
        &mut self,
        k: u64,
        truth: &TruthSample,
        reference: &ReferenceSample,
        command: &CommandSample,
        cos_tilt: f64,
    ) {
        if self.faults.is_empty() {
            return;
        }
        let t = bus::tick_time(k);
        let e = tracking_errors(truth, reference, command);
        let error = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
        for (_, acc) in &mut self.faults {
            acc.record(t, error, cos_tilt, truth.flags, command.flags);
        }
    }

    /// Records tick k when its command never came (a missed or dropped command, a dead or
    /// stalled controller): the fault is still hitting the vehicle then, so its error, tilt
    /// and the plant's reactions (truth flags) count; the position error needs no command.
    #[inline]
    pub fn record_without_command(
        &mut self,
        k: u64,
        truth: &TruthSample,
        reference: &ReferenceSample,
    ) {
        if self.faults.is_empty() {
            return;
        }
        let t = bus::tick_time(k);
        let error = (0..3)
            .map(|i| (truth.position[i] - reference.position[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        let cos_tilt = crate::metrics::cos_tilt(truth);
        for (_, acc) in &mut self.faults {
            acc.record(t, error, cos_tilt, truth.flags, 0);
        }
    }

    /// The figures so far, one per fault in plan order.
    pub fn outcomes(&self) -> Vec<FaultOutcome> {
        self.faults
            .iter()
            .map(|(fault, a)| FaultOutcome {
                kind: fault.kind().to_string(),
                description: fault.describe(),
                at_s: a.at,
                end_s: (!a.open_ended).then_some(a.end),
                detected_s: a.detected,
                reactions: a.reactions,
                baseline_error_m: a.baseline(),
                tolerance_m: a.tolerance(),
                max_error_during_m: a.during.error(),
                max_tilt_during_rad: a.during.tilt(),
                max_error_after_m: a.after.error(),
                max_tilt_after_rad: a.after.tilt(),
                recovered_s: a.recovered,
                recovery_time_s: a.recovered.map(|r| r - a.recovery_from),
                not_seen: None,
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use scenario::faults::{Channel, Process};

    fn dropout(at: f64, duration: Option<f64>) -> Fault {
        Fault::SensorDropout {
            channel: Channel::Z,
            at,
            duration,
        }
    }

    /// One tick: the vehicle `error` m above a reference at (1, 2, 3), rolled by `roll`
    /// rad, with the given flags.
    fn tick(
        error: f64,
        roll: f64,
        truth_flags: u64,
        command_flags: u64,
    ) -> (TruthSample, ReferenceSample, CommandSample) {
        (
            TruthSample {
                position: [1.0, 2.0, 3.0 + error, roll, 0.0, 0.0],
                flags: truth_flags,
                ..TruthSample::default()
            },
            ReferenceSample {
                position: [1.0, 2.0, 3.0],
                ..ReferenceSample::default()
            },
            CommandSample {
                // φ*, θ* do not enter the position error
                attitude_ref: [0.3, -0.2],
                flags: command_flags,
                ..CommandSample::default()
            },
        )
    }

    /// Runs `ticks` ticks of `f(k) = (error, roll, truth flags, command flags)`.
    fn run(faults: &[Fault], ticks: u64, f: impl Fn(u64) -> (f64, f64, u64, u64)) -> FaultTracker {
        let mut tracker = FaultTracker::new(faults);
        for k in 0..ticks {
            let (error, roll, tf, cf) = f(k);
            let (truth, reference, command) = tick(error, roll, tf, cf);
            tracker.record(k, &truth, &reference, &command);
        }
        tracker
    }

    fn close(a: Option<f64>, b: f64) -> bool {
        a.is_some_and(|a| (a - b).abs() < 1e-9)
    }

    /// A controller stalled for 0.2 s: its ticks come without commands, yet the plant's
    /// misses and failsafe, the error and the tilt of those ticks all count.
    #[test]
    fn ticks_without_a_command_still_count() {
        use bus::topics::{TRUTH_FLAG_FAILSAFE, TRUTH_FLAG_MISS};
        let stall = Fault::Stall {
            process: Process::Controller,
            at: 1.0,
            duration: 0.2,
        };
        let mut tracker = FaultTracker::new(&[stall]);
        for k in 0..2500u64 {
            let stalled = (1000..1200).contains(&k);
            let (mut truth, reference, command) = tick(if stalled { 0.2 } else { 0.01 }, 0.0, 0, 0);
            if stalled {
                truth.flags = TRUTH_FLAG_MISS | if k >= 1100 { TRUTH_FLAG_FAILSAFE } else { 0 };
                tracker.record_without_command(k, &truth, &reference);
            } else {
                tracker.record(k, &truth, &reference, &command);
            }
        }
        let o = &tracker.outcomes()[0];
        assert!(close(o.detected_s, 1.0), "{o:?}");
        assert_eq!(o.reactions.deadline_misses, 200);
        assert_eq!(o.reactions.failsafe_ticks, 100);
        assert!(close(o.max_error_during_m, 0.2), "{o:?}");
        assert!(close(o.recovery_time_s, 0.0), "{o:?}");
    }

    /// A dropout at 2 s for 0.5 s, held by the controller from 2.003 s (3 ticks late) to
    /// the end of the window; error 0.01 m before, 0.3 m peak during, decaying linearly from
    /// 0.2001 m at 2.5 s, roll peaking at 0.4 rad during and 0.1 rad after.
    #[test]
    fn detection_maxima_and_recovery_of_a_dropout() {
        let tracker = run(&[dropout(2.0, Some(0.5))], 10_000, |k| match k {
            0..2000 => (0.01, 0.0, 0, 0),
            2000..2003 => (0.05, 0.0, 0, 0),
            2003..2500 => (
                if k == 2250 { 0.3 } else { 0.1 },
                if k == 2300 { 0.4 } else { 0.05 },
                0,
                COMMAND_FLAG_SENSOR_HELD,
            ),
            2500..3500 => (
                0.2 * (3500.5 - k as f64) / 1000.0,
                if k == 2600 { 0.1 } else { 0.0 },
                if k == 2510 { TRUTH_FLAG_REJECTED } else { 0 },
                0,
            ),
            _ => (0.0, 0.0, 0, 0),
        });
        let o = &tracker.outcomes()[0];
        assert_eq!(o.kind, "sensor-dropout");
        assert_eq!(o.description, "sensor-dropout z at 2 s for 0.5 s");
        assert_eq!(o.at_s, 2.0);
        assert_eq!(o.end_s, Some(2.5));
        assert!(close(o.detected_s, 2.003), "{:?}", o.detected_s);
        assert_eq!(
            o.reactions,
            FaultReactions {
                sensor_held_ticks: 497,
                commands_rejected: 1,
                ..FaultReactions::default()
            }
        );
        assert!(close(o.baseline_error_m, 0.01));
        assert_eq!(o.tolerance_m, RECOVERY_TOLERANCE_M);
        assert!(close(o.max_error_during_m, 0.3));
        assert!(close(o.max_tilt_during_rad, 0.4));
        assert!(close(o.max_error_after_m, 0.2001));
        assert!(close(o.max_tilt_after_rad, 0.1));
        // 0.2 (3500.5 − k) / 1000 ≤ 0.05 from k = 3251 on
        assert!(close(o.recovered_s, 3.251), "{:?}", o.recovered_s);
        assert!(close(o.recovery_time_s, 0.751), "{:?}", o.recovery_time_s);
    }

    /// A dropout 0.5 s after an earlier dropout's end: its held ticks are its own, not the
    /// earlier one's, whose reaction interval stops where the later one hits; a fault that
    /// overlaps another counts what shows in its own window as well.
    #[test]
    fn a_later_fault_takes_its_own_reactions() {
        let held = |k: u64| (2000..2500).contains(&k) || (3000..3200).contains(&k);
        let faults = [
            dropout(2.0, Some(0.5)),
            dropout(3.0, Some(0.2)),
            // open while the second hits: overlapping, so it counts the second's too
            dropout(2.9, Some(0.2)),
        ];
        let tracker = run(&faults, 6000, |k| {
            let flags = if held(k) { COMMAND_FLAG_SENSOR_HELD } else { 0 };
            (0.0, 0.0, 0, flags)
        });
        let o = tracker.outcomes();
        // the first's interval [2, 3.5) is cut at 2.9, where the third hits
        assert_eq!(o[0].reactions.sensor_held_ticks, 500, "{:?}", o[0]);
        assert!(close(o[0].detected_s, 2.0));
        assert_eq!(o[1].reactions.sensor_held_ticks, 200, "{:?}", o[1]);
        assert!(close(o[1].detected_s, 3.0));
        assert_eq!(o[2].reactions.sensor_held_ticks, 200, "{:?}", o[2]);
        assert!(close(o[2].detected_s, 3.0));
        // with the second only, the cut is at 3.0
        let alone = run(&faults[..2], 6000, |k| {
            let flags = if held(k) { COMMAND_FLAG_SENSOR_HELD } else { 0 };
            (0.0, 0.0, 0, flags)
        });
        assert_eq!(alone.outcomes()[0].reactions.sensor_held_ticks, 500);
        // alone, its interval [2, 3.5) holds the ticks held from 3 s as well
        let no_cut = run(&faults[..1], 6000, |k| {
            let flags = if held(k) { COMMAND_FLAG_SENSOR_HELD } else { 0 };
            (0.0, 0.0, 0, flags)
        });
        assert_eq!(no_cut.outcomes()[0].reactions.sensor_held_ticks, 700);
    }

    /// The tolerance is twice a large baseline; a single excursion restarts the hold; a
    /// second of calm that the run does not complete is no recovery.
    #[test]
    fn recovery_needs_a_full_second_within_the_tolerance() {
        let fault = dropout(2.0, Some(0.5));
        // baseline 0.1 m: tolerance 0.2 m
        let tracker = run(std::slice::from_ref(&fault), 6000, |k| match k {
            0..2000 => (0.1, 0.0, 0, 0),
            2000..3000 => (0.5, 0.0, 0, 0),
            3400 => (0.25, 0.0, 0, 0),
            _ => (0.15, 0.0, 0, 0),
        });
        let o = &tracker.outcomes()[0];
        assert!(close(o.baseline_error_m, 0.1));
        assert!((o.tolerance_m - 0.2).abs() < 1e-12);
        assert!(close(o.recovered_s, 3.401), "{:?}", o.recovered_s);
        assert!(close(o.recovery_time_s, 0.901));

        // the same, but the run ends 0.9 s after the error came back
        let tracker = run(std::slice::from_ref(&fault), 4300, |k| match k {
            0..2000 => (0.1, 0.0, 0, 0),
            2000..3000 => (0.5, 0.0, 0, 0),
            3400 => (0.25, 0.0, 0, 0),
            _ => (0.15, 0.0, 0, 0),
        });
        let o = &tracker.outcomes()[0];
        assert_eq!(o.recovered_s, None);
        assert_eq!(o.recovery_time_s, None);
    }

    #[test]
    fn an_error_that_never_comes_back_is_not_recovered() {
        let tracker = run(&[dropout(1.5, Some(0.5))], 8000, |k| {
            (if k < 1500 { 0.0 } else { 1.0 }, 0.0, 0, 0)
        });
        let o = &tracker.outcomes()[0];
        assert_eq!(o.baseline_error_m, Some(0.0));
        assert_eq!(o.recovered_s, None);
        assert_eq!(o.recovery_time_s, None);
        assert_eq!(o.max_error_after_m, Some(1.0));
    }

    /// A bias gives plausible measurements: nothing reacts, the error shows it. Open-ended,
    /// so no "after" window, and the recovery is measured from `at`; before 1 s there is no
    /// baseline.
    #[test]
    fn an_undetectable_open_ended_bias_is_measured_but_not_detected() {
        let bias = Fault::SensorBias {
            channel: Channel::X,
            at: 0.5,
            duration: None,
            bias: 0.2,
        };
        // a failsafe flag before the fault is not its reaction
        let tracker = run(&[bias], 5000, |k| match k {
            100 => (0.0, 0.0, TRUTH_FLAG_FAILSAFE, 0),
            0..500 => (0.0, 0.0, 0, 0),
            500..1500 => (0.2 * (1500 - k) as f64 / 1000.0 + 0.0205, 0.0, 0, 0),
            _ => (0.02, 0.0, 0, 0),
        });
        let o = &tracker.outcomes()[0];
        assert_eq!(o.detected_s, None);
        assert!(o.reactions.is_empty());
        assert_eq!(o.end_s, None);
        assert_eq!(o.baseline_error_m, None);
        assert_eq!(o.tolerance_m, RECOVERY_TOLERANCE_M);
        assert!(close(o.max_error_during_m, 0.2205));
        assert_eq!(o.max_error_after_m, None);
        assert_eq!(o.max_tilt_after_rad, None);
        // 0.2 (1500 − k) / 1000 + 0.0205 ≤ 0.05 from k = 1353 on
        assert!(close(o.recovered_s, 1.353), "{:?}", o.recovered_s);
        assert!(close(o.recovery_time_s, 0.853));
    }

    /// A kill's window is zero-length: nothing "during", reactions up to 1 s after;
    /// missing ticks are not seen.
    #[test]
    fn a_kill_has_no_during_window_and_missing_ticks_are_not_seen() {
        let kill = Fault::Kill {
            process: Process::Controller,
            at: 3.0,
            restart_after: Some(0.2),
        };
        let mut tracker = FaultTracker::new(&[kill]);
        for k in (0..10_000_u64).filter(|k| !(3000..3200).contains(k)) {
            let (tf, error) = match k {
                3200..3300 => (TRUTH_FLAG_MISS | TRUTH_FLAG_FAILSAFE, 0.4),
                4100 => (TRUTH_FLAG_MISS, 0.0), // outside [at, at + 1 s)
                _ => (0, 0.0),
            };
            let (truth, reference, command) = tick(error, 0.0, tf, 0);
            tracker.record(k, &truth, &reference, &command);
        }
        let o = &tracker.outcomes()[0];
        assert_eq!(o.end_s, Some(3.0));
        assert_eq!(o.max_error_during_m, None);
        assert_eq!(o.max_tilt_during_rad, None);
        assert!(close(o.detected_s, 3.2));
        assert_eq!(o.reactions.deadline_misses, 100);
        assert_eq!(o.reactions.failsafe_ticks, 100);
        assert!(close(o.max_error_after_m, 0.4));
        assert!(close(o.recovered_s, 3.3));
        assert!(close(o.recovery_time_s, 0.3));
    }

    /// A NaN error (a diverged vehicle) shows as NaN and is never within the tolerance.
    #[test]
    fn a_nan_error_stays_visible_and_is_no_recovery() {
        let tracker = run(&[dropout(1.0, Some(0.1))], 4000, |k| {
            (if k >= 1050 { f64::NAN } else { 0.0 }, 0.0, 0, 0)
        });
        let o = &tracker.outcomes()[0];
        assert!(o.max_error_during_m.unwrap().is_nan());
        assert!(o.max_error_after_m.unwrap().is_nan());
        assert_eq!(o.recovered_s, None);
    }

    #[test]
    fn outcomes_serialise_with_their_keys() {
        let tracker = run(&[dropout(2.0, Some(0.5))], 4000, |_| (0.0, 0.0, 0, 0));
        let json = serde_json::to_value(tracker.outcomes()).unwrap();
        let entry = &json[0];
        for key in [
            "kind",
            "description",
            "at_s",
            "end_s",
            "detected_s",
            "reactions",
            "baseline_error_m",
            "tolerance_m",
            "max_error_during_m",
            "max_tilt_during_rad",
            "max_error_after_m",
            "max_tilt_after_rad",
            "recovered_s",
            "recovery_time_s",
        ] {
            assert!(entry.get(key).is_some(), "{key} missing in {entry}");
        }
        for key in [
            "deadline_misses",
            "commands_rejected",
            "failsafe_ticks",
            "overruns",
            "sensor_held_ticks",
            "reference_held_ticks",
        ] {
            assert_eq!(entry["reactions"][key], 0, "reactions.{key}");
        }
        assert!(entry["detected_s"].is_null());
        let back: Vec<FaultOutcome> = serde_json::from_value(json).unwrap();
        assert_eq!(back, tracker.outcomes());
    }

    #[global_allocator]
    static GLOBAL: bus::alloc_count::CountingAllocator = bus::alloc_count::CountingAllocator;
    use bus::alloc_count as counting;

    /// docs/conventions.md, habit 6: [`FaultTracker::record`] is in the hot path: zero
    /// allocations over 20 000 ticks of three faults with every window and reaction exercised.
    #[test]
    fn record_allocates_nothing_per_tick() {
        let faults = [
            dropout(2.0, Some(0.5)),
            Fault::Kill {
                process: Process::Reference,
                at: 5.0,
                restart_after: None,
            },
            Fault::SensorBias {
                channel: Channel::Y,
                at: 8.0,
                duration: None,
                bias: 0.1,
            },
        ];
        let mut tracker = FaultTracker::new(&faults);
        let (mut truth, reference, mut command) = tick(0.0, 0.0, 0, 0);
        let before = counting::on_this_thread();
        for k in 0..20_000_u64 {
            let t = bus::tick_time(k);
            truth.position[2] = 3.0 + 0.1 * (t * 3.0).sin();
            truth.position[3] = 0.05 * t.cos();
            truth.flags = if k % 7 == 0 { TRUTH_FLAG_MISS } else { 0 };
            command.flags = if k % 5 == 0 {
                COMMAND_FLAG_SENSOR_HELD
            } else {
                0
            };
            tracker.record(k, &truth, &reference, &command);
        }
        assert_eq!(counting::on_this_thread() - before, 0);
        let outcomes = tracker.outcomes();
        // the counter sees allocations: `outcomes` makes strings and a Vec
        assert!(counting::on_this_thread() > before);
        assert!(outcomes.iter().all(|o| o.detected_s.is_some()));
    }
}
