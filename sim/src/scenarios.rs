//! The built-in scenarios (`scenarios/*.toml`, embedded in the binary) and loading a
//! scenario by name or from a file.

use scenario::{GainsMode, Scenario, ScenarioError};
use std::path::Path;

/// (name, TOML text) of every built-in scenario.
pub const BUILT_IN: &[(&str, &str)] = &[
    ("exp1", include_str!("../../scenarios/exp1.toml")),
    ("exp2", include_str!("../../scenarios/exp2.toml")),
    (
        "exp2-case1",
        include_str!("../../scenarios/exp2-case1.toml"),
    ),
    ("exp3", include_str!("../../scenarios/exp3.toml")),
    ("exp4", include_str!("../../scenarios/exp4.toml")),
    ("exp5", include_str!("../../scenarios/exp5.toml")),
    (
        "exp1-ground",
        include_str!("../../scenarios/exp1-ground.toml"),
    ),
    (
        "exp4-ground",
        include_str!("../../scenarios/exp4-ground.toml"),
    ),
    (
        "exp5-ground",
        include_str!("../../scenarios/exp5-ground.toml"),
    ),
    ("yaw-turn", include_str!("../../scenarios/yaw-turn.toml")),
];

/// The default scenario of `quadloop sim` and `quadloop run`.
pub const DEFAULT: &str = "exp1";

/// A built-in scenario by name.
pub fn built_in(name: &str) -> Option<Result<Scenario, ScenarioError>> {
    BUILT_IN
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(n, text)| Scenario::parse(text, &format!("built-in scenario {n}")))
}

/// A scenario from a name (built-in) or a path to a TOML file.
pub fn load(name_or_path: &str) -> Result<Scenario, ScenarioError> {
    let source = source(name_or_path)?;
    Scenario::parse(&source.text, &source.origin)
}

/// A scenario's TOML text as written, before parsing, and the origin its errors name.
pub struct Source {
    pub text: String,
    /// `built-in scenario NAME` or the path.
    pub origin: String,
}

/// The text of a built-in scenario, or of the file at `name_or_path`.
pub fn source(name_or_path: &str) -> Result<Source, ScenarioError> {
    if let Some((name, text)) = BUILT_IN.iter().find(|(n, _)| *n == name_or_path) {
        return Ok(Source {
            text: text.to_string(),
            origin: format!("built-in scenario {name}"),
        });
    }
    let path = Path::new(name_or_path);
    let looks_like_file =
        name_or_path.ends_with(".toml") || name_or_path.contains('/') || path.exists();
    if !looks_like_file {
        let names: Vec<&str> = BUILT_IN.iter().map(|(n, _)| *n).collect();
        return Err(ScenarioError {
            origin: name_or_path.to_string(),
            field: "scenario".to_string(),
            message: format!(
                "no built-in scenario of that name (built-in: {}) and no such file",
                names.join(", ")
            ),
        });
    }
    let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
        origin: name_or_path.to_string(),
        field: "file".to_string(),
        message: format!("cannot read: {e}"),
    })?;
    Ok(Source {
        text,
        origin: name_or_path.to_string(),
    })
}

/// What the scenario asks that will have no effect: faults that hit after its end, and a
/// weights file under fixed gains (`weights_from` names where it was given: `--weights`).
pub fn plan_warnings(scenario: &Scenario, weights_from: Option<&str>) -> Vec<String> {
    let mut warnings: Vec<String> = scenario
        .faults
        .iter()
        .enumerate()
        .filter(|(_, f)| f.window().at >= scenario.duration)
        .map(|(i, f)| {
            format!(
                "faults[{i}].at: {} s is not before the run's end at {} s: {} never hits",
                f.window().at,
                scenario.duration,
                f.kind()
            )
        })
        .collect();
    if let Some(given) = weights_from.filter(|_| scenario.gains == GainsMode::Fixed) {
        warnings.push(format!(
            "{given}: gains = \"fixed\" uses no networks (the axes' `fixed` values are the \
             gains): the weights file has no effect"
        ));
    }
    warnings
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_built_in_scenario_parses_and_is_named_after_itself() {
        for (name, _) in BUILT_IN {
            let s = built_in(name).unwrap().unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(&s.name, name);
            assert!(!s.description.is_empty());
        }
    }
}
