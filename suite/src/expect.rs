//! Expectations: a path into `report.json` and a bound (docs/test-suites.md,
//! "Expectations").
//!
//! A path is the report's keys joined by dots, with `[n]` for the n-th entry of a list:
//! `outcome`, `metrics.rms_error.z`, `faults[0].recovery_time_s`. It is checked, before
//! anything runs, against the contract of `report.json` ([`contract`]): a report with every
//! key a sim or a run can write. A path to an object is refused too: it names no figure.

use super::file::{ClockName, ExpectEntry};
use logger::faults::{FaultOutcome, FaultReactions};
use logger::report::{ProcessFigures, Report, Settings, TickAccounting};
use scenario::number::Short;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::sync::OnceLock;

/// One step of a metric path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Step {
    Key(String),
    Index(usize),
}

/// What the figure must be.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Bound {
    /// Equal to this value (numbers compare as numbers: 1 equals 1.0).
    Equals(Value),
    /// Within [min, max], either end open when absent.
    Range { min: Option<f64>, max: Option<f64> },
}

impl Bound {
    /// `= "completed"`, `≤ 0.05`, `in [1, 2]`.
    pub fn describe(&self) -> String {
        match self {
            Bound::Equals(v) => format!("= {v}"),
            Bound::Range {
                min: Some(lo),
                max: Some(hi),
            } => format!("in [{}, {}]", Short(*lo), Short(*hi)),
            Bound::Range {
                min: Some(lo),
                max: None,
            } => format!("≥ {}", Short(*lo)),
            Bound::Range {
                min: None,
                max: Some(hi),
            } => format!("≤ {}", Short(*hi)),
            Bound::Range {
                min: None,
                max: None,
            } => "any".into(),
        }
    }

    /// Whether `actual` meets the bound; an absent figure meets none.
    pub fn holds(&self, actual: Option<&Value>) -> bool {
        let Some(actual) = actual else {
            return false;
        };
        match self {
            Bound::Equals(expected) => match (expected.as_f64(), actual.as_f64()) {
                (Some(e), Some(a)) => e == a,
                _ => expected == actual,
            },
            Bound::Range { min, max } => match actual.as_f64() {
                Some(a) if !a.is_nan() => {
                    min.is_none_or(|lo| a >= lo) && max.is_none_or(|hi| a <= hi)
                }
                _ => false,
            },
        }
    }
}

/// One checked `[[case.expect]]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Expectation {
    /// The path as written.
    pub metric: String,
    #[serde(skip)]
    pub path: Vec<Step>,
    pub bound: Bound,
    /// [s] simulated, inclusive.
    pub window: Option<[f64; 2]>,
    pub required: bool,
}

impl Expectation {
    /// `metrics.rms_error.z over [12, 30] s ≤ 0.05`.
    pub fn describe(&self) -> String {
        match self.window {
            Some([t1, t2]) => format!(
                "{} over [{}, {}] s {}",
                self.metric,
                Short(t1),
                Short(t2),
                self.bound.describe()
            ),
            None => format!("{} {}", self.metric, self.bound.describe()),
        }
    }

    /// The implicit first expectation of a case that has none on `outcome`.
    pub fn completed() -> Self {
        Self::equals_completed("outcome")
    }

    /// The implicit first expectation of a case that bounds `commands.*` itself: the
    /// vehicle's outcome, as its own bound replaces the run's on the commands.
    pub fn vehicle_completed() -> Self {
        Self::equals_completed("vehicle_outcome")
    }

    fn equals_completed(key: &str) -> Self {
        Self {
            metric: key.into(),
            path: vec![Step::Key(key.into())],
            bound: Bound::Equals(Value::String("completed".into())),
            window: None,
            required: true,
        }
    }
}

