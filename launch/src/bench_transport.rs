//! `quadloop bench transport`: the same four-process loop over each transport (issue 6),
//! once per (wait strategy, transport) pair, with the same scenario, clock, scheduling and
//! cores; then the latency table side by side (`<out>/transport.md`) and the overlay plot
//! ([`draw_overlay`]).
//!
//! Each run is a complete run directory of its own, `<out>/<wait>-<transport>`, written by
//! [`crate::run::run`] exactly as `quadloop run --wait <wait> --transport <transport>` would.

use bus::transport::Transport;
use logger::report::{Outcome, Report};
use role::wait_name;
use role::WaitArg;
use scenario::Scenario;
use setup::RunOptions;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The table's file in the bench directory.
pub const TABLE_FILE: &str = "transport.md";

/// One run of the bench.
#[derive(Debug, Clone)]
pub struct BenchRun {
    pub wait: WaitArg,
    pub transport: Transport,
    /// Its run directory.
    pub dir: PathBuf,
    /// Its report, or why there is none.
    pub report: Result<Report, String>,
}

impl BenchRun {
    /// True if the run completed.
    pub fn completed(&self) -> bool {
        self.report
            .as_ref()
            .is_ok_and(|r| r.outcome == Outcome::Completed)
    }

    /// True if the run's host could not keep its time (`host_unfit`): no verdict.
    pub fn host_unfit(&self) -> bool {
        self.report
            .as_ref()
            .is_ok_and(|r| r.outcome == Outcome::HostUnfit)
    }
}

/// The name of a pair's run directory under the bench directory.
pub fn run_dir_name(wait: WaitArg, transport: Transport) -> String {
    format!("{}-{transport}", wait_name(wait))
}

/// Checks what the bench will run before anything starts: every transport must be able to
/// run `scenario` with `template` ([`RunOptions::check`]), the wait list is not empty, and
/// `out` may become the bench directory. Errors are one line naming the flag or scenario.
pub fn check(
    scenario: &Scenario,
    waits: &[WaitArg],
    template: &RunOptions,
    out: &Path,
) -> Result<(), String> {
    if waits.is_empty() {
        return Err("command line: --wait: no wait strategy given".into());
    }
    if !scenario.faults.is_empty() {
        return Err(format!(
            "{}: scenario: has [[faults]] ({}): the bench runs it over uds too, which carries no fault plans",
            scenario.name,
            scenario.faults.len()
        ));
    }
    for transport in Transport::ALL {
        RunOptions {
            transport,
            ..template.clone()
        }
        .check(scenario)?;
    }
    sim::run_dir::check_available(out)
}

/// Runs the bench into `out`: for each wait of `waits`, the loop over each of
/// [`Transport::ALL`], with the rest of `template`; then writes [`TABLE_FILE`] and draws the
/// overlay. A run that fails is a row saying so; the others still run. SIGINT or SIGTERM
/// stops the bench after the run under way (which it ends, `aborted`): the table holds the
/// runs so far. `on_start` hears of each run as it starts (its directory's name, its number,
/// how many there are).
pub fn run(
    scenario: &Scenario,
    waits: &[WaitArg],
    template: &RunOptions,
    out: &Path,
    mut on_start: impl FnMut(&str, usize, usize),
) -> Result<Vec<BenchRun>, String> {
    check(scenario, waits, template, out)?;
    std::fs::create_dir_all(out)
        .map_err(|e| format!("{}: cannot create the output directory: {e}", out.display()))?;
    let mut runs = Vec::new();
    'bench: for &wait in waits {
        for transport in Transport::ALL {
            if role::stop_requested() {
                break 'bench;
            }
            let opts = RunOptions {
                wait,
                transport,
                live: false,
                ..template.clone()
            };
            let name = run_dir_name(wait, transport);
            on_start(&name, runs.len() + 1, waits.len() * Transport::ALL.len());
            let dir = out.join(name);
            let report = crate::run::run(scenario, &opts, &dir).map(|(report, _)| report);
            runs.push(BenchRun {
                wait,
                transport,
                dir,
                report,
            });
        }
    }
    let table = table(scenario, template, &runs);
    std::fs::write(out.join(TABLE_FILE), &table)
        .map_err(|e| format!("{}: {e}", out.join(TABLE_FILE).display()))?;
    let dirs: Vec<PathBuf> = runs
        .iter()
        .filter(|r| r.report.is_ok())
        .map(|r| r.dir.clone())
        .collect();
    draw_overlay(&dirs, out)?;
    Ok(runs)
}

/// The latency percentile plot of the bench's run directories `dirs` (those with a report)
/// overlaid, and a `report.html` comparing them, in the bench directory `out`
/// (`figures::compare_runs`).
pub fn draw_overlay(dirs: &[PathBuf], out: &Path) -> Result<(), String> {
    figures::compare_runs(dirs, out).map(|_| ())
}

