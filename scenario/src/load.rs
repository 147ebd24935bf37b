//! Loading a scenario: TOML parsing that rejects unknown keys and wrong types, then the
//! resolution and validation of [`Scenario`]; every error is one line naming the file, the
//! field and the value.

use crate::experiment::*;
use crate::params::VehicleParams;

/// A scenario that could not be loaded: one line naming origin, field and problem.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{origin}: {field}: {message}")]
pub struct ScenarioError {
    /// The file (or built-in name) the scenario came from.
    pub origin: String,
    /// Dotted path of the offending key, or `line L, column C` for syntax errors.
    pub field: String,
    /// What is wrong, with the value.
    pub message: String,
}

impl Scenario {
    /// Parses and validates a scenario; `origin` names the file in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Scenario, ScenarioError> {
        Self::resolved(parse_toml(text, origin)?, origin)
    }

    /// As [`Scenario::parse`], from a table already parsed (a scenario edited as data, as
    /// `quadloop test` edits one for each case of a matrix).
    pub fn from_table(table: toml::Table, origin: &str) -> Result<Scenario, ScenarioError> {
        let doc = toml::Value::Table(table);
        let scenario = serde_path_to_error::deserialize(doc.clone()).map_err(|e| {
            let path = e.path().to_string();
            let message = e
                .into_inner()
                .to_string()
                .replace('\n', " ")
                .trim()
                .to_string();
            ScenarioError {
                origin: origin.to_string(),
                field: if path.is_empty() || path == "." {
                    "(top level)".to_string()
                } else {
                    crate::pinpoint::pinpoint(&doc, &path, &message).unwrap_or(path)
                },
                message,
            }
        })?;
        Self::resolved(scenario, origin)
    }

    /// The scenario with what resolves at load time filled in, validated.
    fn resolved(mut scenario: Scenario, origin: &str) -> Result<Scenario, ScenarioError> {
        // written out as it resolves, so that the run directory's copy says it
        scenario.controller.ground_rest = Some(scenario.ground_rest());
        scenario
            .validate()
            .map_err(|(field, message)| ScenarioError {
                origin: origin.to_string(),
                field,
                message,
            })?;
        Ok(scenario)
    }

    /// Whether the controller holds its loops at rest on the ground: `controller.ground_rest`,
    /// or, where it is unset, `plant.ground` (a vehicle without ground contact never stands on
    /// one, and a loop resting at z = 0 would let it fall).
    pub fn ground_rest(&self) -> bool {
        self.controller.ground_rest.unwrap_or(self.plant.ground)
    }

    /// Whether the controller's eq. (8) reads the virtual controls in the yaw frame:
    /// `controller.eq8_frame`, or, where it is "auto", whether the plant turns its thrust
    /// with yaw (`plant.model = "rigid-body"`).
    pub fn eq8_in_yaw_frame(&self) -> bool {
        match self.controller.eq8_frame {
            Eq8Frame::Auto => self.plant.model == PlantModel::RigidBody,
            Eq8Frame::Yaw => true,
            Eq8Frame::World => false,
        }
    }

    /// The scenario as TOML, every default filled in (the run directory's copy).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a validated scenario serialises")
    }

    /// The rigid body the plant flies: `vehicle` with its mass (m of eq. 4) and moments of
    /// inertia (I of eq. 5) scaled by `plant.mass_factor` and `plant.inertia_factor`. The
    /// controller is given `vehicle` itself, so the factors are the model error it must be
    /// robust to.
    pub fn plant_vehicle(&self) -> VehicleParams {
        let v = self.vehicle;
        let f = &self.plant;
        VehicleParams {
            mass: v.mass * f.mass_factor,
            arm: v.arm,
            inertia: [0, 1, 2].map(|i| v.inertia[i] * f.inertia_factor[i]),
        }
    }

    /// Number of 1 ms ticks.
    pub fn ticks(&self) -> u64 {
        (self.duration / crate::DT).round() as u64
    }
}

/// Deserialises TOML, rejecting unknown keys and wrong types with the dotted path of the
/// offending key (or its line and column); `origin` names the file.
pub fn parse_toml<T: serde::de::DeserializeOwned>(
    text: &str,
    origin: &str,
) -> Result<T, ScenarioError> {
    let deserializer = toml::Deserializer::new(text);
    serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let message = inner.message().replace('\n', " ").trim().to_string();
        let field = if path.is_empty() || path == "." {
            match inner.span() {
                _ if message.starts_with("missing field") => "(top level)".to_string(),
                Some(span) => line_column(text, span.start),
                None => "(top level)".to_string(),
            }
        } else {
            toml::from_str::<toml::Value>(text)
                .ok()
                .and_then(|doc| crate::pinpoint::pinpoint(&doc, &path, &message))
                .unwrap_or(path)
        };
        ScenarioError {
            origin: origin.to_string(),
            field,
            message,
        }
    })
}

fn line_column(text: &str, offset: usize) -> String {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    format!("line {line}, column {column}")
}