/// Checks one entry; `at` is its place in the file (`case[0].expect[1]`), `duration` the
/// case's simulated seconds. The error is one line naming the key and the value.
pub fn check(
    entry: &ExpectEntry,
    at: &str,
    clock: ClockName,
    duration: f64,
) -> Result<Expectation, String> {
    let path = parse_path(&entry.metric).map_err(|e| format!("{at}.metric: {e}"))?;
    let shape = lookup(contract(), &path, true).ok_or_else(|| {
        format!(
            "{at}.metric: {:?}: no report has this key (the keys of report.json: docs/design.md, \"report.json\")",
            entry.metric
        )
    })?;
    if shape.is_object() || shape.is_array() {
        return Err(format!(
            "{at}.metric: {:?}: names {}, not a figure{}",
            entry.metric,
            if shape.is_object() {
                "an object"
            } else {
                "a list"
            },
            keys_of(shape)
        ));
    }
    if clock == ClockName::Sim && RUN_ONLY.contains(&first_key(&path)) {
        return Err(format!(
            "{at}.metric: {:?}: only runs have it (clock \"lockstep\" or \"realtime\"), and this case is clock \"sim\"",
            entry.metric
        ));
    }
    let bound = bound(entry, at)?;
    check_bound_type(&bound, shape, entry, at)?;
    if let Some([t1, t2]) = entry.window {
        if first_key(&path) != "metrics" {
            return Err(format!(
                "{at}.window: a window applies to metrics.* only, not {:?}",
                entry.metric
            ));
        }
        if !(0.0 <= t1 && t1 <= t2 && t2 <= duration) {
            return Err(format!(
                "{at}.window: [{}, {}]: outside the case's duration [0, {}] s (or t1 > t2)",
                Short(t1),
                Short(t2),
                Short(duration)
            ));
        }
        let ticks = (duration / bus::DT).round() as u64;
        let (first, last) = super::window::tick_range([t1, t2]);
        if first > last || first >= ticks {
            return Err(format!(
                "{at}.window: [{}, {}]: holds no tick (the case's ticks are at 0, {:.3}, …, {:.3} s)",
                Short(t1),
                Short(t2),
                bus::DT,
                bus::tick_time(ticks.saturating_sub(1))
            ));
        }
    }
    Ok(Expectation {
        metric: entry.metric.clone(),
        path,
        bound,
        window: entry.window,
        required: entry.required,
    })
}

fn bound(entry: &ExpectEntry, at: &str) -> Result<Bound, String> {
    match (&entry.equals, entry.min, entry.max) {
        (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
            Err(format!("{at}: equals and min/max: give one or the other"))
        }
        (Some(v), None, None) => {
            let json = serde_json::to_value(v).map_err(|e| format!("{at}.equals: {e}"))?;
            Ok(Bound::Equals(json))
        }
        (None, None, None) => Err(format!("{at}: no bound: give equals, min or max")),
        (None, min, max) => {
            for (key, v) in [("min", min), ("max", max)] {
                if v.is_some_and(f64::is_nan) {
                    return Err(format!("{at}.{key}: nan: not a bound"));
                }
            }
            if let (Some(lo), Some(hi)) = (min, max) {
                if lo > hi {
                    return Err(format!(
                        "{at}.min: {} is above max = {}",
                        Short(lo),
                        Short(hi)
                    ));
                }
            }
            Ok(Bound::Range { min, max })
        }
    }
}

/// Refuses a bound the figure can never meet for its type: `equals` of another type than
/// the figure's (`outcome = 5`), `min`/`max` on a string or a boolean, `equals` a list or a
/// table. A figure the contract leaves null (a time that may be absent) takes any.
fn check_bound_type(
    bound: &Bound,
    shape: &Value,
    entry: &ExpectEntry,
    at: &str,
) -> Result<(), String> {
    let kind = |v: &Value| match v {
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Bool(_) => "a boolean",
        Value::Null => "null",
        Value::Array(_) => "a list",
        Value::Object(_) => "a table",
    };
    match bound {
        Bound::Equals(v) if v.is_array() || v.is_object() || v.is_null() => Err(format!(
            "{at}.equals: {v}: a string, a boolean or a number is needed"
        )),
        Bound::Equals(v) if !shape.is_null() && kind(v) != kind(shape) => Err(format!(
            "{at}.equals: {v}: {:?} is {}, so it never equals {}",
            entry.metric,
            kind(shape),
            kind(v)
        )),
        Bound::Range { min, max } if shape.is_string() || shape.is_boolean() => Err(format!(
            "{at}.{}: {:?} is {}: give equals, not min or max",
            if min.is_some() { "min" } else { "max" },
            entry.metric,
            kind(shape)
        )),
        _ => Ok(()),
    }
}

