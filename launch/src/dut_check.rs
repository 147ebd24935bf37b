//! `quadloop dut check --launch FILE.toml`: flies an external controller (a device under
//! test) through a short lockstep run and says in plain words what is wrong with it
//! (docs/controller-interface.md, "Checking a controller").
//!
//! The run is an ordinary `quadloop run --clock lockstep --record none --no-plots`, started
//! as a child process so that a process that hangs can be stopped (SIGINT) after a wall-time
//! budget. The verdict comes from what the run leaves: `report.json` (outcome, the plant's
//! counters), `events.log` (the ports the bench never saw) and `controller.log` (the
//! process's own output, where iceoryx2's errors are, since only the process that failed to
//! open a service sees why).

use abi::{WireTopic, ICEORYX2_VERSION};
use serde_json::Value;
use setup::launch_file::{External, LaunchFile};
use std::io::Read;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// What to check.
pub struct CheckOptions<'a> {
    pub launch: &'a Path,
    /// `--model`: the plant's equations of motion, `paper` or `rigid-body`; None: the
    /// scenario's.
    pub model: Option<&'a str>,
    /// `--fidelity`: `ideal` or `rotors`; None: the scenario's.
    pub fidelity: Option<&'a str>,
    /// A built-in scenario name or a path.
    pub scenario: &'a str,
    /// [s] simulated.
    pub duration: f64,
    /// Keep the run directory here; None: a temporary one, removed afterwards.
    pub out: Option<&'a Path>,
    /// [s] of wall time before the run is stopped; None: [`default_budget_s`].
    pub timeout: Option<f64>,
}

/// The outcome of a check: its lines, and whether the process flew the short run.
pub struct Verdict {
    pub passed: bool,
    pub lines: Vec<String>,
}

/// [s] The default wall-time budget: the start, then 10 wall seconds a simulated second
/// (a controller that answers in time flies lockstep far faster than that).
pub fn default_budget_s(x: &External, duration: f64) -> f64 {
    x.ready_timeout + 5.0 + 10.0 * duration
}

/// Runs the check. Err: bad input (one line, exit code 2 for the caller), before or as the
/// run refuses it.
pub fn check(opts: &CheckOptions) -> Result<Verdict, String> {
    let file = LaunchFile::load(opts.launch)?;
    let x = file.controller.clone().ok_or_else(|| {
        format!(
            "{}: controller.command: missing: `quadloop dut check` checks an external controller",
            opts.launch.display()
        )
    })?;
    if !(opts.duration > 0.0 && opts.duration <= 60.0) {
        return Err(format!(
            "command line: --duration: {}: must be in (0, 60] s",
            opts.duration
        ));
    }
    let (dir, temporary) = match opts.out {
        Some(d) => (d.to_path_buf(), false),
        None => (
            std::env::temp_dir().join(format!("quadloop-dut-check-{}", std::process::id())),
            true,
        ),
    };
    if temporary {
        // a directory left by an earlier process of the same pid
        let _ = std::fs::remove_dir_all(&dir);
    }
    let budget = opts
        .timeout
        .unwrap_or_else(|| default_budget_s(&x, opts.duration));
    // late answers may be the host's: measured first, said before the findings
    let host = host::preflight::check(bus::rt::RtPolicy::Other, host::preflight::SHORT);
    let mut flown = fly(opts, &dir, budget)?;
    flown.command_timeout_s = file.command_timeout;
    flown.unfit_host = (!host.fit).then_some(host.reason);
    let verdict = judge(&x, opts, &dir, &flown);
    if temporary {
        let _ = std::fs::remove_dir_all(&dir);
    }
    verdict
}

/// What the child `quadloop run` did.
struct Flown {
    /// Its stderr.
    stderr: String,
    /// [s] Set if the budget ran out and the run was stopped.
    stopped_after: Option<f64>,
    /// [s] The launch file's `controller.command_timeout`.
    command_timeout_s: f64,
    /// Why the host looked unfit before the check, if it did.
    unfit_host: Option<String>,
}

