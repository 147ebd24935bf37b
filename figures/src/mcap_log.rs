//! `timeseries.mcap`: a run's `timeseries.csv` as an MCAP file (<https://mcap.dev>), so that
//! Foxglove and PlotJuggler open a run as it is, without plugins.
//!
//! Each CSV row (one tick k) becomes five messages, one on each topic of the loop, all
//! logged and published at the tick's simulated time t in nanoseconds (`round(t · 1e9)`),
//! with k as their sequence number:
//!
//! - `/sensor`: what the vehicle measured, `x y z phi theta psi` (columns `*_meas`);
//! - `/truth`: the simulated world: true `x … psi` and `x_dot … psi_dot`, `mass`, actual
//!   rotor speeds `rotor1 … rotor4`, the disturbances applied (`dist_*`, `ground_effect`)
//!   and the plant's flags `on_ground miss overrun rejected failsafe`;
//! - `/reference`: the planned trajectory `x y z psi` (columns `*_ref`);
//! - `/command`: the controller's answer: its online attitude references `phi_ref
//!   theta_ref`, `u tau_phi tau_theta tau_psi`, rotor speed commands `rotor1 … rotor4`
//!   (columns `rotor*_cmd`), virtual controls `v_*`, gain-map parameters (`gamma_*`, or
//!   `zeta_* omega_* pole_*` for eq. 45), leading gains `lead_gain_*` and the
//!   controller's flags `idle tilt_limited rotor_saturated sensor_held reference_held`;
//! - `/state`: what the `state` topic carries (`bus::topics::StateSample`), derived from
//!   the true q and q̇ by `StateSample::from_truth`: `x y z` and `x_dot y_dot z_dot`
//!   (world ENU), the attitude quaternion `qw qx qy qz` of R(η) (docs/frames.md) and the
//!   body rates `wx wy wz` (FLU).
//!
//! The column `t` is the time of every message rather than a field; every other column is
//! one field of one channel. [`COLUMNS`] is that mapping, one entry per column, and the
//! header of each file is checked against it: an unknown, repeated or missing column is an
//! error. Messages are JSON objects (message encoding `json`) in the header's column order;
//! each channel has a JSON Schema (schema encoding `jsonschema`) giving every field's type
//! and unit. Numbers that are not finite (NaN, ±inf, or an empty field) are written `null`;
//! flags, 0 or 1 in the CSV, are booleans.

use bus::{Axis, AXES};
use mcap::records::MessageHeader;
use scenario::Polynomial;
use serde::ser::{SerializeMap, Serializer};
use serde::Serialize;
use serde_json::json;
use std::collections::BTreeMap;
use std::fs::{self, File};
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// A channel of `timeseries.mcap`: one topic of the loop (docs/design.md, "Topics").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Topic {
    /// `/sensor`: the measured q.
    Sensor,
    /// `/truth`: the simulated world.
    Truth,
    /// `/reference`: the planned trajectory.
    Reference,
    /// `/command`: the controller's answer.
    Command,
    /// `/state`: the full state estimate of the `state` topic, derived from the truth.
    State,
}

/// The number of channels.
pub const NUM_TOPICS: usize = 5;

impl Topic {
    /// The channels, in the order they are added to the file.
    pub const ALL: [Topic; NUM_TOPICS] = [
        Topic::Sensor,
        Topic::Truth,
        Topic::Reference,
        Topic::Command,
        Topic::State,
    ];

    /// The channel's topic name in the file.
    pub const fn name(self) -> &'static str {
        match self {
            Topic::Sensor => "/sensor",
            Topic::Truth => "/truth",
            Topic::Reference => "/reference",
            Topic::Command => "/command",
            Topic::State => "/state",
        }
    }

    /// The name of the channel's schema.
    pub const fn schema_name(self) -> &'static str {
        match self {
            Topic::Sensor => "quadloop.Sensor",
            Topic::Truth => "quadloop.Truth",
            Topic::Reference => "quadloop.Reference",
            Topic::Command => "quadloop.Command",
            Topic::State => "quadloop.State",
        }
    }

    /// What one message of the channel is, for its schema.
    const fn description(self) -> &'static str {
        match self {
            Topic::Sensor => {
                "What the vehicle measures at tick k: positions and Euler angles, no velocities"
            }
            Topic::Truth => {
                "The simulated world at tick k: true state, mass, rotor speeds, disturbances \
                 applied, and what went wrong on the tick before (the plant's view)"
            }
            Topic::Reference => "The planned trajectory at tick k",
            Topic::Command => {
                "The controller's answer to sensor sample k: attitude references, thrust and \
                 torques, rotor speed commands, virtual controls, gains and flags"
            }
            Topic::State => {
                "The state sample k (quadloop::StateSample): world ENU position and velocity, \
                 attitude quaternion of R(eta), FLU body rates; derived from the truth"
            }
        }
    }
}

