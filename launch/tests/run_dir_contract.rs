//! What a `sim` run directory promises a user (docs/scenarios.md, docs/design.md): its
//! `scenario.toml` names every value and flies the same run again, `report.json` always has
//! `faults` and counts refused commands, runs started in the same second get directories of
//! their own, and a plan entry that can have no effect is warned about.

mod common;

use common::{metric_bits, quadloop, report, text, TempDir};
use std::fs;
use std::process::Command;

/// A hover whose plane path starts away from the origin, with no `[start]`: the start pose
/// follows the reference at t = 0.
const OFF_ORIGIN: &str = r#"name = "off-origin"
duration = 1.0
[reference]
xy = { kind = "hold", x = 1.5, y = -2.0 }
z = { kind = "constant", value = 1.0 }
psi = { kind = "constant", value = 0.25 }
"#;

#[track_caller]
fn sim_ok(args: &[&str]) -> String {
    let o = quadloop(args);
    assert_eq!(o.status.code(), Some(0), "{args:?}: {}", text(&o.stderr));
    text(&o.stderr)
}

#[test]
fn the_run_directory_scenario_names_the_start_and_flies_the_same_run() {
    let dir = TempDir::new("as-ran");
    let file = dir.join("s.toml");
    fs::write(&file, OFF_ORIGIN).unwrap();
    let (first, second) = (dir.join("first"), dir.join("second"));
    sim_ok(&[
        "sim",
        file.to_str().unwrap(),
        "--out",
        first.to_str().unwrap(),
    ]);
    let copy = fs::read_to_string(first.join("scenario.toml")).unwrap();
    let table: toml::Table = toml::from_str(&copy).unwrap();
    let start = table["start"].as_table().expect("[start] written out");
    assert_eq!(start["x"].as_float(), Some(1.5), "{copy}");
    assert_eq!(start["y"].as_float(), Some(-2.0), "{copy}");
    assert_eq!(start["z"].as_float(), Some(0.0), "{copy}");
    assert_eq!(start["psi"].as_float(), Some(0.25), "{copy}");
    assert_eq!(table["faults"].as_array().map(Vec::len), Some(0), "{copy}");
    assert_eq!(table["controller"]["eq8_frame"].as_str(), Some("auto"));
    let again = first.join("scenario.toml");
    sim_ok(&[
        "sim",
        again.to_str().unwrap(),
        "--out",
        second.to_str().unwrap(),
    ]);
    assert_eq!(metric_bits(&report(&first)), metric_bits(&report(&second)));
    assert_eq!(
        fs::read_to_string(second.join("scenario.toml")).unwrap(),
        copy,
        "the copy of the copy is the copy"
    );
}

#[test]
fn a_fault_free_report_has_an_empty_faults_list() {
    let dir = TempDir::new("no-faults");
    let out = dir.join("out");
    sim_ok(&[
        "sim",
        "exp1",
        "--duration",
        "0.5",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(report(&out)["faults"], serde_json::json!([]));
}

/// A step the rotors cannot follow at once (4 m in 0.5 s, inside the ±5 m safety box): the
/// built-in controller asks the rotors for all they have and no more (issue 28: its u and τ
/// stay inside the rotors and the plant's checks), so the plant refuses nothing and its
/// failsafe never engages; the run completes and its counters say the rotors saturated.
#[test]
fn a_step_out_of_the_rotors_reach_saturates_them_and_the_plant_refuses_nothing_in_sim() {
    let dir = TempDir::new("refused");
    let file = dir.join("s.toml");
    fs::write(
        &file,
        OFF_ORIGIN.replace(
            "z = { kind = \"constant\", value = 1.0 }",
            "z = { kind = \"step\", at = 0.5, from = 1.0, to = 5.0 }",
        ),
    )
    .unwrap();
    let out = dir.join("out");
    sim_ok(&[
        "sim",
        file.to_str().unwrap(),
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    let r = report(&out);
    let counters = &r["counters"];
    assert_eq!(counters["rejected_command_ticks"], 0, "{counters}");
    assert_eq!(counters["failsafe_ticks"], 0, "{counters}");
    let saturated = counters["rotor_saturated_ticks"].as_u64().unwrap();
    assert!(
        saturated > 0 && saturated <= 1000,
        "only after the step: {counters}"
    );
    assert_eq!(r["outcome"], "completed");
}

#[test]
fn runs_of_the_same_second_get_directories_of_their_own() {
    let dir = TempDir::new("same-second");
    for _ in 0..3 {
        let o = Command::new(common::BIN)
            .args(["sim", "exp1", "--duration", "0.01", "--no-plots"])
            .current_dir(&dir.0)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    }
    let runs: Vec<_> = fs::read_dir(dir.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(runs.len(), 3, "{runs:?}");
    assert!(
        runs.iter().all(|r| r.join("report.json").is_file()),
        "{runs:?}"
    );
}

#[test]
fn a_fault_after_the_end_and_weights_under_fixed_gains_are_warned_about() {
    let dir = TempDir::new("warnings");
    let file = dir.join("s.toml");
    fs::write(
        &file,
        format!(
            "{OFF_ORIGIN}[[faults]]\nkind = \"sensor-bias\"\nchannel = \"x\"\nat = 3.0\nbias = 0.1\n"
        ),
    )
    .unwrap();
    let out = dir.join("late");
    let stderr = sim_ok(&[
        "sim",
        file.to_str().unwrap(),
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        stderr.contains(
            "quadloop: warning: faults[0].at: 3 s is not before the run's end at 1 s: sensor-bias never hits"
        ),
        "{stderr}"
    );
    // within the run, no warning
    let out = dir.join("in-time");
    let stderr = sim_ok(&[
        "sim",
        file.to_str().unwrap(),
        "--duration",
        "4",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!stderr.contains("warning"), "{stderr}");

    let weights = common::repo_root().join("scenarios/exp3-weights.toml");
    let out = dir.join("fixed");
    let stderr = sim_ok(&[
        "sim",
        "exp3",
        "--duration",
        "0.1",
        "--gains",
        "fixed",
        "--weights",
        weights.to_str().unwrap(),
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        stderr.contains("quadloop: warning: --weights: gains = \"fixed\" uses no networks"),
        "{stderr}"
    );
}
