//! A replay against its recording (docs/replay.md, "Drift"): `timeseries.csv` row by row,
//! joined on `t`, every column compared as written (the shortest text that reads back to
//! the same f64, so equal text is equal bits), then `report.json`'s figures that timing
//! decides. The first difference is the drift; a replay with none is bit-identical.

use serde::Serialize;
use serde_json::Value;
use std::path::Path;

/// The `report.json` keys a replay must reproduce exactly: what the vehicle and the loop
/// did, not how long it took (latency, causes of misses and wall time are the host's).
pub const REPORT_KEYS: [&str; 7] = [
    "vehicle_outcome",
    "metrics",
    "tick_accounting",
    "deadline_misses",
    "overruns",
    "counters",
    "metrics_ticks_left_out",
];

/// Where a replay first differed from its recording: `report.json`'s `replay.drift`.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Drift {
    /// The tick of the first row that differs; None for a figure of the report.
    pub tick: Option<u64>,
    /// [s] Its time.
    pub t: Option<f64>,
    /// The column of `timeseries.csv`, or the key of `report.json` (`metrics.itae.z`).
    pub column: String,
    /// As the recording has it (`absent` for a missing row or key).
    pub recorded: String,
    /// As the replay has it.
    pub replayed: String,
    /// Other columns of that row that differ too.
    pub other_columns: Vec<String>,
}

impl Drift {
    /// The one line said when a replay drifts.
    pub fn sentence(&self) -> String {
        let at = match self.tick {
            Some(k) => format!("at tick {k} (t = {:.3} s), ", k as f64 * 1e-3),
            None => String::new(),
        };
        let others = if self.other_columns.is_empty() {
            String::new()
        } else {
            format!(" (and {})", self.other_columns.join(", "))
        };
        if self.column == "row" {
            // a tick complete in one and not in the other: a command that came in only one
            return format!(
                "the replay drifted from its recording {at}row: recorded {}, replayed {} (the tick's command came in one of them only)",
                self.recorded, self.replayed
            );
        }
        format!(
            "the replay drifted from its recording {at}{}: recorded {}, replayed {}{others}",
            self.column, self.recorded, self.replayed
        )
    }
}

/// `report.json`'s `replay`: what a replay was compared with, and where it first differed.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct ReplayReport {
    /// The recorded run directory.
    pub recording: String,
    /// What was compared: `timeseries.csv` (where the recording kept one) and the keys of
    /// `report.json` ([`REPORT_KEYS`]).
    pub compared: Vec<String>,
    /// Nothing compared differed: the replay is bit-identical to its recording.
    pub identical: bool,
    /// The first difference, if any.
    pub drift: Option<Drift>,
}

