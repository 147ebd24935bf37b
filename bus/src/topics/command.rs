use super::MAX_GAIN_PARAMS;
use crate::wire::{wire_flags, wire_sample};
use crate::{NUM_AXES, NUM_ROTORS};
use iceoryx2::prelude::ZeroCopySend;

wire_flags! {
    COMMAND_FLAGS;
    /// `flags` bit: the vehicle sits on the ground with nothing asked of it; motors idle.
    pub const COMMAND_FLAG_IDLE: u64 = 1 << 0;
    /// `flags` bit: eq. (8)'s attitude references were clipped to the tilt limit.
    pub const COMMAND_FLAG_TILT_LIMITED: u64 = 1 << 1;
    /// `flags` bit: at least one rotor speed command was clipped to its limits.
    pub const COMMAND_FLAG_ROTOR_SATURATED: u64 = 1 << 2;
    /// `flags` bit: a measured channel was invalid and its last valid value was used
    /// (`controller::input_guard`).
    pub const COMMAND_FLAG_SENSOR_HELD: u64 = 1 << 3;
    /// `flags` bit: the reference was invalid and the last valid one was used.
    pub const COMMAND_FLAG_REFERENCE_HELD: u64 = 1 << 4;
    /// `flags` bit: this command answers a newer sensor sample than the one the controller
    /// expected: it came to the samples more than a tick late and skipped the ones between
    /// (real time only).
    pub const COMMAND_FLAG_SKIPPED_LATE: u64 = 1 << 5;
    /// `flags` bit: the controller's previous command went out more than half a tick after its
    /// stamp: the controller was stalled between stamping and sending it (real time only).
    pub const COMMAND_FLAG_PREVIOUS_SENT_LATE: u64 = 1 << 6;
}

wire_sample! {
    /// Topic `command`: the controller's answer to sensor sample k.
    ///
    /// Publisher: controller. Subscribers: plant, logger.
    #[repr(C)]
    #[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
    #[type_name("quadloop::CommandSample")]
    pub struct CommandSample {
        /// [-] the sensor seq k this command answers.
        pub seq: u64,
        /// [ns] CLOCK_MONOTONIC when published.
        pub stamp_ns: u64,
        /// [ns] `stamp_ns` of the sensor sample answered (the plant's publish stamp).
        pub sensor_stamp_ns: u64,
        /// [ns] when the controller received that sensor sample.
        pub sensor_received_ns: u64,
        /// [-] seq of the reference sample used (k unless the reference was late).
        pub reference_seq: u64,
        /// [ns] `stamp_ns` of that reference sample.
        pub reference_stamp_ns: u64,
        /// [ns] when the controller received it.
        pub reference_received_ns: u64,
        /// [-] `COMMAND_FLAG_*` bits.
        pub flags: u64,
        /// [N] main thrust u, eq. (26).
        pub thrust: f64,
        /// [N m] generalised torques (τ_φ, τ_θ, τ_ψ) of eq. (5), from eq. (26).
        pub torque: [f64; 3],
        /// [rad/s] rotor speed commands ω₁..ω₄ from the mixer (inverse of eq. 1), clipped.
        pub rotor_speed: [f64; NUM_ROTORS],
        /// [m/s², rad/s²] virtual controls v_μ of eq. (13), axes in the order of eq. (2).
        pub virtual_control: [f64; NUM_AXES],
        /// [rad] attitude references (φ*, θ*) of eq. (8), computed online.
        pub attitude_ref: [f64; 2],
        /// [-] gain-map parameters per axis: γ of eq. (34) in slot 0, or (ζ_c, ω_c, P_c) of
        /// eq. (45); unused slots are NaN.
        pub gain_params: [[f64; MAX_GAIN_PARAMS]; NUM_AXES],
        /// [-] the leading gain β_{r+3} of eq. (13) per axis (5γ for eq. 34).
        pub lead_gain: [f64; NUM_AXES],
        /// [m, rad] the tracking errors e_μ of eq. (7) the controller used.
        pub error: [f64; NUM_AXES],
        /// [m/s, rad/s] the integral reconstructors ê_μ of eq. (11).
        pub reconstructed_rate: [f64; NUM_AXES],
    }
}
