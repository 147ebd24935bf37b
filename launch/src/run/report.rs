//! The report of a run, composed once every process has ended: the outcome, from how the
//! supervision saw the run end and the logger's measurements; the settings the processes
//! ran with; their own figures (CPU, counters); `report.json` and the run's plots.

use super::start::LiveStatus;
use super::supervisor::{CpuUse, Supervisor};
use super::verdict;
use super::{io_error, Ending, Events, Watch};
use bus::clock::monotonic_ns;
use bus::names::roles;
use bus::rt::RtPolicy;
use bus::transport::Transport;
use logger::process::STATE_FILE;
use logger::report::{
    CpuPercent, Measurements, Outcome, ProcessFigures, Report, Settings, SCHEMA_VERSION,
};
use role::{clock_name, wait_name};
use role::{RoleStats, RtArg};
use scenario::Scenario;
use setup::RunOptions;
use sim::run_dir::RunDir;
use std::path::PathBuf;

/// Composes the report of the run of `scenario` in `dir`, once `sup`'s processes have all
/// ended: closes the launcher's ports (`watch`), writes the outcome into `events.log`, then
/// `report.json` (and the plots if `opts.plots`, nothing more if `opts.report_only`) through
/// [`RunDir::complete`]; returns the report and the run directory.
pub(super) fn compose(
    scenario: &Scenario,
    opts: &RunOptions,
    dir: &RunDir,
    sup: &Supervisor,
    watch: Watch,
    ending: Ending,
    events: &mut Events,
) -> Result<(Report, PathBuf), String> {
    let wall_time_s = (monotonic_ns() - watch.loop_start) as f64 * 1e-9;
    let intruders = watch.intruders.count();
    let refused = close_services(watch.live_status, sup, opts, events);
    // uds: the connections refused; iceoryx2: the processes not of the run on its services
    let refused_peers = match opts.transport {
        Transport::Uds => refused,
        Transport::Iceoryx2 => intruders,
    };
    let measurements: Option<Measurements> = std::fs::read_to_string(dir.file("measurements.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    // no logger follows to continue from its snapshot: a run that ended before its
    // logger did (aborted, say) leaves none behind either
    for file in [STATE_FILE.to_string(), format!("{STATE_FILE}.tmp")] {
        let _ = std::fs::remove_file(dir.file(&file));
    }
    let ticks_seen = measurements.as_ref().map_or(0, |m| m.ticks_seen);
    let m = measurements.as_ref();
    let vehicle = outcome_of(ending, m, ticks_seen, scenario.ticks());
    let vehicle_outcome = vehicle.0;
    let host = (watch.realtime, watch.preflight.clone());
    let verdict = judged(vehicle, m, host, opts, wall_time_s, events);
    let (outcome, reason) = (verdict.outcome, verdict.reason);
    events.add(format!("outcome: {}: {reason}", outcome.name()));
    let stats: Vec<Option<&RoleStats>> = sup.processes.iter().map(|p| p.stats.as_ref()).collect();
    let report = Report {
        schema_version: SCHEMA_VERSION,
        quadloop_version: sim::VERSION.to_string(),
        scenario: scenario.name.clone(),
        mode: "run".into(),
        clock: clock_name(opts.clock).into(),
        gains: scenario.gains.name().into(),
        fidelity: scenario.fidelity.name().into(),
        model: scenario.plant.model.name().into(),
        duration_s: bus::tick_time(ticks_seen),
        ticks: ticks_seen,
        wall_time_s,
        outcome,
        outcome_reason: reason,
        vehicle_outcome: Some(vehicle_outcome),
        host: verdict.host,
        commands: Some(verdict.commands),
        metrics: m
            .map(|m| m.metrics)
            .unwrap_or_else(|| logger::Metrics::new(scenario.objective).summary()),
        counters: m.map(|m| m.counters).unwrap_or_default(),
        settings: Some(settings(opts, &placements(sup), &stats)),
        // a run that ended before its logger measured anything still has every key, with
        // zero counts (docs/design.md: runs have them)
        latency: Some(m.map(|m| m.latency).unwrap_or_default()),
        deadline_misses: Some(m.map_or(0, |m| m.deadline_misses)),
        host_stall_ticks: Some(m.map_or(0, |m| m.host_stall_ticks)),
        plan_stall_ticks: Some(m.map_or(0, |m| m.plan_stall_ticks)),
        miss_causes: Some(m.map(|m| m.miss_causes).unwrap_or_default()),
        overruns: Some(m.map_or(0, |m| m.overruns)),
        lost_samples: Some(m.map(|m| m.lost_samples).unwrap_or_default()),
        faults: reached(
            scenario,
            m.map(|m| m.faults.clone()).unwrap_or_default(),
            watch.state_read,
        ),
        logger_gap_ticks: Some(m.map_or(0, |m| m.logger_gap_ticks)),
        metrics_ticks_left_out: Some(m.map_or(0, Measurements::metrics_ticks_left_out)),
        recording: Some(opts.recording.to_string()),
        tick_accounting: Some(m.map(|m| m.tick_accounting).unwrap_or_default()),
        refused_peers: Some(refused_peers),
        replay: None,
        processes: Some(process_figures(sup, &stats, m)),
    };
    let mut report = report;
    if let Some(recording) = &opts.replay_of {
        super::replay_check::judge(recording, dir, &mut report, events);
    }
    if opts.report_only {
        dir.complete_report_only(&report)
    } else {
        dir.complete(&report, opts.plots)
    }
    .map_err(io_error(dir))?;
    Ok((report, dir.path().to_path_buf()))
}

/// The run's verdict on what the vehicle did (`vehicle`), with the host (of a real-time
/// run, and its preflight) and the commands judged ([`verdict::judge`]); a replay's is the vehicle's alone, its misses being its
/// recording's, flown on purpose (whether it matched is `replay_check`'s). The host's
/// judgement goes to `events.log`, and a completed run on an unfit host says so.
fn judged(
    vehicle: (Outcome, String),
    m: Option<&Measurements>,
    (realtime, preflight): (bool, Option<host::preflight::PreflightSummary>),
    opts: &RunOptions,
    wall_time_s: f64,
    events: &mut Events,
) -> verdict::Verdict {
    let host_figures = m
        .filter(|_| realtime)
        .map(|m| verdict::host_figures(m, wall_time_s, opts.external_controller().is_some()));
    let mut verdict = verdict::judge(vehicle.clone(), host_figures, m);
    if opts.replay_of.is_some() {
        (verdict.outcome, verdict.reason) = vehicle;
    }
    if let Some(host) = verdict.host.as_mut() {
        host.preflight = preflight;
        events.add(format!(
            "host: {}: {}",
            if host.fit { "fit" } else { "unfit" },
            host.reason
        ));
        if !host.fit && verdict.outcome == Outcome::Completed {
            eprintln!(
                "quadloop: warning: the host could not keep the loop's time ({}): the run completed, but its timing figures are the host's",
                host.reason
            );
        }
    }
    verdict
}

/// The faults' entries, each marked `not_seen` where it acts on `sensor` and a process
/// besides the logger read `state`, the truth, which no fault touches (docs/faults.md, "What
/// a fault reaches").
fn reached(
    scenario: &Scenario,
    mut faults: Vec<logger::faults::FaultOutcome>,
    state_read: bool,
) -> Vec<logger::faults::FaultOutcome> {
    if state_read {
        for (fault, entry) in scenario.faults.iter().zip(faults.iter_mut()) {
            if fault.acts_on_sensor() {
                entry.not_seen = Some(
                    "the controller subscribed to `state`, the true state, which this fault, on `sensor`, does not touch".into(),
                );
            }
        }
    }
    faults
}

/// Closes the launcher's own ports (`live_status`), after counting what they carried, and,
/// on uds, removes the run's socket directory; writes the peers the ports refused into
/// `events.log` ([`log_refused_peers`]) and returns their total.
fn close_services(
    live_status: LiveStatus,
    sup: &Supervisor,
    opts: &RunOptions,
    events: &mut Events,
) -> u64 {
    let mut launcher_ports = RoleStats {
        role: roles::LAUNCHER.into(),
        ..RoleStats::default()
    };
    if let Ok((_, status, checkpoints, _)) = &live_status {
        launcher_ports.add_transport(status.transport_counters(), status.refused_peers());
        launcher_ports.add_transport(
            checkpoints.transport_counters(),
            checkpoints.refused_peers(),
        );
    }
    drop(live_status);
    let refused_peers = log_refused_peers(
        events,
        sup.processes
            .iter()
            .filter_map(|p| p.stats.as_ref())
            .chain([&launcher_ports]),
    );
    if opts.transport == Transport::Uds {
        if let Err(e) = bus::ports::remove_socket_dir(sup.names()) {
            events.add(format!("uds: the socket directory stays: {e}"));
        }
    }
    refused_peers
}

/// The outcome of the run and its reason, in this order: a diverged loop, a lost plant,
/// a failure, a requested stop, no measurements, ticks missing (the logger saw
/// `ticks_seen` of `end_ticks`), a crash on the way, else completed.
fn outcome_of(
    ending: Ending,
    m: Option<&Measurements>,
    ticks_seen: u64,
    end_ticks: u64,
) -> (Outcome, String) {
    if ending.diverged {
        (
            Outcome::Diverged,
            "the plant stopped the run: the closed loop diverged".to_string(),
        )
    } else if let Some(how) = ending.plant_lost {
        (
            Outcome::PlantLost,
            format!(
                "the plant process died ({how}) at t = {:.3} s: the simulated world ended",
                bus::tick_time(ticks_seen)
            ),
        )
    } else if let Some(why) = ending.restarts_exhausted {
        (Outcome::RestartLimit, why)
    } else if let Some(f) = ending.failure {
        (Outcome::Aborted, f)
    } else if ending.aborted_by_user {
        (
            Outcome::Aborted,
            format!(
                "stopped by SIGINT/SIGTERM at t = {:.3} s",
                bus::tick_time(ticks_seen)
            ),
        )
    } else if m.is_none() {
        (
            Outcome::Aborted,
            "the logger wrote no measurements".to_string(),
        )
    } else if ticks_seen < end_ticks {
        (
            Outcome::Aborted,
            format!("the logger saw {ticks_seen} of {end_ticks} ticks"),
        )
    } else if let Some(crash) = m.and_then(|m| m.crash) {
        // it flew to the end, but crashed on the way (logger::crash)
        (crash.outcome(), crash.describe())
    } else {
        (
            Outcome::Completed,
            Outcome::Completed.sentence().to_string(),
        )
    }
}

/// Each process's (core or -1, policy), in [`setup::ROLES`] order: a built-in's from its
/// stats, an external one's as the kernel gave them at its start; None for a process that
/// told nothing.
fn placements<'a>(sup: &'a Supervisor<'_>) -> Vec<Option<(i64, &'a str)>> {
    sup.processes
        .iter()
        .map(|p| {
            p.stats
                .as_ref()
                .map(|s| (s.core, s.rt.as_str()))
                .or(p.placement)
        })
        .collect()
}

/// The settings the processes ran with (`placements` and `stats`, in [`setup::ROLES`]
/// order), beside those asked for.
fn settings(
    opts: &RunOptions,
    placements: &[Option<(i64, &str)>],
    stats: &[Option<&RoleStats>],
) -> Settings {
    let policies: Vec<&str> = placements
        .iter()
        .take(3)
        .map(|p| p.map_or("unknown", |(_, rt)| rt))
        .collect();
    let rt = if policies.iter().all(|p| *p == policies[0]) {
        policies[0].to_string()
    } else {
        "mixed".to_string()
    };
    Settings {
        transport: opts.transport.name().into(),
        wait: wait_name(opts.wait).into(),
        // the controller's: the process that waits for a sample it cannot know the time of
        hybrid_margin_ns: role::resolve_margin_ns(
            opts.margin_us,
            if placements[1].is_some_and(|(_, rt)| rt == "fifo") {
                RtPolicy::Fifo
            } else {
                RtPolicy::Other
            },
        ),
        rt,
        rt_requested: if opts.rt == RtArg::Fifo {
            "fifo".into()
        } else {
            "other".into()
        },
        cores: placements
            .iter()
            .map(|p| p.map_or(-1, |(core, _)| core))
            .collect(),
        host: host_name(),
        kernel: kernel_release(),
        rt_warnings: stats
            .iter()
            .flatten()
            .flat_map(|s| s.warnings.iter().map(move |w| format!("{}: {w}", s.role)))
            .collect(),
        controller: opts
            .external_controller()
            .map_or_else(|| "built-in".to_string(), |x| x.argv.join(" ")),
        launch_file: opts.launch.as_ref().map(|l| {
            std::fs::canonicalize(&l.path)
                .unwrap_or_else(|_| l.path.clone())
                .display()
                .to_string()
        }),
    }
}

/// The processes' own figures: the CPU share of each (an external process's from
/// [`Supervisor::external_cpu`], the others' from their `stats`), the logger's host figures
/// from `m`, and every role's counters.
fn process_figures(
    sup: &Supervisor,
    stats: &[Option<&RoleStats>],
    m: Option<&Measurements>,
) -> ProcessFigures {
    let cpu = |i: usize| {
        if sup.processes[i].external {
            return sup.external_cpu.percent();
        }
        stats[i].map_or(0.0, |s| {
            CpuUse {
                cpu_s: s.cpu_s,
                wall_s: s.wall_s,
            }
            .percent()
        })
    };
    ProcessFigures {
        cpu_percent: CpuPercent {
            plant: cpu(0),
            controller: cpu(1),
            reference: cpu(2),
            logger: cpu(3),
        },
        steal_s: m.and_then(|m| m.steal_s),
        host_stall_threshold_ns: m.map_or(0, |m| m.host_stall_threshold_ns),
        late_or_duplicate_samples: m.map_or(0, |m| m.late_or_duplicate_samples),
        role_counters: stats
            .iter()
            .flatten()
            .map(|s| (s.role.clone(), s.counters.clone()))
            .collect(),
    }
}

/// Writes the peers the ports refused into `events.log`, one line each as the roles kept
/// them and a total; returns the total of every role's `uds_refused.*` and
/// `iox_refused.*` counters (each transport counts only its own).
fn log_refused_peers<'a>(events: &mut Events, stats: impl Iterator<Item = &'a RoleStats>) -> u64 {
    let mut total = 0;
    for s in stats {
        let count: u64 = s
            .counters
            .iter()
            .filter(|(k, _)| k.starts_with("uds_refused.") || k.starts_with("iox_refused."))
            .map(|(_, n)| n)
            .sum();
        for line in &s.refused_peers {
            events.add(format!("security: {}: {line}", s.role));
        }
        if count > s.refused_peers.len() as u64 {
            events.add(format!(
                "security: {}: {} more refused peer(s), counted, not listed",
                s.role,
                count - s.refused_peers.len() as u64
            ));
        }
        total += count;
    }
    if total > 0 {
        events.add(format!("security: {total} peer(s) not of the run refused"));
    }
    total
}

/// The host's name, from /proc.
fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|_| "unknown".into())
}

/// The kernel's release, from /proc.
fn kernel_release() -> String {
    std::fs::read_to_string("/proc/sys/kernel/osrelease")
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|_| "unknown".into())
}