/// A `timeseries.csv` read whole: its header and rows of text fields.
struct Series {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

fn read_series(path: &Path) -> Result<Series, String> {
    let name = path.display();
    let mut reader = csv::Reader::from_path(path).map_err(|e| format!("{name}: {e}"))?;
    let header = reader
        .headers()
        .map_err(|e| format!("{name}: {e}"))?
        .iter()
        .map(str::to_string)
        .collect();
    let mut rows = Vec::new();
    for (i, row) in reader.records().enumerate() {
        let row = row.map_err(|e| format!("{name}: row {}: {e}", i + 1))?;
        rows.push(row.iter().map(str::to_string).collect());
    }
    Ok(Series { header, rows })
}

/// [ticks] The tick of a row's `t` text.
fn tick_of(t: &str) -> Option<u64> {
    t.parse::<f64>().ok().map(|t| (t * 1000.0).round() as u64)
}

/// Compares the replay's time series with the recording's, joined on `t`. Every row of the
/// recording must be in the replay; `every_tick` (the recording kept every tick) asks the
/// converse too. None: no difference.
pub fn timeseries(
    recorded: &Path,
    replayed: &Path,
    every_tick: bool,
) -> Result<Option<Drift>, String> {
    let (a, b) = (read_series(recorded)?, read_series(replayed)?);
    if a.header != b.header {
        return Ok(Some(Drift {
            tick: None,
            t: None,
            column: "header".into(),
            recorded: a.header.join(","),
            replayed: b.header.join(","),
            other_columns: Vec::new(),
        }));
    }
    let mut replay_rows = b.rows.iter().peekable();
    for row in &a.rows {
        let t = row.first().map_or("", String::as_str);
        let k = tick_of(t);
        // the replay's rows before this one are the recording's too, if it kept every tick
        while let Some(extra) = replay_rows.next_if(|r| tick_of(&r[0]) < k) {
            if every_tick {
                return Ok(Some(missing_row(extra, "none", "a row")));
            }
        }
        match replay_rows.next_if(|r| tick_of(&r[0]) == k) {
            Some(other) => {
                if let Some(drift) = row_drift(&a.header, row, other) {
                    return Ok(Some(drift));
                }
            }
            None => return Ok(Some(missing_row(row, "a row", "none"))),
        }
    }
    match replay_rows.next() {
        Some(extra) if every_tick => Ok(Some(missing_row(extra, "none", "a row"))),
        _ => Ok(None),
    }
}

fn missing_row(row: &[String], recorded: &str, replayed: &str) -> Drift {
    let t = row.first().map_or("", String::as_str);
    Drift {
        tick: tick_of(t),
        t: t.parse().ok(),
        column: "row".into(),
        recorded: recorded.into(),
        replayed: replayed.into(),
        other_columns: Vec::new(),
    }
}

/// The first column of two rows of the same `t` that differs, and the others after it.
fn row_drift(header: &[String], recorded: &[String], replayed: &[String]) -> Option<Drift> {
    let mut differing = header
        .iter()
        .zip(recorded.iter().zip(replayed))
        .filter(|(_, (a, b))| a != b);
    let (column, (a, b)) = differing.next()?;
    let t = &recorded[0];
    Some(Drift {
        tick: tick_of(t),
        t: t.parse().ok(),
        column: column.clone(),
        recorded: a.clone(),
        replayed: b.clone(),
        other_columns: differing.map(|(c, _)| c.clone()).take(8).collect(),
    })
}

/// Compares the figures of [`REPORT_KEYS`] of two `report.json`s, leaf by leaf. None: the
/// same.
pub fn report(recorded: &Value, replayed: &Value) -> Option<Drift> {
    REPORT_KEYS.iter().find_map(|key| {
        leaf_drift(
            key.to_string(),
            recorded.get(*key).unwrap_or(&Value::Null),
            replayed.get(*key).unwrap_or(&Value::Null),
        )
    })
}

fn leaf_drift(path: String, a: &Value, b: &Value) -> Option<Drift> {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let keys = x.keys().chain(y.keys().filter(|k| !x.contains_key(*k)));
            keys.into_iter().find_map(|k| {
                leaf_drift(
                    format!("{path}.{k}"),
                    x.get(k).unwrap_or(&Value::Null),
                    y.get(k).unwrap_or(&Value::Null),
                )
            })
        }
        _ if a == b => None,
        _ => Some(Drift {
            tick: None,
            t: None,
            column: path,
            recorded: leaf_text(a),
            replayed: leaf_text(b),
            other_columns: Vec::new(),
        }),
    }
}

fn leaf_text(v: &Value) -> String {
    match v {
        Value::Null => "absent".into(),
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    fn temp(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("replay-compare-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn the_first_differing_row_and_column_is_the_drift() {
        let d = temp("rows");
        let a = write(&d, "a.csv", "t,z,u\n0,1,2\n0.001,1.5,2\n0.002,1.7,3\n");
        let same = write(&d, "b.csv", "t,z,u\n0,1,2\n0.001,1.5,2\n0.002,1.7,3\n");
        assert_eq!(timeseries(&a, &same, true).unwrap(), None);
        let off = write(
            &d,
            "c.csv",
            "t,z,u\n0,1,2\n0.001,1.5000000000000002,9\n0.002,1.7,3\n",
        );
        let drift = timeseries(&a, &off, true).unwrap().unwrap();
        assert_eq!((drift.tick, drift.column.as_str()), (Some(1), "z"));
        assert_eq!(drift.other_columns, vec!["u".to_string()]);
        assert!(drift
            .sentence()
            .contains("at tick 1 (t = 0.001 s), z: recorded 1.5"));
        let short = write(&d, "e.csv", "t,z,u\n0,1,2\n0.002,1.7,3\n");
        let drift = timeseries(&a, &short, true).unwrap().unwrap();
        assert_eq!((drift.tick, drift.replayed.as_str()), (Some(1), "none"));
        // a recording of every other tick joins on t with a replay of every tick
        let every_2 = write(&d, "f.csv", "t,z,u\n0,1,2\n0.002,1.7,3\n");
        assert_eq!(timeseries(&every_2, &a, false).unwrap(), None);
        assert!(timeseries(&every_2, &a, true).unwrap().is_some());
        let _ = std::fs::remove_dir_all(d);
    }

    #[test]
    fn a_figure_of_the_report_that_differs_is_named_by_its_path() {
        let a: Value =
            serde_json::json!({"metrics": {"itae": {"z": 1.0}}, "overruns": 3, "latency": 1});
        let mut b = a.clone();
        b["latency"] = 2.into(); // the host's, not compared
        assert_eq!(report(&a, &b), None);
        b["metrics"]["itae"]["z"] = 1.0000000000000002.into();
        let drift = report(&a, &b).unwrap();
        assert_eq!(drift.column, "metrics.itae.z");
        b = a.clone();
        b["overruns"] = Value::Null;
        assert_eq!(report(&a, &b).unwrap().replayed, "absent");
    }
}
