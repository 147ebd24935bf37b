//! A weights file: the B-spline networks (eqs. 27–28) whose initial weights `quadloop tune`
//! found by particle swarm optimisation (Section 4.3, Algorithm 1, objective eq. 41), with
//! what it took to find them. `quadloop sim|run --weights FILE` loads the networks over a
//! scenario's.
//!
//! The networks sit under `[controller.<axis>]` exactly as in a scenario file, so a tuned
//! table can be pasted into a scenario as it is. A whole network is carried, not only its
//! weights: the weights mean something only with the input ranges, bounds and output map
//! they were tuned with.
//!
//! ```toml
//! quadloop_version = "0.1.0+abc1234"
//! scenario = "exp3"
//! gains = "frozen"
//! duration = 10.0
//! seed = 1
//! [objective]
//! epsilon = 0.5
//! kappa = 0.1
//! [pso]
//! particles = 50
//! # ...
//! [figures.start]
//! f_o = 40.2
//! # ...
//! [controller.z]
//! polynomial = "pair"
//! [[controller.z.networks]]
//! weights = [0.3, -1.2, 2.0, 0.8]
//! # ...
//! ```

use crate::axis::{Axis, AXES};
use crate::validate::Validator;
use crate::{parse_toml, GainsMode, NetworkSpec, Objective, Polynomial, Scenario, ScenarioError};
use serde::{Deserialize, Serialize};

/// A weights file (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WeightsFile {
    /// The `quadloop` that tuned the weights.
    pub quadloop_version: String,
    /// The scenario the weights were tuned on.
    pub scenario: String,
    /// The gain mode every evaluation ran with (`frozen`: Algorithm 1 has no online learning).
    pub gains: GainsMode,
    /// [s] simulated time of every evaluation.
    pub duration: f64,
    /// The seed of the swarm (the scenario's own seed drives its disturbances).
    pub seed: u64,
    /// ε, κ of eq. (41).
    pub objective: Objective,
    pub pso: PsoRecord,
    pub figures: TuneFigures,
    /// The tuned networks, per axis, in the scenario file's layout.
    pub controller: AxisTables,
}

/// The swarm's settings and what the run took.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PsoRecord {
    pub particles: usize,
    pub iterations: usize,
    /// [-] the search box of every weight.
    #[serde(deserialize_with = "crate::exact::array")]
    pub bounds: [f64; 2],
    /// The axes whose networks were searched.
    pub axes: Vec<Axis>,
    /// Closed-loop runs evaluated.
    pub evaluations: u64,
    /// Of those, runs that diverged (scored with a penalty).
    pub diverged: u64,
    /// [s]
    pub wall_time_s: f64,
}

/// eq. (41) and its terms for the starting weights and for the best ones found.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TuneFigures {
    pub start: Figures,
    pub best: Figures,
}

/// The terms of f_o = ε (M_p + ITAE) + κ ISCI (eq. 41) for one set of weights.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Figures {
    /// The score the swarm minimised: f_o, or a penalty for a run that diverged.
    pub cost: f64,
    pub f_o: f64,
    /// [%] M_p
    pub overshoot_z: f64,
    /// [m s²] eq. (42) on z
    pub itae_z: f64,
    /// [N² s] eq. (43) on u
    pub isci_u: f64,
    /// Whether the run diverged.
    pub diverged: bool,
}

/// `[controller.<axis>]` tables; an absent axis keeps the scenario's networks.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisTables {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x: Option<AxisNetworks>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y: Option<AxisNetworks>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z: Option<AxisNetworks>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phi: Option<AxisNetworks>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta: Option<AxisNetworks>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub psi: Option<AxisNetworks>,
}

impl AxisTables {
    /// The tables in the order of eq. (2).
    pub fn axes(&self) -> [(Axis, Option<&AxisNetworks>); 6] {
        let t = [&self.x, &self.y, &self.z, &self.phi, &self.theta, &self.psi];
        std::array::from_fn(|i| (AXES[i], t[i].as_ref()))
    }

    /// Sets the table of `axis`.
    pub fn set(&mut self, axis: Axis, networks: AxisNetworks) {
        let slot = match axis {
            Axis::X => &mut self.x,
            Axis::Y => &mut self.y,
            Axis::Z => &mut self.z,
            Axis::Phi => &mut self.phi,
            Axis::Theta => &mut self.theta,
            Axis::Psi => &mut self.psi,
        };
        *slot = Some(networks);
    }
}

/// One axis's networks: one per parameter of its gain polynomial.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisNetworks {
    /// Must be the scenario's polynomial for this axis.
    #[serde(default)]
    pub polynomial: Polynomial,
    pub networks: Vec<NetworkSpec>,
}

impl WeightsFile {
    /// Parses and validates a weights file; `origin` names the file in errors.
    pub fn parse(text: &str, origin: &str) -> Result<WeightsFile, ScenarioError> {
        let file: WeightsFile = parse_toml(text, origin)?;
        file.validate().map_err(|(field, message)| ScenarioError {
            origin: origin.to_string(),
            field,
            message,
        })?;
        Ok(file)
    }

