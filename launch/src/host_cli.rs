//! `quadloop host check`: the preflight ([`host::preflight`]) in plain words, or as JSON.

use crate::cli::HostCheckArgs;
use bus::rt::RtPolicy;
use host::preflight::{self, PreflightSummary};
use role::RtArg;
use std::process::ExitCode;

/// Measures this host and prints the verdict: exit code 0 when it is fit, 1 when not.
pub fn check(args: &HostCheckArgs) -> ExitCode {
    let policy = match args.rt {
        RtArg::Fifo => RtPolicy::Fifo,
        RtArg::Other => RtPolicy::Other,
    };
    let summary = preflight::check(policy, preflight::FULL);
    if args.json {
        match serde_json::to_string_pretty(&summary) {
            Ok(json) => say!("{json}"),
            Err(e) => {
                eprintln!("quadloop: error: {e}");
                return ExitCode::FAILURE;
            }
        }
    } else {
        for line in words(&summary, policy) {
            say!("{line}");
        }
    }
    if summary.fit {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

/// The figures and the verdict, a line each.
fn words(s: &PreflightSummary, asked: RtPolicy) -> Vec<String> {
    let fifo = if s.fifo_permitted {
        "SCHED_FIFO permitted".to_string()
    } else if asked == RtPolicy::Fifo {
        "SCHED_FIFO refused: a run with --rt fifo would fall back to SCHED_OTHER".to_string()
    } else {
        "SCHED_FIFO refused (runs with --rt fifo would fall back to SCHED_OTHER)".to_string()
    };
    let steal = s
        .steal_percent
        .map_or("unknown (/proc/stat unreadable)".to_string(), |p| {
            format!("{p:.1} % of the CPU time")
        });
    let verdict = if s.fit {
        format!(
            "fit: this host can run quadloop in real time ({})",
            s.reason
        )
    } else {
        format!(
            "unfit: this host cannot keep quadloop's 1 kHz: {}. Real-time runs here would \
             blame the controller for the host: use `--clock lockstep`, or try again when the \
             host is quieter",
            s.reason
        )
    };
    vec![
        format!("quadloop host check: {} cores, {fifo}", s.cores),
        format!(
            "  1 kHz timer, {} wake-ups under SCHED_{}: late by p50 {:.0} µs, p99 {:.0} µs, max {:.1} ms",
            s.wakeups,
            s.policy.to_uppercase(),
            s.wakeup_p50_us,
            s.wakeup_p99_us,
            s.wakeup_max_us * 1e-3
        ),
        format!("  steal: {steal} over {:.1} s", s.wall_s),
        format!(
            "  effective clock: {:.2} GHz (dependent adds a second)",
            s.effective_clock_ghz
        ),
        verdict,
    ]
}
