//! The bench judges its own host (issue 28, docs/design.md, "The host on trial"): with the
//! machine loaded by a SCHED_FIFO hog the test starts itself, a real-time run is found
//! unfit and never blamed on the controller, `quadloop host check` says the host is unfit,
//! and a suite's verdicts against the device become inconclusive, retried, exit code 3.

mod common;

use common::junit::validate_junit;
use common::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// [ms] The hog takes each core for `BURST_MS` of every `PERIOD_MS`.
const BURST_MS: u64 = 20;
const PERIOD_MS: u64 = 50;

/// A SCHED_FIFO 99 thread on each of the cores this process may use, above the run's
/// priority (80), busy `BURST_MS` of every `PERIOD_MS`; stopped when dropped.
struct Hog {
    stop: Arc<AtomicBool>,
    threads: Vec<std::thread::JoinHandle<()>>,
}

impl Hog {
    /// The hog on every core, or why it cannot run here (no SCHED_FIFO).
    fn start() -> Result<Self, String> {
        fifo_permitted()?;
        let stop = Arc::new(AtomicBool::new(false));
        let cores = core_affinity::get_core_ids().unwrap_or_default();
        eprintln!(
            "hog: SCHED_FIFO 99 on cores {:?}, {BURST_MS} ms of every {PERIOD_MS} ms",
            cores.iter().map(|c| c.id).collect::<Vec<_>>()
        );
        let threads = cores
            .into_iter()
            .map(|core| {
                let stop = stop.clone();
                std::thread::spawn(move || hog(core, &stop))
            })
            .collect();
        Ok(Self { stop, threads })
    }
}

impl Drop for Hog {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

fn hog(core: core_affinity::CoreId, stop: &AtomicBool) {
    core_affinity::set_for_current(core);
    let param = libc::sched_param { sched_priority: 99 };
    // SAFETY: pid 0 is this thread; param is a valid sched_param.
    unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) };
    while !stop.load(Ordering::Relaxed) {
        let burst = Instant::now();
        while burst.elapsed() < Duration::from_millis(BURST_MS) {
            std::hint::spin_loop();
        }
        std::thread::sleep(Duration::from_millis(PERIOD_MS - BURST_MS));
    }
}

#[test]
fn a_run_on_a_stalled_host_is_the_hosts_and_never_the_controllers() {
    let _serial = serial();
    let hog = match Hog::start() {
        Ok(h) => h,
        Err(why) => return skipped("a real-time run under a SCHED_FIFO hog", &why),
    };
    let dir = TempDir::new("host-hog-run");
    let out = dir.join("run");
    let o = quadloop(&[
        "run",
        "exp1",
        "--duration",
        "3",
        "--rt",
        "fifo",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    drop(hog);
    let said = format!("{}{}", text(&o.stdout), text(&o.stderr));
    let r = report(&out);
    let host = &r["host"];
    assert_eq!(host["fit"], false, "{host}\n{said}");
    assert!(host["reason"].as_str().unwrap().contains("above"), "{host}");
    let preflight = &host["preflight"];
    assert_eq!(
        preflight["fit"], false,
        "the preflight saw the hog: {preflight}"
    );
    assert!(said.contains("warning: this host looks unfit"), "{said}");
    match r["outcome"].as_str().unwrap() {
        "completed" => {
            assert_eq!(o.status.code(), Some(0), "{said}");
            assert!(said.contains("warning: the host could not keep"), "{said}");
        }
        "host_unfit" => assert_eq!(o.status.code(), Some(3), "{said}"),
        other => panic!("outcome {other} on a host the hog stalled: {said}"),
    }
    eprintln!(
        "under the hog: outcome {}, vehicle {}, {}",
        r["outcome"], r["vehicle_outcome"], host["reason"]
    );
}

#[test]
fn host_check_says_a_stalled_host_is_unfit_and_a_bad_flag_is_bad_input() {
    let _serial = serial();
    let o = quadloop(&["host", "check", "--rt", "sometimes"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    let hog = match Hog::start() {
        Ok(h) => h,
        Err(why) => return skipped("quadloop host check under a SCHED_FIFO hog", &why),
    };
    let o = quadloop(&["host", "check", "--json"]);
    drop(hog);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stdout));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(summary["fit"], false, "{summary}");
    // 20 ms bursts: wake-ups far later than half a tick
    assert!(
        summary["wakeup_max_us"].as_f64().unwrap() > 10_000.0,
        "{summary}"
    );
    let o = quadloop(&["host", "check"]);
    let words = text(&o.stdout);
    assert!(
        words.contains("effective clock") && words.contains("steal"),
        "{words}"
    );
}

/// A suite whose real-time cases would fail the device: one expectation no run can meet,
/// and a negative case.
const SUITE: &str = r#"
[suite]
name = "hog"

[[case]]
name = "impossible"
scenario = "exp1"
clock = "realtime"
duration = 2.0
[[case.expect]]
metric = "latency.sense_to_actuate.p99_ns"
max = 1

[[case]]
name = "negative"
scenario = "exp1"
clock = "realtime"
duration = 2.0
expect_verdict = "fail"
[[case.expect]]
metric = "latency.sense_to_actuate.p99_ns"
max = 1
"#;

#[test]
fn verdicts_against_the_device_on_a_stalled_host_are_inconclusive_and_retried() {
    let _serial = serial();
    let dir = TempDir::new("host-hog-suite");
    let suite = dir.join("hog.toml");
    std::fs::write(&suite, SUITE).unwrap();
    let out = dir.join("campaign");
    let hog = match Hog::start() {
        Ok(h) => h,
        Err(why) => return skipped("a suite under a SCHED_FIFO hog", &why),
    };
    let o = quadloop(&[
        "test",
        suite.to_str().unwrap(),
        "--retries",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    drop(hog);
    let said = format!("{}{}", text(&o.stdout), text(&o.stderr));
    assert_eq!(o.status.code(), Some(3), "{said}");
    assert!(said.contains("2 inconclusive"), "{said}");
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    for case in results["cases"].as_array().unwrap() {
        assert_eq!(case["status"], "inconclusive", "{case}");
        assert!(
            case["message"].as_str().unwrap().starts_with("host_unfit"),
            "{case}"
        );
        let tries = case["tries"].as_array().unwrap();
        assert_eq!(tries.len(), 1, "one retry: {case}");
        let earlier = tries[0]["run_dir"].as_str().unwrap();
        assert!(out.join(earlier).join("report.json").exists(), "{earlier}");
    }
    let junit = std::fs::read_to_string(out.join("junit.xml")).unwrap();
    assert_eq!(
        junit.matches("<error type=\"host_unfit\"").count(),
        2,
        "{junit}"
    );
    assert_eq!(
        junit.matches("<rerunError type=\"host_unfit\"").count(),
        2,
        "{junit}"
    );
    validate_junit(&junit).unwrap();
    let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(summary.contains("INCONCLUSIVE"), "{summary}");
}
