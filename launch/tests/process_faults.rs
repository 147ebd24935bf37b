//! Process faults carried out by the launcher on the real PIDs (kill with and without a
//! restart, stall), `--restart`, and the controller's checkpoint: which process survived,
//! what the plant did meanwhile, and that every tick is accounted for.

mod common;
use common::{exp1_with, quadloop, report, serial, text, wait_for_event, Series, TempDir, BIN};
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

/// The recovery `report.json` gives a planned kill at `at` s: `recovered_s` from the kill
/// on, and `recovery_time_s` = recovered − end (a kill's window has no length); returns
/// `recovered_s`.
fn kill_recovery(r: &Value, at: f64) -> f64 {
    let fault = &r["faults"][0];
    assert_eq!(
        (
            fault["kind"].as_str(),
            fault["at_s"].as_f64(),
            fault["end_s"].as_f64()
        ),
        (Some("kill"), Some(at), Some(at)),
        "{fault}"
    );
    let recovered = fault["recovered_s"]
        .as_f64()
        .unwrap_or_else(|| panic!("no recovery reported: {fault}"));
    let time = fault["recovery_time_s"].as_f64().unwrap();
    assert!(recovered >= at, "{fault}");
    assert!((time - (recovered - at)).abs() < 1e-9, "{fault}");
    recovered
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
    // the lockstep plant waited at the fault's tick for the launcher: it hit exactly there
    assert!(events.contains("hit at t = 20.000 s"), "{events}");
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
    // back on the path, and held there for a second, before the run ended
    let recovered = kill_recovery(&r, 3.0);
    assert!(recovered <= 5.0, "recovered at {recovered} s");
}

/// A controller killed for good: the plant holds the last command, then ramps the motors
/// down (an ESC's failsafe, not an autopilot: with the last torques held the vehicle may
/// tip over, and the run then ends as diverged, at once; or it falls, a crash). Either way
/// the run ends promptly and completely, and the ticks without a controller are the plan's,
/// not counted against it.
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
        // the motors ramped down: the vehicle falls below its take-off height (no ground)
        Some("crashed") => {
            assert_eq!(o.status.code(), Some(1));
            assert_eq!(r["ticks"], 7000);
            assert!(counter(&r, "plant", "failsafe_ticks") > 3000);
        }
        other => panic!("{other:?}: {}\n{events}", r["outcome_reason"]),
    }
}