/// What a column holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A number; written `null` when it is not finite or the field is empty.
    Number,
    /// 0 or 1 in the CSV; a JSON boolean.
    Flag,
}

/// Where a column lands in the MCAP file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lands {
    /// The time of the tick: every message's log time, publish time and sequence.
    Time,
    /// The field `field` of the messages on `topic`.
    Field {
        topic: Topic,
        field: &'static str,
        kind: Kind,
    },
}

/// One column of `timeseries.csv` and where it lands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Column {
    /// The column's name in the CSV header.
    pub name: &'static str,
    /// Where its values go.
    pub lands: Lands,
    /// "[unit] meaning", for the channel's schema.
    pub description: &'static str,
}

/// A column that lands in `topic` as `field` of `kind`.
const fn field(
    name: &'static str,
    topic: Topic,
    field: &'static str,
    kind: Kind,
    description: &'static str,
) -> Column {
    Column {
        name,
        lands: Lands::Field { topic, field, kind },
        description,
    }
}

const fn number(name: &'static str, topic: Topic, f: &'static str, d: &'static str) -> Column {
    field(name, topic, f, Kind::Number, d)
}

const fn flag(name: &'static str, topic: Topic, f: &'static str, d: &'static str) -> Column {
    field(name, topic, f, Kind::Flag, d)
}

use Topic::{Command, Reference, Sensor, Truth};

