//! `timeseries.csv`: one row a tick, streamed to disk as the run goes.
//!
//! Columns: time; references (x*, y*, z*, ψ*, and the online φ*, θ*); measured q; true q
//! and q̇; true mass; commands u, τ; rotor speed commands and actual speeds; virtual
//! controls v; gain-map parameters and leading gain β_{r+3} per axis; disturbances
//! applied; flags. Numbers are written in their shortest round-trip form.

use bus::topics::{
    COMMAND_FLAG_IDLE, COMMAND_FLAG_REFERENCE_HELD, COMMAND_FLAG_ROTOR_SATURATED,
    COMMAND_FLAG_SENSOR_HELD, COMMAND_FLAG_TILT_LIMITED, TRUTH_FLAG_FAILSAFE, TRUTH_FLAG_MISS,
    TRUTH_FLAG_ON_GROUND, TRUTH_FLAG_OVERRUN, TRUTH_FLAG_REJECTED,
};
use bus::{CommandSample, ReferenceSample, SensorSample, TruthSample, AXES, NUM_ROTORS};
use scenario::Scenario;
use std::io::Write;

/// The columns of `scenario`'s time series, in order (the module docs).
pub fn header(scenario: &Scenario) -> Vec<String> {
    let mut header: Vec<String> = vec!["t".into()];
    for name in ["x_ref", "y_ref", "z_ref", "psi_ref", "phi_ref", "theta_ref"] {
        header.push(name.into());
    }
    for axis in AXES {
        header.push(format!("{}_meas", axis.name()));
    }
    for axis in AXES {
        header.push(axis.name().into());
    }
    for axis in AXES {
        header.push(format!("{}_dot", axis.name()));
    }
    header.push("mass".into());
    for name in ["u", "tau_phi", "tau_theta", "tau_psi"] {
        header.push(name.into());
    }
    for i in 1..=NUM_ROTORS {
        header.push(format!("rotor{i}_cmd"));
    }
    for i in 1..=NUM_ROTORS {
        header.push(format!("rotor{i}"));
    }
    for axis in AXES {
        header.push(format!("v_{}", axis.name()));
    }
    for (axis, gains) in AXES.iter().zip(scenario.controller.axes()) {
        for p in gains.polynomial.param_names() {
            header.push(format!("{p}_{}", axis.name()));
        }
    }
    for axis in AXES {
        header.push(format!("lead_gain_{}", axis.name()));
    }
    for name in [
        "dist_fx",
        "dist_fy",
        "dist_fz",
        "ground_effect",
        "dist_tau_phi",
        "dist_tau_theta",
        "dist_tau_psi",
    ] {
        header.push(name.into());
    }
    for name in [
        "on_ground",
        "idle",
        "tilt_limited",
        "rotor_saturated",
        "miss",
        "overrun",
        "rejected",
        "failsafe",
        "sensor_held",
        "reference_held",
    ] {
        header.push(name.into());
    }
    header
}

/// Streams rows into a CSV writer; formatting does not allocate.
pub struct TimeseriesWriter<W: Write> {
    csv: csv::Writer<W>,
    /// For each axis, how many gain parameters it has.
    params_per_axis: [usize; 6],
    number: ryu::Buffer,
}

impl<W: Write> TimeseriesWriter<W> {
    /// Writes the header for `scenario`'s axes.
    pub fn new(out: W, scenario: &Scenario) -> csv::Result<Self> {
        let mut csv = csv::Writer::from_writer(out);
        csv.write_record(header(scenario))?;
        Ok(Self::resume_csv(csv, scenario))
    }

    /// Continues a time series another writer began (a restarted logger): no header.
    pub fn resume(out: W, scenario: &Scenario) -> Self {
        Self::resume_csv(csv::Writer::from_writer(out), scenario)
    }

    fn resume_csv(csv: csv::Writer<W>, scenario: &Scenario) -> Self {
        let mut params_per_axis = [0; 6];
        for (i, gains) in scenario.controller.axes().iter().enumerate() {
            params_per_axis[i] = gains.polynomial.param_names().len();
        }
        Self {
            csv,
            params_per_axis,
            number: ryu::Buffer::new(),
        }
    }

    /// Writes out what is buffered.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.csv.flush()
    }

    /// The inner writer.
    pub fn get_ref(&self) -> &W {
        self.csv.get_ref()
    }

    #[inline]
    fn num(&mut self, v: f64) -> csv::Result<()> {
        if v.is_finite() {
            self.csv.write_field(self.number.format_finite(v))
        } else if v.is_nan() {
            self.csv.write_field("NaN")
        } else if v > 0.0 {
            self.csv.write_field("inf")
        } else {
            self.csv.write_field("-inf")
        }
    }

    #[inline]
    fn flag(&mut self, on: bool) -> csv::Result<()> {
        self.csv.write_field(if on { "1" } else { "0" })
    }

    /// One row for tick k.
    pub fn write(
        &mut self,
        t: f64,
        sensor: &SensorSample,
        truth: &TruthSample,
        reference: &ReferenceSample,
        command: &CommandSample,
    ) -> csv::Result<()> {
        self.num(t)?;
        for v in reference.position {
            self.num(v)?;
        }
        self.num(reference.yaw)?;
        self.num(command.attitude_ref[0])?;
        self.num(command.attitude_ref[1])?;
        for v in sensor.measured {
            self.num(v)?;
        }
        for v in truth.position {
            self.num(v)?;
        }
        for v in truth.velocity {
            self.num(v)?;
        }
        self.num(truth.mass)?;
        self.num(command.thrust)?;
        for v in command.torque {
            self.num(v)?;
        }
        for v in command.rotor_speed {
            self.num(v)?;
        }
        for v in truth.rotor_speed {
            self.num(v)?;
        }
        for v in command.virtual_control {
            self.num(v)?;
        }
        for i in 0..6 {
            for p in 0..self.params_per_axis[i] {
                self.num(command.gain_params[i][p])?;
            }
        }
        for v in command.lead_gain {
            self.num(v)?;
        }
        for v in truth.force_disturbance {
            self.num(v)?;
        }
        self.num(truth.ground_effect)?;
        for v in truth.torque_disturbance {
            self.num(v)?;
        }
        self.flag(truth.flags & TRUTH_FLAG_ON_GROUND != 0)?;
        self.flag(command.flags & COMMAND_FLAG_IDLE != 0)?;
        self.flag(command.flags & COMMAND_FLAG_TILT_LIMITED != 0)?;
        self.flag(command.flags & COMMAND_FLAG_ROTOR_SATURATED != 0)?;
        // what went wrong on the tick before (the plant's view) and what the controller held
        self.flag(truth.flags & TRUTH_FLAG_MISS != 0)?;
        self.flag(truth.flags & TRUTH_FLAG_OVERRUN != 0)?;
        self.flag(truth.flags & TRUTH_FLAG_REJECTED != 0)?;
        self.flag(truth.flags & TRUTH_FLAG_FAILSAFE != 0)?;
        self.flag(command.flags & COMMAND_FLAG_SENSOR_HELD != 0)?;
        self.flag(command.flags & COMMAND_FLAG_REFERENCE_HELD != 0)?;
        self.csv.write_record(None::<&[u8]>)
    }

    /// Flushes and returns the inner writer.
    pub fn finish(self) -> std::io::Result<W> {
        self.csv.into_inner().map_err(|e| e.into_error())
    }
}
