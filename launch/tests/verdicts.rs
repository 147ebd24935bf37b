//! Verdicts that don't lie (issue 28, docs/design.md, "Verdicts"): a run in which the device
//! under test did not fly the vehicle is `controller_failed` with exit code 1, and its
//! metrics cover every tick the vehicle flew, on whatever command the plant held.

mod common;

use common::*;

/// Flies exp1 in lockstep for `duration` seconds under the launch file `launch`; the exit
/// code, stderr and report.
fn lockstep(
    venv: &std::path::Path,
    dir: &TempDir,
    launch: &str,
    duration: &str,
) -> (Option<i32>, String, serde_json::Value) {
    let out = dir.join("run");
    let o = run_with_venv(
        venv,
        &[
            "run",
            "exp1",
            "--clock",
            "lockstep",
            "--duration",
            duration,
            "--no-plots",
            "--launch",
            launch,
            "--out",
            out.to_str().unwrap(),
        ],
    );
    let err = format!("{}{}", text(&o.stdout), text(&o.stderr));
    (o.status.code(), err, report(&out))
}

/// [N² s] ISCI of u for hover thrust held over `seconds` (exp1's vehicle, 0.98 kg).
fn hover_isci(seconds: f64) -> f64 {
    let u = 0.98 * 9.81;
    u * u * seconds
}

#[test]
fn a_controller_that_sends_nan_from_one_second_on_did_not_fly_the_vehicle() {
    let _serial = serial();
    let venv = python_venv();
    let dir = TempDir::new("verdict-nan");
    let launch = faulty_launch_file(&dir, "nan", "");
    let (code, out, r) = lockstep(&venv, &dir, &launch, "4");
    assert_eq!(code, Some(1), "{out}");
    assert_eq!(r["outcome"], "controller_failed", "{out}");
    let reason = r["outcome_reason"].as_str().unwrap();
    assert!(reason.contains("rejected"), "{reason}");
    let commands = &r["commands"];
    assert_eq!(commands["flew"], false);
    // every command from tick 1000 on is NaN: 3000 of the 4000 ticks judged
    let rejected = commands["rejected"].as_u64().unwrap();
    assert!((2990..=3000).contains(&rejected), "{commands}");
    assert!(
        commands["valid_percent"].as_f64().unwrap() < 30.0,
        "{commands}"
    );
    // the vehicle flew on what the plant held: the effort of the rejected ticks is counted
    let isci = r["metrics"]["isci"]["u"].as_f64().unwrap();
    assert!(isci.is_finite() && isci > 0.0, "{isci}");
    assert!(r["vehicle_outcome"].is_string(), "{r}");
}

#[test]
fn a_command_timeout_below_the_answer_time_fails_the_run_and_no_tick_leaves_the_metrics() {
    let _serial = serial();
    let venv = python_venv();
    let dir = TempDir::new("verdict-timeout");
    let launch = faulty_launch_file(&dir, "slow", "command_timeout = 0.002");
    let (code, out, r) = lockstep(&venv, &dir, &launch, "2");
    assert_eq!(code, Some(1), "{out}");
    assert_eq!(r["outcome"], "controller_failed", "{out}");
    let commands = &r["commands"];
    let invalid = commands["missing"].as_u64().unwrap() + commands["late"].as_u64().unwrap();
    assert!(invalid > 1000, "{commands}");
    let accounting = &r["tick_accounting"];
    assert!(
        accounting["no_command"].as_u64().unwrap() > 0,
        "{accounting}"
    );
    // ISCI over every tick of the 2 s, missed or not: near hover's, not a sixth of it
    let isci = r["metrics"]["isci"]["u"].as_f64().unwrap();
    assert!(
        isci > 0.8 * hover_isci(2.0),
        "ISCI u {isci}: ticks left out"
    );
}

