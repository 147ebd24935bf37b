//! Controllers quadloop did not write, in Python with the official iceoryx2 package, fly as
//! the device under test: a PD controller on the paper's `sensor` topic
//! (`examples/python/pd_controller.py`) and a standard geometric one on the `state` topic
//! (`examples/python/state_controller.py`). The
//! test makes the pinned environment itself (`examples/python/venv.sh`, under `target/`).

mod common;

use common::*;

/// The plant took every command of the run `what`: none rejected, none late.
fn assert_every_command_taken(r: &serde_json::Value, what: &str) {
    let plant = &r["processes"]["role_counters"]["plant"];
    for k in [
        "commands_not_finite",
        "commands_out_of_range",
        "commands_out_of_sequence",
        "deadline_misses",
    ] {
        assert_eq!(plant[k], 0, "{what}: {k}: {plant}");
    }
}

#[test]
fn the_python_pd_controller_flies_exp1_in_lockstep() {
    let _serial = serial();
    let venv = python_venv();
    let dir = TempDir::new("python-pd");
    let out = dir.join("run");
    let launch = repo_root().join("examples/python/pd.toml");
    let started = std::time::Instant::now();
    let o = run_with_venv(
        &venv,
        &[
            "run",
            "exp1",
            "--clock",
            "lockstep",
            "--no-plots",
            "--launch",
            launch.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    );
    let wall = started.elapsed().as_secs_f64();
    assert!(o.status.success(), "{}{}", text(&o.stdout), text(&o.stderr));
    let r = report(&out);
    println!(
        "exp1 (45 s) in lockstep with the Python PD controller: {wall:.1} s wall, {:.2} simulated s a wall s",
        45.0 / r["wall_time_s"].as_f64().unwrap()
    );
    assert_eq!(r["outcome"], "completed", "{}", r["outcome_reason"]);
    assert_eq!(r["tick_accounting"]["recorded"], 45_000);
    assert_every_command_taken(&r, "exp1");
    let rms = &r["metrics"]["rms_error"];
    println!("RMS error: {rms}");
    for (axis, bound) in [("x", 0.05), ("y", 0.05), ("z", 0.1)] {
        let e = rms[axis].as_f64().unwrap();
        assert!(e < bound, "RMS {axis} {e} m");
    }
    let log = std::fs::read_to_string(out.join("controller.log")).unwrap();
    assert!(log.contains("pd_controller: flying run exp1-"), "{log}");
    assert_eq!(r["settings"]["controller"], "python3 pd_controller.py");

    // `quadloop report` sets it beside the paper's controller on the same experiment
    let paper = dir.join("paper");
    let o = quadloop(&[
        "run",
        "exp1",
        "--clock",
        "lockstep",
        "--no-plots",
        "--out",
        paper.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let compared = dir.join("compared");
    let o = quadloop(&[
        "report",
        paper.to_str().unwrap(),
        out.to_str().unwrap(),
        "--out",
        compared.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let page = std::fs::read_to_string(compared.join("report.html")).unwrap();
    for needle in [
        "Tracking and effort",
        "built-in",
        "python3 pd_controller.py",
        "ISCI u",
        "sense-to-actuate p50",
    ] {
        assert!(page.contains(needle), "{needle:?} not in the page");
    }
    let isci =
        |r: &serde_json::Value| format!("{:.1}", r["metrics"]["isci"]["u"].as_f64().unwrap());
    let paper_report = report(&paper);
    assert!(page.contains(&isci(&paper_report)) && page.contains(&isci(&r)));
    assert!(r["latency"]["sense_to_actuate"]["count"].as_u64().unwrap() > 40_000);
    // the launcher measures the external process's CPU itself (/proc at t0, wait4 at exit)
    let cpu = r["processes"]["cpu_percent"]["controller"]
        .as_f64()
        .unwrap();
    println!("the Python PD controller's CPU: {cpu:.1} % of a core");
    assert!(cpu > 1.0 && cpu < 150.0, "{cpu} %");
}

/// The bench's faults apply to the Python controller as to the built-in one (lockstep, 20 s
/// of exp1): a kill restarts it by the plan's `restart_after`, a SIGSTOP stalls it, and the
/// plant receives its commands through the plan's `drop` and `corrupt` on `command`
/// (applied on receipt, since the bench does not publish them). Each is counted where the
/// built-in controller's would be, the report's faults section covers all four, and the
/// vehicle recovers from each.
#[test]
fn the_python_pd_controller_meets_a_kill_a_stall_and_dropped_and_corrupted_commands() {
    let _serial = serial();
    let venv = python_venv();
    let dir = TempDir::new("python-pd-faults");
    let scenario = exp1_with(
        &dir,
        "[[faults]]\nkind = \"kill\"\nprocess = \"controller\"\nat = 4.0\nrestart_after = 0.0\n\
         [[faults]]\nkind = \"stall\"\nprocess = \"controller\"\nat = 8.0\nduration = 0.3\n\
         [[faults]]\nkind = \"drop\"\ntopic = \"command\"\nat = 12.0\nevery = 2\ncount = 3\n\
         [[faults]]\nkind = \"corrupt\"\ntopic = \"command\"\nat = 14.0\ncount = 2\nfield = \"thrust\"\nvalue = \"nan\"\n",
    );
    let out = dir.join("run");
    let launch = repo_root().join("examples/python/pd.toml");
    let o = run_with_venv(
        &venv,
        &[
            "run",
            scenario.to_str().unwrap(),
            "--clock",
            "lockstep",
            "--duration",
            "20",
            "--no-plots",
            "--launch",
            launch.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert!(o.status.success(), "{}{}", text(&o.stdout), text(&o.stderr));
    let r = report(&out);
    assert_eq!(r["outcome"], "completed", "{}", r["outcome_reason"]);
    let events = std::fs::read_to_string(out.join("events.log")).unwrap();
    assert!(events.contains("controller: restarted, pid"), "{events}");
    assert!(events.contains("fault: stall controller"), "{events}");
    let log = std::fs::read_to_string(out.join("controller.log")).unwrap();
    assert_eq!(
        log.matches("pd_controller: flying run").count(),
        2,
        "the first process and the restarted one:\n{log}"
    );
    let plant = &r["processes"]["role_counters"]["plant"];
    assert_eq!(plant["fault.command.drop"], 3, "{plant}");
    assert_eq!(plant["fault.command.corrupt"], 2, "{plant}");
    assert_eq!(plant["commands_not_finite"], 2, "{plant}");
    let misses = plant["deadline_misses"].as_u64().unwrap();
    assert!(misses >= 5, "drops, the kill, the stall: {misses} misses");
    let faults = r["faults"].as_array().unwrap();
    let kinds: Vec<&str> = faults.iter().map(|f| f["kind"].as_str().unwrap()).collect();
    assert_eq!(kinds, ["kill", "stall", "drop", "corrupt"]);
    for f in faults {
        assert!(
            f["recovery_time_s"].as_f64().is_some_and(|t| t < 3.0),
            "not recovered within 3 s: {f}"
        );
    }
    println!(
        "Python PD under faults: {misses} misses; recovery times {:?} s",
        faults
            .iter()
            .map(|f| f["recovery_time_s"].as_f64().unwrap())
            .collect::<Vec<_>>()
    );
}

/// A standard controller written from docs/controller-interface.md and docs/frames.md
/// (`examples/python/state_controller.py`: geometric, on SO(3), reading the `state` topic's
/// quaternion, body rates and velocity) flies the yaw-turn, a path flown while the heading
/// turns to 2.1 rad by 25 s, on the rigid-body plant: in `rotors` fidelity, where it inverts
/// eq. (1) itself, and in `ideal`, where it sends τ_η = W(η)ᵀ τ_b. On the `paper` model,
/// whose torques act on other angles than the quaternion's (frames.md), the same controller
/// tips over within the first second, which is why the docs send it to `rigid-body`.
#[test]
fn a_standard_controller_on_the_state_topic_flies_the_yaw_turn_on_the_rigid_body() {
    let _serial = serial();
    let venv = python_venv();
    let dir = TempDir::new("python-state");
    let launch = repo_root().join("examples/python/state.toml");
    let fly = |name: &str, extra: &[&str]| {
        let out = dir.join(name);
        let mut args = vec![
            "run",
            "yaw-turn",
            "--clock",
            "lockstep",
            "--wait",
            "event",
            "--duration",
            "25",
            "--no-plots",
            "--launch",
            launch.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = run_with_venv(&venv, &args);
        (o, out)
    };
    for (name, extra) in [("rotors", vec![]), ("ideal", vec!["--fidelity", "ideal"])] {
        let (o, out) = fly(name, &extra);
        assert!(o.status.success(), "{}{}", text(&o.stdout), text(&o.stderr));
        let r = report(&out);
        assert_eq!(r["outcome"], "completed", "{name}: {}", r["outcome_reason"]);
        assert_eq!(r["model"], "rigid-body");
        assert_eq!(r["lost_samples"]["state"], 0, "{name}");
        assert_every_command_taken(&r, name);
        let rms = &r["metrics"]["rms_error"];
        println!("the state controller, yaw-turn 25 s, {name}: RMS error {rms}");
        for (axis, bound) in [("x", 0.03), ("y", 0.03), ("z", 0.1), ("psi", 0.1)] {
            let e = rms[axis].as_f64().unwrap();
            assert!(e < bound, "{name}: RMS {axis} {e}");
        }
        let log = std::fs::read_to_string(out.join("controller.log")).unwrap();
        assert!(!log.contains("no state sample"), "{name}: {log}");
    }
    let (o, out) = fly("paper", &["--fidelity", "ideal", "--model", "paper"]);
    let r = report(&out);
    assert_eq!(o.status.code(), Some(1), "a diverged run exits 1");
    assert_eq!(r["outcome"], "diverged", "{}", r["outcome_reason"]);
    let ticks = r["ticks"].as_u64().unwrap();
    println!("the state controller on the paper model: diverged after {ticks} ticks");
    assert!(ticks < 1000, "{ticks} ticks");
}
