//! `figures::mcap_log` on real `timeseries.csv` files: short built-in runs written by
//! `sim::simulate_to_dir`, converted, and read back with the `mcap` crate.

use figures::mcap_log::{write_mcap, Kind, Lands, Topic, COLUMNS};
use serde_json::Value;
use std::collections::{BTreeSet, HashMap};
use std::fs;
use std::path::{Path, PathBuf};

/// A fresh directory for one test, removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(test: &str) -> Self {
        let path =
            std::env::temp_dir().join(format!("quadloop-mcap-{test}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&path);
        fs::create_dir_all(&path).unwrap();
        Self(path)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

/// Runs built-in `scenario` for `duration` seconds into `dir/run`; returns the run directory,
/// without the `timeseries.mcap` that `sim` wrote, so that each test converts on its own.
fn simulate(scenario: &str, duration: f64, dir: &Path) -> PathBuf {
    let mut s = sim::scenarios::built_in(scenario).unwrap().unwrap();
    s.duration = duration;
    let (_, run) = sim::simulate_to_dir(&s, dir.join("run"), false, Default::default()).unwrap();
    fs::remove_file(run.join("timeseries.mcap")).unwrap();
    run
}

/// The CSV as a header and rows of fields.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header = reader.headers().unwrap().iter().map(String::from).collect();
    let rows = reader
        .records()
        .map(|r| r.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

/// The file's messages per topic, in file order, as (log time, publish time, sequence, JSON).
fn read_messages(mcap: &[u8]) -> HashMap<String, Vec<(u64, u64, u32, Value)>> {
    let mut by_topic: HashMap<String, Vec<_>> = HashMap::new();
    for message in mcap::MessageStream::new(mcap).unwrap() {
        let message = message.unwrap();
        let json: Value = serde_json::from_slice(&message.data).unwrap_or_else(|e| {
            panic!("{}: not JSON: {e}", message.channel.topic);
        });
        by_topic
            .entry(message.channel.topic.clone())
            .or_default()
            .push((
                message.log_time,
                message.publish_time,
                message.sequence,
                json,
            ));
    }
    by_topic
}

/// Where a header column lands, from the module's table.
fn lands(column: &str) -> Lands {
    COLUMNS
        .iter()
        .find(|c| c.name == column)
        .unwrap_or_else(|| panic!("column {column} is not in COLUMNS"))
        .lands
}

/// `/state` is `StateSample::from_truth` of each row's true q and q̇ (the `state` topic's
/// conversion, the frames crate), at every tick.
fn check_state_channel(
    header: &[String],
    rows: &[Vec<String>],
    messages: &[(u64, u64, u32, Value)],
    fields: &BTreeSet<String>,
) {
    let expected: BTreeSet<String> = [
        "x", "y", "z", "x_dot", "y_dot", "z_dot", "qw", "qx", "qy", "qz", "wx", "wy", "wz",
    ]
    .map(String::from)
    .into();
    assert_eq!(*fields, expected);
    let column = |name: &str| header.iter().position(|c| c == name).unwrap();
    let q = ["x", "y", "z", "phi", "theta", "psi"].map(column);
    let q_dot = ["x_dot", "y_dot", "z_dot", "phi_dot", "theta_dot", "psi_dot"].map(column);
    let (mut turned, mut tilted) = (false, false);
    for (r, row) in rows.iter().enumerate() {
        let value = |c: usize| row[c].parse::<f64>().unwrap();
        let truth = bus::TruthSample {
            position: q.map(value),
            velocity: q_dot.map(value),
            ..Default::default()
        };
        let state = bus::StateSample::from_truth(&truth, 0);
        let m = &messages[r].3;
        let got = |f: &str| m[f].as_f64().unwrap();
        assert_eq!(messages[r].2 as usize, r);
        assert_eq!([got("x"), got("y"), got("z")], state.position, "row {r}");
        assert_eq!([got("x_dot"), got("y_dot"), got("z_dot")], state.velocity);
        assert_eq!(
            [got("qw"), got("qx"), got("qy"), got("qz")],
            state.quaternion,
            "row {r}"
        );
        assert_eq!(
            [got("wx"), got("wy"), got("wz")],
            state.body_rates,
            "row {r}"
        );
        let norm: f64 = state.quaternion.iter().map(|c| c * c).sum();
        assert!((norm - 1.0).abs() < 1e-12, "row {r}: |q|² = {norm}");
        turned |= state.quaternion[0] < 1.0 - 1e-9;
        tilted |= truth.position[3..].iter().any(|a| a.abs() > 1e-6);
    }
    assert_eq!(turned, tilted, "the quaternion leaves identity when η does");
}

/// Converts `run`'s CSV and checks the MCAP file against it, value for value.
fn check_round_trip(run: &Path) -> Vec<String> {
    let csv_path = run.join("timeseries.csv");
    let mcap_path = run.join("timeseries.mcap");
    let summary = write_mcap(&csv_path, &mcap_path).unwrap();
    let (header, rows) = read_csv(&csv_path);
    assert!(!rows.is_empty());
    assert_eq!(summary.rows, rows.len() as u64);
    for (topic, count) in summary.messages {
        assert_eq!(count, rows.len() as u64, "{}", topic.name());
    }

    let bytes = fs::read(&mcap_path).unwrap();
    let file = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a summary section");
    let stats = file.stats.as_ref().unwrap();
    assert_eq!(stats.message_count, 5 * rows.len() as u64);
    assert_eq!(file.channels.len(), 5);
    let mut schema_fields: HashMap<String, BTreeSet<String>> = HashMap::new();
    for topic in Topic::ALL {
        let channel = file
            .channels
            .values()
            .find(|c| c.topic == topic.name())
            .unwrap_or_else(|| panic!("no channel {}", topic.name()));
        assert_eq!(channel.message_encoding, "json");
        assert_eq!(stats.channel_message_counts[&channel.id], rows.len() as u64);
        let schema = channel.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "jsonschema");
        assert_eq!(schema.name, topic.schema_name());
        let schema: Value = serde_json::from_slice(&schema.data).unwrap();
        assert_eq!(schema["type"], "object");
        let properties = schema["properties"].as_object().unwrap();
        for (field, property) in properties {
            let ty = &property["type"];
            assert!(
                *ty == serde_json::json!(["number", "null"]) || *ty == "boolean",
                "{field}: {ty}"
            );
            let description = property["description"].as_str().unwrap();
            assert!(description.starts_with('['), "{field}: {description}");
        }
        schema_fields.insert(topic.name().into(), properties.keys().cloned().collect());
    }

    // every column but t is one field of one channel, and the schemas hold nothing else
    let mut mapped: HashMap<String, BTreeSet<String>> = HashMap::new();
    assert_eq!(header[0], "t");
    for column in &header {
        match lands(column) {
            Lands::Time => assert_eq!(column, "t"),
            Lands::Field { topic, field, .. } => {
                let fresh = mapped
                    .entry(topic.name().into())
                    .or_default()
                    .insert(field.into());
                assert!(fresh, "{column}: {}.{field} is taken", topic.name());
            }
        }
    }
    // /state is derived from the truth, not a column's channel
    let state_fields = schema_fields.remove("/state").expect("a /state channel");
    assert_eq!(mapped, schema_fields);

    let messages = read_messages(&bytes);
    assert_eq!(messages.len(), 5);
    check_state_channel(&header, &rows, &messages["/state"], &state_fields);
    let messages: HashMap<_, _> = messages
        .into_iter()
        .filter(|(t, _)| t != "/state")
        .collect();
    for (topic, list) in &messages {
        assert_eq!(list.len(), rows.len(), "{topic}");
        let fields: BTreeSet<String> = list[0].3.as_object().unwrap().keys().cloned().collect();
        assert_eq!(fields, schema_fields[topic], "{topic}");
    }

    for (r, row) in rows.iter().enumerate() {
        let t: f64 = row[0].parse().unwrap();
        let time_ns = (t * 1e9).round() as u64;
        for list in messages.values() {
            let (log_time, publish_time, sequence, _) = list[r];
            assert_eq!((log_time, publish_time), (time_ns, time_ns));
            assert_eq!(sequence as usize, r, "sequence is the tick index");
            if r > 0 {
                assert!(log_time > list[r - 1].0);
            }
        }
        for (column, text) in header.iter().zip(row) {
            let Lands::Field { topic, field, kind } = lands(column) else {
                continue;
            };
            let value = &messages[topic.name()][r].3[field];
            match kind {
                Kind::Flag => {
                    assert_eq!(*value, Value::Bool(text == "1"), "row {r} {column}");
                }
                Kind::Number => {
                    let v: f64 = text.parse().unwrap();
                    if v.is_finite() {
                        assert_eq!(value.as_f64(), Some(v), "row {r} {column}");
                    } else {
                        assert!(value.is_null(), "row {r} {column}: {value}");
                    }
                }
            }
        }
    }

    // a spot check that does not go through the table
    let z = header.iter().position(|c| c == "z").unwrap();
    let r = rows.len() - 1;
    let truth_z = messages["/truth"][r].3["z"].as_f64().unwrap();
    assert_eq!(truth_z, rows[r][z].parse::<f64>().unwrap());
    assert!(
        truth_z > 0.1,
        "exp1 and exp3 have taken off by then: {truth_z}"
    );
    header
}

#[test]
fn exp1_converts_value_for_value() {
    let dir = TempDir::new("exp1");
    let header = check_round_trip(&simulate("exp1", 2.0, &dir.0));
    assert!(header.iter().any(|c| c == "gamma_z"));
}

/// exp3's height gains come from eq. (45): three gain columns for z instead of one.
#[test]
fn exp3_pair_gains_convert_value_for_value() {
    let dir = TempDir::new("exp3");
    let header = check_round_trip(&simulate("exp3", 2.0, &dir.0));
    for column in ["zeta_z", "omega_z", "pole_z", "gamma_x"] {
        assert!(header.iter().any(|c| c == column), "{column}");
    }
}

/// Rewrites one field of data row `row` (0-based) of the run's CSV.
fn edit_field(run: &Path, row: usize, column: &str, text: &str) {
    let path = run.join("timeseries.csv");
    let csv = fs::read_to_string(&path).unwrap();
    let mut lines: Vec<String> = csv.lines().map(String::from).collect();
    let index = lines[0].split(',').position(|c| c == column).unwrap();
    let mut fields: Vec<&str> = lines[row + 1].split(',').collect();
    fields[index] = text;
    lines[row + 1] = fields.join(",");
    fs::write(&path, lines.join("\n") + "\n").unwrap();
}

#[test]
fn nan_infinite_and_empty_numbers_become_null() {
    let dir = TempDir::new("nan");
    let run = simulate("exp1", 0.05, &dir.0);
    edit_field(&run, 3, "gamma_x", "NaN");
    edit_field(&run, 3, "u", "");
    edit_field(&run, 3, "dist_fx", "-inf");
    let mcap_path = run.join("timeseries.mcap");
    write_mcap(&run.join("timeseries.csv"), &mcap_path).unwrap();
    let messages = read_messages(&fs::read(&mcap_path).unwrap());
    let command = &messages["/command"][3].3;
    assert!(command["gamma_x"].is_null());
    assert!(command["u"].is_null());
    assert!(messages["/truth"][3].3["dist_fx"].is_null());
    assert!(messages["/command"][2].3["gamma_x"].is_f64());
}

/// Converts and expects an error: one line, naming the file, and no MCAP file or
/// temporary file left in the run directory.
fn expect_error(run: &Path) -> String {
    let csv_path = run.join("timeseries.csv");
    let before: BTreeSet<_> = fs::read_dir(run)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    let e = write_mcap(&csv_path, &run.join("timeseries.mcap")).unwrap_err();
    assert!(!e.contains('\n'), "{e}");
    assert!(e.starts_with(&format!("{}: ", csv_path.display())), "{e}");
    let after: BTreeSet<_> = fs::read_dir(run)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(before, after, "{e}");
    assert!(!run.join("timeseries.mcap").exists());
    e
}

#[test]
fn a_malformed_row_is_a_one_line_error_and_leaves_no_file() {
    let dir = TempDir::new("malformed");
    let run = simulate("exp1", 0.05, &dir.0);
    // data row 5 is line 7 of the file (the header is line 1)
    edit_field(&run, 5, "z_meas", "1.2.3");
    let e = expect_error(&run);
    assert!(
        e.ends_with(r#": line 7: column z_meas: not a number: "1.2.3""#),
        "{e}"
    );

    edit_field(&run, 5, "z_meas", "0");
    edit_field(&run, 9, "miss", "2");
    let e = expect_error(&run);
    assert!(
        e.ends_with(r#": line 11: column miss: a flag is 0 or 1, not "2""#),
        "{e}"
    );

    edit_field(&run, 9, "miss", "0");
    edit_field(&run, 20, "t", "-1");
    let e = expect_error(&run);
    assert!(e.contains(": line 22: column t: "), "{e}");
}

#[test]
fn a_short_row_is_a_one_line_error() {
    let dir = TempDir::new("short");
    let run = simulate("exp1", 0.05, &dir.0);
    let path = run.join("timeseries.csv");
    let mut csv = fs::read_to_string(&path).unwrap();
    csv.push_str("0.05,1,2\n");
    fs::write(&path, csv).unwrap();
    let e = expect_error(&run);
    let fields = fs::read_to_string(&path)
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .split(',')
        .count();
    assert!(
        e.ends_with(&format!(": line 52: 3 fields, the header has {fields}")),
        "{e}"
    );
}

#[test]
fn a_bad_header_names_the_column() {
    let dir = TempDir::new("header");
    let run = simulate("exp1", 0.05, &dir.0);
    let path = run.join("timeseries.csv");
    let good = fs::read_to_string(&path).unwrap();

    fs::write(&path, good.replacen("x_meas", "x_measured", 1)).unwrap();
    let e = expect_error(&run);
    assert!(
        e.ends_with(r#": header: unknown column "x_measured""#),
        "{e}"
    );

    fs::write(&path, good.replacen(",mass,", ",z,", 1)).unwrap();
    let e = expect_error(&run);
    assert!(e.ends_with(r#": header: column "z" appears twice"#), "{e}");

    fs::write(&path, good.replacen(",gamma_z,", ",zeta_z,", 1)).unwrap();
    let e = expect_error(&run);
    assert!(
        e.ends_with(": header: the gain columns of axis z are [zeta_z]; expected [gamma_z] or [zeta_z omega_z pole_z]"),
        "{e}"
    );

    // a dropped column shortens the header: the rows no longer fit it either, but the
    // header is read first
    let header = good.lines().next().unwrap().replacen(",mass,", ",", 1);
    fs::write(&path, format!("{header}\n")).unwrap();
    let e = expect_error(&run);
    assert!(e.ends_with(": header: missing columns mass"), "{e}");

    fs::write(&path, "").unwrap();
    let e = expect_error(&run);
    assert!(e.ends_with(": header: empty: no header"), "{e}");
}

/// A failed conversion keeps the file a good one wrote before.
#[test]
fn a_failed_conversion_keeps_the_previous_file() {
    let dir = TempDir::new("keep");
    let run = simulate("exp1", 0.05, &dir.0);
    let mcap_path = run.join("timeseries.mcap");
    write_mcap(&run.join("timeseries.csv"), &mcap_path).unwrap();
    let good = fs::read(&mcap_path).unwrap();
    edit_field(&run, 5, "x", "x");
    assert!(write_mcap(&run.join("timeseries.csv"), &mcap_path).is_err());
    assert_eq!(fs::read(&mcap_path).unwrap(), good);
    let names: Vec<_> = fs::read_dir(&run)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(
        !names.iter().any(|n| n.to_string_lossy().ends_with(".tmp")),
        "{names:?}"
    );
}

/// A whole 45 s exp1 run (45 000 rows): run with `cargo test --release -p figures --test
/// mcap -- --ignored --nocapture`; prints the sizes and the time.
#[test]
#[ignore = "a 45 s simulation; a measurement, in release"]
fn exp1_whole_run_converts_and_prints_its_time() {
    let dir = TempDir::new("exp1-whole");
    let run = simulate("exp1", 45.0, &dir.0);
    let csv_path = run.join("timeseries.csv");
    let mcap_path = run.join("timeseries.mcap");
    let start = std::time::Instant::now();
    let summary = write_mcap(&csv_path, &mcap_path).unwrap();
    let elapsed = start.elapsed();
    let csv_size = fs::metadata(&csv_path).unwrap().len();
    let mcap_size = fs::metadata(&mcap_path).unwrap().len();
    println!(
        "{} rows: timeseries.csv {csv_size} B, timeseries.mcap {mcap_size} B, converted in {elapsed:?}",
        summary.rows
    );
    assert_eq!(summary.rows, 45_000);
}
