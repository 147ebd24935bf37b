use crate::wire::{wire_flags, wire_sample};
use crate::NUM_ROTORS;
use iceoryx2::prelude::ZeroCopySend;

wire_flags! {
    TRUTH_FLAGS;
    /// `flags` bit: the vehicle rests on the ground.
    pub const TRUTH_FLAG_ON_GROUND: u64 = 1 << 0;
    /// `flags` bit: command_{k−1} had not arrived when tick k started; the plant held the last
    /// applied command over [t_{k−1}, t_k] (a deadline miss).
    pub const TRUTH_FLAG_MISS: u64 = 1 << 1;
    /// `flags` bit: the real-time plant itself started tick k late by more than a tick (an
    /// overrun: a stall or a host pause), and integrated the elapsed ticks with the held command.
    pub const TRUTH_FLAG_OVERRUN: u64 = 1 << 2;
    /// `flags` bit: the actuator failsafe ramped the held command down over the previous tick
    /// (`plant::failsafe`).
    pub const TRUTH_FLAG_FAILSAFE: u64 = 1 << 3;
    /// `flags` bit: the command for the previous tick came but was rejected as invalid.
    pub const TRUTH_FLAG_REJECTED: u64 = 1 << 4;
}

wire_sample! {
    /// Topic `truth`: the simulated world at tick k, for the logger only (the controller never
    /// subscribes, so it cannot see velocities).
    ///
    /// Publisher: plant. Subscriber: logger.
    #[repr(C)]
    #[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
    #[type_name("quadloop::TruthSample")]
    pub struct TruthSample {
        /// [-] tick k.
        pub seq: u64,
        /// [ns] CLOCK_MONOTONIC when published.
        pub stamp_ns: u64,
        /// [ns] when the plant published sensor sample k.
        pub sensor_stamp_ns: u64,
        /// [-] seq of the command applied over [t_{k-1}, t_k]; u64::MAX before the first.
        pub applied_command_seq: u64,
        /// [ns] when the plant received that command; 0 before the first.
        pub command_received_ns: u64,
        /// [-] `TRUTH_FLAG_*` bits.
        pub flags: u64,
        /// [ns] when the plant started tick k (woke up); 0 in lockstep.
        pub tick_start_ns: u64,
        /// [ns] when tick k was due, t0 + k · dt; 0 in lockstep.
        pub tick_deadline_ns: u64,
        /// [m, rad] true q = (x, y, z, φ, θ, ψ).
        pub position: [f64; 6],
        /// [m/s, rad/s] true q̇.
        pub velocity: [f64; 6],
        /// [kg] true mass m(t), eq. (48).
        pub mass: f64,
        /// [N] world-frame disturbance forces (ζ_x, ζ_y, ζ_z) of eq. (4) applied at t_k:
        /// vibration (eq. 32) plus ground effect (eq. 40).
        pub force_disturbance: [f64; 3],
        /// [N] the ground-effect part ξ_z of eq. (40), included in `force_disturbance[2]`.
        pub ground_effect: f64,
        /// [N m] generalised disturbance torques (ξ_φ, ξ_θ, ξ_ψ) of eq. (5), eq. (46).
        pub torque_disturbance: [f64; 3],
        /// [N] thrust u the plant applied (after actuators in `rotors` fidelity).
        pub applied_thrust: f64,
        /// [N m] generalised torques the plant applied.
        pub applied_torque: [f64; 3],
        /// [rad/s] actual rotor speeds (`rotors` fidelity; the commands in `ideal`).
        pub rotor_speed: [f64; NUM_ROTORS],
    }
}