/// Every column `timeseries.csv` can have (`logger::timeseries`) and where it lands. A file
/// has all of them but the gain-map parameters, of which each axis has one polynomial's
/// set: `gamma_<axis>` (eq. 34) or `zeta_<axis> omega_<axis> pole_<axis>` (eq. 45).
// one line a column reads as the table it is; rustfmt would spread each over five
#[rustfmt::skip]
pub const COLUMNS: &[Column] = &[
    Column {
        name: "t",
        lands: Lands::Time,
        description: "[s] simulated time t_k = k · dt of the tick",
    },
    // references
    number("x_ref", Reference, "x", "[m] reference x*, world frame"),
    number("y_ref", Reference, "y", "[m] reference y*, world frame"),
    number("z_ref", Reference, "z", "[m] reference z*, world frame"),
    number("psi_ref", Reference, "psi", "[rad] reference yaw ψ*"),
    number("phi_ref", Command, "phi_ref", "[rad] attitude reference φ* of eq. (8), computed online"),
    number("theta_ref", Command, "theta_ref", "[rad] attitude reference θ* of eq. (8), computed online"),
    // measured q
    number("x_meas", Sensor, "x", "[m] measured x, world frame"),
    number("y_meas", Sensor, "y", "[m] measured y, world frame"),
    number("z_meas", Sensor, "z", "[m] measured z, world frame"),
    number("phi_meas", Sensor, "phi", "[rad] measured roll φ (Euler angle)"),
    number("theta_meas", Sensor, "theta", "[rad] measured pitch θ (Euler angle)"),
    number("psi_meas", Sensor, "psi", "[rad] measured yaw ψ (Euler angle)"),
    // true q and q̇
    number("x", Truth, "x", "[m] true x, world frame"),
    number("y", Truth, "y", "[m] true y, world frame"),
    number("z", Truth, "z", "[m] true z, world frame"),
    number("phi", Truth, "phi", "[rad] true roll φ"),
    number("theta", Truth, "theta", "[rad] true pitch θ"),
    number("psi", Truth, "psi", "[rad] true yaw ψ"),
    number("x_dot", Truth, "x_dot", "[m/s] true velocity ẋ"),
    number("y_dot", Truth, "y_dot", "[m/s] true velocity ẏ"),
    number("z_dot", Truth, "z_dot", "[m/s] true velocity ż"),
    number("phi_dot", Truth, "phi_dot", "[rad/s] true rate φ̇"),
    number("theta_dot", Truth, "theta_dot", "[rad/s] true rate θ̇"),
    number("psi_dot", Truth, "psi_dot", "[rad/s] true rate ψ̇"),
    number("mass", Truth, "mass", "[kg] true mass m(t), eq. (48)"),
    // commands
    number("u", Command, "u", "[N] main thrust u, eq. (26)"),
    number("tau_phi", Command, "tau_phi", "[N m] generalised torque τ_φ of eq. (5), from eq. (26)"),
    number("tau_theta", Command, "tau_theta", "[N m] generalised torque τ_θ of eq. (5), from eq. (26)"),
    number("tau_psi", Command, "tau_psi", "[N m] generalised torque τ_ψ of eq. (5), from eq. (26)"),
    number("rotor1_cmd", Command, "rotor1", "[rad/s] speed command ω₁ from the mixer (inverse of eq. 1), clipped"),
    number("rotor2_cmd", Command, "rotor2", "[rad/s] speed command ω₂ from the mixer (inverse of eq. 1), clipped"),
    number("rotor3_cmd", Command, "rotor3", "[rad/s] speed command ω₃ from the mixer (inverse of eq. 1), clipped"),
    number("rotor4_cmd", Command, "rotor4", "[rad/s] speed command ω₄ from the mixer (inverse of eq. 1), clipped"),
    // actual rotor speeds
    number("rotor1", Truth, "rotor1", "[rad/s] actual speed of rotor 1 (the command in ideal fidelity)"),
    number("rotor2", Truth, "rotor2", "[rad/s] actual speed of rotor 2 (the command in ideal fidelity)"),
    number("rotor3", Truth, "rotor3", "[rad/s] actual speed of rotor 3 (the command in ideal fidelity)"),
    number("rotor4", Truth, "rotor4", "[rad/s] actual speed of rotor 4 (the command in ideal fidelity)"),
    // virtual controls
    number("v_x", Command, "v_x", "[m/s²] virtual control v_x of eq. (13)"),
    number("v_y", Command, "v_y", "[m/s²] virtual control v_y of eq. (13)"),
    number("v_z", Command, "v_z", "[m/s²] virtual control v_z of eq. (13)"),
    number("v_phi", Command, "v_phi", "[rad/s²] virtual control v_φ of eq. (13)"),
    number("v_theta", Command, "v_theta", "[rad/s²] virtual control v_θ of eq. (13)"),
    number("v_psi", Command, "v_psi", "[rad/s²] virtual control v_ψ of eq. (13)"),
    // gain-map parameters: binomial map, eq. (34)
    number("gamma_x", Command, "gamma_x", "[1/s] gain-map parameter γ of eq. (34), axis x"),
    number("gamma_y", Command, "gamma_y", "[1/s] gain-map parameter γ of eq. (34), axis y"),
    number("gamma_z", Command, "gamma_z", "[1/s] gain-map parameter γ of eq. (34), axis z"),
    number("gamma_phi", Command, "gamma_phi", "[1/s] gain-map parameter γ of eq. (34), axis φ"),
    number("gamma_theta", Command, "gamma_theta", "[1/s] gain-map parameter γ of eq. (34), axis θ"),
    number("gamma_psi", Command, "gamma_psi", "[1/s] gain-map parameter γ of eq. (34), axis ψ"),
    // gain-map parameters: pair map, eq. (45)
    number("zeta_x", Command, "zeta_x", "[-] damping ζ_c of eq. (45), axis x"),
    number("zeta_y", Command, "zeta_y", "[-] damping ζ_c of eq. (45), axis y"),
    number("zeta_z", Command, "zeta_z", "[-] damping ζ_c of eq. (45), axis z"),
    number("zeta_phi", Command, "zeta_phi", "[-] damping ζ_c of eq. (45), axis φ"),
    number("zeta_theta", Command, "zeta_theta", "[-] damping ζ_c of eq. (45), axis θ"),
    number("zeta_psi", Command, "zeta_psi", "[-] damping ζ_c of eq. (45), axis ψ"),
    number("omega_x", Command, "omega_x", "[rad/s] natural frequency ω_c of eq. (45), axis x"),
    number("omega_y", Command, "omega_y", "[rad/s] natural frequency ω_c of eq. (45), axis y"),
    number("omega_z", Command, "omega_z", "[rad/s] natural frequency ω_c of eq. (45), axis z"),
    number("omega_phi", Command, "omega_phi", "[rad/s] natural frequency ω_c of eq. (45), axis φ"),
    number("omega_theta", Command, "omega_theta", "[rad/s] natural frequency ω_c of eq. (45), axis θ"),
    number("omega_psi", Command, "omega_psi", "[rad/s] natural frequency ω_c of eq. (45), axis ψ"),
    number("pole_x", Command, "pole_x", "[1/s] real pole P_c of eq. (45), axis x"),
    number("pole_y", Command, "pole_y", "[1/s] real pole P_c of eq. (45), axis y"),
    number("pole_z", Command, "pole_z", "[1/s] real pole P_c of eq. (45), axis z"),
    number("pole_phi", Command, "pole_phi", "[1/s] real pole P_c of eq. (45), axis φ"),
    number("pole_theta", Command, "pole_theta", "[1/s] real pole P_c of eq. (45), axis θ"),
    number("pole_psi", Command, "pole_psi", "[1/s] real pole P_c of eq. (45), axis ψ"),
    // leading gains
    number("lead_gain_x", Command, "lead_gain_x", "[1/s] leading gain β_{r+3} of eq. (13), axis x (5γ for eq. 34)"),
    number("lead_gain_y", Command, "lead_gain_y", "[1/s] leading gain β_{r+3} of eq. (13), axis y (5γ for eq. 34)"),
    number("lead_gain_z", Command, "lead_gain_z", "[1/s] leading gain β_{r+3} of eq. (13), axis z (5γ for eq. 34)"),
    number("lead_gain_phi", Command, "lead_gain_phi", "[1/s] leading gain β_{r+3} of eq. (13), axis φ (5γ for eq. 34)"),
    number("lead_gain_theta", Command, "lead_gain_theta", "[1/s] leading gain β_{r+3} of eq. (13), axis θ (5γ for eq. 34)"),
    number("lead_gain_psi", Command, "lead_gain_psi", "[1/s] leading gain β_{r+3} of eq. (13), axis ψ (5γ for eq. 34)"),
    // disturbances applied
    number("dist_fx", Truth, "dist_fx", "[N] world-frame disturbance force ζ_x of eq. (4) applied at t_k"),
    number("dist_fy", Truth, "dist_fy", "[N] world-frame disturbance force ζ_y of eq. (4) applied at t_k"),
    number("dist_fz", Truth, "dist_fz", "[N] world-frame disturbance force ζ_z of eq. (4) applied at t_k: vibration (eq. 32) plus ground effect (eq. 40)"),
    number("ground_effect", Truth, "ground_effect", "[N] the ground-effect part ξ_z of eq. (40), included in dist_fz"),
    number("dist_tau_phi", Truth, "dist_tau_phi", "[N m] generalised disturbance torque ξ_φ of eq. (5), eq. (46)"),
    number("dist_tau_theta", Truth, "dist_tau_theta", "[N m] generalised disturbance torque ξ_θ of eq. (5), eq. (46)"),
    number("dist_tau_psi", Truth, "dist_tau_psi", "[N m] generalised disturbance torque ξ_ψ of eq. (5), eq. (46)"),
    // flags
    flag("on_ground", Truth, "on_ground", "[-] the vehicle rests on the ground"),
    flag("idle", Command, "idle", "[-] the vehicle sits on the ground with nothing asked of it; motors idle"),
    flag("tilt_limited", Command, "tilt_limited", "[-] the attitude references of eq. (8) were clipped to the tilt limit"),
    flag("rotor_saturated", Command, "rotor_saturated", "[-] at least one rotor speed command was clipped to its limits"),
    flag("miss", Truth, "miss", "[-] the command of the tick before had not arrived when this tick started; the plant held the last applied command (a deadline miss)"),
    flag("overrun", Truth, "overrun", "[-] the real-time plant started this tick late by more than a tick and integrated the elapsed ticks with the held command"),
    flag("rejected", Truth, "rejected", "[-] the command for the tick before came but was rejected as invalid"),
    flag("failsafe", Truth, "failsafe", "[-] the actuator failsafe ramped the held command down over the tick before"),
    flag("sensor_held", Command, "sensor_held", "[-] a measured channel was invalid and its last valid value was used"),
    flag("reference_held", Command, "reference_held", "[-] the reference was invalid and the last valid one was used"),
];

