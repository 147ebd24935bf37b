//! What each case gave (`DIR/results.json`): what `junit.xml`, the summaries and
//! `quadloop test merge` are written from. `results.json` is written last, so a directory
//! with it holds a whole campaign (or a whole shard of one).

use super::expect::{Bound, Expectation};
use super::file::Verdict;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::path::Path;

/// The version of `results.json`'s layout; keys are added, never renamed.
pub const RESULTS_VERSION: u32 = 1;

/// How a case ended, in JUnit's terms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Its verdict was its `expect_verdict`.
    Passed,
    /// Its verdict was not its `expect_verdict`: a `<failure>`.
    Failed,
    /// It could not be judged: it crashed, timed out, was interrupted, or the harness
    /// failed: an `<error>`.
    Error,
    /// Not run: the campaign was stopped first.
    Skipped,
    /// Its verdict would have counted against the device under test, but the host could not
    /// keep the loop's time (`report.json`'s `host.fit` false): no verdict, after its
    /// retries (`--retries`). An `<error type="host_unfit">`.
    Inconclusive,
}

impl Status {
    pub const fn name(self) -> &'static str {
        match self {
            Status::Passed => "passed",
            Status::Failed => "failed",
            Status::Error => "error",
            Status::Skipped => "skipped",
            Status::Inconclusive => "inconclusive",
        }
    }
}

/// One expectation, judged.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Judged {
    pub metric: String,
    pub window: Option<[f64; 2]>,
    pub bound: Bound,
    pub required: bool,
    /// The figure the run gave; null when the report has no such entry.
    pub actual: Value,
    /// Whether the report has the entry at all.
    pub present: bool,
    pub held: bool,
}

impl Judged {
    pub fn new(expectation: &Expectation, actual: Option<&Value>) -> Self {
        Self {
            metric: expectation.metric.clone(),
            window: expectation.window,
            bound: expectation.bound.clone(),
            required: expectation.required,
            actual: actual.cloned().unwrap_or(Value::Null),
            present: actual.is_some(),
            held: expectation.bound.holds(actual),
        }
    }

    /// `metrics.rms_error.z over [12, 30] s = 0.0612, expected ≤ 0.05`.
    pub fn sentence(&self) -> String {
        let what = match self.window {
            Some([t1, t2]) => format!(
                "{} over [{}, {}] s",
                self.metric,
                scenario::number::Short(t1),
                scenario::number::Short(t2)
            ),
            None => self.metric.clone(),
        };
        let actual = match (self.present, self.window) {
            (true, _) => format!("= {}", shown(&self.actual)),
            (false, Some(_)) => "has no tick: the flight ended before the window".into(),
            (false, None) => "is absent from the report".into(),
        };
        format!("{what} {actual}, expected {}", self.bound.describe())
    }
}

/// A figure as a sentence writes it: numbers to 6 significant digits.
pub fn shown(v: &Value) -> String {
    match v {
        Value::Number(n) => match n.as_f64() {
            Some(f) if n.is_f64() => format!("{}", scenario::number::Short(six_significant(f))),
            _ => n.to_string(),
        },
        Value::String(s) => format!("{s:?}"),
        other => other.to_string(),
    }
}

/// `v` to 6 significant digits (the nearest double to that decimal).
pub fn six_significant(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let decimals = 5 - v.abs().log10().floor() as i32;
    if decimals < 0 {
        return format!("{v:e}").parse().unwrap_or(v);
    }
    format!("{v:.*}", decimals as usize).parse().unwrap_or(v)
}