/// [µs] of ns, one decimal.
fn us(ns: u64) -> String {
    format!("{:.1}", ns as f64 / 1000.0)
}

/// Samples the uds publishers of the loop's topics dropped (full buffers, absent
/// subscribers), from the roles' counters; the status topic (the launcher's line, a
/// lockstep plant's throttle) is not the loop's. None on iceoryx2.
fn loop_drops(report: &Report) -> Option<u64> {
    let processes = report.processes.as_ref()?;
    let mut total = None;
    for counters in processes.role_counters.values() {
        for (key, n) in counters {
            let Some(rest) = key.strip_prefix("uds_dropped.") else {
                continue;
            };
            if ["sensor.", "truth.", "reference.", "command."]
                .iter()
                .any(|t| rest.starts_with(t))
            {
                *total.get_or_insert(0) += n;
            }
        }
    }
    total
}

/// The markdown table of the bench: a header saying how the runs ran, then one row per run,
/// the transports of one wait side by side.
pub fn table(scenario: &Scenario, template: &RunOptions, runs: &[BenchRun]) -> String {
    let mut md = String::new();
    let first = runs.iter().find_map(|r| r.report.as_ref().ok());
    let settings = first.and_then(|r| r.settings.as_ref());
    let mut obtained: Vec<&str> = runs
        .iter()
        .filter_map(|r| r.report.as_ref().ok()?.settings.as_ref())
        .map(|s| s.rt.as_str())
        .collect();
    obtained.dedup();
    let _ = writeln!(md, "# Transport comparison: iceoryx2 and uds\n");
    let _ = writeln!(
        md,
        "Scenario {}, {} s each, {} clock, rt {} (obtained: {}), hybrid margin {} µs, cores \
         (plant, controller, reference, logger) {}, host {}, kernel {}.\n",
        scenario.name,
        scenario.duration,
        role::clock_name(template.clock),
        if template.rt == role::RtArg::Fifo {
            "fifo"
        } else {
            "other"
        },
        if obtained.is_empty() {
            "unknown".to_string()
        } else {
            obtained.join(", ")
        },
        settings.map_or_else(|| "?".into(), |s| (s.hybrid_margin_ns / 1000).to_string()),
        settings.map_or_else(|| "?".into(), |s| format!("{:?}", s.cores)),
        settings.map_or("?", |s| s.host.as_str()),
        settings.map_or("?", |s| s.kernel.as_str()),
    );
    let _ = writeln!(
        md,
        "| wait | transport | sense-to-actuate p50 / p90 / p99 / p99.9 / max µs | hop sensor p99 µs \
         | hop command p99 µs | compute p50 µs | misses (host stall) | lost | uds drops | CPU plant / controller % |"
    );
    let _ = writeln!(
        md,
        "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | --- |"
    );
    for run in runs {
        let (wait, transport) = (wait_name(run.wait), run.transport.name());
        let r = match &run.report {
            Err(e) => {
                let _ = writeln!(md, "| {wait} | {transport} | (no report: {e}) |");
                continue;
            }
            Ok(r) => r,
        };
        let Some(lat) = &r.latency else {
            let _ = writeln!(
                md,
                "| {wait} | {transport} | ({}: {}) |",
                r.outcome.name(),
                r.outcome_reason
            );
            continue;
        };
        let s = &lat.sense_to_actuate;
        let outcome = if r.outcome == Outcome::Completed {
            String::new()
        } else {
            format!(" ({})", r.outcome.name())
        };
        let cpu = r.processes.as_ref().map(|p| &p.cpu_percent);
        let _ = writeln!(
            md,
            "| {wait} | {transport}{outcome} | {} / {} / {} / {} / {} | {} | {} | {} | {} ({}) | {} | {} | {} |",
            us(s.p50_ns),
            us(s.p90_ns),
            us(s.p99_ns),
            us(s.p999_ns),
            us(s.max_ns),
            us(lat.hop.sensor.p99_ns),
            us(lat.hop.command.p99_ns),
            us(lat.controller_compute.p50_ns),
            r.deadline_misses.unwrap_or(0),
            r.host_stall_ticks.unwrap_or(0),
            r.lost_samples.map_or(0, |l| l.total()),
            loop_drops(r).map_or_else(|| "–".to_string(), |n| n.to_string()),
            cpu.map_or_else(
                || "?".to_string(),
                |c| format!("{:.1} / {:.1}", c.plant, c.controller)
            ),
        );
    }
    let _ = writeln!(
        md,
        "\nlost: sequence gaps at the logger, all four topics; uds drops: samples the uds \
         publishers of the loop's topics could not send (a full send buffer, a subscriber \
         absent), counted at the sender; misses in host stalls as `host_stall_ticks`."
    );
    md
}
