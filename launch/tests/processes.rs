//! `quadloop run` with real processes: lockstep reproduces `sim` bit for bit (invariant I1),
//! a real-time smoke run completes with nothing lost, and Ctrl-C stops every process and
//! leaves a complete, honest run directory behind.
//!
//! Real-time tests share the machine's two cores with the rest of the suite, so every test
//! here takes a host-wide file lock: one at a time, whether run by `cargo test` threads or by
//! nextest processes.

use std::fs;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{
    fifo_permitted, metric_bits, quadloop, report, serial, skipped, text, wait_for_event, Series,
    TempDir, BIN,
};
use serde_json::Value;
use std::path::Path;

/// Invariant I1: `quadloop run exp1 --clock lockstep` and `quadloop sim exp1` give the same
/// trajectory (the whole time series, byte for byte) and the same metrics, bit for bit.
#[test]
fn lockstep_run_reproduces_sim_bit_for_bit() {
    let _serial = serial();
    let dir = TempDir::new("lockstep-i1");
    let (sim, run) = (dir.join("sim"), dir.join("run"));
    let o = quadloop(&["sim", "exp1", "--out", sim.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let started = Instant::now();
    let o = quadloop(&[
        "run",
        "exp1",
        "--clock",
        "lockstep",
        "--out",
        run.to_str().unwrap(),
    ]);
    let wall = started.elapsed();
    assert!(o.status.success(), "{}{}", text(&o.stdout), text(&o.stderr));
    let (rs, rr) = (report(&sim), report(&run));
    assert_eq!(rr["outcome"], "completed", "{}", rr["outcome_reason"]);
    assert_eq!(rr["clock"], "lockstep");
    assert_eq!(rr["ticks"], 45_000);
    assert_eq!(metric_bits(&rs), metric_bits(&rr));
    let (ts, tr) = (
        fs::read(sim.join("timeseries.csv")).unwrap(),
        fs::read(run.join("timeseries.csv")).unwrap(),
    );
    assert!(ts == tr, "the lockstep time series differs from sim's");
    for topic in ["sensor", "truth", "reference", "command"] {
        assert_eq!(
            rr["lost_samples"][topic], 0,
            "{topic}: {}",
            rr["lost_samples"]
        );
    }
    assert_eq!(rr["deadline_misses"], 0);
    for figure in [
        "sense_to_actuate",
        "controller_compute",
        "tick_jitter",
        "hop_sensor",
        "hop_reference",
        "hop_command",
    ] {
        assert!(
            run.join("latency").join(format!("{figure}.hgrm")).is_file(),
            "{figure}.hgrm"
        );
    }
    eprintln!(
        "lockstep exp1: 45 s simulated in {:.2} s wall ({:.0}x real time)",
        wall.as_secs_f64(),
        45.0 / wall.as_secs_f64()
    );
}

/// Invariant I1 under the rigid body: `yaw-turn` (rigid-body plant, rotors, eq. (8) in
/// the yaw frame) through the first 20 s of its half turn, lockstep against sim, bit for
/// bit in the metrics and the time series.
#[test]
fn lockstep_reproduces_sim_bit_for_bit_under_the_rigid_body() {
    let _serial = serial();
    let dir = TempDir::new("lockstep-rigid-body");
    let (sim, run) = (dir.join("sim"), dir.join("run"));
    let common = ["yaw-turn", "--duration", "20", "--no-plots"];
    let o = quadloop(&[&["sim"], &common[..], &["--out", sim.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", text(&o.stderr));
    let o = quadloop(
        &[
            &["run"],
            &common[..],
            &["--clock", "lockstep", "--out", run.to_str().unwrap()],
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}{}", text(&o.stdout), text(&o.stderr));
    let (rs, rr) = (report(&sim), report(&run));
    assert_eq!(rr["outcome"], "completed", "{}", rr["outcome_reason"]);
    assert_eq!(
        (&rs["model"], &rr["model"]),
        (&"rigid-body".into(), &"rigid-body".into())
    );
    assert_eq!(rr["ticks"], 20_000);
    assert_eq!(metric_bits(&rs), metric_bits(&rr));
    let (ts, tr) = (
        fs::read(sim.join("timeseries.csv")).unwrap(),
        fs::read(run.join("timeseries.csv")).unwrap(),
    );
    assert!(
        ts == tr,
        "the rigid-body lockstep time series differs from sim's"
    );
}

/// Invariant I1 on a real-time run, as far as it held: the rows of `run` before its first
/// miss, overrun or unrecorded tick are `sim`'s, byte for byte (a miss at tick k changes
/// the flags of row k and the state after it). Returns that first tick, `ticks` when none.
fn same_as_sim_until_disturbed(run: &Path, sim: &Series, ticks: u64) -> u64 {
    let series = Series::read(run);
    let (miss, overrun) = (series.column("miss"), series.column("overrun"));
    let first = (0..ticks)
        .find(|k| {
            !series.rows.contains_key(k)
                || series.value(*k, miss) != 0.0
                || series.value(*k, overrun) != 0.0
        })
        .unwrap_or(ticks);
    for k in 0..first {
        assert!(
            series.rows[&k] == sim.rows[&k],
            "tick {k}, before any miss, differs from sim (I1):\n{}\n{}",
            series.rows[&k],
            sim.rows[&k]
        );
    }
    first
}

/// A few seconds of real time: completes, every tick recorded, nothing lost, the report's
/// latency and settings present; lenient bounds only (a shared, noisy machine). I1: up to
/// its first miss or overrun the trajectory is sim's, and a run with none is sim's bit for
/// bit. A loaded machine rarely gives 3000 ticks without a miss under SCHED_OTHER, so a run
/// with misses is followed by one more, under SCHED_FIFO where this machine permits it;
/// when that one misses too, the test says that the whole-run comparison was skipped.
#[test]
fn realtime_smoke_run_completes_with_nothing_lost() {
    let _serial = serial();
    let dir = TempDir::new("realtime-smoke");
    let (sim, run) = (dir.join("sim"), dir.join("run"));
    let o = quadloop(&[
        "sim",
        "exp3",
        "--duration",
        "3",
        "--no-plots",
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let started = Instant::now();
    let o = quadloop(&[
        "run",
        "exp3",
        "--duration",
        "3",
        "--out",
        run.to_str().unwrap(),
    ]);
    let wall = started.elapsed();
    assert!(o.status.success(), "{}{}", text(&o.stdout), text(&o.stderr));
    let r = report(&run);
    assert_eq!(r["outcome"], "completed", "{}", r["outcome_reason"]);
    assert_eq!(
        (r["clock"].as_str(), r["ticks"].as_u64()),
        (Some("realtime"), Some(3000))
    );
    assert!(
        wall >= Duration::from_secs(3) && wall < Duration::from_secs(30),
        "{wall:?}"
    );
    let lost = &r["lost_samples"];
    let total: u64 = ["sensor", "truth", "reference", "command"]
        .iter()
        .map(|t| lost[t].as_u64().unwrap())
        .sum();
    assert_eq!(total, 0, "lost samples: {lost}");
    // A smoke bound only: a shared 2-core machine under SCHED_OTHER has given 517 misses in
    // 3000 ticks; a loop that misses every tick (a broken wait) is what this catches.
    let misses = r["deadline_misses"].as_u64().unwrap();
    assert!(misses < 1500, "{misses} deadline misses in 3000 ticks");
    eprintln!("real-time smoke: {misses} deadline misses in 3000 ticks (SCHED_OTHER)");
    let rows = std::fs::read_to_string(run.join("misses.csv")).unwrap();
    assert_eq!(
        rows.lines().count() as u64,
        misses + 1,
        "misses.csv has a header and a row per miss:\n{rows}"
    );
    let s2a = &r["latency"]["sense_to_actuate"];
    // a tick counts when its sensor sample and its command were both recorded: with the
    // misses the smoke bound allows, well over a third of them
    assert!(s2a["count"].as_u64().unwrap() > 1000, "{s2a}");
    let p50 = s2a["p50_ns"].as_u64().unwrap();
    assert!(p50 < 1_000_000, "{s2a}");
    assert!(
        r["settings"]["wait"] == "hybrid" && r["settings"]["kernel"].is_string(),
        "{}",
        r["settings"]
    );

    let sim_series = Series::read(&sim);
    let rs = report(&sim);
    let clean = |r: &Value| r["deadline_misses"] == 0 && r["overruns"] == 0;
    let mut tries = vec![(
        "default".to_string(),
        same_as_sim_until_disturbed(&run, &sim_series, 3000),
        r["deadline_misses"].clone(),
        r["overruns"].clone(),
    )];
    let mut compared = clean(&r).then_some(r);
    if compared.is_none() {
        let fifo = fifo_permitted();
        let rt = if fifo.is_ok() { "fifo" } else { "other" };
        let again = dir.join("again");
        let o = quadloop(&[
            "run",
            "exp3",
            "--duration",
            "3",
            "--rt",
            rt,
            "--no-plots",
            "--out",
            again.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}{}", text(&o.stdout), text(&o.stderr));
        let r = report(&again);
        tries.push((
            format!(
                "--rt {rt}{}",
                fifo.err().map_or(String::new(), |e| format!(" ({e})"))
            ),
            same_as_sim_until_disturbed(&again, &sim_series, 3000),
            r["deadline_misses"].clone(),
            r["overruns"].clone(),
        ));
        compared = clean(&r).then_some(r);
    }
    let said: Vec<String> = tries
        .iter()
        .map(|(how, first, misses, overruns)| {
            format!("{how}: {misses} misses, {overruns} overruns, sim's up to tick {first}")
        })
        .collect();
    match compared {
        Some(r) => {
            assert_eq!(
                metric_bits(&rs),
                metric_bits(&r),
                "a clean real-time run must equal sim (I1)"
            );
            assert_eq!(tries.last().unwrap().1, 3000);
            eprintln!(
                "real-time smoke: I1 compared on the whole run; {}",
                said.join("; ")
            );
        }
        None => skipped(
            "I1 on a whole real-time run",
            &format!("no run without a miss: {}", said.join("; ")),
        ),
    }
    eprintln!("real-time smoke: sense-to-actuate p50 {p50} ns");
}

/// Ctrl-C (SIGINT to the launcher) stops every process within a second or two; the run
/// directory is complete, says `aborted`, and no process of the run is left.
#[test]
fn sigint_stops_every_process_and_writes_an_aborted_report() {
    let _serial = serial();
    let dir = TempDir::new("sigint");
    let run = dir.join("run");
    let mut child = Command::new(BIN)
        .args(["run", "exp1", "--out", run.to_str().unwrap()])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    // SAFETY: kill with our child's pid.
    unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
    let started = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(
            started.elapsed() < Duration::from_secs(15),
            "the launcher did not stop"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    assert!(!status.success());
    let r = report(&run);
    assert_eq!(r["outcome"], "aborted");
    assert!(
        r["outcome_reason"].as_str().unwrap().contains("SIGINT"),
        "{}",
        r["outcome_reason"]
    );
    // every child pid of events.log is gone
    let events = fs::read_to_string(run.join("events.log")).unwrap();
    let pids: Vec<i32> = events
        .lines()
        .filter_map(|l| l.split(", pid ").nth(1))
        .map(|p| p.trim().parse().unwrap())
        .collect();
    assert_eq!(pids.len(), 4, "{events}");
    for pid in pids {
        // SAFETY: signal 0 only checks whether the process exists.
        let alive = unsafe { libc::kill(pid, 0) } == 0;
        assert!(!alive, "process {pid} is still running");
    }
    assert!(r["ticks"].as_u64().unwrap() > 0);
}

/// A run killed with SIGKILL, launcher and children at once (they die with it through
/// PR_SET_PDEATHSIG), leaves nothing that stops the next run: the next launcher removes the
/// dead nodes' stale resources at start (invariant I3) and completes.
#[test]
fn a_run_killed_with_sigkill_does_not_stop_the_next_one() {
    let _serial = serial();
    let dir = TempDir::new("sigkill");
    let (first, second) = (dir.join("first"), dir.join("second"));
    let mut child = Command::new(BIN)
        .args(["run", "exp1", "--out", first.to_str().unwrap()])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        !first.join("report.json").exists(),
        "a killed run must not look complete"
    );
    std::thread::sleep(Duration::from_millis(200));
    let o = quadloop(&[
        "run",
        "exp3",
        "--clock",
        "lockstep",
        "--duration",
        "2",
        "--out",
        second.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}{}", text(&o.stdout), text(&o.stderr));
    let r = report(&second);
    assert_eq!(r["outcome"], "completed", "{}", r["outcome_reason"]);
    let events = fs::read_to_string(second.join("events.log")).unwrap();
    let removed: u64 = events
        .lines()
        .find_map(|l| l.split("removed ").nth(1))
        .and_then(|rest| rest.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{events}"));
    assert!(
        removed >= 4,
        "the killed run's four nodes were not cleaned up: {events}"
    );
}

/// Killing the plant (the simulated world) ends the run: the other processes stop and the
/// run directory is complete with outcome `plant_lost`.
#[test]
fn killing_the_plant_ends_the_run_as_plant_lost() {
    let _serial = serial();
    let dir = TempDir::new("kill-plant");
    let run = dir.join("run");
    let mut launcher = Command::new(BIN)
        .args(["run", "exp1", "--out", run.to_str().unwrap()])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let log = wait_for_event(&run, "t0 = ");
    let pid_of = |role: &str| -> i32 {
        log.lines()
            .find(|l| l.contains(&format!("{role}: started, pid ")))
            .and_then(|l| l.split(", pid ").nth(1))
            .and_then(|p| p.trim().parse().ok())
            .unwrap_or_else(|| panic!("no {role} pid in {log}"))
    };
    let pids: Vec<i32> = ["plant", "controller", "reference", "logger"]
        .iter()
        .map(|r| pid_of(r))
        .collect();
    std::thread::sleep(Duration::from_millis(1000));
    // SAFETY: kill with the plant's pid, a child of our child.
    unsafe { libc::kill(pids[0], libc::SIGKILL) };
    let started = Instant::now();
    while launcher.try_wait().unwrap().is_none() {
        assert!(
            started.elapsed() < Duration::from_secs(15),
            "the run did not end after the plant died"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let r = report(&run);
    assert_eq!(r["outcome"], "plant_lost", "{}", r["outcome_reason"]);
    let ticks = r["ticks"].as_u64().unwrap();
    assert!(ticks > 100 && ticks < 45_000, "{ticks}");
    assert!(
        run.join("timeseries.csv").is_file()
            && run.join("latency").join("sense_to_actuate.hgrm").is_file()
    );
    for pid in pids {
        // SAFETY: signal 0 only checks whether the process exists.
        assert!(
            unsafe { libc::kill(pid, 0) } != 0,
            "process {pid} is still running"
        );
    }
}

/// Invariant I4: two runs at once on one host do not see each other's samples: each equals
/// its own `sim` bit for bit, and neither logger got a sample it did not expect.
#[test]
fn two_runs_at_once_do_not_see_each_others_samples() {
    let _serial = serial();
    let dir = TempDir::new("two-runs");
    let cases = [("exp3", "3"), ("exp2", "3")];
    let mut children = Vec::new();
    for (name, duration) in cases {
        let out = dir.join(&format!("run-{name}"));
        let child = Command::new(BIN)
            .args([
                "run",
                name,
                "--clock",
                "lockstep",
                "--duration",
                duration,
                "--out",
                out.to_str().unwrap(),
            ])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        children.push((name, duration, out, child));
    }
    for (name, duration, out, child) in children {
        let o = child.wait_with_output().unwrap();
        assert!(o.status.success(), "{name}: {}", text(&o.stderr));
        let sim = dir.join(&format!("sim-{name}"));
        let so = quadloop(&[
            "sim",
            name,
            "--duration",
            duration,
            "--out",
            sim.to_str().unwrap(),
        ]);
        assert!(so.status.success());
        let r = report(&out);
        assert_eq!(r["outcome"], "completed", "{name}: {}", r["outcome_reason"]);
        assert_eq!(
            r["processes"]["late_or_duplicate_samples"], 0,
            "{name} saw foreign samples"
        );
        assert_eq!(
            metric_bits(&report(&sim)),
            metric_bits(&r),
            "{name} differs from its sim"
        );
    }
}

/// The hybrid margin is `--margin-us` if given, else the default of the policy the processes
/// obtained (130 µs under SCHED_FIFO, 100 µs under SCHED_OTHER), and the report says which.
#[test]
fn the_hybrid_margin_defaults_to_the_policy_obtained() {
    let _serial = serial();
    let dir = TempDir::new("margin-default");
    let fifo = fifo_permitted();
    if let Err(why) = &fifo {
        skipped("the hybrid margin under SCHED_FIFO", why);
    }
    for (name, extra, fifo_us, other_us) in [
        ("other", &["--rt", "other"][..], 100, 100),
        ("fifo", &["--rt", "fifo"][..], 130, 100),
        ("given", &["--rt", "fifo", "--margin-us", "70"][..], 70, 70),
    ] {
        let out = dir.join(name);
        let mut args = vec![
            "run",
            "exp3",
            "--clock",
            "lockstep",
            "--duration",
            "0.5",
            "--no-plots",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = quadloop(&args);
        assert!(o.status.success(), "{name}: {}", text(&o.stderr));
        let settings = &report(&out)["settings"];
        // where this machine grants SCHED_FIFO the processes must have obtained it
        let fifo_obtained = extra.contains(&"fifo") && fifo.is_ok();
        assert_eq!(
            settings["rt"],
            if fifo_obtained { "fifo" } else { "other" },
            "{name}: {settings}"
        );
        let expected_us = if fifo_obtained { fifo_us } else { other_us };
        assert_eq!(
            settings["hybrid_margin_ns"],
            expected_us * 1000,
            "{name}: {settings}"
        );
        let md = fs::read_to_string(out.join("report.md")).unwrap();
        assert!(
            md.contains(&format!("hybrid margin {expected_us} µs")),
            "{name}"
        );
    }
}
