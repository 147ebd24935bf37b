//! `--record all|every=N|none` and the free-space check (issue 14, docs/design.md,
//! "Recording"): what is written follows the choice, the metrics never do, and a run that
//! would not fit on the disk is refused before it writes anything.

mod common;

use common::*;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn sim(out: &Path, record: &str) -> serde_json::Value {
    let o = quadloop(&[
        "sim",
        "exp1",
        "--duration",
        "4",
        "--record",
        record,
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{record}: {}", text(&o.stderr));
    report(out)
}

fn rows(csv: &Path) -> usize {
    std::fs::read_to_string(csv).unwrap().lines().count() - 1
}

#[test]
fn every_n_keeps_every_nth_row_and_the_same_metrics() {
    let dir = TempDir::new("record-every");
    let all = sim(&dir.join("all"), "all");
    let every = sim(&dir.join("every"), "every=10");
    assert_eq!(rows(&dir.join("all/timeseries.csv")), 4000);
    assert_eq!(rows(&dir.join("every/timeseries.csv")), 400);
    let t: Vec<String> = std::fs::read_to_string(dir.join("every/timeseries.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .take(3)
        .map(|l| l.split(',').next().unwrap().to_string())
        .collect();
    assert_eq!(t, ["0.0", "0.01", "0.02"]);
    assert_eq!(
        (&all["recording"], &every["recording"]),
        (&"all".into(), &"every=10".into())
    );
    assert_eq!(metric_bits(&all), metric_bits(&every));
    assert_eq!(every["tick_accounting"]["recorded"], 4000);
    for f in ["timeseries.mcap", "position.png", "report.html"] {
        assert!(dir.join("every").join(f).exists(), "{f}");
    }
}

#[test]
fn none_writes_the_report_only_and_the_same_metrics() {
    let dir = TempDir::new("record-none");
    let all = sim(&dir.join("all"), "all");
    let none = sim(&dir.join("none"), "none");
    assert_eq!(metric_bits(&all), metric_bits(&none));
    assert_eq!(none["recording"], "none");
    for f in ["timeseries.csv", "timeseries.mcap", "position.png"] {
        assert!(!dir.join("none").join(f).exists(), "{f} written");
    }
    for f in ["report.json", "report.md", "scenario.toml"] {
        assert!(dir.join("none").join(f).exists(), "{f} missing");
    }
}

/// A lockstep run with `--record none`: the report, latency figures, misses and events,
/// the metrics as sim's (invariant I1), no time series.
#[test]
fn a_run_with_record_none_keeps_latency_misses_and_events() {
    let _serial = serial();
    let dir = TempDir::new("record-none-run");
    let run = dir.join("run");
    let o = quadloop(&[
        "run",
        "exp1",
        "--clock",
        "lockstep",
        "--duration",
        "3",
        "--record",
        "none",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let r = report(&run);
    assert_eq!(r["recording"], "none");
    for f in [
        "report.json",
        "events.log",
        "misses.csv",
        "latency/sense_to_actuate.hgrm",
        "latency.png",
    ] {
        assert!(run.join(f).exists(), "{f} missing");
    }
    for f in ["timeseries.csv", "timeseries.mcap", "position.png"] {
        assert!(!run.join(f).exists(), "{f} written");
    }
    assert_eq!(r["tick_accounting"]["recorded"], 3000);
    let sim_dir = dir.join("sim");
    let o = quadloop(&[
        "sim",
        "exp1",
        "--duration",
        "3",
        "--record",
        "none",
        "--out",
        sim_dir.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert_eq!(metric_bits(&report(&sim_dir)), metric_bits(&r));
}

/// /dev/shm is a tmpfs of at most the machine's memory: a day of exp1 (some 150 GB) does not
/// fit there. Refused in one line with exit 2 and nothing made; `--no-space-check` starts.
#[test]
fn a_run_that_would_not_fit_is_refused_unless_told_to_go_on() {
    let base = Path::new("/dev/shm").join(format!("quadloop-space-{}", std::process::id()));
    let out = base.join("run");
    let o = quadloop(&[
        "sim",
        "exp1",
        "--duration",
        "86400",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with(&format!(
            "quadloop: error: {}: --record all: 86400 s",
            out.display()
        )) && err.contains("GB")
            && err.contains("--no-space-check"),
        "{err}"
    );
    assert!(!out.exists(), "a refused run made its directory");

    let mut child = Command::new(BIN)
        .args([
            "sim",
            "exp1",
            "--duration",
            "86400",
            "--no-space-check",
            "--out",
        ])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while !out.join("timeseries.csv").exists() && started.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
    let went_on = out.join("timeseries.csv").exists();
    let _ = std::fs::remove_dir_all(&base);
    assert!(went_on, "--no-space-check did not start the run");
}

#[test]
fn a_bad_record_value_is_one_line_and_exit_2() {
    let o = quadloop(&["sim", "exp1", "--record", "every=0"]);
    assert_eq!(o.status.code(), Some(2));
    let err = text(&o.stderr);
    assert!(
        err.contains("invalid value 'every=0' for '--record <all|every=N|none>'")
            && err.contains("expected all, none or every=N"),
        "{err}"
    );
}
