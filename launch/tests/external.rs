//! `quadloop run --launch FILE.toml` with an external controller (issue 15,
//! docs/controller-interface.md): here the built-in controller itself, started as an
//! external command that takes its run from the `QUADLOOP_*` environment, so that what the
//! bench does around a foreign process is checked against known answers.

mod common;

use common::*;
use std::path::Path;

/// A launch file whose controller is `command` (TOML array items), in `dir`.
fn launch_file(dir: &TempDir, command: &str, extra: &str) -> String {
    let path = dir.join("dut.toml");
    std::fs::write(
        &path,
        format!("[controller]\ncommand = [{command}]\nready_timeout = 2.0\n{extra}\n"),
    )
    .unwrap();
    path.to_str().unwrap().to_string()
}

fn built_in_as_external(dir: &TempDir, extra: &str) -> String {
    launch_file(dir, &format!("{BIN:?}, \"controller\""), extra)
}

fn run(args: &[&str]) -> std::process::Output {
    quadloop(&[&["run"], args].concat())
}

/// Lockstep is as deterministic as the external process: the built-in controller started
/// from a launch file flies bit for bit what sim flies, and its environment says the run.
#[test]
fn an_external_controller_in_lockstep_flies_as_sim() {
    let _serial = serial();
    let dir = TempDir::new("external-lockstep");
    let env_file = dir.join("env.txt");
    let launch = launch_file(
        &dir,
        &format!(
            "\"sh\", \"-c\", \"env | grep ^QUADLOOP_ | sort > {}; exec {BIN} controller\"",
            env_file.display()
        ),
        "env = { MY_VAR = \"1\" }",
    );
    let out = dir.join("run");
    let o = run(&[
        "exp1",
        "--clock",
        "lockstep",
        "--duration",
        "5",
        "--no-plots",
        "--launch",
        &launch,
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}{}", text(&o.stdout), text(&o.stderr));
    let r = report(&out);
    assert_eq!(r["outcome"], "completed");
    // an external process sends no stats: the launcher reads where it placed it
    let settings = &r["settings"];
    assert_eq!(settings["rt"], "other", "{settings}");
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    if cores >= 2 {
        assert_eq!(settings["cores"][1], 1, "the default pins it: {settings}");
    } else {
        eprintln!("one core: the controller's default core is not checked");
    }
    let sim = dir.join("sim");
    let o = quadloop(&[
        "sim",
        "exp1",
        "--duration",
        "5",
        "--no-plots",
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert_eq!(metric_bits(&report(&sim)), metric_bits(&r));
    let env = std::fs::read_to_string(&env_file).unwrap();
    let events = std::fs::read_to_string(out.join("events.log")).unwrap();
    let run_id = events
        .split("start: namespace ")
        .nth(1)
        .and_then(|s| s.split(',').next())
        .unwrap();
    let run_dir = std::fs::canonicalize(&out).unwrap();
    for line in [
        format!("QUADLOOP_RUN={run_id}"),
        "QUADLOOP_ROLE=controller".to_string(),
        "QUADLOOP_CLOCK=lockstep".to_string(),
        "QUADLOOP_DT_NS=1000000".to_string(),
        format!("QUADLOOP_RUN_DIR={}", run_dir.display()),
        format!(
            "QUADLOOP_SCENARIO={}",
            run_dir.join("scenario.toml").display()
        ),
    ] {
        assert!(env.lines().any(|l| l == line), "{line} not in\n{env}");
    }
    let t0: u64 = env
        .lines()
        .find_map(|l| l.strip_prefix("QUADLOOP_T0_NS="))
        .unwrap()
        .parse()
        .unwrap();
    assert!(events.contains(&format!("t0 = {t0} ns")), "{events}");
    assert!(events.contains("controller: ready: publishes command"));
    // its output goes to controller.log: the built-in role's ready and stats lines
    let log = std::fs::read_to_string(out.join("controller.log")).unwrap();
    assert!(
        log.starts_with("ready\n") && log.contains("stats {"),
        "{log}"
    );
}

/// A process that never opens its ports fails the run in one line that says which.
#[test]
fn an_external_controller_that_never_opens_its_ports_fails_the_start() {
    let _serial = serial();
    let dir = TempDir::new("external-silent");
    let launch = launch_file(&dir, "\"sleep\", \"30\"", "");
    let out = dir.join("run");
    let started = std::time::Instant::now();
    let o = run(&[
        "exp1",
        "--clock",
        "lockstep",
        "--launch",
        &launch,
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    assert!(started.elapsed().as_secs_f64() < 15.0);
    let r = report(&out);
    assert_eq!(r["outcome"], "aborted");
    let reason = r["outcome_reason"].as_str().unwrap();
    assert!(
        reason.starts_with("the external controller (sleep 30) was not ready within its ready_timeout of 2 s: no publisher on command; no subscriber of its own on sensor; no subscriber of its own on reference"),
        "{reason}"
    );
}

/// A planned kill of the external controller, started again after 0.2 s by the plan: the
/// run completes and reports the fault. The kill is at 4 s, in the hover after the
/// take-off. The restarted built-in controller has no checkpoint: cold-started mid-climb
/// (at 2 s, climbing at 2.5 m/s), its first thrust is 0 and its tilt references then step
/// to the limit, which a loaded host's late ticks can turn into a divergence
/// (docs/controller-interface.md).
#[test]
fn a_killed_external_controller_is_restarted_and_the_run_completes() {
    let _serial = serial();
    let dir = TempDir::new("external-kill");
    let launch = built_in_as_external(&dir, "restart = \"never\"");
    let scenario = exp1_with(
        &dir,
        "[[faults]]\nkind = \"kill\"\nprocess = \"controller\"\nat = 4.0\nrestart_after = 0.2\n",
    );
    let out = dir.join("run");
    let o = run(&[
        scenario.to_str().unwrap(),
        "--duration",
        "6",
        "--no-plots",
        "--launch",
        &launch,
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}{}", text(&o.stdout), text(&o.stderr));
    let r = report(&out);
    assert_eq!(r["outcome"], "completed", "{}", r["outcome_reason"]);
    let events = std::fs::read_to_string(out.join("events.log")).unwrap();
    assert!(events.contains("controller: restarted, pid"), "{events}");
    assert_eq!(r["faults"][0]["kind"], "kill");
    assert!(r["tick_accounting"]["no_command"].as_u64().unwrap() > 0);
}

#[test]
fn launch_files_the_run_cannot_use_are_refused_in_one_line() {
    let dir = TempDir::new("external-bad");
    let launch = built_in_as_external(&dir, "");
    let o = run(&["exp1", "--transport", "uds", "--launch", &launch]);
    assert_eq!(o.status.code(), Some(2));
    let err = text(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with(&format!(
            "quadloop: error: command line: --launch: {launch} runs an external controller, which speaks iceoryx2"
        )),
        "{err}"
    );
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "[plant]\ncommand = [\"my_plant\"]\n").unwrap();
    let o = run(&["exp1", "--launch", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = text(&o.stderr);
    assert!(
        err.starts_with(&format!(
            "quadloop: error: {}: plant.command: an external plant is not supported yet",
            bad.display()
        )) && err.lines().count() == 1,
        "{err}"
    );
    let o = run(&["exp1", "--launch", "no/such/file.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).starts_with("quadloop: error: no/such/file.toml: file: cannot read"));
    assert!(!Path::new("runs").join("exp1").exists());
}

/// The plan's faults on `command` apply to an external controller, on the bench's side: the
/// plant and the logger apply them as they receive its commands. The built-in controller
/// started as an external command (told so by `QUADLOOP_COMMAND_FAULTS_ON_RECEIPT`, so that
/// its own publisher applies none) gives in lockstep the run the default start gives with
/// the faults applied where they are sent: the same metrics bit for bit, misses, rejections,
/// tick accounting and fault counts.
#[test]
fn command_faults_on_an_external_controller_apply_on_receipt_as_on_sending() {
    let _serial = serial();
    let dir = TempDir::new("external-command-faults");
    let scenario = exp1_with(
        &dir,
        "[[faults]]\nkind = \"drop\"\ntopic = \"command\"\nat = 2.0\nevery = 3\ncount = 3\n\
         [[faults]]\nkind = \"corrupt\"\ntopic = \"command\"\nat = 3.0\ncount = 2\nfield = \"thrust\"\nvalue = \"nan\"\n\
         [[faults]]\nkind = \"delay\"\ntopic = \"command\"\nat = 4.0\ncount = 2\nticks = 1\n\
         [[faults]]\nkind = \"duplicate\"\ntopic = \"command\"\nat = 4.5\ncount = 2\n\
         [[faults]]\nkind = \"reorder\"\ntopic = \"command\"\nat = 5.0\ncount = 4\n\
         [[faults]]\nkind = \"freeze\"\ntopic = \"command\"\nat = 5.5\ncount = 3\n",
    );
    let scenario = scenario.to_str().unwrap();
    let launch = built_in_as_external(&dir, "");
    let fly = |name: &str, extra: &[&str]| {
        let out = dir.join(name);
        let o = run(&[
            &[
                scenario,
                "--clock",
                "lockstep",
                "--duration",
                "7",
                "--no-plots",
                "--out",
                out.to_str().unwrap(),
            ],
            extra,
        ]
        .concat());
        assert!(o.status.success(), "{}{}", text(&o.stdout), text(&o.stderr));
        report(&out)
    };
    let sent = fly("built-in", &[]);
    let received = fly("external", &["--launch", &launch]);
    assert_eq!(received["outcome"], "completed");
    assert_eq!(metric_bits(&sent), metric_bits(&received));
    for key in ["deadline_misses", "tick_accounting", "faults"] {
        assert_eq!(sent[key], received[key], "{key}");
    }
    let counters = |r: &serde_json::Value, role: &str| -> Vec<(String, serde_json::Value)> {
        let Some(c) = r["processes"]["role_counters"][role].as_object() else {
            return Vec::new(); // an external process reports no counters
        };
        c.iter()
            .filter(|(k, _)| k.starts_with("fault.command."))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect()
    };
    let by_sender = counters(&sent, "controller");
    assert_eq!(by_sender.len(), 6, "{by_sender:?}");
    assert!(counters(&received, "controller").is_empty());
    assert_eq!(by_sender, counters(&received, "plant"));
    let plant = &received["processes"]["role_counters"]["plant"];
    for key in [
        "deadline_misses",
        "commands_not_finite",
        "commands_out_of_sequence",
    ] {
        assert_eq!(
            sent["processes"]["role_counters"]["plant"][key], plant[key],
            "{key}"
        );
    }
    assert!(plant["deadline_misses"].as_u64().unwrap() >= 3, "{plant}");
    assert_eq!(plant["commands_not_finite"], 2, "{plant}");
}