/// Runs the short lockstep run into `dir`, stopping it after `budget_s` of wall time.
fn fly(opts: &CheckOptions, dir: &Path, budget_s: f64) -> Result<Flown, String> {
    let exe =
        std::env::current_exe().map_err(|e| format!("cannot find the quadloop executable: {e}"))?;
    let mut child = Command::new(exe)
        .arg("run")
        .arg(opts.scenario)
        .args(["--clock", "lockstep", "--no-plots", "--record", "none"])
        .arg("--duration")
        .arg(opts.duration.to_string())
        .arg("--launch")
        .arg(opts.launch)
        .args(opts.model.map(|m| ["--model", m]).into_iter().flatten())
        .args(
            opts.fidelity
                .map(|f| ["--fidelity", f])
                .into_iter()
                .flatten(),
        )
        .arg("--out")
        .arg(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start `quadloop run`: {e}"))?;
    let mut stderr = child.stderr.take().expect("piped");
    let reader = std::thread::spawn(move || {
        let mut text = String::new();
        let _ = stderr.read_to_string(&mut text);
        text
    });
    let started = Instant::now();
    let mut stopped_after = None;
    let status = loop {
        if let Some(status) = child.try_wait().map_err(|e| e.to_string())? {
            break status;
        }
        let elapsed = started.elapsed().as_secs_f64();
        if stopped_after.is_none() && elapsed > budget_s {
            // the launcher stops every process and writes an aborted report
            // SAFETY: a plain kill(2) of our own child.
            unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
            stopped_after = Some(budget_s);
        } else if stopped_after.is_some() && elapsed > budget_s + LAUNCHER_STOP_S {
            // a launcher that does not stop: its processes die with it (PR_SET_PDEATHSIG)
            let _ = child.kill();
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let stderr = reader.join().unwrap_or_default();
    if status.code() == Some(2) {
        // the run refused its input: its one line is ours
        let line = stderr.lines().last().unwrap_or("").trim();
        return Err(line
            .strip_prefix("quadloop: error: ")
            .unwrap_or(line)
            .to_string());
    }
    Ok(Flown {
        stderr,
        stopped_after,
        command_timeout_s: 0.0,
        unfit_host: None,
    })
}

/// The verdict from what the run left in `dir`.
fn judge(x: &External, opts: &CheckOptions, dir: &Path, flown: &Flown) -> Result<Verdict, String> {
    let read = |name: &str| std::fs::read_to_string(dir.join(name)).unwrap_or_default();
    let Ok(report) = serde_json::from_str::<Value>(&read("report.json")) else {
        // the run could not start it at all (a command that is not there)
        let line = flown.stderr.lines().last().unwrap_or("(no output)").trim();
        let why = match flown.stopped_after {
            Some(budget) => format!(
                "the check's {} s of wall time (--timeout) ran out before the run began",
                scenario::number::Short(budget)
            ),
            None => format!(
                "{} (the run wrote no report.json)",
                line.strip_prefix("quadloop: error: ").unwrap_or(line)
            ),
        };
        return Ok(Verdict {
            passed: false,
            lines: vec![format!("FAILED: it did not start: {why}")],
        });
    };
    let events = read("events.log");
    let log = read("controller.log");
    let run_id = events
        .lines()
        .find_map(|l| l.split("start: namespace ").nth(1))
        .and_then(|rest| rest.split(',').next())
        .unwrap_or("<run>")
        .to_string();
    let mut lines = vec![format!(
        "dut check: {} ({}), {} s of {} in lockstep, model {}, fidelity {}",
        x.argv.join(" "),
        opts.launch.display(),
        scenario::number::Short(opts.duration),
        report["scenario"].as_str().unwrap_or(opts.scenario),
        report["model"].as_str().unwrap_or("?"),
        report["fidelity"].as_str().unwrap_or("?")
    )];
    if let Some(why) = &flown.unfit_host {
        lines.push(format!(
            "note: this host looks unfit for real time ({why}): late or missing answers below \
             may be the host's, not the controller's (`quadloop host check`)"
        ));
    }
    let mut problems = Vec::new();
    let started = events.contains("t0 = ");
    let outcome = report["outcome"].as_str().unwrap_or("?");
    let reason = report["outcome_reason"].as_str().unwrap_or("");
    if !started {
        match flown.stopped_after {
            Some(budget) => problems.push(format!(
                "it did not start within the check's {} s of wall time (--timeout): {reason}",
                scenario::number::Short(budget)
            )),
            None => problems.push(format!("it did not start: {reason}")),
        }
        problems.extend(ports_not_seen(&events));
    } else if let Some(budget) = flown.stopped_after {
        problems.push(format!(
            "the check stopped the run after {} s of wall time: answers are missing or too slow",
            scenario::number::Short(budget)
        ));
    } else if outcome != "completed" {
        problems.push(format!("the run was {outcome}: {reason}"));
        if report["vehicle_outcome"] == "diverged" && report["model"] == "paper" {
            problems.push(
                "the `paper` model is the paper's decoupled dynamics, not a rigid body: a \
                 controller that reads `state` and is written for a rigid body flies \
                 `--model rigid-body` (docs/controller-interface.md)"
                    .to_string(),
            );
        }
    }
    problems.extend(answers(&report, opts, flown.command_timeout_s));
    lines.extend(answer_time_warning(&report, flown.command_timeout_s));
    let said = iceoryx2_errors(&log);
    let passed = problems.is_empty() && said.is_empty() && outcome == "completed";
    if passed {
        lines.push(format!(
            "ok: every one of {} ticks answered in time, with its own seq, and no command rejected",
            report["ticks"]
        ));
        let s2a = &report["latency"]["sense_to_actuate"];
        lines.push(format!(
            "sense-to-actuate p50 {:.1} µs, p99 {:.1} µs (lockstep)",
            s2a["p50_ns"].as_f64().unwrap_or(f64::NAN) * 1e-3,
            s2a["p99_ns"].as_f64().unwrap_or(f64::NAN) * 1e-3
        ));
        return Ok(Verdict { passed, lines });
    }
    lines.push("FAILED:".to_string());
    lines.extend(problems.iter().map(|p| format!("- {p}")));
    lines.extend(said.iter().map(|p| format!("- {p}")));
    if !started || !said.is_empty() {
        lines.push(format!(
            "the bench offers (iceoryx2 {ICEORYX2_VERSION}, default config and domain):"
        ));
        lines.extend(offers(&run_id).into_iter().map(|o| format!("  {o}")));
    }
    let tail: Vec<&str> = log.lines().rev().take(LOG_TAIL).collect();
    if tail.is_empty() {
        lines.push("its output (controller.log): nothing".to_string());
    } else {
        lines.push("its last output (controller.log):".to_string());
        lines.extend(tail.iter().rev().map(|l| format!("  | {l}")));
    }
    Ok(Verdict { passed, lines })
}

/// [s] How long a launcher told to stop may take before it is killed: its own stop gives
/// the processes 5 s before SIGKILL, then writes the report.
const LAUNCHER_STOP_S: f64 = 20.0;

/// Lines of the process's output relayed on a failure.
const LOG_TAIL: usize = 12;

/// The launcher's `not ready` lines of a failed start: the ports it never saw.
fn ports_not_seen(events: &str) -> Vec<String> {
    events
        .lines()
        .filter_map(|l| l.split("controller: not ready: ").nth(1))
        .map(|what| match what.strip_suffix(": not seen") {
            Some(port) => format!("{port} never appeared (the bench looked every 20 ms)"),
            None => what.replace(": seen, then gone", " appeared, then went"),
        })
        .collect()
}

/// What the plant counted against the answers: misses, wrong seqs, rejected commands.
fn answers(report: &Value, opts: &CheckOptions, command_timeout_s: f64) -> Vec<String> {
    let plant = &report["processes"]["role_counters"]["plant"];
    let count = |k: &str| plant[k].as_u64().unwrap_or(0);
    let ticks = count("ticks");
    let mut problems = Vec::new();
    let misses = count("deadline_misses");
    if misses > 0 {
        problems.push(format!(
            "no answer in time for {misses} of the {ticks} ticks flown (the plant waits up to \
             the launch file's controller.command_timeout for each)"
        ));
    }
    let late = count("commands_late");
    if late > 0 {
        problems.push(format!(
            "{late} answers came late: for a sensor sample the plant had already given up on \
             (after the launch file's controller.command_timeout, {} ms)",
            command_timeout_s * 1e3
        ));
    }
    let wrong_seq = count("commands_out_of_sequence");
    if wrong_seq > 0 {
        problems.push(format!(
            "{wrong_seq} answers carried the wrong seq: the command that answers sensor \
             sample k must have seq = k"
        ));
    }
    let not_finite = count("commands_not_finite");
    if not_finite > 0 {
        problems.push(format!(
            "{not_finite} commands had a NaN or infinite field that drives the plant ({} \
             fidelity)",
            report["settings"]["fidelity"]
                .as_str()
                .unwrap_or("the run's")
        ));
    }
    let out_of_range = count("commands_out_of_range");
    if out_of_range > 0 {
        problems.push(format!(
            "{out_of_range} commands were out of the vehicle's range"
        ));
    }
    let expected = (opts.duration / bus::DT).round() as u64;
    if ticks > 0 && ticks < expected && problems.is_empty() {
        problems.push(format!("only {ticks} of {expected} ticks were flown"));
    }
    problems
}

/// A warning when the answer times measured reach the launch file's `command_timeout`:
/// answers that came after the plant gave up (`commands_late`), or a controller compute
/// (`latency.controller_compute`, for a controller that stamps its commands) at or above it.
/// Each such answer is a miss, flown on the held command.
fn answer_time_warning(report: &Value, command_timeout_s: f64) -> Option<String> {
    let late = report["processes"]["role_counters"]["plant"]["commands_late"]
        .as_u64()
        .unwrap_or(0);
    let compute = &report["latency"]["controller_compute"];
    let measured = compute["count"].as_u64().unwrap_or(0) > 0;
    let max_ms = compute["max_ns"].as_f64().unwrap_or(0.0) * 1e-6;
    let timeout_ms = command_timeout_s * 1e3;
    let slow = measured && max_ms >= timeout_ms;
    if late == 0 && !slow {
        return None;
    }
    let times = if measured {
        format!("took up to {max_ms:.1} ms")
    } else {
        format!("came after it {late} times")
    };
    Some(format!(
        "warning: its answers {times}, at or above the launch file's controller.command_timeout \
         ({timeout_ms:.1} ms): the plant gives up on such answers and flies the held command; \
         raise command_timeout above its answer times (docs/controller-interface.md)"
    ))
}

/// iceoryx2's error names in the process's output, each translated.
fn iceoryx2_errors(log: &str) -> Vec<String> {
    let mut said = Vec::new();
    for (name, meaning) in IOX2_ERRORS {
        if log.contains(name) {
            said.push(format!("iceoryx2 said {name}: {meaning}"));
        }
    }
    said
}

/// iceoryx2's open errors that a controller meets, and what they mean here.
const IOX2_ERRORS: &[(&str, &str)] = &[
    (
        "IncompatibleTypes",
        "the type name, size or alignment of a payload it asked for differs from what the \
         bench offers (below): generate the types with `quadloop abi`",
    ),
    (
        "VersionMismatch",
        "it uses an iceoryx2 release other than the bench's; use exactly that release",
    ),
    (
        "ServiceInCorruptedState",
        "most likely it uses an iceoryx2 release other than the bench's (a 0.9 client says \
         this, not VersionMismatch); use exactly the bench's release",
    ),
    (
        "DoesNotExist",
        "it opened a service that does not exist: the names are quadloop/<QUADLOOP_RUN>/<topic> \
         and, for the events, quadloop/<QUADLOOP_RUN>/<topic>/wake",
    ),
    (
        "IncompatibleMessagingPattern",
        "it opened a service with the wrong pattern: <topic> is publish-subscribe, \
         <topic>/wake is an event",
    ),
    (
        "DoesNotSupportRequested",
        "it asked a service for more than the bench offers (below)",
    ),
    (
        "ExceedsMaxNumberOf",
        "a service has no room for one more port or node (limits below): does it open ports \
         twice?",
    ),
    (
        "IncompatibleAttributes",
        "it asked for attributes the bench's services do not have: the bench sets none",
    ),
    (
        "InsufficientPermissions",
        "it runs as another user: a run's services are open to their owner only",
    ),
];

/// What the bench offers a controller on each of its topics.
fn offers(run_id: &str) -> Vec<String> {
    let mine = ["sensor", "reference", "command"];
    abi::topics()
        .into_iter()
        .filter(|t| mine.contains(&t.name))
        .map(|t| offer(&t, run_id))
        .chain([format!(
            "limits a service: {} publishers, {} subscribers, {} nodes; an event: {} notifiers, \
             {} listeners",
            bus::ports::MAX_PUBLISHERS,
            bus::ports::MAX_SUBSCRIBERS,
            bus::ports::MAX_NODES,
            bus::ports::MAX_NOTIFIERS,
            bus::ports::MAX_LISTENERS
        )])
        .collect()
}

fn offer(t: &WireTopic, run_id: &str) -> String {
    let you = if t.name == "command" {
        "you publish"
    } else {
        "you subscribe"
    };
    format!(
        "quadloop/{run_id}/{}: {} ({} bytes, alignment {}; {you}, buffer up to {}, history {}); \
         event quadloop/{run_id}/{}/wake",
        t.name, t.layout.type_name, t.layout.size, t.layout.align, t.max_buffer, t.history, t.name
    )
}
