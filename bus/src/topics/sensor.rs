use crate::wire::wire_sample;
use iceoryx2::prelude::ZeroCopySend;
wire_sample! {
    /// Topic `sensor`: what the vehicle measures at tick k, positions and angles only (the
    /// paper's contribution 1: no velocities).
    ///
    /// Publisher: plant. Subscribers: controller, logger.
    #[repr(C)]
    #[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
    #[type_name("quadloop::SensorSample")]
    pub struct SensorSample {
        /// [-] tick k.
        pub seq: u64,
        /// [ns] CLOCK_MONOTONIC when published.
        pub stamp_ns: u64,
        /// [m, rad] measured q = (x, y, z, φ, θ, ψ) of eq. (2), world frame, Euler angles.
        pub measured: [f64; 6],
    }
}