/// Every gain-map polynomial. A test matches on [`Polynomial`] exhaustively, so that a new
/// one does not compile until it is listed here and its columns are in [`COLUMNS`].
const POLYNOMIALS: [Polynomial; 2] = [Polynomial::Binomial, Polynomial::Pair];

/// The gain columns of `axis` under `polynomial`, as `logger::timeseries` names them.
fn gain_columns(polynomial: Polynomial, axis: Axis) -> Vec<String> {
    polynomial
        .param_names()
        .iter()
        .map(|p| format!("{p}_{}", axis.name()))
        .collect()
}

/// Whether `name` is a gain column of `axis` under any polynomial.
fn is_gain_column_of(name: &str, axis: Axis) -> bool {
    POLYNOMIALS
        .iter()
        .any(|&p| gain_columns(p, axis).iter().any(|g| g == name))
}

/// What [`write_mcap`] wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct McapSummary {
    /// Data rows of the CSV (ticks).
    pub rows: u64,
    /// Messages written per channel, in the order of [`Topic::ALL`].
    pub messages: [(Topic, u64); NUM_TOPICS],
}

/// One field of a channel: which header column it comes from.
struct Field {
    column: usize,
    field: &'static str,
    kind: Kind,
}

/// How one file's header lands: the table entry of each column, and each channel's fields.
struct Plan {
    columns: Vec<&'static Column>,
    time: usize,
    /// Per channel, in the order of [`Topic::ALL`] (none for `/state`, which is derived).
    fields: [Vec<Field>; NUM_TOPICS],
    /// The columns of the true q and q̇ that `/state` is derived from, in
    /// [`STATE_INPUTS`]'s order.
    state_inputs: [usize; 12],
}

