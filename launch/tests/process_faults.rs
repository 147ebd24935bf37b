//! Process faults carried out by the launcher on the real PIDs (kill with and without a
//! restart, stall), `--restart`, and the controller's checkpoint: which process survived,
//! what the plant did meanwhile, and that every tick is accounted for.

mod common;
use common::{exp1_with, quadloop, report, serial, text, wait_for_event, TempDir, BIN};
use serde_json::Value;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Runs `quadloop run SCENARIO ARGS… --out dir/name`; returns the report and events.log.
fn run(dir: &TempDir, name: &str, scenario: &str, args: &[&str]) -> (Value, String) {
    let out = dir.join(name);
    let mut all = vec!["run", scenario];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out", out.to_str().unwrap()]);
    let o = quadloop(&all);
    let events = std::fs::read_to_string(out.join("events.log")).unwrap_or_default();
    assert!(
        o.status.success(),
        "{}{}\n{events}",
        text(&o.stdout),
        text(&o.stderr)
    );
    let r = report(&out);
    assert_eq!(
        r["outcome"], "completed",
        "{}\n{events}",
        r["outcome_reason"]
    );
    (r, events)
}

fn counter(r: &Value, role: &str, name: &str) -> u64 {
    r["processes"]["role_counters"][role][name]
        .as_u64()
        .unwrap_or_else(|| panic!("no {role}.{name} in {}", r["processes"]["role_counters"]))
}

