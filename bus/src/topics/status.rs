use crate::wire::wire_sample;
use iceoryx2::prelude::ZeroCopySend;

wire_sample! {
    /// Topic `status`: the logger's progress and live figures, ten times a second and at the end.
    /// The launcher shows it on its status line; in lockstep the plant throttles to it so the
    /// logger never falls a buffer behind (nothing lost in a fault-free lockstep run: I2).
    ///
    /// Publisher: logger. Subscribers: launcher, plant.
    #[repr(C)]
    #[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
    #[type_name("quadloop::StatusSample")]
    pub struct StatusSample {
        /// [-] publication counter.
        pub seq: u64,
        /// [ns] CLOCK_MONOTONIC when published.
        pub stamp_ns: u64,
        /// [-] ticks recorded so far; the next expected tick.
        pub ticks_recorded: u64,
        /// [ns] sense-to-actuate p99 so far (0 before the first).
        pub sense_to_actuate_p99_ns: u64,
        /// [-] deadline misses so far.
        pub deadline_misses: u64,
        /// [-] samples lost so far, all topics.
        pub lost_samples: u64,
        /// [m] current position error norm.
        pub position_error: f64,
    }
}
