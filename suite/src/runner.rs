//! Flying a suite's cases (docs/test-suites.md, "The runner").
//!
//! - `sim` cases fly in this process, on worker threads, without writing anything but their
//!   report (a failed one is flown again into its run directory, with its time series and
//!   figures: the sim is deterministic, so the second flight is the first);
//! - `lockstep` cases are `quadloop run --clock lockstep` child processes, each in its own
//!   namespace (every run makes its own), sharing the workers with the `sim` cases;
//! - `realtime` cases run afterwards, one at a time, with nothing else of the suite running.
//!
//! SIGINT or SIGTERM stops the campaign: running children get SIGINT (their launcher stops
//! its processes and removes its shared memory), cases not started are `skipped`, and the
//! results so far are written.

use super::expand::Case;
use super::expect::{lookup, Expectation};
use super::file::{ClockName, Verdict};
use super::results::{CaseResult, EarlierTry, Judged, Status};
use super::window::{self, WindowObserver, Windows};
use logger::recording::Recording;
use role::stop_requested;
use serde_json::Value;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// `--keep`: which cases keep their time series and figures (every case keeps its report).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Keep {
    All,
    Failed,
    None,
}

/// How the campaign runs.
pub struct RunnerOptions {
    /// The campaign directory: `cases/<id>/` under it.
    pub out: PathBuf,
    /// Cases at once (`sim` and `lockstep`).
    pub jobs: usize,
    pub keep: Keep,
    /// How many times an inconclusive case is flown again (`--retries`).
    pub retries: usize,
}

/// `--retries`' default: an inconclusive case is flown up to twice more. A host stall
/// passes in seconds to minutes (docs/results.md, "The host on trial"), and each retry of a
/// real-time case costs its duration again.
pub const DEFAULT_RETRIES: usize = 2;

/// [s] A launcher that has not stopped this long after its SIGINT is killed (its processes
/// die with it).
const LAUNCHER_STOP_S: f64 = 20.0;

/// Runs `cases`; `finished` sees each result as it comes (progress). Returns them in the
/// order given, every case present: a case not run is `skipped`.
pub fn run(
    cases: &[Case],
    opts: &RunnerOptions,
    finished: &(dyn Fn(&CaseResult) + Sync),
) -> Vec<CaseResult> {
    let slots: Vec<Mutex<Option<CaseResult>>> = cases.iter().map(|_| Mutex::new(None)).collect();
    let shared: Vec<usize> = (0..cases.len())
        .filter(|&i| cases[i].clock != ClockName::Realtime)
        .collect();
    let next = AtomicUsize::new(0);
    let workers = opts.jobs.clamp(1, shared.len().max(1));
    std::thread::scope(|scope| {
        for worker in 0..workers {
            let (next, shared, slots) = (&next, &shared, &slots);
            scope.spawn(move || loop {
                let n = next.fetch_add(1, Ordering::Relaxed);
                let Some(&i) = shared.get(n) else { break };
                let result = run_or_skip(&cases[i], opts, worker_cores(worker));
                finished(&result);
                *slots[i].lock().expect("no worker panics holding it") = Some(result);
            });
        }
    });
    // real time: one at a time, alone
    for (i, case) in cases.iter().enumerate() {
        if case.clock == ClockName::Realtime {
            let result = run_or_skip(case, opts, None);
            finished(&result);
            *slots[i].lock().expect("single-threaded here") = Some(result);
        }
    }
    slots
        .into_iter()
        .zip(cases)
        .map(|(slot, case)| {
            slot.into_inner()
                .ok()
                .flatten()
                .unwrap_or_else(|| skipped(case))
        })
        .collect()
}

