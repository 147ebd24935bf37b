use crate::wire::wire_sample;
use iceoryx2::prelude::ZeroCopySend;

/// [-] Values a checkpoint holds; the controller of the built-in scenarios needs about 300.
pub const CHECKPOINT_CAPACITY: usize = 512;

wire_sample! {
    /// Topic `checkpoint`: the controller's evolving state after it answered tick `seq`
    /// (`controller::checkpoint`), published every tick. The launcher keeps the newest copy, so
    /// that a restarted controller resumes from it rather than from zero (issue 4; a dead
    /// node's publisher data is reclaimed, so the copy must live in a surviving process).
    ///
    /// Publisher: controller. Subscriber: launcher.
    #[repr(C)]
    #[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
    #[type_name("quadloop::CheckpointSample")]
    pub struct CheckpointSample {
        /// [-] the tick whose command this state follows.
        pub seq: u64,
        /// [ns] CLOCK_MONOTONIC when published.
        pub stamp_ns: u64,
        /// [-] values used in `state`.
        pub len: u64,
        /// [-] the state's values, opaque to everyone but the controller; the first `len`
        /// are used, the rest are 0.
        pub state: [f64; CHECKPOINT_CAPACITY],
    }
}

impl Default for CheckpointSample {
    fn default() -> Self {
        Self {
            seq: 0,
            stamp_ns: 0,
            len: 0,
            state: [0.0; CHECKPOINT_CAPACITY],
        }
    }
}

impl CheckpointSample {
    /// The values in use.
    pub fn values(&self) -> &[f64] {
        &self.state[..(self.len as usize).min(CHECKPOINT_CAPACITY)]
    }
}
