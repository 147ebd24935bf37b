//! The suite file as written (docs/test-suites.md, "The suite file"): `[suite]`, then one
//! `[[case]]` per entry, each with its overrides, `[[case.faults]]`, `[[case.expect]]`,
//! `[case.matrix]` and `[case.monte_carlo]`.
//!
//! Unknown keys and wrong types are rejected with the dotted path of the key
//! (`case[2].expect[0].maxx`). The matrix and the Monte Carlo tables are read a second time,
//! from the document itself, to keep their keys in file order and their values as written:
//! both go into case ids.

use scenario::faults::Fault;
use scenario::{parse_toml, Fidelity, GainsMode, PlantModel};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteFile {
    pub suite: SuiteHeader,
    #[serde(default, rename = "case")]
    pub cases: Vec<CaseEntry>,
}

/// `[suite]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteHeader {
    pub name: String,
    /// One line for the summary.
    #[serde(default)]
    pub description: String,
    /// Cases run at once [default: the number of cores]; `--jobs` overrides it.
    pub jobs: Option<usize>,
    /// Seeds the draws of `{ uniform = … }` and `{ scale = … }` values.
    #[serde(default)]
    pub seed: u64,
}

/// How a case is flown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ClockName {
    /// In-process, as `quadloop sim`: no processes, no latency.
    Sim,
    /// `quadloop run --clock lockstep`: the processes, as fast as they go.
    Lockstep,
    /// `quadloop run --clock realtime`: the processes at 1 kHz, one case at a time.
    Realtime,
}

impl ClockName {
    pub const fn name(self) -> &'static str {
        match self {
            ClockName::Sim => "sim",
            ClockName::Lockstep => "lockstep",
            ClockName::Realtime => "realtime",
        }
    }
}

/// A case's verdict: its required expectations all held, or not.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    #[default]
    Pass,
    Fail,
}

impl Verdict {
    pub const fn name(self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Fail => "fail",
        }
    }
}

/// One `[[case]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseEntry {
    pub name: String,
    /// One line for the summary.
    #[serde(default)]
    pub description: String,
    /// A built-in scenario name or a path, relative to the suite file; absent for a
    /// replay, which flies its recording's.
    #[serde(default)]
    pub scenario: String,
    /// A recorded run directory, relative to the suite file, to fly again in lockstep with
    /// its timing (`quadloop run --replay-timing`, docs/replay.md).
    pub replay: Option<PathBuf>,
    /// [default: `lockstep` with a `launch` file, else `sim`].
    pub clock: Option<ClockName>,
    pub duration: Option<f64>,
    pub gains: Option<GainsMode>,
    pub fidelity: Option<Fidelity>,
    /// `plant.model`: "paper" or "rigid-body" (`--model`).
    pub model: Option<PlantModel>,
    pub seed: Option<u64>,
    /// A weights file (`quadloop tune`), relative to the suite file.
    pub weights: Option<PathBuf>,
    /// `quadloop run --wait`.
    pub wait: Option<String>,
    /// `quadloop run --rt`.
    pub rt: Option<String>,
    /// `quadloop run --transport`.
    pub transport: Option<String>,
    /// The launch file of `quadloop run --launch`, relative to the suite file.
    pub launch: Option<PathBuf>,
    #[serde(default)]
    pub tags: Vec<String>,
    /// [s] of wall time before the case is stopped and counted an error.
    pub timeout: Option<f64>,
    #[serde(default)]
    pub expect_verdict: Verdict,
    /// Added to the scenario's own fault plan.
    #[serde(default)]
    pub faults: Vec<Fault>,
    #[serde(default)]
    pub expect: Vec<ExpectEntry>,
    /// Read again, in order, by [`ordered_table`]; accepted here whatever its keys.
    #[serde(default)]
    pub matrix: toml::Table,
    #[serde(default)]
    pub monte_carlo: Option<toml::Table>,
}

/// One `[[case.expect]]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExpectEntry {
    /// A path into `report.json`: `metrics.rms_error.z`, `faults[0].recovery_time_s`.
    pub metric: String,
    pub equals: Option<toml::Value>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// [s] simulated, inclusive: the metric from the ticks of this window only.
    #[serde(default, deserialize_with = "two_times")]
    pub window: Option<[f64; 2]>,
    #[serde(default = "yes")]
    pub required: bool,
}

