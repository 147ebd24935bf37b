//! A real-time run's timing, recorded so that the run can be flown again in lockstep with
//! the same timing (docs/replay.md): the events of each tick ([`timing`]) and how they are
//! read from its samples ([`events`]), what a run directory must hold to be replayed
//! ([`recording`]), and the comparison of a replay with its recording ([`compare`]).
//!
//! The logger writes the events, the launcher checks a recording and compares, the plant
//! and the built-in controller follow the events in a replay.

pub mod compare;
pub mod events;
pub mod recording;
pub mod timing;

pub use timing::{TickEvents, TimingScript};

/// [ticks] How far a replay's plant runs ahead of the newest command it is owed: more than
/// the longest `delay` fault (64 ticks), which holds a command until the controller's later
/// ones, and less than what the controller's queues hold (its references: 256, 64 of them
/// ahead of the plant).
pub const LEAD: u64 = 96;

/// [samples] What the plant's command queue and the controller's sensor queue hold in a
/// replay: more than [`LEAD`].
pub const REPLAY_BUFFER: usize = 128;