/// The truth columns `/state` is derived from: q = (x, y, z, φ, θ, ψ), then q̇.
const STATE_INPUTS: [&str; 12] = [
    "x",
    "y",
    "z",
    "phi",
    "theta",
    "psi",
    "x_dot",
    "y_dot",
    "z_dot",
    "phi_dot",
    "theta_dot",
    "psi_dot",
];

/// The fields of a `/state` message, with "[unit] meaning".
const STATE_FIELDS: [(&str, &str); 13] = [
    ("x", "[m] position x, world frame (ENU)"),
    ("y", "[m] position y, world frame (ENU)"),
    ("z", "[m] position z, world frame (ENU, up)"),
    ("x_dot", "[m/s] velocity, world frame"),
    ("y_dot", "[m/s] velocity, world frame"),
    ("z_dot", "[m/s] velocity, world frame"),
    ("qw", "[-] attitude quaternion w of R(eta) = Rz(psi) Rx(-phi) Ry(-theta), body (FLU) to world, w >= 0"),
    ("qx", "[-] attitude quaternion x"),
    ("qy", "[-] attitude quaternion y"),
    ("qz", "[-] attitude quaternion z"),
    ("wx", "[rad/s] body rate about body x (FLU)"),
    ("wy", "[rad/s] body rate about body y (FLU)"),
    ("wz", "[rad/s] body rate about body z (FLU)"),
];

impl Plan {
    /// Checks `header` against [`COLUMNS`]; the error names the offending columns.
    fn new(header: &csv::ByteRecord) -> Result<Self, String> {
        if header.is_empty() || header == &csv::ByteRecord::from(vec![""]) {
            return Err("empty: no header".to_string());
        }
        let mut columns: Vec<&'static Column> = Vec::with_capacity(header.len());
        for name in header {
            let name = String::from_utf8_lossy(name);
            let column = COLUMNS
                .iter()
                .find(|c| c.name == name)
                .ok_or_else(|| format!("unknown column {name:?}"))?;
            if columns.iter().any(|c| c.name == name) {
                return Err(format!("column {name:?} appears twice"));
            }
            columns.push(column);
        }
        let has = |name: &str| columns.iter().any(|c| c.name == name);
        let missing: Vec<&str> = COLUMNS
            .iter()
            .map(|c| c.name)
            .filter(|&name| !AXES.iter().any(|&a| is_gain_column_of(name, a)) && !has(name))
            .collect();
        if !missing.is_empty() {
            return Err(format!("missing columns {}", missing.join(", ")));
        }
        for axis in AXES {
            let present: Vec<&str> = columns
                .iter()
                .map(|c| c.name)
                .filter(|name| is_gain_column_of(name, axis))
                .collect();
            if !POLYNOMIALS
                .iter()
                .any(|&p| gain_columns(p, axis) == present)
            {
                let expected: Vec<String> = POLYNOMIALS
                    .iter()
                    .map(|&p| gain_columns(p, axis).join(" "))
                    .collect();
                return Err(format!(
                    "the gain columns of axis {} are [{}]; expected [{}]",
                    axis.name(),
                    present.join(" "),
                    expected.join("] or [")
                ));
            }
        }
        let time = columns
            .iter()
            .position(|c| c.lands == Lands::Time)
            .expect("t is not a gain column, so it is present");
        let fields = Topic::ALL.map(|topic| {
            columns
                .iter()
                .enumerate()
                .filter_map(|(column, c)| match c.lands {
                    Lands::Field {
                        topic: t,
                        field,
                        kind,
                    } if t == topic => Some(Field {
                        column,
                        field,
                        kind,
                    }),
                    _ => None,
                })
                .collect()
        });
        let state_inputs = STATE_INPUTS.map(|name| {
            columns
                .iter()
                .position(|c| c.name == name)
                .expect("a truth column is not a gain column, so it is present")
        });
        Ok(Self {
            columns,
            time,
            fields,
            state_inputs,
        })
    }