    /// Reads, parses and validates the weights file at `path`.
    pub fn load(path: &std::path::Path) -> Result<WeightsFile, ScenarioError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
            origin: origin.clone(),
            field: "file".to_string(),
            message: format!("cannot read: {e}"),
        })?;
        Self::parse(&text, &origin)
    }

    /// The file as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a weights file serialises")
    }

    /// Every network well formed, as many as its polynomial has parameters, at least one axis.
    fn validate(&self) -> Result<(), (String, String)> {
        let mut v = Validator::default();
        let mut any = false;
        for (axis, table) in self.controller.axes() {
            let Some(table) = table else { continue };
            any = true;
            let f = format!("controller.{}", axis.name());
            v.networks(&f, table.polynomial, &table.networks);
        }
        if !any {
            v.fail(
                "controller",
                "no [controller.<axis>] table: the file holds no networks".to_string(),
            );
        }
        match v.error {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// Replaces the scenario's networks on every axis this file has a table for, and
    /// validates the result; `origin` names this file in errors.
    pub fn apply(&self, scenario: &mut Scenario, origin: &str) -> Result<(), ScenarioError> {
        let error = |field: String, message: String| ScenarioError {
            origin: origin.to_string(),
            field,
            message,
        };
        for ((axis, table), gains) in self
            .controller
            .axes()
            .into_iter()
            .zip(scenario.controller.axes_mut())
        {
            let Some(table) = table else { continue };
            if table.polynomial != gains.polynomial {
                return Err(error(
                    format!("controller.{}.polynomial", axis.name()),
                    format!(
                        "{:?} does not match the scenario's {:?}",
                        table.polynomial.name(),
                        gains.polynomial.name()
                    ),
                ));
            }
            gains.networks.clone_from(&table.networks);
        }
        scenario.validate().map_err(|(f, m)| error(f, m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn exp3_like() -> Scenario {
        let mut s: Scenario = parse_toml(
            "name = \"t\"\nduration = 1.0\n[reference]\nxy = { kind = \"hold\", x = 0.0, y = 0.0 }\nz = { kind = \"step\", from = 0.0, to = 1.0, at = 0.0 }\npsi = { kind = \"constant\", value = 0.0 }\n",
            "test",
        )
        .unwrap();
        s.controller.z.polynomial = Polynomial::Pair;
        s.controller.z.fixed = vec![1.2, 1.5, 3.0];
        s.controller.z.networks = vec![NetworkSpec::default(); 3];
        s.validate().unwrap();
        s
    }

    fn file_for(s: &Scenario) -> WeightsFile {
        let mut controller = AxisTables::default();
        let mut z = s.controller.z.clone();
        z.networks[1].weights = [0.25, -1.5, 3.0, 4.75];
        controller.set(
            Axis::Z,
            AxisNetworks {
                polynomial: z.polynomial,
                networks: z.networks,
            },
        );
        let figures = Figures {
            cost: 1.0,
            f_o: 1.0,
            overshoot_z: 0.5,
            itae_z: 1.2,
            isci_u: 3.0,
            diverged: false,
        };
        WeightsFile {
            quadloop_version: "test".into(),
            scenario: s.name.clone(),
            gains: GainsMode::Frozen,
            duration: s.duration,
            seed: 7,
            objective: Objective::default(),
            pso: PsoRecord {
                particles: 4,
                iterations: 2,
                bounds: [-5.0, 5.0],
                axes: vec![Axis::Z],
                evaluations: 12,
                diverged: 1,
                wall_time_s: 0.5,
            },
            figures: TuneFigures {
                start: figures,
                best: figures,
            },
            controller,
        }
    }

    #[test]
    fn a_written_file_reads_back_equal_and_sets_the_networks() {
        let mut s = exp3_like();
        let file = file_for(&s);
        let back = WeightsFile::parse(&file.to_toml(), "w.toml").unwrap();
        assert_eq!(back, file);
        back.apply(&mut s, "w.toml").unwrap();
        assert_eq!(s.controller.z.networks[1].weights, [0.25, -1.5, 3.0, 4.75]);
        // the other axes keep the scenario's networks
        assert_eq!(s.controller.x, exp3_like().controller.x);
    }

    #[test]
    fn malformed_files_name_the_field_and_value() {
        let s = exp3_like();
        let text = file_for(&s).to_toml();
        let err = |t: &str| WeightsFile::parse(t, "w.toml").unwrap_err().to_string();
        let nan = text.replacen("weights = [0.25,", "weights = [nan,", 1);
        assert_eq!(
            err(&nan),
            "w.toml: controller.z.networks[1].weights[0]: NaN is out of range [-1e6, 1e6]"
        );
        let short = text.replacen("weights = [0.25, -1.5, 3.0, 4.75]", "weights = [0.25]", 1);
        assert!(
            err(&short).starts_with("w.toml: controller.z.networks[1].weights: "),
            "{}",
            err(&short)
        );
        let unknown = text.replacen("[objective]", "[objective]\nlambda = 1.0", 1);
        assert!(
            err(&unknown).starts_with("w.toml: objective.lambda: unknown field"),
            "{}",
            err(&unknown)
        );
        let mut two = file_for(&s);
        two.controller.z.as_mut().unwrap().networks.pop();
        assert_eq!(
            err(&two.to_toml()),
            "w.toml: controller.z.networks: 2 network(s) given, 3 needed for polynomial = \"pair\": [\"zeta\", \"omega\", \"pole\"]"
        );
        let mut none = file_for(&s);
        none.controller = AxisTables::default();
        assert!(err(&none.to_toml()).starts_with("w.toml: controller: no [controller.<axis>]"));
    }

    #[test]
    fn a_file_for_another_polynomial_is_refused_on_apply() {
        let s = exp3_like();
        let file = file_for(&s);
        let mut other = exp3_like();
        other.controller.z = crate::AxisGains::binomial(3.0, 1.0);
        let e = file.apply(&mut other, "w.toml").unwrap_err().to_string();
        assert_eq!(
            e,
            "w.toml: controller.z.polynomial: \"pair\" does not match the scenario's \"binomial\""
        );
    }
}