#[test]
fn restarts_back_off_and_give_up_on_a_controller_that_keeps_crashing() {
    let _serial = serial();
    let venv = python_venv();
    let dir = TempDir::new("verdict-restarts");
    // it answers 500 ticks a life, then raises
    let launch = faulty_launch_file(&dir, "crash", "restart = \"on-failure\"");
    let (code, out, r) = lockstep(&venv, &dir, &launch, "20");
    assert_eq!(code, Some(1), "{out}");
    assert_eq!(r["outcome"], "restart_limit", "{out}");
    let reason = r["outcome_reason"].as_str().unwrap();
    assert!(reason.contains("6 times within 10 s"), "{reason}");
    let events = std::fs::read_to_string(dir.join("run").join("events.log")).unwrap();
    let delays: Vec<&str> = events
        .lines()
        .filter_map(|l| l.split("controller: restarting in ").nth(1))
        .map(|rest| rest.split(' ').next().unwrap())
        .collect();
    assert_eq!(delays, ["0", "50", "100", "200", "400"], "{events}");
}

/// A device under test that dies before the run begins is named every time, with the last
/// line of its output (here Python's `ModuleNotFoundError`), never `plant_lost`.
#[test]
fn a_controller_that_dies_before_the_run_is_named_with_its_last_output_every_time() {
    let _serial = serial();
    let dir = TempDir::new("verdict-early-death");
    let launch = dir.join("dies.toml");
    std::fs::write(
        &launch,
        "[controller]\ncommand = [\"python3\", \"-c\", \"import quadloop_no_such_module\"]\nready_timeout = 5.0\n",
    )
    .unwrap();
    for attempt in 0..5 {
        let out = dir.join(&format!("run{attempt}"));
        let o = quadloop(&[
            "run",
            "exp1",
            "--clock",
            "lockstep",
            "--duration",
            "1",
            "--no-plots",
            "--launch",
            launch.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        let said = format!("{}{}", text(&o.stdout), text(&o.stderr));
        assert_eq!(o.status.code(), Some(1), "{said}");
        let r = report(&out);
        assert_eq!(r["outcome"], "aborted", "attempt {attempt}: {said}");
        let reason = r["outcome_reason"].as_str().unwrap();
        assert!(
            reason.contains("the controller process ended before the run began")
                && reason.contains("ModuleNotFoundError"),
            "attempt {attempt}: {reason}"
        );
    }
}

/// `state` is the truth: a sensor fault under a controller that reads it is marked not
/// seen (docs/faults.md, "What a fault reaches"); under the built-in controller, which reads
/// `sensor`, it is not.
#[test]
fn a_sensor_fault_under_a_controller_that_reads_state_is_marked_not_seen() {
    let _serial = serial();
    let venv = python_venv();
    let dir = TempDir::new("verdict-not-seen");
    let root = repo_root();
    let scenario = dir.join("yaw-noise.toml");
    let base = std::fs::read_to_string(root.join("scenarios/yaw-turn.toml")).unwrap();
    std::fs::write(
        &scenario,
        format!("{base}\n[[faults]]\nkind = \"sensor-noise\"\nchannel = \"x\"\nat = 1.0\nduration = 0.5\nsigma = 0.2\n"),
    )
    .unwrap();
    let fly = |name: &str, launch: Option<&str>| {
        let out = dir.join(name);
        let mut args = vec![
            "run",
            scenario.to_str().unwrap(),
            "--clock",
            "lockstep",
            "--duration",
            "3",
            "--no-plots",
            "--out",
            out.to_str().unwrap(),
        ];
        if let Some(l) = launch {
            args.extend(["--launch", l]);
        }
        let o = run_with_venv(&venv, &args);
        (
            format!("{}{}", text(&o.stdout), text(&o.stderr)),
            report(&out),
        )
    };
    let state_toml = root.join("examples/python/state.toml");
    let (said, r) = fly("state", Some(state_toml.to_str().unwrap()));
    let fault = &r["faults"][0];
    let why = fault["not_seen"]
        .as_str()
        .unwrap_or_else(|| panic!("{fault}\n{said}"));
    assert!(why.contains("`state`"), "{why}");
    let md = std::fs::read_to_string(dir.join("state").join("report.md")).unwrap();
    assert!(md.contains("**not seen**"), "{md}");
    let (said, r) = fly("built-in", None);
    assert!(
        r["faults"][0].get("not_seen").is_none(),
        "{}\n{said}",
        r["faults"][0]
    );
}