/// `quadloop run exp1 --duration 4 --restart` whose `role` is killed with SIGKILL from
/// outside (no fault plan: the launcher did not plan it) 1.5 s after t0; asserts that the
/// launcher restarted it and the run completed; returns the report, events.log and the run
/// directory.
fn killed_unplanned_with_restart(dir: &TempDir, role: &str) -> (Value, String, std::path::PathBuf) {
    let out = dir.join("run");
    let launcher = Command::new(BIN)
        .args([
            "run",
            "exp1",
            "--duration",
            "4",
            "--restart",
            "--no-plots",
            "--out",
        ])
        .arg(&out)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let log = wait_for_event(&out, "t0 = ");
    let pid: i32 = log
        .lines()
        .find(|l| l.contains(&format!("{role}: started, pid ")))
        .and_then(|l| l.split(", pid ").nth(1))
        .and_then(|p| p.trim().parse().ok())
        .unwrap_or_else(|| panic!("no {role} pid in\n{log}"));
    std::thread::sleep(Duration::from_millis(1500));
    // SAFETY: kill with the pid of `role`, a child of our child.
    unsafe { libc::kill(pid, libc::SIGKILL) };
    let started = Instant::now();
    let mut launcher = launcher;
    while launcher.try_wait().unwrap().is_none() {
        if started.elapsed() > Duration::from_secs(30) {
            let _ = launcher.kill();
            panic!(
                "the run did not end 30 s after the kill:\n{}",
                std::fs::read_to_string(out.join("events.log")).unwrap()
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let o = launcher.wait_with_output().unwrap();
    let events = std::fs::read_to_string(out.join("events.log")).unwrap();
    assert!(o.status.success(), "{}\n{events}", text(&o.stderr));
    assert!(
        events.contains(&format!("{role}: restarting in 0 ms (--restart;")),
        "{events}"
    );
    assert!(
        events.contains(&format!("{role}: restarted, pid ")),
        "{events}"
    );
    let r = report(&out);
    assert_eq!(
        r["outcome"], "completed",
        "{}\n{events}",
        r["outcome_reason"]
    );
    assert_eq!(r["ticks"], 4000);
    (r, events, out)
}

/// `--restart`: a controller that dies unplanned (SIGKILL from outside) is started again
/// and resumes from the checkpoint.
#[test]
fn restart_flag_restarts_a_controller_that_died_unplanned() {
    let _serial = serial();
    let dir = TempDir::new("restart-flag");
    let (_, events, _) = killed_unplanned_with_restart(&dir, "controller");
    assert!(
        events.contains("controller: resumed from the checkpoint"),
        "{events}"
    );
}

/// `--restart`: a reference generator that dies unplanned is started again and rejoins at
/// the plant's tick; the controller held the last reference meanwhile, and the references
/// never published are counted lost.
#[test]
fn restart_flag_restarts_a_reference_that_died_unplanned() {
    let _serial = serial();
    let dir = TempDir::new("restart-flag-reference");
    let (r, events, _) = killed_unplanned_with_restart(&dir, "reference");
    assert!(events.contains("reference: resumed at tick"), "{events}");
    assert!(
        r["lost_samples"]["reference"].as_u64().unwrap() > 0,
        "{}",
        r["lost_samples"]
    );
    assert!(counter(&r, "controller", "references_held") > 0);
    assert_eq!(r["logger_gap_ticks"], 0, "the logger ran throughout");
}

/// `--restart`: a logger that dies unplanned is started again and continues the run from
/// its snapshot: one time series, the gap stated, the snapshot gone at the end.
#[test]
fn restart_flag_restarts_a_logger_that_died_unplanned() {
    let _serial = serial();
    let dir = TempDir::new("restart-flag-logger");
    let (r, events, out) = killed_unplanned_with_restart(&dir, "logger");
    assert!(
        events.contains("logger: resumed the run at tick"),
        "{events}"
    );
    let gap = r["logger_gap_ticks"].as_u64().unwrap();
    assert!(gap > 0 && gap < 4000, "gap {gap}");
    assert!(
        r["lost_samples"]["truth"].as_u64().unwrap() >= gap,
        "{}",
        r["lost_samples"]
    );
    let recorded = counter(&r, "logger", "ticks_recorded");
    assert!(recorded <= 4000 - gap, "{recorded} recorded, gap {gap}");
    let rows = Series::read(&out).rows.len() as u64;
    assert_eq!(rows, recorded, "one row a recorded tick");
    assert!(
        !out.join("logger.state").exists(),
        "the snapshot outlived the run"
    );
}

/// A logger killed before its first snapshot of 1000 recorded ticks (at 0.5 s, lockstep)
/// continues the run from its start: the state it saved before t0. Before, the restarted
/// logger found no `logger.state`, ended with exit code 1, and the run failed (with
/// `--restart`: restarted without end).
#[test]
fn a_logger_killed_before_its_first_snapshot_continues_from_the_start() {
    let _serial = serial();
    let dir = TempDir::new("kill-logger-early");
    let s = exp1_with(
        &dir,
        "[[faults]]\nkind = \"kill\"\nprocess = \"logger\"\nat = 0.5\nrestart_after = 0.0\n",
    );
    let (r, events) = run(
        &dir,
        "run",
        s.to_str().unwrap(),
        &["--clock", "lockstep", "--duration", "3", "--no-plots"],
    );
    assert!(
        events.contains("logger: resumed the run at tick 0"),
        "{events}"
    );
    assert_eq!(r["ticks"], 3000);
    let gap = r["logger_gap_ticks"].as_u64().unwrap();
    assert!(gap >= 500, "gap {gap}: the kill came at tick 500");
    let recorded = counter(&r, "logger", "ticks_recorded");
    let series = Series::read(&dir.join("run"));
    assert_eq!(series.rows.len() as u64, recorded);
    // one stretch unrecorded from tick 0: the gap, then what was lost while the restarted
    // logger's subscribers connected
    let first = *series.rows.keys().next().unwrap();
    assert!(first >= gap, "a row in the gap: tick {first}, gap {gap}");
    assert_eq!(recorded, 3000 - first, "ticks missing after tick {first}");
}

/// `--restart` gives up on a restarted process that ends before it rejoins the run (here a
/// logger whose snapshot was overwritten while it was down): it would end so again, and
/// restarted without end the run waited for it to its time limit. The run now fails at
/// once and says why.
#[test]
fn a_restart_that_ends_before_it_rejoins_is_not_restarted_again() {
    let _serial = serial();
    let dir = TempDir::new("restart-fails");
    let s = exp1_with(
        &dir,
        "[[faults]]\nkind = \"kill\"\nprocess = \"logger\"\nat = 2.0\nrestart_after = 1.0\n",
    );
    let out = dir.join("run");
    let mut launcher = Command::new(BIN)
        .args([
            "run",
            s.to_str().unwrap(),
            "--clock",
            "lockstep",
            "--duration",
            "6",
        ])
        .args(["--restart", "--no-plots", "--out"])
        .arg(&out)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    wait_for_event(&out, "logger: ended, signal 9");
    std::fs::write(out.join("logger.state"), b"not a snapshot").unwrap();
    let started = Instant::now();
    let status = loop {
        if let Some(status) = launcher.try_wait().unwrap() {
            break status;
        }
        if started.elapsed() > Duration::from_secs(20) {
            let _ = launcher.kill();
            panic!(
                "the run did not end:\n{}",
                std::fs::read_to_string(out.join("events.log")).unwrap()
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let events = std::fs::read_to_string(out.join("events.log")).unwrap();
    assert!(!status.success(), "{events}");
    assert_eq!(
        events.matches("logger: restarted, pid").count(),
        1,
        "{events}"
    );
    assert!(
        events.contains(
            "logger: not restarted again: the restarted process ended before it rejoined the run"
        ),
        "{events}"
    );
    let r = report(&out);
    assert_eq!(r["outcome"], "aborted", "{events}");
    assert!(
        r["outcome_reason"]
            .as_str()
            .unwrap()
            .contains("the logger process ended during the run"),
        "{}",
        r["outcome_reason"]
    );
}

/// The logger killed at 10 s and restarted continues the same run from its last snapshot,
/// and its report is the uninterrupted run's less exactly what the gap took: lockstep flies
/// the same loop whether the logger lives or not, so every row it recorded is the
/// uninterrupted run's row, the ticks it did not record are one stretch from the snapshot's
/// tick on (the ticks it was down for, `logger_gap_ticks`, and those whose samples it lost
/// while its subscribers connected again, counted in `lost_samples`), and metrics, counters
/// and histograms are the uninterrupted run's less those ticks' share. Were the restored
/// metrics, counters or histograms dropped, they would hold the second half of the run only.
#[test]
fn a_restarted_logger_continues_the_run_and_states_its_gap() {
    let _serial = serial();
    let dir = TempDir::new("kill-logger");
    let s = exp1_with(
        &dir,
        "[[faults]]\nkind = \"kill\"\nprocess = \"logger\"\nat = 10.0\nrestart_after = 0.0\n",
    );
    let args = ["--clock", "lockstep", "--duration", "20", "--no-plots"];
    let (r, events) = run(&dir, "run", s.to_str().unwrap(), &args);
    let (whole, _) = run(&dir, "whole", "exp1", &args);
    let resumed: u64 = events
        .lines()
        .find_map(|l| l.split("logger: resumed the run at tick ").nth(1))
        .and_then(|k| k.trim().parse().ok())
        .unwrap_or_else(|| panic!("no resumed tick in\n{events}"));
    assert_eq!(r["ticks"], 20_000);
    assert_eq!(whole["ticks"], 20_000);
    assert_eq!(counter(&whole, "logger", "ticks_recorded"), 20_000);
    assert_eq!(
        whole["logger_gap_ticks"], 0,
        "the whole run's logger ran throughout"
    );

    // one stretch of ticks unrecorded, from the snapshot's tick on; every row recorded is
    // the uninterrupted run's
    let (series, full) = (
        Series::read(&dir.join("run")),
        Series::read(&dir.join("whole")),
    );
    assert_eq!(series.header, full.header);
    assert_eq!(full.rows.len(), 20_000);
    for (k, row) in &series.rows {
        assert_eq!(
            row, &full.rows[k],
            "tick {k} differs from the uninterrupted run"
        );
    }
    let unrecorded: Vec<u64> = (0..20_000)
        .filter(|k| !series.rows.contains_key(k))
        .collect();
    let m = unrecorded.len() as u64;
    assert!(m > 0, "nothing missing: the logger was not down");
    assert_eq!(
        (unrecorded[0], *unrecorded.last().unwrap()),
        (resumed, resumed + m - 1),
        "the unrecorded ticks are not one stretch from the snapshot's tick {resumed}"
    );
    // the lockstep plant runs on while no logger throttles it, but never more than the
    // logger's buffer (4096) past the progress the last one published
    assert!(m < 4096, "{m} ticks unrecorded");
    let recorded = counter(&r, "logger", "ticks_recorded");
    assert_eq!(
        recorded,
        20_000 - m,
        "ticks_recorded against the time series"
    );
    let gap = r["logger_gap_ticks"].as_u64().unwrap();
    let lost = &r["lost_samples"];
    let lost_of = |t: &str| lost[t].as_u64().unwrap();
    assert_eq!(lost_of("truth"), gap, "{lost}");
    // the gap, then samples lost while the restarted logger's subscribers connected: every
    // unrecorded tick lost a sample, and no sample was lost elsewhere
    let most_lost = ["sensor", "truth", "reference", "command"]
        .iter()
        .map(|t| lost_of(t))
        .max()
        .unwrap();
    assert!(gap > 0 && gap <= m, "gap {gap}, {m} unrecorded");
    assert_eq!(
        most_lost, m,
        "unrecorded ticks without a lost sample: {lost}"
    );
    eprintln!("logger restart: resumed at tick {resumed}, gap {gap}, {m} unrecorded, lost {lost}");

    // metrics: the uninterrupted run's less the unrecorded ticks' terms, from its rows
    let axes = ["x", "y", "z", "phi", "theta", "psi"];
    let columns = axes.map(|a| (full.column(a), full.column(&format!("{a}_ref"))));
    let errors = |k: u64| columns.map(|(q, q_ref)| full.value(k, q) - full.value(k, q_ref));
    let input_columns = ["u", "tau_phi", "tau_theta", "tau_psi"].map(|c| full.column(c));
    let inputs = |k: u64| input_columns.map(|c| full.value(k, c));
    let (mut itae, mut itse, mut square, mut isci) = ([0.0; 6], [0.0; 6], [0.0; 6], [0.0; 4]);
    for &k in &unrecorded {
        let w = bus::tick_time(k) * bus::DT;
        for (i, e) in errors(k).into_iter().enumerate() {
            itae[i] += w * e.abs();
            itse[i] += w * e * e;
            square[i] += e * e;
        }
        for (i, u) in inputs(k).into_iter().enumerate() {
            isci[i] += u * u * bus::DT;
        }
    }
    let close = |what: &str, got: f64, expected: f64| {
        assert!(
            (got - expected).abs() <= 1e-9 * expected.abs() + 1e-15,
            "{what}: {got} after the restart, {expected} expected from the uninterrupted run"
        );
    };
    let metric = |r: &Value, family: &str, axis: &str| r["metrics"][family][axis].as_f64().unwrap();
    for (i, axis) in axes.into_iter().enumerate() {
        close(
            &format!("itae.{axis}"),
            metric(&r, "itae", axis),
            metric(&whole, "itae", axis) - itae[i],
        );
        close(
            &format!("itse.{axis}"),
            metric(&r, "itse", axis),
            metric(&whole, "itse", axis) - itse[i],
        );
        let rms = metric(&whole, "rms_error", axis);
        let expected = ((rms * rms * 20_000.0 - square[i]) / recorded as f64).sqrt();
        close(
            &format!("rms_error.{axis}"),
            metric(&r, "rms_error", axis),
            expected,
        );
        let max = series
            .rows
            .keys()
            .map(|&k| errors(k)[i].abs())
            .fold(0.0, f64::max);
        assert_eq!(metric(&r, "max_error", axis), max, "max_error.{axis}");
    }
    for (i, input) in ["u", "tau_phi", "tau_theta", "tau_psi"]
        .into_iter()
        .enumerate()
    {
        close(
            &format!("isci.{input}"),
            metric(&r, "isci", input),
            metric(&whole, "isci", input) - isci[i],
        );
    }
    // counters: the uninterrupted run's less the unrecorded ticks' flags
    for (counter, flag) in [
        ("tilt_limited_ticks", "tilt_limited"),
        ("rotor_saturated_ticks", "rotor_saturated"),
        ("idle_ticks", "idle"),
        ("on_ground_ticks", "on_ground"),
    ] {
        let column = full.column(flag);
        let in_gap = unrecorded
            .iter()
            .filter(|&&k| full.value(k, column) != 0.0)
            .count() as u64;
        assert_eq!(
            r["counters"][counter].as_u64().unwrap(),
            whole["counters"][counter].as_u64().unwrap() - in_gap,
            "{counter}: {} after the restart, {} uninterrupted, {in_gap} in the gap",
            r["counters"],
            whole["counters"]
        );
    }
    assert!(
        whole["counters"]["rotor_saturated_ticks"].as_u64().unwrap() > 0,
        "exp1 saturates no rotor: the counters' check compares zeros"
    );
    // histograms: sense-to-actuate pairs tick k-1 with truth_k, so the gap's truths take
    // gap + 1 of them
    let count = |r: &Value| r["latency"]["sense_to_actuate"]["count"].as_u64().unwrap();
    assert_eq!(count(&r), count(&whole) - gap - 1, "sense-to-actuate count");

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
    // the faults' figures continue too: the recovery is found on the ticks the restarted
    // logger saw, none of the gap's
    let recovered = kill_recovery(&r, 10.0);
    assert!(
        recovered >= bus::tick_time(resumed + gap),
        "recovered at {recovered} s, in the gap from tick {resumed} ({gap} ticks)"
    );
    // the baseline, the second before the kill, is the dead logger's up to its snapshot
    let baseline = series
        .rows
        .keys()
        .filter(|&&k| bus::tick_time(k) >= 10.0 - 1.0 && k < resumed)
        .map(|&k| {
            let e = errors(k);
            (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt()
        })
        .reduce(f64::max);
    assert_eq!(
        r["faults"][0]["baseline_error_m"].as_f64(),
        baseline,
        "the baseline before the kill, from ticks 9000..{resumed}"
    );
}