/// The top-level keys only runs write (docs/design.md, "report.json", "runs only").
const RUN_ONLY: &[&str] = &[
    "settings",
    "commands",
    "host",
    "plan_stall_ticks",
    "latency",
    "deadline_misses",
    "host_stall_ticks",
    "miss_causes",
    "overruns",
    "lost_samples",
    "logger_gap_ticks",
    "metrics_ticks_left_out",
    "replay",
    "refused_peers",
    "processes",
];

fn first_key(path: &[Step]) -> &str {
    match path.first() {
        Some(Step::Key(k)) => k,
        _ => "",
    }
}

/// `a.b[2].c` as steps.
pub fn parse_path(text: &str) -> Result<Vec<Step>, String> {
    let bad = || format!("{text:?}: not a path (keys joined by dots, [n] for a list entry)");
    let mut steps = Vec::new();
    for part in text.split('.') {
        let (key, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if key.is_empty() {
            return Err(bad());
        }
        steps.push(Step::Key(key.to_string()));
        while !rest.is_empty() {
            let close = rest.find(']').ok_or_else(bad)?;
            let index = rest[1..close].parse::<usize>().map_err(|_| bad())?;
            if !rest.starts_with('[') {
                return Err(bad());
            }
            steps.push(Step::Index(index));
            rest = &rest[close + 1..];
        }
    }
    Ok(steps)
}

/// The value at `path`. With `any_index`, an index takes the first entry (the contract has
/// one of each list); an object with the key `*` takes any key (a map). A map of figures
/// whose names hold dots (`processes.role_counters.plant.fault.command.drop`) takes the rest
/// of the path, joined by dots, as one name.
pub fn lookup<'a>(mut value: &'a Value, path: &[Step], any_index: bool) -> Option<&'a Value> {
    let mut rest = path;
    while let Some((step, tail)) = rest.split_first() {
        rest = tail;
        value = match step {
            Step::Key(k) => {
                let object = value.as_object()?;
                match object.get(k) {
                    Some(v) => v,
                    None if is_map_of_figures(value, any_index) => {
                        let name = joined_keys(k, tail)?;
                        rest = &[];
                        object.get(&name).or_else(|| object.get("*"))?
                    }
                    None => object.get("*")?,
                }
            }
            Step::Index(i) => {
                let array = value.as_array()?;
                array.get(if any_index { 0 } else { *i })?
            }
        };
    }
    Some(value)
}

/// A map whose values are all numbers (in the contract: its `*` entry is one).
fn is_map_of_figures(value: &Value, contract: bool) -> bool {
    let Some(object) = value.as_object() else {
        return false;
    };
    if contract {
        object.get("*").is_some_and(Value::is_number)
    } else {
        !object.is_empty() && object.values().all(Value::is_number)
    }
}

/// `first.k2.k3` from a key and the keys after it; None if an index follows.
fn joined_keys(first: &str, tail: &[Step]) -> Option<String> {
    let mut name = first.to_string();
    for step in tail {
        match step {
            Step::Key(k) => {
                name.push('.');
                name.push_str(k);
            }
            Step::Index(_) => return None,
        }
    }
    Some(name)
}

fn keys_of(shape: &Value) -> String {
    match shape.as_object() {
        Some(o) => format!(
            "; its keys: {}",
            o.keys().cloned().collect::<Vec<_>>().join(", ")
        ),
        None => "; give an index, [0]".into(),
    }
}

