//! The loop over Unix domain sockets (`--transport uds`, issue 6): lockstep reproduces
//! `sim` bit for bit (invariant I1) as on iceoryx2, a real-time run completes and reports
//! its lost samples, what uds does not carry is refused in one line, and `quadloop bench
//! transport` writes a run directory per transport and the table side by side.
//!
//! The tests that start processes take the host-wide lock of `common::serial`.

use std::fs;
use std::process::{Command, Stdio};
use std::time::Duration;

mod common;
use common::{
    exp1_with, metric_bits, quadloop, report, serial, text, wait_for_event, TempDir, BIN,
};

/// Invariant I1 on uds: `quadloop run exp1 --clock lockstep --transport uds` gives sim's
/// time series byte for byte and its metrics bit for bit, with nothing lost.
#[test]
fn lockstep_over_uds_reproduces_sim_bit_for_bit() {
    let _serial = serial();
    let dir = TempDir::new("uds-lockstep-i1");
    let (sim, run) = (dir.join("sim"), dir.join("run"));
    let o = quadloop(&[
        "sim",
        "exp1",
        "--duration",
        "5",
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let o = quadloop(&[
        "run",
        "exp1",
        "--clock",
        "lockstep",
        "--transport",
        "uds",
        "--duration",
        "5",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}{}", text(&o.stdout), text(&o.stderr));
    let (rs, rr) = (report(&sim), report(&run));
    assert_eq!(rr["outcome"], "completed", "{}", rr["outcome_reason"]);
    assert_eq!(
        (rr["clock"].as_str(), rr["settings"]["transport"].as_str()),
        (Some("lockstep"), Some("uds"))
    );
    assert_eq!(rr["ticks"], 5000);
    assert_eq!(metric_bits(&rs), metric_bits(&rr));
    let (ts, tr) = (
        fs::read(sim.join("timeseries.csv")).unwrap(),
        fs::read(run.join("timeseries.csv")).unwrap(),
    );
    assert!(ts == tr, "the uds lockstep time series differs from sim's");
    for topic in ["sensor", "truth", "reference", "command"] {
        assert_eq!(rr["lost_samples"][topic], 0, "{}", rr["lost_samples"]);
    }
    assert_eq!(rr["deadline_misses"], 0);
    // nothing dropped at any uds publisher of the loop's topics either. The checkpoint
    // topic is newest-only (MAX_BUFFER 4: iceoryx2 overwrites the oldest without a count) and
    // nothing reads it on uds, where restarts are refused; in lockstep the launcher's 2 ms
    // poll falls behind its 4 KiB samples on a loaded machine (seen once: 114 of 5000)
    let counters = &rr["processes"]["role_counters"];
    let drops: Vec<String> = ["plant", "controller", "reference", "logger"]
        .iter()
        .flat_map(|role| {
            counters[role]
                .as_object()
                .unwrap()
                .iter()
                .filter(|(k, v)| {
                    k.starts_with("uds_dropped.")
                        && !k.starts_with("uds_dropped.checkpoint.")
                        && v.as_u64() != Some(0)
                })
                .map(move |(k, v)| format!("{role}: {k} = {v}"))
        })
        .collect();
    assert!(drops.is_empty(), "{drops:?}");
}

/// Two seconds of real time on uds: completes, reports its lost samples (zero expected on a
/// quiet machine, not asserted: the suite shares two cores), its latency and its transport.
#[test]
fn a_realtime_run_over_uds_completes_and_reports_lost_samples() {
    let _serial = serial();
    let dir = TempDir::new("uds-realtime");
    let run = dir.join("run");
    let o = quadloop(&[
        "run",
        "exp1",
        "--duration",
        "2",
        "--transport",
        "uds",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}{}", text(&o.stdout), text(&o.stderr));
    let r = report(&run);
    assert_eq!(r["outcome"], "completed", "{}", r["outcome_reason"]);
    assert_eq!(
        (r["clock"].as_str(), r["ticks"].as_u64()),
        (Some("realtime"), Some(2000))
    );
    assert_eq!(r["settings"]["transport"], "uds");
    let lost = &r["lost_samples"];
    for topic in ["sensor", "truth", "reference", "command"] {
        assert!(lost[topic].is_u64(), "{lost}");
    }
    assert!(
        r["latency"]["sense_to_actuate"]["count"].as_u64().unwrap() > 0,
        "{}",
        r["latency"]
    );
    assert!(fs::read_to_string(run.join("report.md"))
        .unwrap()
        .contains("| transport | uds |"));
}

/// Invariant I2 on uds: a logger stopped for 2.5 s of real time falls behind by more than its
/// connections hold, the publishers drop what does not fit and count it, and every truth
/// sample dropped for the logger is a lost truth sample in the report, by sequence gap.
#[test]
fn samples_dropped_for_a_stalled_logger_are_counted_lost() {
    let _serial = serial();
    let dir = TempDir::new("uds-logger-stall");
    let run = dir.join("run");
    let launcher = Command::new(BIN)
        .args([
            "run",
            "exp1",
            "--duration",
            "3.5",
            "--transport",
            "uds",
            "--out",
        ])
        .arg(&run)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let log = wait_for_event(&run, "t0 = ");
    let logger: i32 = log
        .lines()
        .find_map(|l| l.split("logger: started, pid ").nth(1))
        .and_then(|p| p.trim().parse().ok())
        .unwrap_or_else(|| panic!("no logger pid in {log}"));
    std::thread::sleep(Duration::from_millis(300));
    // SAFETY: signals to the logger, a child of our child.
    unsafe { libc::kill(logger, libc::SIGSTOP) };
    std::thread::sleep(Duration::from_millis(2500));
    // SAFETY: as above.
    unsafe { libc::kill(logger, libc::SIGCONT) };
    let o = launcher.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));
    let r = report(&run);
    assert_eq!(r["outcome"], "completed", "{}", r["outcome_reason"]);
    let dropped = &r["processes"]["role_counters"]["plant"]["uds_dropped.truth.logger"];
    let dropped = dropped.as_u64().unwrap();
    assert!(dropped > 0, "nothing dropped for the stopped logger");
    assert_eq!(
        r["lost_samples"]["truth"].as_u64(),
        Some(dropped),
        "{}",
        r["lost_samples"]
    );
    let commands = &r["processes"]["role_counters"]["controller"]["uds_dropped.command.logger"];
    assert!(commands.as_u64().unwrap() > 0 && r["lost_samples"]["command"].as_u64().unwrap() > 0);
}

/// iceoryx2 runs say so in `settings.transport` too.
#[test]
fn an_iceoryx2_run_reports_its_transport() {
    let _serial = serial();
    let dir = TempDir::new("iox-transport-key");
    let run = dir.join("run");
    let o = quadloop(&[
        "run",
        "exp3",
        "--clock",
        "lockstep",
        "--duration",
        "0.5",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let r = report(&run);
    assert_eq!(r["settings"]["transport"], "iceoryx2");
    let counters = r["processes"]["role_counters"].to_string();
    assert!(!counters.contains("uds_dropped"), "{counters}");
}

/// One line on stderr, exit code 2, nothing run.
#[track_caller]
fn refused(args: &[&str], out: &std::path::Path) -> String {
    let o = quadloop(args);
    let stderr = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(!out.join("report.json").exists() && !out.exists());
    stderr.trim_end().to_string()
}

/// A fault plan, or `--restart`, on uds: refused before anything starts, naming the flag.
#[test]
fn faults_and_restarts_over_uds_are_refused_in_one_line() {
    let dir = TempDir::new("uds-refused");
    let plan = exp1_with(
        &dir,
        "[[faults]]\nkind = \"drop\"\ntopic = \"sensor\"\nat = 1.0\nevery = 2\n",
    );
    let out = dir.join("out");
    let line = refused(
        &[
            "run",
            plan.to_str().unwrap(),
            "--transport",
            "uds",
            "--out",
            out.to_str().unwrap(),
        ],
        &out,
    );
    assert!(
        line.starts_with("quadloop: error: command line: --transport uds: scenario ")
            && line.contains("has [[faults]] (1), which need --transport iceoryx2"),
        "{line}"
    );
    let line = refused(
        &[
            "run",
            "exp1",
            "--transport",
            "uds",
            "--restart",
            "--out",
            out.to_str().unwrap(),
        ],
        &out,
    );
    assert!(
        line.starts_with(
            "quadloop: error: command line: --transport uds: --restart needs --transport iceoryx2"
        ),
        "{line}"
    );
    let line = refused(
        &[
            "bench",
            "transport",
            plan.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &out,
    );
    assert!(
        line.contains(": scenario: has [[faults]] (1): the bench runs it over uds too"),
        "{line}"
    );
    let line = refused(&["run", "exp1", "--transport", "tcp"], &out);
    assert!(
        line.contains("tcp") && line.contains("iceoryx2, uds"),
        "{line}"
    );
}

/// `quadloop bench transport --duration 1 --wait hybrid`: a complete run directory per
/// transport and `transport.md` with a row for each, side by side.
#[test]
fn bench_transport_writes_a_run_per_transport_and_the_table() {
    let _serial = serial();
    let dir = TempDir::new("bench-transport");
    let out = dir.join("bench");
    let o = quadloop(&[
        "bench",
        "transport",
        "--duration",
        "1",
        "--wait",
        "hybrid",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}{}", text(&o.stdout), text(&o.stderr));
    for transport in ["iceoryx2", "uds"] {
        let r = report(&out.join(format!("hybrid-{transport}")));
        assert_eq!(r["outcome"], "completed", "{}", r["outcome_reason"]);
        assert_eq!(r["settings"]["transport"], transport);
        assert_eq!(
            (r["ticks"].as_u64(), r["clock"].as_str()),
            (Some(1000), Some("realtime"))
        );
    }
    let table = fs::read_to_string(out.join("transport.md")).unwrap();
    let rows: Vec<&str> = table
        .lines()
        .filter(|l| l.starts_with("| hybrid |"))
        .collect();
    assert_eq!(rows.len(), 2, "{table}");
    assert!(
        rows[0].starts_with("| hybrid | iceoryx2 | ") && rows[1].starts_with("| hybrid | uds | "),
        "{table}"
    );
    assert!(
        table.contains("Scenario exp1, 1 s each, realtime clock"),
        "{table}"
    );
    // the table is printed too
    assert!(text(&o.stdout).contains(rows[1]));
    // and drawn: both runs overlaid in one percentile plot, on a page that compares them
    let png = fs::read(out.join("latency.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"));
    let svg = fs::read_to_string(out.join("latency.svg")).unwrap();
    assert!(svg.contains("\nhybrid-iceoryx2\n") && svg.contains("\nhybrid-uds\n"));
    let html = fs::read_to_string(out.join("report.html")).unwrap();
    assert!(
        html.contains("<td>uds</td>") && html.contains("<td>iceoryx2</td>"),
        "{html}"
    );
}