/// The cores of worker w's lockstep runs: a pair of its own among the cores this process
/// may use, while there are enough (w = 0 gets the first two: 0, 1 on a whole machine), so
/// that parallel runs do not share their pinned cores; None on one core (the default).
fn worker_cores(worker: usize) -> Option<[usize; 2]> {
    // the cores this process may use (a Slurm or Kubernetes allocation is a subset)
    let allowed: Vec<usize> = core_affinity::get_core_ids()
        .unwrap_or_default()
        .into_iter()
        .map(|c| c.id)
        .collect();
    let n = allowed.len();
    (n >= 2).then(|| [allowed[(2 * worker) % n], allowed[(2 * worker + 1) % n]])
}

/// Flies `case`, and again while it is inconclusive, up to `opts.retries` more times; each
/// earlier try's run directory is kept beside the last one's as `<id>.try<n>`.
fn run_or_skip(case: &Case, opts: &RunnerOptions, cores: Option<[usize; 2]>) -> CaseResult {
    let mut tries = Vec::new();
    loop {
        if stop_requested() && tries.is_empty() {
            return skipped(case);
        }
        let mut result = fly_once(case, opts, cores);
        let again = result.status == Status::Inconclusive
            && tries.len() < opts.retries
            && !stop_requested();
        if !again {
            result.tries = tries;
            return result;
        }
        let n = tries.len() + 1;
        let dir = opts.out.join("cases").join(&case.dir_name);
        let kept = format!("{}.try{n}", case.dir_name);
        let run_dir = std::fs::rename(&dir, opts.out.join("cases").join(&kept))
            .ok()
            .map(|()| format!("cases/{kept}"));
        tries.push(EarlierTry {
            status: result.status,
            message: result.message,
            outcome: result.outcome,
            wall_time_s: result.wall_time_s,
            run_dir,
        });
    }
}

/// One flight of `case`, judged, its artefacts kept or removed.
fn fly_once(case: &Case, opts: &RunnerOptions, cores: Option<[usize; 2]>) -> CaseResult {
    let started = Instant::now();
    let dir = opts.out.join("cases").join(&case.dir_name);
    let flown = match case.clock {
        ClockName::Sim => fly_in_process(case, &dir),
        _ => fly_as_processes(case, &dir, opts.keep, cores),
    };
    let mut result = judge(case, flown);
    if result.outcome.is_none() {
        // an error (a timeout, Ctrl-C) may still have left the run's own report
        result.outcome = figures::run_files::read_report(&dir)
            .ok()
            .map(|r| r.outcome.name().to_string());
    }
    let keep = match opts.keep {
        Keep::All => true,
        Keep::Failed => result.status != Status::Passed,
        Keep::None => false,
    };
    match artefacts(case, &dir, keep) {
        Ok(drawn) => result.artefacts_kept = drawn && dir.join("timeseries.csv").exists(),
        Err(e) => {
            result.status = Status::Error;
            result.message = format!("harness: {e}");
        }
    }
    result.wall_time_s = started.elapsed().as_secs_f64();
    result
}

/// What a flight left for the judge.
struct Flown {
    /// `report.json` as a value.
    report: Result<Value, String>,
    windows: Windows,
}

fn windows_of(case: &Case) -> Windows {
    let list: Vec<[f64; 2]> = case.expectations.iter().filter_map(|e| e.window).collect();
    Windows::new(&list, case.scenario.objective)
}

/// In this process, with nothing written but `report.json`, `report.md` and `scenario.toml`.
fn fly_in_process(case: &Case, dir: &Path) -> Flown {
    let mut windows = windows_of(case);
    let started = Instant::now();
    let limit = case.timeout_s;
    let mut timed_out = false;
    let report = sim::evaluate_with(
        &case.scenario,
        &mut WindowObserver {
            windows: &mut windows,
            go_on: || {
                timed_out = limit.is_some_and(|l| started.elapsed().as_secs_f64() > l);
                !timed_out && !stop_requested()
            },
        },
    );
    let written = write_report_only(case, dir, &report);
    let report = if timed_out {
        Err(format!(
            "timed out after {} s of wall time",
            scenario::number::Short(limit.unwrap_or(0.0))
        ))
    } else if stop_requested() {
        Err("interrupted (SIGINT/SIGTERM)".to_string())
    } else {
        written.and_then(|()| serde_json::to_value(&report).map_err(|e| e.to_string()))
    };
    Flown { report, windows }
}

