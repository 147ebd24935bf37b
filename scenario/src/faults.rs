//! The fault plan of a scenario (`[[faults]]`, docs/scenarios.md): what goes wrong, when,
//! and for how long, injected outside the controller's logic (docs/design.md, invariant I5).
//!
//! Four families, each applied by the part of the system that owns it:
//! - process faults (`kill`, `stall`): the launcher, on the real PIDs;
//! - sample faults (`drop`, `delay`, `duplicate`, `reorder`, `corrupt`, `freeze`): the shim
//!   in the publishing port ([`crate::shim`]);
//! - sensor faults (`sensor-noise`, `sensor-bias`, `sensor-drift`, `sensor-dropout`): the
//!   plant's sensor model;
//! - actuator faults (`rotor-efficiency`, `rotor-stuck`): the plant's rotor model.
//!
//! Times are simulated seconds, so a fault hits the same tick in `sim`, lockstep and real
//! time. A fault is active on ticks k with `at` ≤ t_k < `at` + `duration` (no duration: to
//! the end of the run); sample faults may also stop after `count` samples.

use serde::{Deserialize, Serialize};

/// One fault of the plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Fault {
    /// SIGKILL the process at `at`; start it again `restart_after` seconds (wall clock)
    /// later, if given. Killing the plant ends the run (`plant_lost`).
    Kill {
        process: Process,
        /// [s]
        at: f64,
        /// [s] wall-clock delay before the restart; absent: no restart.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        restart_after: Option<f64>,
    },
    /// SIGSTOP the process at `at`, SIGCONT it `duration` seconds (wall clock) later.
    Stall {
        process: Process,
        /// [s]
        at: f64,
        /// [s]
        duration: f64,
    },
    /// Samples are not published: each with `probability`, or every `every`-th one.
    Drop {
        topic: FaultTopic,
        /// [s]
        at: f64,
        /// [s] absent: to the end of the run
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration: Option<f64>,
        /// [-] at most this many samples; absent: no limit
        #[serde(default, skip_serializing_if = "Option::is_none")]
        count: Option<u64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        probability: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        every: Option<u64>,
    },
    /// Samples are published `ticks` ticks late (a FIFO: their order is kept).
    Delay {
        topic: FaultTopic,
        /// [s]
        at: f64,
        /// [s] absent: to the end of the run
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration: Option<f64>,
        /// [-] at most this many samples; absent: no limit
        #[serde(default, skip_serializing_if = "Option::is_none")]
        count: Option<u64>,
        /// [ticks] 1..=[`MAX_DELAY_TICKS`]
        ticks: u32,
    },
    /// Every sample is published twice.
    Duplicate {
        topic: FaultTopic,
        /// [s]
        at: f64,
        /// [s] absent: to the end of the run
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration: Option<f64>,
        /// [-] at most this many samples; absent: no limit
        #[serde(default, skip_serializing_if = "Option::is_none")]
        count: Option<u64>,
    },
    /// Consecutive samples are published in swapped pairs: k+1 before k.
    Reorder {
        topic: FaultTopic,
        /// [s]
        at: f64,
        /// [s] absent: to the end of the run
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration: Option<f64>,
        /// [-] at most this many samples; absent: no limit
        #[serde(default, skip_serializing_if = "Option::is_none")]
        count: Option<u64>,
    },
    /// One field of each sample is overwritten with `value`.
    Corrupt {
        topic: FaultTopic,
        /// [s]
        at: f64,
        /// [s] absent: to the end of the run
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration: Option<f64>,
        /// [-] at most this many samples; absent: no limit
        #[serde(default, skip_serializing_if = "Option::is_none")]
        count: Option<u64>,
        /// A field of the topic: [`FaultTopic::fields`].
        field: String,
        value: CorruptValue,
    },
    /// The last sample published before the fault is published again in place of each new
    /// one, sequence number and all (a stuck transmit buffer).
    Freeze {
        topic: FaultTopic,
        /// [s]
        at: f64,
        /// [s] absent: to the end of the run
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration: Option<f64>,
        /// [-] at most this many samples; absent: no limit
        #[serde(default, skip_serializing_if = "Option::is_none")]
        count: Option<u64>,
    },
    /// Gaussian noise of standard deviation `sigma` added to one measured channel.
    SensorNoise {
        channel: Channel,
        /// [s]
        at: f64,
        /// [s] absent: to the end of the run
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration: Option<f64>,
        /// [m or rad]
        sigma: f64,
    },
    /// A constant `bias` added to one channel.
    SensorBias {
        channel: Channel,
        /// [s]
        at: f64,
        /// [s] absent: to the end of the run
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration: Option<f64>,
        /// [m or rad]
        bias: f64,
    },
    /// An error growing at `rate` per second from the fault's start.
    SensorDrift {
        channel: Channel,
        /// [s]
        at: f64,
        /// [s] absent: to the end of the run
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration: Option<f64>,
        /// [m/s or rad/s]
        rate: f64,
    },
    /// The channel reads NaN: no measurement.
    SensorDropout {
        channel: Channel,
        /// [s]
        at: f64,
        /// [s] absent: to the end of the run
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration: Option<f64>,
    },
    /// Rotor `rotor` (1..=4) produces `efficiency` × its thrust and drag torque.
    RotorEfficiency {
        rotor: u32,
        /// [s]
        at: f64,
        /// [s] absent: to the end of the run
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration: Option<f64>,
        /// [-] 0..=1
        efficiency: f64,
    },
    /// Rotor `rotor` turns at `speed` whatever it is commanded.
    RotorStuck {
        rotor: u32,
        /// [s]
        at: f64,
        /// [s] absent: to the end of the run
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration: Option<f64>,
        /// [rad/s]
        speed: f64,
    },
}

