//! quadloop's experiment as data, at the bottom of the workspace: what is flown, without
//! anything that flies it (no transport, no process).
//!
//! - [`experiment`]: the TOML schema of an experiment ([`Scenario`] and its parts);
//! - [`load`]: parsing a scenario file, with one-line errors that name file, field and value;
//! - [`validate`]: the ranges a scenario's values must keep;
//! - [`faults`]: the scenario's fault plan (`[[faults]]`), which the processes carry out;
//! - [`weights`]: a weights file, the networks `quadloop tune` trained, loaded over a
//!   scenario's;
//! - [`axis`]: the six controlled coordinates q = [x y z φ θ ψ]ᵀ of eq. (2);
//! - [`params`]: Table 1's vehicle and the rotor constants the paper leaves open;
//! - [`limits`]: the largest command the plant accepts;
//! - [`exact`]: fixed-size arrays that refuse a wrong length in a file; [`pinpoint`]: the
//!   key an error inside a `kind` table is about; [`number`]: ranges and the short number
//!   form of error lines.
//!
//! Every other crate of the workspace depends on this one (docs/design.md, "The map").

pub mod axis;
pub mod exact;
pub mod experiment;
pub mod faults;
pub mod limits;
pub mod load;
pub mod number;
pub mod params;
pub mod pinpoint;
pub mod validate;
pub mod weights;

pub use axis::{Axis, AXES, NUM_AXES};
pub use experiment::*;
pub use load::{parse_toml, ScenarioError};
pub use params::{RotorParams, VehicleParams, NUM_ROTORS};
pub use validate::check_seed;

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
