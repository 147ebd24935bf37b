//! quadloop's transport: the fixed-size samples the processes exchange and how they travel.
//!
//! - [`topics`]: the samples, one file per topic;
//! - [`wire`]: the description each sample type carries (fields, offsets, docs, flag
//!   bits), from which the `abi` crate makes the bindings of other languages;
//! - [`shim`]: the scenario's sample faults, applied in the publishing port (invariant I5);
//! - [`names`], [`ports`]: service names under a run namespace, and publisher/subscriber
//!   ports over iceoryx2 or Unix sockets ([`transport`]) with their wait strategies;
//! - [`clock`]: CLOCK_MONOTONIC, absolute sleeps, the tick schedule;
//! - [`rt`]: affinity, SCHED_FIFO, mlockall, timer slack.
//!
//! It stands on `scenario` (the experiment as data, whose fault plan the shim carries out)
//! and `frames`; every process crate stands on it (docs/design.md, "The map").

pub mod alloc_count;
pub mod clock;
pub mod names;
pub mod ports;
pub mod rt;
pub mod shim;
pub mod topics;
pub mod transport;
pub mod wire;

pub use scenario::{
    tick_time, Axis, RotorParams, VehicleParams, AXES, DT, GRAVITY, NUM_AXES, NUM_ROTORS,
};
pub use topics::{CommandSample, ReferenceSample, SensorSample, StateSample, TruthSample};