fn yes() -> bool {
    true
}

/// `[t1, t2]`, refusing a list of any other length (a fixed-size array would take the
/// first two of three).
fn two_times<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<[f64; 2]>, D::Error> {
    let times = Vec::<f64>::deserialize(d)?;
    <[f64; 2]>::try_from(times.as_slice())
        .map(Some)
        .map_err(|_| serde::de::Error::invalid_length(times.len(), &"two times, [t1, t2]"))
}

/// A suite file read and parsed, with its directory (paths in it are relative to it).
pub struct Loaded {
    pub path: PathBuf,
    pub dir: PathBuf,
    pub file: SuiteFile,
    /// The file's text, for [`ordered_table`].
    pub text: String,
    /// The text's 64-bit FNV-1a, in hex: which suite file this is, wherever it lies.
    pub digest: String,
}

/// Reads and parses `path`; the error is one line naming the file, the key and the value.
pub fn load(path: &Path) -> Result<Loaded, String> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| format!("{origin}: cannot read: {e}"))?;
    let file: SuiteFile = parse_toml(&text, &origin).map_err(|e| e.to_string())?;
    if file.cases.is_empty() {
        return Err(format!(
            "{origin}: case: no [[case]]: a suite flies at least one case"
        ));
    }
    let dir = path
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."));
    Ok(Loaded {
        path: path.to_path_buf(),
        dir,
        file,
        digest: format!("{:016x}", fnv1a(&text)),
        text,
    })
}

/// One key of a matrix or Monte Carlo table, in file order.
#[derive(Debug, Clone)]
pub struct WrittenEntry {
    /// The key, unquoted: `vehicle.mass`.
    pub key: String,
    /// The value.
    pub value: toml::Value,
    /// For an array, each element as written (`1.10` stays `1.10`).
    pub elements_as_written: Vec<String>,
}

/// The entries of `case[index].<table>` in file order; empty if the table is absent. A
/// dotted key written without quotes (`vehicle.mass = [0.9, 1.1]`, which TOML reads as a
/// table `vehicle` holding `mass`) or a sub-table header is the same key as the quoted one.
/// The error names the key that holds no value (an array of tables). `text` is the suite
/// file, which [`load`] has parsed already.
pub fn ordered_table(text: &str, index: usize, table: &str) -> Result<Vec<WrittenEntry>, String> {
    let document: toml_edit::DocumentMut = text.parse().map_err(|e| one_line(&format!("{e}")))?;
    let Some(entries) = case_table(&document, index, table) else {
        return Ok(Vec::new());
    };
    let mut flat = Vec::new();
    flatten(entries, "", &mut flat)?;
    // in file order: TOML groups the dotted keys that share a first part under it
    let spanned = toml_edit::ImDocument::parse(text).map_err(|e| one_line(&format!("{e}")))?;
    let mut positions = std::collections::BTreeMap::new();
    if let Some(entries) = case_table(&spanned, index, table) {
        key_positions(entries, "", &mut positions);
    }
    flat.sort_by_key(|e| positions.get(&e.key).copied().unwrap_or(usize::MAX));
    Ok(flat)
}

/// `case[index].<table>` of a parsed suite file.
fn case_table<'a>(
    document: &'a toml_edit::Table,
    index: usize,
    table: &str,
) -> Option<&'a dyn toml_edit::TableLike> {
    document
        .get("case")
        .and_then(|c| c.as_array_of_tables())
        .and_then(|cases| cases.get(index))
        .and_then(|case| case.get(table))
        .and_then(|t| t.as_table_like())
}

/// Where each flattened key of `table` starts in the file (its last part's span).
fn key_positions(
    table: &dyn toml_edit::TableLike,
    prefix: &str,
    positions: &mut std::collections::BTreeMap<String, usize>,
) {
    for (name, item) in table.iter() {
        let key = format!("{prefix}{name}");
        if let Some(sub) = item.as_table() {
            key_positions(sub, &format!("{key}."), positions);
        } else if let Some(start) = table
            .get_key_value(name)
            .and_then(|(k, _)| k.span())
            .map(|span| span.start)
        {
            positions.insert(key, start);
        }
    }
}