fn write_report_only(
    case: &Case,
    dir: &Path,
    report: &logger::report::Report,
) -> Result<(), String> {
    let run_dir = sim::run_dir::RunDir::create(dir)?;
    let io = |e: std::io::Error| format!("{}: {e}", dir.display());
    run_dir.write_scenario(&case.scenario).map_err(io)?;
    run_dir.complete_report_only(report).map_err(io)
}

/// A `quadloop run` child, stopped after the case's timeout.
fn fly_as_processes(case: &Case, dir: &Path, keep: Keep, cores: Option<[usize; 2]>) -> Flown {
    let mut windows = windows_of(case);
    let report = run_child(case, dir, keep, !windows.is_empty(), cores).and_then(|report| {
        if !windows.is_empty() {
            window::from_timeseries(&mut windows, &dir.join("timeseries.csv"))?;
        }
        Ok(report)
    });
    Flown { report, windows }
}

fn run_child(
    case: &Case,
    dir: &Path,
    keep: Keep,
    windows: bool,
    cores: Option<[usize; 2]>,
) -> Result<Value, String> {
    let inputs = dir.with_file_name(format!(".{}.input", case.dir_name));
    std::fs::create_dir_all(&inputs).map_err(|e| format!("harness: {}: {e}", inputs.display()))?;
    let scenario_file = inputs.join("scenario.toml");
    let log_file = inputs.join("quadloop.log");
    std::fs::write(&scenario_file, case.scenario.to_toml())
        .map_err(|e| format!("harness: {}: {e}", scenario_file.display()))?;
    let record = if windows || keep != Keep::None {
        Recording::All
    } else {
        Recording::None
    };
    let outcome = spawn_and_wait(case, dir, &scenario_file, &log_file, record, cores);
    // the child's output goes with its run
    let _ = std::fs::create_dir_all(dir);
    let _ = std::fs::rename(&log_file, dir.join("quadloop.log"));
    let _ = std::fs::remove_dir_all(&inputs);
    let ended = outcome?;
    let text = std::fs::read_to_string(dir.join("report.json"));
    match (ended, text) {
        (Ended::TimedOut(s), _) => Err(format!(
            "timed out after {} s of wall time",
            scenario::number::Short(s)
        )),
        (Ended::Interrupted, _) => Err("interrupted (SIGINT/SIGTERM)".into()),
        (Ended::Exited(Some(2)), _) => Err(format!(
            "quadloop run refused the case: {}",
            last_line(&dir.join("quadloop.log"))
        )),
        (Ended::Exited(code), Err(_)) => Err(format!(
            "the run wrote no report.json (exit {}): {}",
            code.map_or("by a signal".into(), |c| c.to_string()),
            last_line(&dir.join("quadloop.log"))
        )),
        (Ended::Exited(_), Ok(text)) => {
            serde_json::from_str(&text).map_err(|e| format!("report.json: {e}"))
        }
    }
}

enum Ended {
    Exited(Option<i32>),
    TimedOut(f64),
    Interrupted,
}

