//! A replay judged against its recording, once its report is composed and before it is
//! written (docs/replay.md, "Drift"): a replay that differs says so in `report.json`'s
//! `replay`, its `outcome` (`replay_drifted`, exit code 1) and `events.log`, naming the
//! first tick and column that differ. It never finishes quietly with other numbers.

use super::Events;
use logger::report::{Outcome, Report};
use replay::compare::{ReplayReport, REPORT_KEYS};
use replay::recording::Recording;
use sim::run_dir::RunDir;
use std::path::Path;

/// Compares the replay in `dir` with `recording` and writes the finding into `report`.
pub(super) fn judge(recording: &Path, dir: &RunDir, report: &mut Report, events: &mut Events) {
    let finding = compare(recording, dir.path(), report).unwrap_or_else(|e| ReplayReport {
        recording: recording.display().to_string(),
        compared: Vec::new(),
        identical: false,
        drift: Some(replay::compare::Drift {
            tick: None,
            t: None,
            column: "comparison".into(),
            recorded: "readable".into(),
            replayed: e,
            other_columns: Vec::new(),
        }),
    });
    match &finding.drift {
        Some(drift) => {
            report.outcome = Outcome::ReplayDrifted;
            report.outcome_reason = drift.sentence();
            events.add(format!("replay: drifted: {}", drift.sentence()));
        }
        None => events.add(format!(
            "replay: identical to {} ({})",
            finding.recording,
            finding.compared.join(", ")
        )),
    }
    report.replay = Some(finding);
}

/// The replay in `replayed` against the run directory `recording`: its time series where
/// it kept one, then the figures of [`REPORT_KEYS`].
fn compare(recording: &Path, replayed: &Path, report: &Report) -> Result<ReplayReport, String> {
    let rec = Recording::open(recording, sim::VERSION)?;
    let mut compared = Vec::new();
    let mut drift = None;
    if let Some(series) = &rec.timeseries {
        compared.push("timeseries.csv".to_string());
        drift =
            replay::compare::timeseries(series, &replayed.join("timeseries.csv"), rec.every_tick)?;
    }
    let ours = serde_json::to_value(report).map_err(|e| e.to_string())?;
    compared.extend(REPORT_KEYS.iter().map(|k| format!("report.json {k}")));
    if drift.is_none() {
        drift = replay::compare::report(&rec.report, &ours);
    }
    Ok(ReplayReport {
        recording: rec.dir.display().to_string(),
        compared,
        identical: drift.is_none(),
        drift,
    })
}