/// The values of `table` under `prefix`, sub-tables' keys joined to theirs with dots.
fn flatten(
    table: &dyn toml_edit::TableLike,
    prefix: &str,
    flat: &mut Vec<WrittenEntry>,
) -> Result<(), String> {
    for (key, item) in table.iter() {
        let key = format!("{prefix}{key}");
        if let Some(sub) = item.as_table() {
            flatten(sub, &format!("{key}."), flat)?;
            continue;
        }
        let value = item
            .as_value()
            .ok_or_else(|| format!("{key:?}: an array of tables, not a value"))?;
        let elements_as_written = match value.as_array() {
            Some(array) => array.iter().map(written).collect(),
            None => Vec::new(),
        };
        let value = to_value(value).ok_or_else(|| format!("{key:?}: {value}: not a value"))?;
        flat.push(WrittenEntry {
            key,
            value,
            elements_as_written,
        });
    }
    Ok(())
}

/// A value as the file writes it, without the whitespace around it; a string without its
/// quotes (`gains=fixed`, not `gains="fixed"`).
fn written(value: &toml_edit::Value) -> String {
    if let Some(text) = value.as_str() {
        return text.to_string();
    }
    let mut value = value.clone();
    value.decor_mut().clear();
    value.to_string()
}

/// A document value as a `toml` value.
fn to_value(value: &toml_edit::Value) -> Option<toml::Value> {
    let mut value = value.clone();
    value.decor_mut().clear();
    let text = format!("v = {value}");
    let mut table: toml::Table = toml::from_str(&text).ok()?;
    table.remove("v")
}

/// A multi-line message on one line.
pub fn one_line(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// 64-bit FNV-1a: a stable hash of a draw's name, and of a suite file's text
/// (`results.json`'s `suite_digest`); the standard library's is not stable.
pub fn fnv1a(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matrix_keys_keep_file_order_and_values_as_written() {
        let text = r#"
[suite]
name = "s"

[[case]]
name = "a"
scenario = "exp1"
[case.matrix]
seed = [3, 1]
"vehicle.mass" = [0.90, 1.1]
"controller.tilt_limit" = [0.5]
"#;
        let entries = ordered_table(text, 0, "matrix").unwrap();
        let keys: Vec<&str> = entries.iter().map(|e| e.key.as_str()).collect();
        assert_eq!(keys, ["seed", "vehicle.mass", "controller.tilt_limit"]);
        assert_eq!(entries[1].elements_as_written, ["0.90", "1.1"]);
        assert_eq!(
            entries[0].value,
            toml::Value::Array(vec![3.into(), 1.into()])
        );
        assert!(ordered_table(text, 0, "monte_carlo").unwrap().is_empty());
        assert!(ordered_table(text, 1, "matrix").unwrap().is_empty());
    }

    /// TOML reads an unquoted dotted key as a table: it is the same key as the quoted one.
    #[test]
    fn unquoted_dotted_keys_are_the_quoted_ones() {
        let text = r#"
[[case]]
name = "a"
[case.matrix]
vehicle.mass = [0.9, 1.1]
[case.monte_carlo]
samples = 2
plant.mass_factor = { uniform = [0.9, 1.1] }
"#;
        let matrix = ordered_table(text, 0, "matrix").unwrap();
        assert_eq!(matrix[0].key, "vehicle.mass");
        // dotted keys that share a first part stay in file order, not grouped under it
        let grouped =
            "[[case]]\n[case.matrix]\nvehicle.mass = [1.0]\nseed = [1]\nvehicle.arm = [0.2]\n";
        let keys: Vec<String> = ordered_table(grouped, 0, "matrix")
            .unwrap()
            .into_iter()
            .map(|e| e.key)
            .collect();
        assert_eq!(keys, ["vehicle.mass", "seed", "vehicle.arm"]);
        assert_eq!(matrix[0].elements_as_written, ["0.9", "1.1"]);
        let drawn = ordered_table(text, 0, "monte_carlo").unwrap();
        let keys: Vec<&str> = drawn.iter().map(|e| e.key.as_str()).collect();
        assert_eq!(keys, ["samples", "plant.mass_factor"]);
        assert!(drawn[1].value.is_table());
    }
}