    /// The JSON Schema of the derived `/state` messages.
    fn state_schema(&self) -> Vec<u8> {
        let mut properties = serde_json::Map::new();
        for (field, description) in STATE_FIELDS {
            properties.insert(
                field.to_string(),
                json!({ "type": ["number", "null"], "description": description }),
            );
        }
        let required: Vec<&str> = STATE_FIELDS.iter().map(|(f, _)| *f).collect();
        let schema = json!({
            "$schema": "https://json-schema.org/draft/2020-12/schema",
            "title": Topic::State.schema_name(),
            "description": format!(
                "{}; logged at the tick's simulated time, sequence = tick index k",
                Topic::State.description()
            ),
            "type": "object",
            "properties": properties,
            "required": required,
            "additionalProperties": false,
        });
        serde_json::to_vec(&schema).expect("a JSON value serialises")
    }

    /// The `/state` message of one row, as `StateSample::from_truth` makes it.
    fn state_values(&self, values: &[Value]) -> [Option<f64>; 13] {
        let input = self.state_inputs.map(|column| match values[column] {
            Value::Number(Some(v)) => v,
            _ => f64::NAN,
        });
        let mut truth = bus::TruthSample::default();
        truth.position.copy_from_slice(&input[..6]);
        truth.velocity.copy_from_slice(&input[6..]);
        let state = bus::topics::StateSample::from_truth(&truth, 0);
        let all = [
            state.position[0],
            state.position[1],
            state.position[2],
            state.velocity[0],
            state.velocity[1],
            state.velocity[2],
            state.quaternion[0],
            state.quaternion[1],
            state.quaternion[2],
            state.quaternion[3],
            state.body_rates[0],
            state.body_rates[1],
            state.body_rates[2],
        ];
        all.map(|v| Some(v).filter(|v| v.is_finite()))
    }

    /// The JSON Schema of `topic`'s messages.
    fn schema(&self, topic: Topic) -> Vec<u8> {
        if topic == Topic::State {
            return self.state_schema();
        }
        let fields = &self.fields[topic_index(topic)];
        let mut properties = serde_json::Map::new();
        for f in fields {
            let ty = match f.kind {
                Kind::Number => json!(["number", "null"]),
                Kind::Flag => json!("boolean"),
            };
            let column = self.columns[f.column];
            let description = format!(
                "{} (timeseries.csv column {})",
                column.description, column.name
            );
            properties.insert(
                f.field.to_string(),
                json!({ "type": ty, "description": description }),
            );
        }
        let required: Vec<&str> = fields.iter().map(|f| f.field).collect();
        let schema = json!({
            "$schema": "https://json-schema.org/draft/2020-12/schema",
            "title": topic.schema_name(),
            "description": format!(
                "{}; logged at the tick's simulated time, sequence = tick index k",
                topic.description()
            ),
            "type": "object",
            "properties": properties,
            "required": required,
            "additionalProperties": false,
        });
        serde_json::to_vec(&schema).expect("a JSON value serialises")
    }
}

/// The index of `topic` in [`Topic::ALL`].
fn topic_index(topic: Topic) -> usize {
    Topic::ALL
        .iter()
        .position(|&t| t == topic)
        .expect("every topic is in Topic::ALL")
}

/// One parsed CSV field.
#[derive(Debug, Clone, Copy)]
enum Value {
    /// `None` when not finite or empty: JSON `null`.
    Number(Option<f64>),
    Flag(bool),
}

impl Serialize for Value {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match *self {
            Value::Number(v) => v.serialize(s),
            Value::Flag(b) => s.serialize_bool(b),
        }
    }
}

/// Parses a number field: empty, NaN and ±inf give `None`.
fn parse_number(field: &[u8], column: &Column) -> Result<Option<f64>, String> {
    if field.is_empty() {
        return Ok(None);
    }
    let v: f64 = std::str::from_utf8(field)
        .ok()
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| {
            format!(
                "column {}: not a number: {:?}",
                column.name,
                String::from_utf8_lossy(field)
            )
        })?;
    Ok(Some(v).filter(|v| v.is_finite()))
}

/// Parses one field as its column says.
fn parse(field: &[u8], column: &Column) -> Result<Value, String> {
    match column.lands {
        Lands::Time
        | Lands::Field {
            kind: Kind::Number, ..
        } => parse_number(field, column).map(Value::Number),
        Lands::Field {
            kind: Kind::Flag, ..
        } => match field {
            b"0" => Ok(Value::Flag(false)),
            b"1" => Ok(Value::Flag(true)),
            _ => Err(format!(
                "column {}: a flag is 0 or 1, not {:?}",
                column.name,
                String::from_utf8_lossy(field)
            )),
        },
    }
}

