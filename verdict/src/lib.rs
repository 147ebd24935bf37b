//! How a run is judged, tick by tick, in `quadloop sim` and the logger process alike
//! (docs/design.md, "Verdicts"): how it ended ([`outcome`]), the ticks the fault plan
//! answers for ([`plan_windows`]), the device under test's commands ([`commands`]) and
//! crashes ([`crash`]). The figures these judge come from the logger; the launcher composes
//! the verdict from them.

pub mod commands;
pub mod crash;
pub mod outcome;
pub mod plan_windows;

pub use outcome::Outcome;

/// [s] How long after a fault's end a reaction is still attributed to it: the second in
/// which the loop settles (`report.json`'s `faults[i].reactions`, and the plan's windows).
pub const REACTION_S: f64 = 1.0;