/// [ticks] The longest `delay` the shim holds samples for.
pub const MAX_DELAY_TICKS: u32 = 64;

/// When a fault is active.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    /// [s] first active time
    pub at: f64,
    /// [s] how long; `None`: to the end of the run
    pub duration: Option<f64>,
}

impl Window {
    /// [s] The end of the window, infinite when open.
    pub fn end(&self) -> f64 {
        self.duration.map_or(f64::INFINITY, |d| self.at + d)
    }

    /// True if tick time `t` is in [at, end).
    #[inline]
    pub fn contains(&self, t: f64) -> bool {
        t >= self.at && t < self.end()
    }
}

/// A process of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Process {
    Plant,
    Controller,
    Reference,
    Logger,
}

impl Process {
    /// Every process, in start order.
    pub const ALL: [Process; 4] = [
        Process::Plant,
        Process::Controller,
        Process::Reference,
        Process::Logger,
    ];

    /// The role name (`quadloop <role>`).
    pub const fn name(self) -> &'static str {
        match self {
            Process::Plant => "plant",
            Process::Controller => "controller",
            Process::Reference => "reference",
            Process::Logger => "logger",
        }
    }
}

/// A topic a sample fault may hit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FaultTopic {
    Sensor,
    Truth,
    Reference,
    Command,
}

impl FaultTopic {
    /// The topic name (docs/design.md, "Topics").
    pub const fn name(self) -> &'static str {
        match self {
            FaultTopic::Sensor => "sensor",
            FaultTopic::Truth => "truth",
            FaultTopic::Reference => "reference",
            FaultTopic::Command => "command",
        }
    }

    /// The fields a `corrupt` fault may name, in the order of
    /// [`crate::ports::Topic::field_mut`].
    pub const fn fields(self) -> &'static [&'static str] {
        match self {
            FaultTopic::Sensor | FaultTopic::Truth => &["x", "y", "z", "phi", "theta", "psi"],
            FaultTopic::Reference => &["x", "y", "z", "psi"],
            FaultTopic::Command => &[
                "thrust",
                "tau_phi",
                "tau_theta",
                "tau_psi",
                "rotor1",
                "rotor2",
                "rotor3",
                "rotor4",
                "phi_ref",
                "theta_ref",
            ],
        }
    }
}