/// Writes the JSON object of one message into `buf`, which it clears first.
fn write_message(buf: &mut Vec<u8>, fields: &[Field], values: &[Value]) -> serde_json::Result<()> {
    buf.clear();
    let mut ser = serde_json::Serializer::new(&mut *buf);
    let mut map = ser.serialize_map(Some(fields.len()))?;
    for f in fields {
        map.serialize_entry(f.field, &values[f.column])?;
    }
    map.end()
}

/// Writes the JSON object of one `/state` message into `buf`, which it clears first.
fn write_state_message(buf: &mut Vec<u8>, values: &[Option<f64>; 13]) -> serde_json::Result<()> {
    buf.clear();
    let mut ser = serde_json::Serializer::new(&mut *buf);
    let mut map = ser.serialize_map(Some(values.len()))?;
    for ((field, _), v) in STATE_FIELDS.iter().zip(values) {
        map.serialize_entry(field, v)?;
    }
    map.end()
}

/// A one-line message for a CSV reading error, naming the file and the line.
fn csv_error(csv_path: &Path, e: &csv::Error) -> String {
    match e.kind() {
        csv::ErrorKind::UnequalLengths {
            pos: Some(pos),
            expected_len,
            len,
        } => format!(
            "{}: line {}: {len} fields, the header has {expected_len}",
            csv_path.display(),
            pos.line()
        ),
        csv::ErrorKind::Io(io) => format!("{}: {io}", csv_path.display()),
        _ => format!("{}: {e}", csv_path.display()),
    }
}