/// `report.json` with every key a sim or a run writes, one entry in each list and `*` for
/// the keys of a map: what a metric path is checked against.
pub fn contract() -> &'static Value {
    static CONTRACT: OnceLock<Value> = OnceLock::new();
    CONTRACT.get_or_init(|| {
        let mut scenario = sim::scenarios::built_in("exp1")
            .and_then(Result::ok)
            .expect("exp1 is built in");
        scenario.duration = 1e-3;
        let mut report: Report = sim::evaluate(&scenario);
        report.settings = Some(Settings {
            transport: String::new(),
            wait: String::new(),
            hybrid_margin_ns: 0,
            rt: String::new(),
            rt_requested: String::new(),
            cores: Vec::new(),
            host: String::new(),
            kernel: String::new(),
            rt_warnings: Vec::new(),
            controller: String::new(),
            launch_file: None,
        });
        report.latency = Some(Default::default());
        report.deadline_misses = Some(0);
        report.host_stall_ticks = Some(0);
        report.plan_stall_ticks = Some(0);
        report.metrics_ticks_left_out = Some(0);
        report.replay = Some(replay::compare::ReplayReport {
            recording: String::new(),
            compared: Vec::new(),
            identical: true,
            drift: None,
        });
        report.commands = Some(logger::commands::CommandCounts::default().judge(0.0));
        let mut host = host::HostFigures::default().judge(&host::THRESHOLDS);
        host.preflight = Some(host::preflight::PreflightSummary {
            fit: true,
            reason: String::new(),
            policy: String::new(),
            fifo_permitted: false,
            cores: 0,
            wakeups: 0,
            wakeup_p50_us: 0.0,
            wakeup_p99_us: 0.0,
            wakeup_max_us: 0.0,
            steal_percent: Some(0.0),
            effective_clock_ghz: 0.0,
            wall_s: 0.0,
        });
        report.host = Some(host);
        report.miss_causes = Some(Default::default());
        report.overruns = Some(0);
        report.lost_samples = Some(Default::default());
        report.logger_gap_ticks = Some(0);
        report.recording = Some(String::new());
        report.tick_accounting = Some(TickAccounting::default());
        report.refused_peers = Some(0);
        let mut processes = ProcessFigures {
            steal_s: Some(0.0),
            ..Default::default()
        };
        processes
            .role_counters
            .entry("*".into())
            .or_default()
            .insert("*".into(), 0);
        report.processes = Some(processes);
        report.faults = vec![FaultOutcome {
            kind: String::new(),
            description: String::new(),
            at_s: 0.0,
            end_s: Some(0.0),
            detected_s: Some(0.0),
            reactions: FaultReactions::default(),
            baseline_error_m: Some(0.0),
            tolerance_m: 0.0,
            max_error_during_m: Some(0.0),
            max_tilt_during_rad: Some(0.0),
            max_error_after_m: Some(0.0),
            max_tilt_after_rad: Some(0.0),
            recovered_s: Some(0.0),
            recovery_time_s: Some(0.0),
            not_seen: Some(String::new()),
        }];
        serde_json::to_value(&report).expect("a report serialises")
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(metric: &str) -> ExpectEntry {
        ExpectEntry {
            metric: metric.into(),
            equals: None,
            min: None,
            max: Some(1.0),
            window: None,
            required: true,
        }
    }

    #[test]
    fn paths_parse_into_keys_and_indices() {
        assert_eq!(
            parse_path("faults[0].recovery_time_s").unwrap(),
            [
                Step::Key("faults".into()),
                Step::Index(0),
                Step::Key("recovery_time_s".into())
            ]
        );
        for bad in ["", "a..b", "a[x]", "a[1", ".a", "a[0]x"] {
            assert!(parse_path(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_contract_knows_every_documented_key_and_no_other() {
        for good in [
            "outcome",
            "metrics.rms_error.z",
            "metrics.isci.u",
            "faults[3].recovery_time_s",
            "faults[0].reactions.failsafe_ticks",
            "latency.hop.sensor.p99_ns",
            "tick_accounting.lost",
            "lost_samples.command",
            "processes.role_counters.plant.fault.command.drop",
            "processes.cpu_percent.controller",
            "deadline_misses",
        ] {
            let mut e = entry(good);
            if good == "outcome" {
                (e.equals, e.max) = (Some("completed".into()), None);
            }
            let checked = check(&e, "e", ClockName::Lockstep, 10.0);
            assert!(checked.is_ok(), "{good}: {checked:?}");
        }
        for bad in ["metrics.rms_eror.z", "metrics.rms_error", "faults", "nope"] {
            let e = check(&entry(bad), "case[0].expect[1]", ClockName::Lockstep, 10.0).unwrap_err();
            assert!(e.starts_with("case[0].expect[1].metric: "), "{e}");
            assert!(e.contains(bad), "{e}");
        }
    }

    /// A bound of another type than its figure's could never hold: refused up front.
    #[test]
    fn a_bound_must_fit_its_figures_type() {
        let with = |metric: &str, equals: Option<toml::Value>, max: Option<f64>| ExpectEntry {
            equals,
            max,
            ..entry(metric)
        };
        for (e, needle) in [
            (
                with("outcome", Some(5.into()), None),
                "e.equals: 5: \"outcome\" is a string",
            ),
            (
                with("outcome", None, Some(5.0)),
                "e.max: \"outcome\" is a string",
            ),
            (
                with("ticks", Some("many".into()), None),
                "e.equals: \"many\": \"ticks\" is a number",
            ),
            (
                with("ticks", Some(true.into()), None),
                "e.equals: true: \"ticks\" is a number",
            ),
            (
                with(
                    "metrics.itae.z",
                    Some(toml::Value::Array(vec![1.into()])),
                    None,
                ),
                "e.equals: [1]: a string, a boolean or a number is needed",
            ),
        ] {
            let got = check(&e, "e", ClockName::Sim, 10.0).unwrap_err();
            assert!(got.starts_with(needle), "{got}");
        }
        for ok in [
            with("ticks", Some(2000.into()), None),
            with("ticks", Some(2000.0.into()), None),
            with("outcome", Some("diverged".into()), None),
        ] {
            assert!(check(&ok, "e", ClockName::Sim, 10.0).is_ok());
        }
    }

    #[test]
    fn run_only_keys_and_bad_windows_are_refused_for_what_they_are() {
        let e = check(
            &entry("latency.tick_jitter.p99_ns"),
            "e",
            ClockName::Sim,
            10.0,
        );
        assert!(e.unwrap_err().contains("only runs have it"));
        let mut windowed = entry("metrics.itae.z");
        windowed.window = Some([5.0, 12.0]);
        let e = check(&windowed, "case[1].expect[0]", ClockName::Sim, 10.0).unwrap_err();
        assert!(e.starts_with("case[1].expect[0].window: [5, 12]"), "{e}");
        windowed.window = Some([5.0, 10.0]);
        assert!(check(&windowed, "e", ClockName::Sim, 10.0).is_ok());
        // within the duration but between ticks, or at t = duration, where no tick is
        for empty in [[10.0, 10.0], [5.0004, 5.0006]] {
            windowed.window = Some(empty);
            let e = check(&windowed, "e", ClockName::Sim, 10.0).unwrap_err();
            assert!(e.contains("holds no tick") && e.contains("9.999 s"), "{e}");
        }
        windowed.window = Some([9.999, 10.0]);
        assert!(check(&windowed, "e", ClockName::Sim, 10.0).is_ok());
        let mut outcome = entry("outcome");
        outcome.window = Some([0.0, 1.0]);
        assert!(check(&outcome, "e", ClockName::Sim, 10.0).is_err());
    }

    #[test]
    fn bounds_hold_inclusively_and_never_on_absent_or_nan_figures() {
        let range = Bound::Range {
            min: Some(1.0),
            max: Some(2.0),
        };
        assert!(range.holds(Some(&serde_json::json!(1.0))));
        assert!(range.holds(Some(&serde_json::json!(2))));
        assert!(!range.holds(Some(&serde_json::json!(2.0000001))));
        assert!(!range.holds(Some(&Value::Null)));
        assert!(!range.holds(None));
        let equals = Bound::Equals(serde_json::json!(0));
        assert!(equals.holds(Some(&serde_json::json!(0.0))));
        let text = Bound::Equals(serde_json::json!("completed"));
        assert!(text.holds(Some(&serde_json::json!("completed"))));
        assert!(!text.holds(Some(&serde_json::json!("diverged"))));
    }
}