fn spawn_and_wait(
    case: &Case,
    dir: &Path,
    scenario: &Path,
    log: &Path,
    record: Recording,
    cores: Option<[usize; 2]>,
) -> Result<Ended, String> {
    let exe =
        std::env::current_exe().map_err(|e| format!("harness: no quadloop executable: {e}"))?;
    let output =
        std::fs::File::create(log).map_err(|e| format!("harness: {}: {e}", log.display()))?;
    let errors = output.try_clone().map_err(|e| format!("harness: {e}"))?;
    let mut command = Command::new(exe);
    let f = &case.flags;
    match &f.replay {
        // the recording decides the scenario, the clock and what is recorded
        Some(recording) => command
            .arg("run")
            .arg("--replay-timing")
            .arg(recording)
            .arg("--report-only"),
        None => command
            .arg("run")
            .arg(scenario)
            .args(["--clock", case.clock.name(), "--report-only", "--record"])
            .arg(record.to_string()),
    };
    command.arg("--out").arg(dir);
    if let Some(w) = f.wait {
        command.args(["--wait", role::wait_name(w)]);
    }
    if let Some(rt) = f.rt {
        command.arg("--rt").arg(value_name(rt));
    }
    if let Some(t) = f.transport {
        command.arg("--transport").arg(value_name(t));
    }
    if let Some(l) = &f.launch {
        command.arg("--launch").arg(l);
    }
    if let Some([a, b]) = cores {
        command.arg("--cores").arg(format!("{a},{b}"));
    }
    let mut child = command
        .stdin(Stdio::null())
        .stdout(output)
        .stderr(errors)
        .spawn()
        .map_err(|e| format!("harness: cannot start `quadloop run`: {e}"))?;
    let started = Instant::now();
    let mut stopping: Option<(f64, Ended)> = None;
    loop {
        if let Some(status) = child.try_wait().map_err(|e| format!("harness: {e}"))? {
            return Ok(match stopping {
                Some((_, why)) => why,
                None => Ended::Exited(status.code()),
            });
        }
        let elapsed = started.elapsed().as_secs_f64();
        match &stopping {
            None => {
                let why = if case.timeout_s.is_some_and(|t| elapsed > t) {
                    Some(Ended::TimedOut(case.timeout_s.unwrap_or(0.0)))
                } else if stop_requested() {
                    Some(Ended::Interrupted)
                } else {
                    None
                };
                if let Some(why) = why {
                    // the launcher stops every process and writes an aborted report
                    // SAFETY: a plain kill(2) of our own child.
                    unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
                    stopping = Some((elapsed, why));
                }
            }
            Some((since, _)) if elapsed > since + LAUNCHER_STOP_S => {
                // its processes die with it (PR_SET_PDEATHSIG)
                let _ = child.kill();
            }
            Some(_) => {}
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// A clap value's name (`fifo`, `uds`).
fn value_name(v: impl clap::ValueEnum) -> String {
    v.to_possible_value()
        .map(|p| p.get_name().to_string())
        .unwrap_or_default()
}

fn last_line(log: &Path) -> String {
    let mut text = String::new();
    if let Ok(mut f) = std::fs::File::open(log) {
        let _ = f.read_to_string(&mut text);
    }
    text.lines()
        .rev()
        .find(|l| !l.trim().is_empty())
        .unwrap_or("(no output)")
        .trim()
        .to_string()
}

/// The expectations against what the flight gave, the verdict and the status.
fn judge(case: &Case, flown: Flown) -> CaseResult {
    let mut result = blank(case);
    let report = match flown.report {
        Ok(r) => r,
        Err(e) => {
            result.status = Status::Error;
            result.message = e;
            return result;
        }
    };
    result.outcome = report["outcome"].as_str().map(str::to_string);
    let asks_outcome = case
        .expectations
        .iter()
        .any(|e| e.metric == "outcome" && e.bound != Expectation::completed().bound);
    if result.outcome.as_deref() == Some("aborted") && !asks_outcome {
        // stopped from outside the flight: a process that did not start, a stop, a write
        // that failed; nothing to judge the device on
        result.status = Status::Error;
        result.message = format!(
            "the run was aborted: {}",
            report["outcome_reason"].as_str().unwrap_or("")
        );
        return result;
    }
    for e in &case.expectations {
        // a window's figures come from its own ticks only; one the flight never reached
        // has none, which meets no bound
        let windowed = e.window.map(|w| {
            flown
                .windows
                .summary(w)
                .and_then(|m| serde_json::to_value(m).ok())
                .map_or(Value::Null, |m| serde_json::json!({ "metrics": m }))
        });
        let source = windowed.as_ref().unwrap_or(&report);
        result
            .expectations
            .push(Judged::new(e, lookup(source, &e.path, false)));
    }
    let failed = result.expectations.iter().any(|j| j.required && !j.held);
    let verdict = if failed { Verdict::Fail } else { Verdict::Pass };
    result.verdict = Some(verdict);
    result.status = if verdict == case.expect_verdict {
        Status::Passed
    } else {
        Status::Failed
    };
    result.message = match (result.status, verdict) {
        (Status::Failed, Verdict::Pass) => {
            "expected to fail (expect_verdict = \"fail\"), but every required expectation held"
                .into()
        }
        _ => result.decisive(),
    };
    if let Some(host) = unfit_host(&report) {
        // a verdict that counts against the device: a failure, or a negative case's
        // expected failure; a positive case that passed stands
        let against = result.status == Status::Failed || verdict == Verdict::Fail;
        if against {
            result.status = Status::Inconclusive;
            result.message = format!(
                "host_unfit: the host could not keep the loop's time ({host}), so the verdict is no verdict: {}",
                result.message
            );
        }
    }
    result
}

/// The host's reason when the run's report says it was unfit (`host.fit` false).
fn unfit_host(report: &Value) -> Option<&str> {
    let host = report.get("host")?;
    (host.get("fit")? == &Value::Bool(false)).then(|| host["reason"].as_str().unwrap_or(""))
}

fn blank(case: &Case) -> CaseResult {
    CaseResult {
        id: case.id.clone(),
        name: case.name.clone(),
        description: case.description.clone(),
        clock: case.clock.name().into(),
        tags: case.tags.clone(),
        scenario: case.scenario.name.clone(),
        seed: case.scenario.seed,
        faults: case.scenario.faults.iter().map(|f| f.describe()).collect(),
        params: case.params.clone(),
        drawn: case.drawn.clone(),
        expect_verdict: case.expect_verdict,
        verdict: None,
        status: Status::Skipped,
        message: String::new(),
        outcome: None,
        expectations: Vec::new(),
        wall_time_s: 0.0,
        run_dir: Some(format!("cases/{}", case.dir_name)),
        artefacts_kept: false,
        launch: case.flags.launch.as_ref().map(|p| p.display().to_string()),
        tries: Vec::new(),
    }
}

fn skipped(case: &Case) -> CaseResult {
    let mut result = blank(case);
    result.message = "not run: the campaign was stopped first".into();
    result.run_dir = None;
    result
}

/// Keeps or removes a finished case's time series and figures. A kept `sim` case is flown
/// again into its directory with its time series, to the tick where the judged flight
/// ended (a timed-out one was stopped there); a kept run gets its figures drawn. Returns
/// whether they are there: not after Ctrl-C, which leaves a case as it stopped (its report,
/// and a run's time series as far as it flew: `quadloop report` draws the rest).
fn artefacts(case: &Case, dir: &Path, keep: bool) -> Result<bool, String> {
    if !dir.exists() || stop_requested() {
        return Ok(false);
    }
    if !keep {
        return remove_heavy_files(dir).map(|()| false);
    }
    if case.clock == ClockName::Sim {
        let judged = figures::run_files::read_report(dir)?;
        let stop_after =
            (judged.outcome == logger::report::Outcome::Aborted).then_some(judged.ticks);
        std::fs::remove_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        sim::simulate_to_dir_until(
            &case.scenario,
            dir.to_path_buf(),
            true,
            Recording::All,
            stop_after,
        )?;
        return Ok(true);
    }
    let report = figures::run_files::read_report(dir)?;
    figures::render_run(dir, &report, dir, true)?;
    Ok(true)
}

/// The time series, the MCAP log and the figures: what `--keep` decides on.
fn remove_heavy_files(dir: &Path) -> Result<(), String> {
    let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for entry in entries.flatten() {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().to_string();
        let heavy = name == "timeseries.csv"
            || name == "timeseries.mcap"
            || name == "report.html"
            || name.ends_with(".png")
            || name.ends_with(".svg");
        if heavy {
            std::fs::remove_file(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        }
    }
    Ok(())
}