/// Converts the `timeseries.csv` at `csv_path` into the MCAP file `mcap_path` (see the
/// module's documentation for what lands where).
///
/// The file is written to a temporary file in the same directory and renamed into place
/// once complete, so a failed conversion leaves no `mcap_path` behind (nor replaces one
/// already there). The error is one line that names the file, and the line for bad rows.
pub fn write_mcap(csv_path: &Path, mcap_path: &Path) -> Result<McapSummary, String> {
    let file =
        File::open(csv_path).map_err(|e| format!("{}: cannot open: {e}", csv_path.display()))?;
    let mut reader = csv::ReaderBuilder::new()
        .buffer_capacity(1 << 16)
        .from_reader(file);
    let header = reader
        .byte_headers()
        .map_err(|e| csv_error(csv_path, &e))?
        .clone();
    let plan = Plan::new(&header).map_err(|e| format!("{}: header: {e}", csv_path.display()))?;
    let tmp = temporary_path(mcap_path)?;
    let result = convert(&mut reader, &plan, csv_path, &tmp, mcap_path).and_then(|summary| {
        fs::rename(&tmp, mcap_path)
            .map_err(|e| format!("{}: cannot rename into place: {e}", mcap_path.display()))?;
        Ok(summary)
    });
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// `dir/.name.tmp` for `dir/name`: hidden, and in the same directory so the rename is atomic.
fn temporary_path(mcap_path: &Path) -> Result<PathBuf, String> {
    let name = mcap_path
        .file_name()
        .ok_or_else(|| format!("{}: not a file name", mcap_path.display()))?;
    let mut tmp = std::ffi::OsString::from(".");
    tmp.push(name);
    tmp.push(".tmp");
    Ok(mcap_path.with_file_name(tmp))
}

/// Reads the rows after the header and writes the whole MCAP file to `tmp`.
fn convert(
    reader: &mut csv::Reader<File>,
    plan: &Plan,
    csv_path: &Path,
    tmp: &Path,
    mcap_path: &Path,
) -> Result<McapSummary, String> {
    let out = |e: &dyn std::fmt::Display| format!("{}: {e}", mcap_path.display());
    let file = File::create(tmp).map_err(|e| out(&e))?;
    let mut writer = mcap::WriteOptions::new()
        .create(BufWriter::with_capacity(1 << 20, file))
        .map_err(|e| out(&e))?;
    let mut channel_ids = [0u16; NUM_TOPICS];
    for (id, topic) in channel_ids.iter_mut().zip(Topic::ALL) {
        let schema = writer
            .add_schema(topic.schema_name(), "jsonschema", &plan.schema(topic))
            .map_err(|e| out(&e))?;
        *id = writer
            .add_channel(schema, topic.name(), "json", &BTreeMap::new())
            .map_err(|e| out(&e))?;
    }

    let mut record = csv::ByteRecord::new();
    let mut values = vec![Value::Number(None); plan.columns.len()];
    let mut buf: Vec<u8> = Vec::with_capacity(4096);
    let mut rows = 0u64;
    while reader
        .read_byte_record(&mut record)
        .map_err(|e| csv_error(csv_path, &e))?
    {
        let line = record.position().map_or(0, |p| p.line());
        let at = |e: String| format!("{}: line {line}: {e}", csv_path.display());
        for ((value, field), column) in values.iter_mut().zip(&record).zip(&plan.columns) {
            *value = parse(field, column).map_err(at)?;
        }
        let t = match values[plan.time] {
            Value::Number(Some(t)) if t >= 0.0 => t,
            _ => {
                return Err(at(format!(
                    "column t: not a finite time ≥ 0: {:?}",
                    String::from_utf8_lossy(&record[plan.time])
                )))
            }
        };
        let time_ns = (t * 1e9).round() as u64;
        let tick = (t / bus::DT).round() as u64;
        let sequence = u32::try_from(tick).map_err(|_| {
            at(format!(
                "tick {tick} is beyond the 2³² ticks an MCAP sequence number holds"
            ))
        })?;
        for ((&channel_id, fields), topic) in channel_ids.iter().zip(&plan.fields).zip(Topic::ALL) {
            if topic == Topic::State {
                write_state_message(&mut buf, &plan.state_values(&values))
            } else {
                write_message(&mut buf, fields, &values)
            }
            .map_err(|e| out(&e))?;
            let header = MessageHeader {
                channel_id,
                sequence,
                log_time: time_ns,
                publish_time: time_ns,
            };
            writer
                .write_to_known_channel(&header, &buf)
                .map_err(|e| out(&e))?;
        }
        rows += 1;
    }

    let summary = writer.finish().map_err(|e| out(&e))?;
    let file = writer
        .into_inner()
        .into_inner()
        .map_err(|e| out(&e.into_error()))?;
    file.sync_all().map_err(|e| out(&e))?;
    let stats = summary.stats.unwrap_or_default();
    let messages = Topic::ALL.map(|topic| {
        let id = channel_ids[topic_index(topic)];
        (
            topic,
            stats.channel_message_counts.get(&id).copied().unwrap_or(0),
        )
    });
    Ok(McapSummary { rows, messages })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn column_names_and_fields_are_unique() {
        let names: HashSet<&str> = COLUMNS.iter().map(|c| c.name).collect();
        assert_eq!(names.len(), COLUMNS.len());
        let mut fields = HashSet::new();
        for c in COLUMNS {
            if let Lands::Field { topic, field, .. } = c.lands {
                assert!(fields.insert((topic, field)), "{} lands twice", c.name);
                let plain = field
                    .bytes()
                    .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'_');
                assert!(plain, "field {field} needs no escaping");
            }
        }
        let times = COLUMNS.iter().filter(|c| c.lands == Lands::Time).count();
        assert_eq!(times, 1);
    }

    #[test]
    fn descriptions_give_a_unit() {
        for c in COLUMNS {
            assert!(c.description.starts_with('['), "{}", c.name);
        }
    }

    #[test]
    fn every_polynomial_has_its_gain_columns() {
        for p in POLYNOMIALS {
            // a new polynomial fails to compile here until it is listed in POLYNOMIALS
            match p {
                Polynomial::Binomial | Polynomial::Pair => {}
            }
            for axis in AXES {
                for name in gain_columns(p, axis) {
                    assert!(COLUMNS.iter().any(|c| c.name == name), "{name}");
                }
            }
        }
    }

    #[test]
    fn message_json_is_valid_with_nulls_and_booleans() {
        let fields = [
            Field {
                column: 0,
                field: "a",
                kind: Kind::Number,
            },
            Field {
                column: 1,
                field: "b",
                kind: Kind::Flag,
            },
            Field {
                column: 2,
                field: "c",
                kind: Kind::Number,
            },
        ];
        let values = [
            Value::Number(Some(-1.5e-7)),
            Value::Flag(true),
            Value::Number(None),
        ];
        let mut buf = b"left over".to_vec();
        write_message(&mut buf, &fields, &values).unwrap();
        assert_eq!(buf, br#"{"a":-1.5e-7,"b":true,"c":null}"#);
    }

    #[test]
    fn numbers_parse_to_null_when_not_finite() {
        let c = &COLUMNS[1];
        assert_eq!(parse_number(b"2.5", c), Ok(Some(2.5)));
        for text in [&b""[..], b"NaN", b"inf", b"-inf"] {
            assert_eq!(parse_number(text, c), Ok(None));
        }
        let e = parse_number(b"2,5", c).unwrap_err();
        assert_eq!(e, r#"column x_ref: not a number: "2,5""#);
    }
}
