//! A finished run's directory as a replay reads it (docs/replay.md, "What a run records"):
//! `report.json`, `scenario.toml`, `timing.csv` and, where the run kept one,
//! `timeseries.csv`. A directory that lacks a part, whose parts disagree, or that another
//! version of quadloop wrote is refused with one line that says which.

use crate::timing::{TickEvents, TimingScript};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The timing file's name in a run directory.
pub const TIMING_FILE: &str = "timing.csv";

/// A run directory that can be replayed.
#[derive(Debug)]
pub struct Recording {
    pub dir: PathBuf,
    /// Its `report.json`.
    pub report: Value,
    /// Its `scenario.toml`: the scenario as it ran, duration, seed, gains, fidelity and
    /// model resolved.
    pub scenario: PathBuf,
    pub script: TimingScript,
    /// The launch file the run named (`settings.launch_file`), if any.
    pub launch_file: Option<PathBuf>,
    /// Its `timeseries.csv`, if it kept one.
    pub timeseries: Option<PathBuf>,
    /// The time series kept every tick (`recording = "all"`).
    pub every_tick: bool,
}

impl Recording {
    /// Opens `dir` for a replay by this quadloop, `version`.
    pub fn open(dir: &Path, version: &str) -> Result<Self, String> {
        let name = dir.display();
        let report_path = dir.join("report.json");
        let text = std::fs::read_to_string(&report_path).map_err(|e| {
            format!("{name}: report.json: cannot read ({e}): not a finished run directory")
        })?;
        let report: Value = serde_json::from_str(&text)
            .map_err(|e| format!("{name}: report.json: not JSON: {e}"))?;
        check_report(&report, version).map_err(|e| format!("{name}: report.json: {e}"))?;
        let scenario = dir.join("scenario.toml");
        if !scenario.is_file() {
            return Err(format!("{name}: scenario.toml: missing"));
        }
        let timing = dir.join(TIMING_FILE);
        if !timing.is_file() {
            return Err(format!(
                "{name}: {TIMING_FILE}: missing: the run was written before quadloop recorded its timing"
            ));
        }
        let script = TimingScript::load(&timing)?;
        check_agreement(&script, &report).map_err(|e| format!("{name}: {e}"))?;
        let recording = report
            .get("recording")
            .and_then(Value::as_str)
            .map(str::to_string);
        let timeseries = Some(dir.join("timeseries.csv"))
            .filter(|p| p.is_file() && recording.as_deref() != Some("none"));
        let launch_file = report
            .pointer("/settings/launch_file")
            .and_then(Value::as_str)
            .map(PathBuf::from);
        Ok(Self {
            dir: dir.to_path_buf(),
            report,
            scenario,
            script,
            launch_file,
            timeseries,
            every_tick: recording.as_deref().is_none_or(|r| r == "all"),
        })
    }
}

/// A run's report, of this version.
fn check_report(report: &Value, version: &str) -> Result<(), String> {
    let text = |key: &str| report.get(key).and_then(Value::as_str).unwrap_or("");
    if text("mode") != "run" {
        return Err(format!(
            "mode: {:?}: not a `quadloop run` (a sim has no timing to replay)",
            text("mode")
        ));
    }
    if text("quadloop_version") != version {
        return Err(format!(
            "quadloop_version: {:?}: written by another quadloop than this one ({version}); replay it with that version",
            text("quadloop_version")
        ));
    }
    Ok(())
}

/// `timing.csv` agrees with `report.json`: the same ticks, overruns and misses, and no
/// tick whose timing the logger could not know.
fn check_agreement(script: &TimingScript, report: &Value) -> Result<(), String> {
    let number = |key: &str| report.get(key).and_then(Value::as_u64);
    let pairs = [
        ("ticks", "end", script.ticks()),
        ("overruns", "overrun", script.count(TickEvents::OVERRUN)),
        ("deadline_misses", "held", script.count(TickEvents::HELD)),
    ];
    for (key, event, counted) in pairs {
        match number(key) {
            Some(n) if n == counted => {}
            n => {
                return Err(format!(
                    "{TIMING_FILE}: {event}: {counted} tick(s), report.json: {key}: {}: the run directory's parts disagree",
                    n.map_or("absent".into(), |n| n.to_string())
                ))
            }
        }
    }
    if let Some(k) = script.first(TickEvents::UNKNOWN) {
        return Err(format!(
            "{TIMING_FILE}: tick {k}: unknown: the logger lost what the plant and the controller did then (a lost truth sample or a logger gap); {} tick(s) so: this run cannot be replayed",
            script.count(TickEvents::UNKNOWN)
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run_dir(name: &str, report: Value, timing: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("replay-rec-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("report.json"), report.to_string()).unwrap();
        std::fs::write(d.join("scenario.toml"), "name = \"x\"\n").unwrap();
        std::fs::write(d.join(TIMING_FILE), timing).unwrap();
        d
    }

    fn report() -> Value {
        serde_json::json!({"mode": "run", "quadloop_version": "1.2.3", "ticks": 10,
            "overruns": 1, "deadline_misses": 2, "recording": "none"})
    }

    const TIMING: &str = "tick,event\n2,overrun\n3,held\n4,held\n4,skipped\n10,end\n";

    #[test]
    fn a_whole_recording_opens() {
        let d = run_dir("whole", report(), TIMING);
        let r = Recording::open(&d, "1.2.3").unwrap();
        assert_eq!(r.script.count(TickEvents::SKIPPED), 1);
        assert!(r.timeseries.is_none() && !r.every_tick && r.launch_file.is_none());
        let _ = std::fs::remove_dir_all(d);
    }

    #[test]
    fn a_recording_that_cannot_be_trusted_is_refused_saying_why() {
        let cases: [(&str, Value, &str, &str); 4] = [
            ("version", report(), TIMING, "quadloop_version: \"1.2.3\""),
            (
                "count",
                report(),
                "tick,event\n2,overrun\n3,held\n10,end\n",
                "held: 1 tick(s), report.json: deadline_misses: 2",
            ),
            (
                "sim",
                serde_json::json!({"mode": "sim"}),
                TIMING,
                "mode: \"sim\"",
            ),
            (
                "unknown",
                report(),
                "tick,event\n2,overrun\n3,held\n4,held\n7,unknown\n10,end\n",
                "tick 7: unknown",
            ),
        ];
        for (name, report, timing, expected) in cases {
            let d = run_dir(name, report, timing);
            let version = if name == "version" { "9.9.9" } else { "1.2.3" };
            let e = Recording::open(&d, version).unwrap_err();
            assert!(e.contains(expected), "{name}: {e}");
            assert!(!e.contains('\n'), "{e}");
            let _ = std::fs::remove_dir_all(d);
        }
    }
}