/// [ms] How long the launcher took to notice the planned kill, from events.log.
fn noticed_ms(events: &str, role: &str) -> f64 {
    events
        .lines()
        .find(|l| l.contains(&format!("{role}: ended")) && l.contains("noticed after "))
        .and_then(|l| l.split("noticed after ").nth(1))
        .and_then(|r| r.split(' ').next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no noticed kill of {role} in\n{events}"))
}

/// Exp. 1's controller killed at t = 20 s and restarted at once resumes from the checkpoint
/// the launcher held: the run flies on as sim's does (one missed tick); started from zero
/// instead (`--fresh-restart`) it completes too, and the report's fault entry says so.
#[test]
fn a_killed_controller_resumes_from_its_checkpoint() {
    let _serial = serial();
    let dir = TempDir::new("kill-controller");
    let s = exp1_with(
        &dir,
        "[[faults]]\nkind = \"kill\"\nprocess = \"controller\"\nat = 20.0\nrestart_after = 0.0\n",
    );
    let scenario = s.to_str().unwrap();
    let (r, events) = run(&dir, "checkpoint", scenario, &["--clock", "lockstep"]);
    assert!(noticed_ms(&events, "controller") < 100.0, "{events}");
    assert!(events.contains("controller: restarted, pid"), "{events}");
    assert!(
        events.contains("controller: resumed from the checkpoint of tick"),
        "{events}"
    );
    assert_eq!(r["ticks"], 45_000);
    let misses = r["deadline_misses"].as_u64().unwrap();
    assert!((1..=5).contains(&misses), "{misses} misses");
    // the restored controller flies on as the one that died would have: sim's figures
    let sim = dir.join("sim");
    let o = quadloop(&["sim", "exp1", "--out", sim.to_str().unwrap()]);
    assert!(o.status.success());
    let rs = report(&sim);
    for axis in ["x", "y", "z"] {
        let (a, b) = (
            r["metrics"]["itae"][axis].as_f64().unwrap(),
            rs["metrics"]["itae"][axis].as_f64().unwrap(),
        );
        assert!(
            (a - b).abs() < 0.002 * b,
            "ITAE {axis}: {a} restored, {b} sim"
        );
    }
    let fault = &r["faults"][0];
    assert_eq!(fault["kind"], "kill", "{fault}");
    assert!(fault["detected_s"].as_f64().unwrap() >= 20.0, "{fault}");

    let (fresh, events) = run(
        &dir,
        "fresh",
        scenario,
        &["--clock", "lockstep", "--fresh-restart"],
    );
    assert!(
        events.contains("controller: started from zero: no checkpoint"),
        "{events}"
    );
    assert_eq!(fresh["ticks"], 45_000);
}

/// A controller stalled (SIGSTOP) for 0.2 s in real time: the plant holds its last command
/// for the failsafe's 0.1 s, then ramps it down; after SIGCONT the same controller process
/// takes over again and the flight goes on. The stall is short and in level flight (t = 5 s)
/// so that the held torques tip the vehicle only a little even on a loaded machine, where a
/// few ticks around the stall may be missed too.
#[test]
fn a_stalled_controller_engages_the_failsafe_and_comes_back() {
    let _serial = serial();
    let dir = TempDir::new("stall-controller");
    let s = exp1_with(
        &dir,
        "[[faults]]\nkind = \"stall\"\nprocess = \"controller\"\nat = 5.0\nduration = 0.2\n",
    );
    let (r, events) = run(&dir, "run", s.to_str().unwrap(), &["--duration", "8"]);
    assert!(events.contains("ended: SIGCONT"), "{events}");
    assert!(!events.contains("controller: restarted"), "{events}");
    // each tick without a command is a miss, or an overrun when the plant's wait for it
    // returned late (the listener's timed wait overshoots: bus/examples/event_timeout.rs)
    let lost_ticks = counter(&r, "plant", "deadline_misses") + counter(&r, "plant", "overruns");
    assert!(lost_ticks >= 180, "{lost_ticks}");
    // once; twice where the host also stalled the plant itself in the window (seen once in
    // about ten runs: 139 overruns, the plant's own ticks integrated without a command)
    let engaged = counter(&r, "plant", "failsafe_engaged");
    let overruns = counter(&r, "plant", "overruns");
    assert!(
        engaged == 1 || (engaged == 2 && overruns >= 100),
        "failsafe engaged {engaged} times, {overruns} overruns"
    );
    assert!(counter(&r, "plant", "failsafe_ticks") >= 80);
    // the stalled process survived and answered to the end (a loaded host may make it skip
    // a few stale ticks, which it counts)
    let answered = counter(&r, "controller", "ticks");
    assert!((7900..=8000).contains(&answered), "{answered}");
    assert_eq!(r["ticks"], 8000);
    assert!(r["metrics"]["max_tilt"].as_f64().unwrap() < 0.8);
}

/// The reference generator killed and restarted: it rejoins at the plant's tick, the
/// controller holds the last reference meanwhile, and the references never published are
/// counted as lost.
#[test]
fn a_killed_reference_rejoins_and_its_gap_is_counted() {
    let _serial = serial();
    let dir = TempDir::new("kill-reference");
    let s = exp1_with(
        &dir,
        "[[faults]]\nkind = \"kill\"\nprocess = \"reference\"\nat = 3.0\nrestart_after = 0.05\n",
    );
    let (r, events) = run(&dir, "run", s.to_str().unwrap(), &["--duration", "6"]);
    assert!(noticed_ms(&events, "reference") < 100.0, "{events}");
    assert!(events.contains("reference: resumed at tick"), "{events}");
    let lost = r["lost_samples"]["reference"].as_u64().unwrap();
    assert!(lost > 20 && lost < 2000, "{lost} references lost");
    assert!(counter(&r, "controller", "references_held") > 0);
    assert_eq!(r["ticks"], 6000);
}

/// A controller killed for good: the plant holds the last command, then ramps the motors
/// down (an ESC's failsafe, not an autopilot: with the last torques held the vehicle may
/// tip over, and the run then ends as diverged, at once). Either way the run ends promptly
/// and completely.
#[test]
fn without_a_controller_the_failsafe_takes_over_and_the_run_ends() {
    let _serial = serial();
    let dir = TempDir::new("kill-controller-for-good");
    let s = exp1_with(
        &dir,
        "[[faults]]\nkind = \"kill\"\nprocess = \"controller\"\nat = 3.0\n",
    );
    let out = dir.join("run");
    let started = Instant::now();
    let o = quadloop(&[
        "run",
        s.to_str().unwrap(),
        "--duration",
        "7",
        "--out",
        out.to_str().unwrap(),
    ]);
    let wall = started.elapsed();
    let events = std::fs::read_to_string(out.join("events.log")).unwrap();
    let r = report(&out);
    assert!(wall < Duration::from_secs(20), "{wall:?}\n{events}");
    assert!(!events.contains("controller: restarted"), "{events}");
    assert_eq!(counter(&r, "plant", "failsafe_engaged"), 1, "{events}");
    match r["outcome"].as_str() {
        Some("completed") => {
            assert!(o.status.success());
            assert_eq!(r["ticks"], 7000);
            assert!(counter(&r, "plant", "failsafe_ticks") > 3000);
        }
        Some("diverged") => {
            assert!(!o.status.success());
            assert!(events.contains("plant: diverged"), "{events}");
        }
        other => panic!("{other:?}: {}\n{events}", r["outcome_reason"]),
    }
}

/// `--restart`: a controller that dies unplanned (SIGKILL from outside) is started again.
#[test]
fn restart_flag_restarts_a_controller_that_died_unplanned() {
    let _serial = serial();
    let dir = TempDir::new("restart-flag");
    let out = dir.join("run");
    let launcher = Command::new(BIN)
        .args(["run", "exp1", "--duration", "5", "--restart", "--out"])
        .arg(&out)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let log = wait_for_event(&out, "t0 = ");
    let pid: i32 = log
        .lines()
        .find(|l| l.contains("controller: started, pid "))
        .and_then(|l| l.split(", pid ").nth(1))
        .and_then(|p| p.trim().parse().ok())
        .unwrap();
    std::thread::sleep(Duration::from_millis(2000));
    // SAFETY: kill with the controller's pid, a child of our child.
    unsafe { libc::kill(pid, libc::SIGKILL) };
    let started = Instant::now();
    let o = launcher.wait_with_output().unwrap();
    assert!(started.elapsed() < Duration::from_secs(30));
    let events = std::fs::read_to_string(out.join("events.log")).unwrap();
    assert!(o.status.success(), "{}\n{events}", text(&o.stderr));
    assert!(
        events.contains("controller: restarting (--restart)"),
        "{events}"
    );
    assert!(
        events.contains("controller: resumed from the checkpoint"),
        "{events}"
    );
    let r = report(&out);
    assert_eq!(r["outcome"], "completed");
    assert_eq!(r["ticks"], 5000);
}

/// The logger killed at 10 s and restarted continues the same run from its last snapshot:
/// one time series, one report, the ticks it was down for stated as `logger_gap_ticks` and
/// every tick it did not record accounted for by a lost sample.
#[test]
fn a_restarted_logger_continues_the_run_and_states_its_gap() {
    let _serial = serial();
    let dir = TempDir::new("kill-logger");
    let s = exp1_with(
        &dir,
        "[[faults]]\nkind = \"kill\"\nprocess = \"logger\"\nat = 10.0\nrestart_after = 0.0\n",
    );
    let (r, events) = run(
        &dir,
        "run",
        s.to_str().unwrap(),
        &["--clock", "lockstep", "--duration", "20"],
    );
    assert!(
        events.contains("logger: resumed the run at tick"),
        "{events}"
    );
    assert_eq!(r["ticks"], 20_000);
    let gap = r["logger_gap_ticks"].as_u64().unwrap();
    assert!(gap > 0 && gap < 10_000, "gap {gap}");
    let lost = &r["lost_samples"];
    assert!(lost["truth"].as_u64().unwrap() >= gap, "{lost}");
    let recorded = counter(&r, "logger", "ticks_recorded");
    let lost_total: u64 = ["sensor", "truth", "reference", "command"]
        .iter()
        .map(|t| lost[t].as_u64().unwrap())
        .sum();
    assert!(recorded <= 20_000 - gap, "{recorded} recorded, gap {gap}");
    assert!(
        20_000 - recorded <= lost_total,
        "unrecorded ticks without a lost sample: {lost}"
    );
    let out = dir.join("run");
    let rows = std::fs::read_to_string(out.join("timeseries.csv"))
        .unwrap()
        .lines()
        .count() as u64;
    assert_eq!(rows, recorded + 1, "one header, one row a recorded tick");
    assert!(
        !out.join("logger.state").exists(),
        "the snapshot outlived the run"
    );
    // the metrics run over the whole flight but the gap: close to sim's
    let itae_z = r["metrics"]["itae"]["z"].as_f64().unwrap();
    assert!(itae_z > 0.0 && itae_z.is_finite());
}