/// One case, run or not.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseResult {
    pub id: String,
    /// The `[[case]]` entry's name: cases of one matrix share it.
    pub name: String,
    pub description: String,
    pub clock: String,
    pub tags: Vec<String>,
    /// The scenario's name and seed as flown.
    pub scenario: String,
    pub seed: u64,
    /// The fault plan as flown, one line per fault.
    pub faults: Vec<String>,
    /// The matrix keys (and `sample`) with their values as the id writes them.
    pub params: Vec<(String, String)>,
    /// The values a Monte Carlo sample drew.
    pub drawn: Vec<(String, String)>,
    pub expect_verdict: Verdict,
    /// null for an error or a case not run.
    pub verdict: Option<Verdict>,
    pub status: Status,
    /// Why: the first failed expectation, the error, or "not run".
    pub message: String,
    /// The run's `outcome`, if it wrote a report.
    pub outcome: Option<String>,
    pub expectations: Vec<Judged>,
    /// [s] of wall time the case took.
    pub wall_time_s: f64,
    /// The run directory, relative to the campaign directory; null for a case not run,
    /// which has none.
    pub run_dir: Option<String>,
    /// The run directory's time series and figures are kept.
    pub artefacts_kept: bool,
    /// The device under test: the case's launch file, as the campaign resolved it; null
    /// for the built-in controller.
    #[serde(default)]
    pub launch: Option<String>,
    /// The earlier tries of a case flown again because it was inconclusive, first first;
    /// empty for a case flown once.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tries: Vec<EarlierTry>,
}

/// A try of a case that was inconclusive and flown again.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EarlierTry {
    pub status: Status,
    /// Why it was inconclusive: the host's figures.
    pub message: String,
    pub outcome: Option<String>,
    pub wall_time_s: f64,
    /// Its run directory, kept beside the last try's (`cases/<id>.try1`).
    pub run_dir: Option<String>,
}

impl CaseResult {
    /// The figure that decided the case, in one sentence: the first required expectation
    /// that failed (else the first that did), else the first expectation, or the error.
    pub fn decisive(&self) -> String {
        match self.status {
            Status::Error | Status::Skipped | Status::Inconclusive => return self.message.clone(),
            _ => {}
        }
        let failed_required = self.expectations.iter().find(|e| e.required && !e.held);
        let failed = self.expectations.iter().find(|e| !e.held);
        let first_own = self.expectations.iter().find(|e| e.metric != "outcome");
        failed_required
            .or(failed)
            .or(first_own)
            .or(self.expectations.first())
            .map_or_else(String::new, Judged::sentence)
    }
}

/// `results.json`: the campaign, its selection and every case of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Results {
    pub results_version: u32,
    pub quadloop_version: String,
    pub suite: String,
    pub description: String,
    /// The suite file, as given.
    pub suite_file: String,
    /// Its text's 64-bit FNV-1a in hex: merge takes shards of one suite file only (empty in
    /// results from before the key).
    #[serde(default)]
    pub suite_digest: String,
    pub seed: u64,
    /// `I/N`, or null for the whole suite.
    pub shard: Option<String>,
    /// `--filter`s, as given.
    pub filters: Vec<String>,
    /// UTC, RFC 3339.
    pub started: String,
    pub hostname: String,
    /// [s] of wall time.
    pub wall_time_s: f64,
    /// Ctrl-C or SIGTERM stopped it.
    pub interrupted: bool,
    /// For `quadloop test merge`: each merged directory's `shard` (`I/N`, or `whole`), in the
    /// order given; empty for a campaign that flew its cases itself.
    #[serde(default)]
    pub merged_shards: Vec<String>,
    pub cases: Vec<CaseResult>,
}

impl Results {
    pub fn count(&self, status: Status) -> usize {
        self.cases.iter().filter(|c| c.status == status).count()
    }

    /// `"K inconclusive, "` for the totals line when K > 0, else nothing (the line stays as
    /// it was for campaigns without).
    pub fn inconclusive_count(&self) -> String {
        match self.count(Status::Inconclusive) {
            0 => String::new(),
            n => format!("{n} inconclusive, "),
        }
    }

    /// Reads `DIR/results.json`.
    pub fn read(dir: &Path) -> Result<Self, String> {
        let path = dir.join("results.json");
        let text = std::fs::read_to_string(&path).map_err(|e| {
            format!(
                "{}: {e} (not a `quadloop test` directory, or a campaign that did not finish)",
                path.display()
            )
        })?;
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
    }
}

/// Writes a file through a temporary one and a rename: a reader sees all of it or none.
pub fn write_atomically(path: &Path, contents: &str) -> std::io::Result<()> {
    let name = path
        .file_name()
        .map_or("out".into(), |n| n.to_string_lossy().to_string());
    let tmp = path.with_file_name(format!(".{name}.tmp"));
    std::fs::write(&tmp, contents)?;
    std::fs::rename(&tmp, path)
}
