//! The samples of the topics (docs/design.md, "Topics"), one file each.
//!
//! Every sample is `#[repr(C)]`, `Copy`, fixed size and made of numbers and fixed arrays
//! only, so it can live in shared memory as it is. Every sample starts with `seq` (the tick
//! k) and `stamp_ns` (CLOCK_MONOTONIC when published). Field docs read "[unit] meaning".
//!
//! Each sample type is defined inside `wire_sample!` and each set of flag bits inside
//! `wire_flags!` (`bus::wire`): they emit the items as written and their description, from
//! which `quadloop abi` makes the bindings of other languages (`bindings/`).

mod checkpoint;
mod command;
mod reference;
mod sensor;
mod state;
mod status;
mod topic;
mod truth;

pub use checkpoint::{CheckpointSample, CHECKPOINT_CAPACITY};
pub use command::{
    CommandSample, COMMAND_FLAGS, COMMAND_FLAG_IDLE, COMMAND_FLAG_PREVIOUS_SENT_LATE,
    COMMAND_FLAG_REFERENCE_HELD, COMMAND_FLAG_ROTOR_SATURATED, COMMAND_FLAG_SENSOR_HELD,
    COMMAND_FLAG_SKIPPED_LATE, COMMAND_FLAG_TILT_LIMITED,
};
pub use reference::ReferenceSample;
pub use sensor::SensorSample;
pub use state::StateSample;
pub use status::StatusSample;
pub use topic::Topic;
pub use truth::{
    TruthSample, TRUTH_FLAGS, TRUTH_FLAG_FAILSAFE, TRUTH_FLAG_MISS, TRUTH_FLAG_ON_GROUND,
    TRUTH_FLAG_OVERRUN, TRUTH_FLAG_REJECTED,
};

/// Number of gain-map parameters an axis can carry (γ of eq. 34, or ζ_c, ω_c, P_c of eq. 45).
pub const MAX_GAIN_PARAMS: usize = 3;

#[cfg(test)]
mod tests {
    use super::*;
    use core::mem::{align_of, size_of};

    /// The layouts are an interface between processes: pin them.
    #[test]
    fn sample_layouts_are_pinned() {
        assert_eq!(
            (size_of::<SensorSample>(), align_of::<SensorSample>()),
            (64, 8)
        );
        assert_eq!(
            (size_of::<ReferenceSample>(), align_of::<ReferenceSample>()),
            (48, 8)
        );
        assert_eq!(
            (size_of::<CommandSample>(), align_of::<CommandSample>()),
            (480, 8)
        );
        assert_eq!(
            (size_of::<TruthSample>(), align_of::<TruthSample>()),
            (288, 8)
        );
        assert_eq!(
            (size_of::<StateSample>(), align_of::<StateSample>()),
            (120, 8)
        );
    }
}
