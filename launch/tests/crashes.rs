//! A vehicle that falls is a crash (issue 28, docs/design.md, "Crashes"): `quadloop sim`
//! names a hard touchdown, a fall below the take-off height without a ground, and a flight
//! out of the safety box as outcomes of their own, with exit code 1.

mod common;

use common::*;

/// The built-in `scenario` with one sensor fault from t = 10 s, as a file in `dir`.
fn with_bias(dir: &TempDir, scenario: &str, channel: &str, bias: f64) -> String {
    let root = repo_root()
        .join("scenarios")
        .join(format!("{scenario}.toml"));
    let text = std::fs::read_to_string(root).unwrap();
    let path = dir.join(&format!("{scenario}-{channel}.toml"));
    std::fs::write(
        &path,
        format!("{text}\n[[faults]]\nkind = \"sensor-bias\"\nchannel = \"{channel}\"\nat = 10.0\nbias = {bias}\n"),
    )
    .unwrap();
    path.to_str().unwrap().to_string()
}

/// `quadloop sim FILE --duration 20`: the exit code and the report.
fn sim(dir: &TempDir, file: &str) -> (Option<i32>, serde_json::Value) {
    let out = dir.join(&format!(
        "out-{}",
        file.len() + dir.0.read_dir().unwrap().count()
    ));
    let o = quadloop(&[
        "sim",
        file,
        "--duration",
        "20",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    (o.status.code(), report(&out))
}

#[test]
fn a_vehicle_that_falls_has_crashed_and_one_that_strays_left_its_safety_box() {
    let dir = TempDir::new("crashes");
    // the controller believes it is 30 m higher than it is: it flies into the ground
    let (code, r) = sim(&dir, &with_bias(&dir, "exp1-ground", "z", 30.0));
    assert_eq!(
        (code, r["outcome"].as_str()),
        (Some(1), Some("crashed")),
        "{r}"
    );
    let reason = r["outcome_reason"].as_str().unwrap();
    assert!(reason.contains("hit the ground at"), "{reason}");
    // without a ground (the paper's set-up): below the take-off height
    let (code, r) = sim(&dir, &with_bias(&dir, "exp1", "z", 30.0));
    assert_eq!(
        (code, r["outcome"].as_str()),
        (Some(1), Some("crashed")),
        "{r}"
    );
    assert!(r["outcome_reason"]
        .as_str()
        .unwrap()
        .contains("below its take-off height"));
    // 10 m off along x: out of the ±5 m box around the reference
    let (code, r) = sim(&dir, &with_bias(&dir, "exp1-ground", "x", 10.0));
    assert_eq!(
        (code, r["outcome"].as_str()),
        (Some(1), Some("left_safety_box")),
        "{r}"
    );
    assert_eq!(r["vehicle_outcome"], "left_safety_box");
}