/// A measured channel of the `sensor` topic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Channel {
    X,
    Y,
    Z,
    Phi,
    Theta,
    Psi,
}

impl Channel {
    /// Its index in `SensorSample::measured` (q = [x y z φ θ ψ]).
    pub const fn index(self) -> usize {
        self as usize
    }
}

/// What a `corrupt` fault writes: a number, or `"nan"`, `"inf"`, `"-inf"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum CorruptValue {
    Number(f64),
    Special(SpecialValue),
}

/// The non-finite values a `corrupt` fault may write.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SpecialValue {
    #[serde(rename = "nan")]
    Nan,
    #[serde(rename = "inf")]
    Inf,
    #[serde(rename = "-inf")]
    NegInf,
}

/// Reads a number or one of the three names, and names the value it refuses (an untagged
/// enum's error would not).
impl<'de> Deserialize<'de> for CorruptValue {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Expect;
        impl serde::de::Visitor<'_> for Expect {
            type Value = CorruptValue;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(r#"a number, "nan", "inf" or "-inf""#)
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<CorruptValue, E> {
                Ok(CorruptValue::Number(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<CorruptValue, E> {
                Ok(CorruptValue::Number(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<CorruptValue, E> {
                Ok(CorruptValue::Number(v as f64))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<CorruptValue, E> {
                match v {
                    "nan" => Ok(CorruptValue::Special(SpecialValue::Nan)),
                    "inf" => Ok(CorruptValue::Special(SpecialValue::Inf)),
                    "-inf" => Ok(CorruptValue::Special(SpecialValue::NegInf)),
                    _ => Err(E::invalid_value(serde::de::Unexpected::Str(v), &self)),
                }
            }
        }
        d.deserialize_any(Expect)
    }
}

impl CorruptValue {
    /// The value as an f64.
    pub fn value(self) -> f64 {
        match self {
            CorruptValue::Number(v) => v,
            CorruptValue::Special(SpecialValue::Nan) => f64::NAN,
            CorruptValue::Special(SpecialValue::Inf) => f64::INFINITY,
            CorruptValue::Special(SpecialValue::NegInf) => f64::NEG_INFINITY,
        }
    }
}

impl Fault {
    /// The `kind` key.
    pub fn kind(&self) -> &'static str {
        match self {
            Fault::Kill { .. } => "kill",
            Fault::Stall { .. } => "stall",
            Fault::Drop { .. } => "drop",
            Fault::Delay { .. } => "delay",
            Fault::Duplicate { .. } => "duplicate",
            Fault::Reorder { .. } => "reorder",
            Fault::Corrupt { .. } => "corrupt",
            Fault::Freeze { .. } => "freeze",
            Fault::SensorNoise { .. } => "sensor-noise",
            Fault::SensorBias { .. } => "sensor-bias",
            Fault::SensorDrift { .. } => "sensor-drift",
            Fault::SensorDropout { .. } => "sensor-dropout",
            Fault::RotorEfficiency { .. } => "rotor-efficiency",
            Fault::RotorStuck { .. } => "rotor-stuck",
        }
    }

    /// [s] When it hits.
    pub fn at(&self) -> f64 {
        self.window().at
    }

    /// The tick a process fault hits: `at` rounded to the nearest tick. The launcher hits
    /// it there, and a lockstep plant pauses before it for that.
    pub fn at_tick(&self) -> u64 {
        (self.at() / crate::DT).round() as u64
    }

    /// Its time window (for process faults: from `at`, for the stall's duration; a kill
    /// has none).
    pub fn window(&self) -> Window {
        match self {
            Fault::Kill { at, .. } => Window {
                at: *at,
                duration: Some(0.0),
            },
            Fault::Stall { at, duration, .. } => Window {
                at: *at,
                duration: Some(*duration),
            },
            Fault::Drop { at, duration, .. }
            | Fault::Delay { at, duration, .. }
            | Fault::Duplicate { at, duration, .. }
            | Fault::Reorder { at, duration, .. }
            | Fault::Corrupt { at, duration, .. }
            | Fault::Freeze { at, duration, .. }
            | Fault::SensorNoise { at, duration, .. }
            | Fault::SensorBias { at, duration, .. }
            | Fault::SensorDrift { at, duration, .. }
            | Fault::SensorDropout { at, duration, .. }
            | Fault::RotorEfficiency { at, duration, .. }
            | Fault::RotorStuck { at, duration, .. } => Window {
                at: *at,
                duration: *duration,
            },
        }
    }

    /// The most samples a sample fault affects, if limited.
    pub fn count(&self) -> Option<u64> {
        match self {
            Fault::Drop { count, .. }
            | Fault::Delay { count, .. }
            | Fault::Duplicate { count, .. }
            | Fault::Reorder { count, .. }
            | Fault::Corrupt { count, .. }
            | Fault::Freeze { count, .. } => *count,
            _ => None,
        }
    }

    /// The topic of a sample fault.
    pub fn topic(&self) -> Option<FaultTopic> {
        match self {
            Fault::Drop { topic, .. }
            | Fault::Delay { topic, .. }
            | Fault::Duplicate { topic, .. }
            | Fault::Reorder { topic, .. }
            | Fault::Corrupt { topic, .. }
            | Fault::Freeze { topic, .. } => Some(*topic),
            _ => None,
        }
    }

    /// The process a process fault acts on.
    pub fn process(&self) -> Option<Process> {
        match self {
            Fault::Kill { process, .. } | Fault::Stall { process, .. } => Some(*process),
            _ => None,
        }
    }

    /// True for faults that act on the `sensor` topic only: the sensor faults, and sample
    /// faults on `sensor`. A controller that reads `state` (the truth) may not see them.
    pub fn acts_on_sensor(&self) -> bool {
        self.is_sensor_fault() || self.topic() == Some(FaultTopic::Sensor)
    }

    /// True for the plant's sensor faults (`sensor-noise`, `-bias`, `-drift`, `-dropout`).
    fn is_sensor_fault(&self) -> bool {
        matches!(
            self,
            Fault::SensorNoise { .. }
                | Fault::SensorBias { .. }
                | Fault::SensorDrift { .. }
                | Fault::SensorDropout { .. }
        )
    }

    /// True for faults the plant applies (sensor and actuator faults), which `sim` runs too.
    pub fn in_plant(&self) -> bool {
        self.is_sensor_fault()
            || matches!(
                self,
                Fault::RotorEfficiency { .. } | Fault::RotorStuck { .. }
            )
    }

    /// One line for reports and events: kind, target, window.
    pub fn describe(&self) -> String {
        let target = match self {
            Fault::Kill { process, .. } | Fault::Stall { process, .. } => {
                process.name().to_string()
            }
            Fault::SensorNoise { channel, .. }
            | Fault::SensorBias { channel, .. }
            | Fault::SensorDrift { channel, .. }
            | Fault::SensorDropout { channel, .. } => format!("{channel:?}").to_lowercase(),
            Fault::RotorEfficiency { rotor, .. } | Fault::RotorStuck { rotor, .. } => {
                format!("rotor {rotor}")
            }
            f => f.topic().map_or("", FaultTopic::name).to_string(),
        };
        let w = self.window();
        match (self, w.duration) {
            (Fault::Kill { restart_after, .. }, _) => format!(
                "kill {target} at {} s{}",
                w.at,
                restart_after.map_or(String::new(), |r| format!(", restart after {r} s"))
            ),
            (_, Some(d)) => format!("{} {target} at {} s for {d} s", self.kind(), w.at),
            (_, None) => format!("{} {target} from {} s", self.kind(), w.at),
        }
    }

    /// Checks the values; the error is (field relative to this fault, message).
    pub fn check(&self, fidelity_has_rotors: bool) -> Result<(), (String, String)> {
        let w = self.window();
        range("at", w.at, 0.0, 1e6)?;
        if let Some(d) = w.duration {
            let lo = if matches!(self, Fault::Kill { .. }) {
                0.0
            } else {
                1e-3
            };
            range("duration", d, lo, 1e6)?;
        }
        if self.count() == Some(0) {
            return Err((
                "count".into(),
                "0 must be at least 1 (leave it out for no limit)".into(),
            ));
        }
        match self {
            Fault::Kill {
                process,
                restart_after,
                ..
            } => {
                if let Some(r) = restart_after {
                    if *process == Process::Plant {
                        return Err((
                            "restart_after".into(),
                            format!("{r}: the plant is the simulated world; killing it ends the run, so it is not restarted"),
                        ));
                    }
                    range("restart_after", *r, 0.0, 60.0)?;
                }
            }
            Fault::Stall { duration, .. } => range("duration", *duration, 1e-3, 60.0)?,
            Fault::Drop {
                probability, every, ..
            } => match (probability, every) {
                (Some(p), None) => range("probability", *p, 0.0, 1.0)?,
                (None, Some(n)) => {
                    if *n == 0 {
                        return Err(("every".into(), "0 must be at least 1".into()));
                    }
                }
                _ => {
                    return Err((
                        "probability".into(),
                        "give exactly one of probability and every".into(),
                    ))
                }
            },
            Fault::Delay { ticks, .. } => {
                if *ticks == 0 || *ticks > MAX_DELAY_TICKS {
                    return Err((
                        "ticks".into(),
                        format!("{ticks} is out of range [1, {MAX_DELAY_TICKS}]"),
                    ));
                }
            }
            Fault::Corrupt { topic, field, .. } => {
                if !topic.fields().contains(&field.as_str()) {
                    return Err((
                        "field".into(),
                        format!(
                            "\"{field}\" is not a field of {}: one of {}",
                            topic.name(),
                            topic.fields().join(", ")
                        ),
                    ));
                }
            }
            Fault::SensorNoise { sigma, .. } => range("sigma", *sigma, 0.0, 100.0)?,
            Fault::SensorBias { bias, .. } => range("bias", *bias, -100.0, 100.0)?,
            Fault::SensorDrift { rate, .. } => range("rate", *rate, -100.0, 100.0)?,
            Fault::RotorEfficiency {
                rotor, efficiency, ..
            } => {
                rotor_index(*rotor, fidelity_has_rotors)?;
                range("efficiency", *efficiency, 0.0, 1.0)?;
            }
            Fault::RotorStuck { rotor, speed, .. } => {
                rotor_index(*rotor, fidelity_has_rotors)?;
                range("speed", *speed, 0.0, 1e5)?;
            }
            Fault::Duplicate { .. }
            | Fault::Reorder { .. }
            | Fault::Freeze { .. }
            | Fault::SensorDropout { .. } => {}
        }
        Ok(())
    }
}

fn range(field: &str, value: f64, lo: f64, hi: f64) -> Result<(), (String, String)> {
    crate::number::check_range(value, lo, hi).map_err(|message| (field.into(), message))
}

fn rotor_index(rotor: u32, fidelity_has_rotors: bool) -> Result<(), (String, String)> {
    if !(1..=crate::NUM_ROTORS as u32).contains(&rotor) {
        return Err((
            "rotor".into(),
            format!("{rotor} is out of range [1, {}]", crate::NUM_ROTORS),
        ));
    }
    if !fidelity_has_rotors {
        return Err((
            "kind".into(),
            "rotor faults need fidelity = \"rotors\" (the ideal fidelity applies u and τ without rotors)".into(),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Vec<Fault>, String> {
        #[derive(Deserialize)]
        struct Plan {
            faults: Vec<Fault>,
        }
        toml::from_str::<Plan>(text)
            .map(|p| p.faults)
            .map_err(|e| e.to_string())
    }

    #[test]
    fn every_kind_parses_and_checks() {
        let faults = parse(
            r#"
            [[faults]]
            kind = "kill"
            process = "controller"
            at = 20.0
            restart_after = 0.1
            [[faults]]
            kind = "stall"
            process = "reference"
            at = 1.0
            duration = 0.05
            [[faults]]
            kind = "drop"
            topic = "command"
            at = 2.0
            duration = 1.0
            every = 3
            [[faults]]
            kind = "corrupt"
            topic = "sensor"
            at = 2.0
            count = 5
            field = "z"
            value = "nan"
            [[faults]]
            kind = "corrupt"
            topic = "command"
            at = 2.0
            count = 1
            field = "thrust"
            value = 1e9
            [[faults]]
            kind = "sensor-bias"
            channel = "theta"
            at = 3.0
            bias = 0.05
            [[faults]]
            kind = "rotor-efficiency"
            rotor = 2
            at = 4.0
            efficiency = 0.7
        "#,
        )
        .unwrap();
        assert_eq!(faults.len(), 7);
        for f in &faults {
            f.check(true).unwrap();
        }
        assert_eq!(faults[2].topic(), Some(FaultTopic::Command));
        assert_eq!(faults[0].process(), Some(Process::Controller));
        assert!(faults[3..5].iter().all(|f| !f.in_plant()));
        assert!(faults[5].in_plant() && faults[6].in_plant());
        match &faults[3] {
            Fault::Corrupt { value, count, .. } => {
                assert!(value.value().is_nan());
                assert_eq!(*count, Some(5));
            }
            _ => unreachable!(),
        }
        assert_eq!(faults[6].window().end(), f64::INFINITY);
        assert_eq!(faults[1].window().end(), 1.05);
    }

    #[test]
    fn unknown_keys_and_kinds_are_rejected() {
        let unknown_key =
            parse("[[faults]]\nkind = \"freeze\"\ntopic = \"sensor\"\nat = 1.0\nsigma = 2.0\n");
        assert!(unknown_key.unwrap_err().contains("sigma"));
        let unknown_kind = parse("[[faults]]\nkind = \"explode\"\nat = 1.0\n");
        assert!(unknown_kind.unwrap_err().contains("explode"));
    }

    #[test]
    fn values_out_of_range_name_their_field() {
        let check = |text: &str, rotors| parse(text).unwrap()[0].check(rotors).unwrap_err();
        let (field, message) = check(
            "[[faults]]\nkind = \"delay\"\ntopic = \"command\"\nat = 1.0\nticks = 0\n",
            true,
        );
        assert_eq!(field, "ticks");
        assert!(message.contains('0'));
        let (field, _) = check(
            "[[faults]]\nkind = \"corrupt\"\ntopic = \"reference\"\nat = 1.0\nfield = \"phi\"\nvalue = 1.0\n",
            true,
        );
        assert_eq!(field, "field");
        let (field, _) = check(
            "[[faults]]\nkind = \"kill\"\nprocess = \"plant\"\nat = 1.0\nrestart_after = 0.5\n",
            true,
        );
        assert_eq!(field, "restart_after");
        let (field, _) = check(
            "[[faults]]\nkind = \"rotor-stuck\"\nrotor = 1\nat = 1.0\nspeed = 300.0\n",
            false,
        );
        assert_eq!(field, "kind");
        let (field, _) = check(
            "[[faults]]\nkind = \"drop\"\ntopic = \"sensor\"\nat = 1.0\nprobability = 0.5\nevery = 2\n",
            true,
        );
        assert_eq!(field, "probability");
        let (field, _) = check(
            "[[faults]]\nkind = \"sensor-noise\"\nchannel = \"x\"\nat = -1.0\nsigma = 0.1\n",
            true,
        );
        assert_eq!(field, "at");
    }
}
