use crate::wire::wire_sample;
use iceoryx2::prelude::ZeroCopySend;
wire_sample! {
    /// Topic `reference`: the planned trajectory at tick k, without derivatives (the paper's
    /// controller does without them).
    ///
    /// Publisher: reference. Subscribers: controller, logger.
    #[repr(C)]
    #[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
    #[type_name("quadloop::ReferenceSample")]
    pub struct ReferenceSample {
        /// [-] tick k.
        pub seq: u64,
        /// [ns] CLOCK_MONOTONIC when published.
        pub stamp_ns: u64,
        /// [m] world frame (x*, y*, z*).
        pub position: [f64; 3],
        /// [rad] ψ*.
        pub yaw: f64,
    }
}
