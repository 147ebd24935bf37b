//! quadloop's shared vocabulary, at the bottom of the workspace.
//!
//! - [`axis`]: the six controlled coordinates q = [x y z φ θ ψ]ᵀ of eq. (2);
//! - [`params`]: Table 1's vehicle and the rotor constants the paper leaves open;
//! - [`kinematics`]: the Euler-rate maps W(η) that plant and controller share;
//! - [`frames`]: world and body frames, the paper's angles, Z-Y-X angles and quaternions;
//! - [`topics`]: the fixed-size samples the processes exchange, one file per topic;
//! - [`abi`]: the same samples as data (type names, layouts, fields, flags, service names),
//!   for the bindings of controllers written in other languages;
//! - [`exact`]: fixed-size arrays that refuse a wrong length in a file; [`pinpoint`]: the
//!   key an error inside a `kind` table is about;
//! - [`scenario`]: the TOML schema of an experiment, with its validation;
//! - [`weights`]: a weights file, the networks `quadloop tune` trained, loaded over a scenario's;
//! - [`faults`]: the scenario's fault plan; [`shim`]: its sample faults, applied in the
//!   publishing port (invariant I5);
//! - [`names`], [`ports`]: service names under a run namespace, and publisher/subscriber
//!   ports over iceoryx2 or Unix sockets ([`transport`]) with their wait strategies;
//! - [`clock`]: CLOCK_MONOTONIC, absolute sleeps, the tick schedule;
//! - [`rt`]: affinity, SCHED_FIFO, mlockall, timer slack.
//!
//! Every other crate depends on this one and on nothing beside it (docs/design.md).

pub mod abi;
pub mod alloc_count;
pub mod axis;
pub mod clock;
pub mod exact;
pub mod faults;
pub mod frames;
pub mod kinematics;
pub mod names;
pub mod number;
pub mod params;
pub mod pinpoint;
pub mod ports;
pub mod rt;
pub mod scenario;
pub mod shim;
pub mod topics;
pub mod transport;
pub mod weights;

pub use axis::{Axis, AXES, NUM_AXES};
pub use params::{RotorParams, VehicleParams, NUM_ROTORS};
pub use topics::{CommandSample, ReferenceSample, SensorSample, StateSample, TruthSample};

/// [s] The tick: every process advances by one 1 ms step (docs/design.md, "Time").
pub const DT: f64 = 1e-3;

/// [m/s²] Standard gravity, Table 1.
pub const GRAVITY: f64 = 9.81;

/// [s] Simulated time of tick k, t_k = k · dt: the one formula every crate uses, so that
/// the in-process loop and the processes agree bit for bit (invariant I1).
#[inline]
pub fn tick_time(k: u64) -> f64 {
    k as f64 * DT
}
