//! Golden copies of what `quadloop sim --record all` writes for each of the paper's
//! experiments: `report.json` whole (less the fields that carry a time or a version) and a
//! digest of every column of `timeseries.csv`. A change that moves code must leave them as
//! they are; a change that means to move a figure regenerates them in the same commit:
//!
//! ```sh
//! QUADLOOP_BLESS=1 cargo test --release -p launch --test golden_sim
//! ```
//!
//! The time series (50 MB a run) is kept as one FNV-1a digest a column, so that a difference
//! names the column it is in.

mod common;

use common::{quadloop, TempDir};
use serde_json::{json, Map, Value};
use std::path::{Path, PathBuf};

/// The experiments whose outputs are pinned.
const EXPERIMENTS: [&str; 5] = ["exp1", "exp2", "exp3", "exp4", "exp5"];

/// Keys of `report.json` that carry a time or a version, left out of the comparison.
const UNPINNED_KEYS: [&str; 2] = ["quadloop_version", "wall_time_s"];

fn golden_path(experiment: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(format!("sim-{experiment}.json"))
}

/// FNV-1a, 64 bits.
fn fnv1a(bytes: &[u8], mut hash: u64) -> u64 {
    for b in bytes {
        hash ^= u64::from(*b);
        hash = hash.wrapping_mul(0x0100_0000_01b3);
    }
    hash
}

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// The row count and, per column in file order, the digest of its cells (each followed by a
/// newline).
fn timeseries_digest(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let mut hashes = vec![FNV_OFFSET; header.len()];
    let mut rows = 0u64;
    for line in lines {
        rows += 1;
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), header.len(), "row {rows} has another width");
        for (hash, cell) in hashes.iter_mut().zip(cells) {
            *hash = fnv1a(b"\n", fnv1a(cell.as_bytes(), *hash));
        }
    }
    let columns: Map<String, Value> = header
        .iter()
        .zip(hashes)
        .map(|(name, h)| (name.to_string(), json!(format!("{h:016x}"))))
        .collect();
    json!({ "rows": rows, "columns": columns })
}

fn pinned_report(dir: &Path) -> Value {
    let mut report = common::report(dir);
    let object = report.as_object_mut().expect("report.json is an object");
    for key in UNPINNED_KEYS {
        assert!(object.remove(key).is_some(), "report.json has no {key}");
    }
    report
}

fn fly(experiment: &str) -> Value {
    let tmp = TempDir::new(&format!("golden-{experiment}"));
    let out = tmp.join("run");
    let o = quadloop(&[
        "sim",
        experiment,
        "--record",
        "all",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        o.status.success(),
        "sim {experiment}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    json!({
        "report": pinned_report(&out),
        "timeseries": timeseries_digest(&out.join("timeseries.csv")),
    })
}

/// Every leaf that differs, as `path: golden → now`.
fn differences(path: &str, golden: &Value, now: &Value, out: &mut Vec<String>) {
    match (golden, now) {
        (Value::Object(a), Value::Object(b)) => {
            for key in a.keys().chain(b.keys().filter(|k| !a.contains_key(*k))) {
                let (x, y) = (a.get(key), b.get(key));
                let sub = format!("{path}.{key}");
                match (x, y) {
                    (Some(x), Some(y)) => differences(&sub, x, y, out),
                    _ => out.push(format!("{sub}: {x:?} → {y:?}")),
                }
            }
        }
        _ if golden != now => out.push(format!("{path}: {golden} → {now}")),
        _ => {}
    }
}

#[test]
fn sim_outputs_of_the_papers_experiments_match_their_golden_copies() {
    let bless = std::env::var_os("QUADLOOP_BLESS").is_some();
    let mut failures = Vec::new();
    for experiment in EXPERIMENTS {
        let now = fly(experiment);
        let path = golden_path(experiment);
        if bless {
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            let text = serde_json::to_string_pretty(&now).unwrap() + "\n";
            std::fs::write(&path, text).unwrap();
            println!("{experiment}: golden copy written to {}", path.display());
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| {
            panic!(
                "{}: {e} (regenerate with QUADLOOP_BLESS=1, see this file's doc)",
                path.display()
            )
        });
        let golden: Value = serde_json::from_str(&text).unwrap();
        let mut diffs = Vec::new();
        differences(experiment, &golden, &now, &mut diffs);
        println!("{experiment}: {} differences", diffs.len());
        failures.extend(diffs);
    }
    assert!(
        failures.is_empty(),
        "sim outputs moved from their golden copies:\n{}",
        failures.join("\n")
    );
}
