//! A real-time run's timing replayed in lockstep (issue 29, docs/replay.md): a run with
//! misses and overruns made on purpose (a stalled controller, a stalled plant) re-flies
//! bit-identically, joined on `t` column by column; a recording tampered with in one field
//! is refused or reported as drifting; a flag that would change the flight is refused.

mod common;

use common::*;
use std::collections::BTreeMap;
use std::path::Path;

/// A 50 ms controller stall (misses, skipped samples, coasting) and a 30 ms plant stall
/// (overruns integrated on the held command).
const STALLS: &str = r#"
[[faults]]
kind = "stall"
process = "controller"
at = 1.0
duration = 0.05

[[faults]]
kind = "stall"
process = "plant"
at = 2.0
duration = 0.03
"#;

/// `timeseries.csv` as rows keyed by `t`, each a map of column to text.
fn rows(dir: &Path) -> BTreeMap<String, BTreeMap<String, String>> {
    let mut reader = csv::Reader::from_path(dir.join("timeseries.csv")).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            let row: BTreeMap<String, String> = header
                .iter()
                .cloned()
                .zip(r.iter().map(String::from))
                .collect();
            (row["t"].clone(), row)
        })
        .collect()
}

/// Flies exp1 for 4 s in real time with the stalls into `dir/rt`.
fn recorded_run(dir: &TempDir) -> std::path::PathBuf {
    let scenario = exp1_with(dir, STALLS);
    let run = dir.join("rt");
    let o = quadloop(&[
        "run",
        scenario.to_str().unwrap(),
        "--duration",
        "4",
        "--no-plots",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert!(run.join("report.json").is_file(), "{}", text(&o.stderr));
    run
}

fn replay(recording: &Path, out: &Path) -> std::process::Output {
    quadloop(&[
        "run",
        "--replay-timing",
        recording.to_str().unwrap(),
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ])
}

#[test]
fn a_real_time_run_with_misses_and_overruns_replays_bit_identically() {
    let _serial = serial();
    let dir = TempDir::new("replay-identical");
    let run = recorded_run(&dir);
    let recorded = report(&run);
    let (misses, overruns) = (
        recorded["deadline_misses"].as_u64().unwrap(),
        recorded["overruns"].as_u64().unwrap(),
    );
    println!(
        "recorded: {} misses, {overruns} overruns: {}",
        misses, recorded["outcome"]
    );
    assert!(
        misses >= 20,
        "a 50 ms controller stall makes misses: {misses}"
    );
    assert!(
        overruns >= 10,
        "a 30 ms plant stall makes overruns: {overruns}"
    );
    let timing = std::fs::read_to_string(run.join("timing.csv")).unwrap();
    assert!(
        timing.lines().count() < 1000,
        "timing.csv holds the events only"
    );

    let out = dir.join("replay");
    let o = replay(&run, &out);
    let replayed = report(&out);
    assert_eq!(
        replayed["replay"]["identical"],
        true,
        "{}\n{}",
        replayed["replay"],
        text(&o.stderr)
    );
    assert_eq!(
        o.status.code(),
        recorded_exit(&recorded),
        "{}",
        text(&o.stderr)
    );
    assert_eq!(replayed["clock"], "lockstep");

    // column by column, joined on t, independently of the product's own comparison
    let (a, b) = (rows(&run), rows(&out));
    assert_eq!(
        a.len() as u64,
        recorded["tick_accounting"]["recorded"].as_u64().unwrap()
    );
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (t, row) in &a {
        for (column, value) in row {
            assert_eq!(&b[t][column], value, "t = {t}: {column}");
        }
    }
    assert_eq!(recorded["tick_accounting"], replayed["tick_accounting"]);
    assert_eq!(metric_bits(&recorded), metric_bits(&replayed));
    assert_eq!(recorded["deadline_misses"], replayed["deadline_misses"]);
    assert_eq!(recorded["overruns"], replayed["overruns"]);

    // a replay is a suite case: the recording becomes a regression test
    replay_as_a_suite_case(&dir, &run, &recorded);
}

/// A suite of two replay cases of `run`: one that expects what the recording did, and passes;
/// one that expects otherwise, and fails; and a case that sets a key the recording decides,
/// refused.
fn replay_as_a_suite_case(dir: &TempDir, run: &Path, recorded: &serde_json::Value) {
    let misses = recorded["deadline_misses"].as_u64().unwrap();
    let suite = dir.join("suite.toml");
    let outcome = recorded["vehicle_outcome"].as_str().unwrap();
    std::fs::write(
        &suite,
        format!(
            r#"[suite]
name = "replays"

[[case]]
name = "as-recorded"
replay = "rt"
expect = [
  {{ metric = "outcome", equals = "{outcome}" }},
  {{ metric = "replay.identical", equals = true }},
  {{ metric = "deadline_misses", equals = {misses} }},
]

[[case]]
name = "fewer-misses"
replay = "rt"
expect = [{{ metric = "deadline_misses", max = {} }}]
"#,
            misses / 2
        ),
    )
    .unwrap();
    assert!(run.ends_with("rt"));
    let out = dir.join("suite-out");
    let o = quadloop(&[
        "test",
        suite.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let status = |id: &str| {
        results["cases"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["id"] == id)
            .map(|c| c["status"].clone())
    };
    assert_eq!(status("as-recorded"), Some("passed".into()), "{results}");
    assert_eq!(status("fewer-misses"), Some("failed".into()), "{results}");
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));

    let bad = dir.join("bad-suite.toml");
    std::fs::write(
        &bad,
        "[suite]\nname = \"bad\"\n\n[[case]]\nname = \"longer\"\nreplay = \"rt\"\nduration = 9.0\n",
    )
    .unwrap();
    let o = quadloop(&[
        "test",
        bad.to_str().unwrap(),
        "--out",
        dir.join("bad-out").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("duration: a replay takes it from its recording"),
        "{}",
        text(&o.stderr)
    );
}

/// The exit code of a faithful replay of `r`: `run`'s for what the vehicle did.
fn recorded_exit(r: &serde_json::Value) -> Option<i32> {
    Some(if r["vehicle_outcome"] == "completed" {
        0
    } else {
        1
    })
}

#[test]
fn a_recording_tampered_with_is_refused_or_drifts_loudly() {
    let _serial = serial();
    let dir = TempDir::new("replay-tampered");
    let run = recorded_run(&dir);
    let copy = |name: &str| {
        let to = dir.join(name);
        std::fs::create_dir_all(&to).unwrap();
        for f in [
            "report.json",
            "scenario.toml",
            "timing.csv",
            "timeseries.csv",
        ] {
            std::fs::copy(run.join(f), to.join(f)).unwrap();
        }
        to
    };

    // one `skipped` row moved to the tick after: the counts still agree, the flight not
    let moved = copy("moved");
    let timing = std::fs::read_to_string(moved.join("timing.csv")).unwrap();
    let row = timing
        .lines()
        .find(|l| l.ends_with(",skipped"))
        .expect("the stall skipped samples")
        .to_string();
    let k: u64 = row.split(',').next().unwrap().parse().unwrap();
    let tampered = timing.replacen(&format!("{row}\n"), &format!("{},skipped\n", k + 400), 1);
    std::fs::write(moved.join("timing.csv"), tampered).unwrap();
    let out = dir.join("replay-moved");
    let o = replay(&moved, &out);
    let r = report(&out);
    println!("moved {row}: {}", r["outcome_reason"]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    assert_eq!(r["outcome"], "replay_drifted");
    let drift = &r["replay"]["drift"];
    assert!(drift["tick"].as_u64().unwrap() <= k + 400, "{drift}");
    assert!(text(&o.stderr).contains("the replay drifted from its recording at tick"));

    // a count that disagrees, another version, a missing part: refused, one line, exit 2
    let held = copy("held-count");
    let timing = std::fs::read_to_string(held.join("timing.csv")).unwrap();
    let first_held = timing
        .lines()
        .find(|l| l.ends_with(",held"))
        .unwrap()
        .to_string();
    std::fs::write(
        held.join("timing.csv"),
        timing.replacen(&format!("{first_held}\n"), "", 1),
    )
    .unwrap();
    let version = copy("version");
    let mut r = report(&version);
    r["quadloop_version"] = "0.0.1".into();
    std::fs::write(version.join("report.json"), r.to_string()).unwrap();
    let missing = copy("missing");
    std::fs::remove_file(missing.join("timing.csv")).unwrap();
    for (dir_name, expected) in [
        (&held, "the run directory's parts disagree"),
        (&version, "quadloop_version: \"0.0.1\""),
        (&missing, "timing.csv: missing"),
    ] {
        let o = replay(dir_name, &dir.join("never"));
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(expected), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
    assert!(
        !dir.join("never").exists(),
        "a refused replay writes nothing"
    );

    // what decides the flight comes from the recording
    let o = quadloop(&[
        "run",
        "--replay-timing",
        run.to_str().unwrap(),
        "--duration",
        "3",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("--duration"),
        "{}",
        text(&o.stderr)
    );
}

/// A foreign controller, the Python PD example, replayed with the launch file its run
/// named: the report says whether its commands came out the same, and where they first
/// differed if not. The bench never finishes such a replay quietly with other numbers.
#[test]
fn a_foreign_controller_is_replayed_and_its_differences_are_named() {
    let _serial = serial();
    let venv = python_venv();
    let dir = TempDir::new("replay-foreign");
    let scenario = exp1_with(
        &dir,
        "[[faults]]\nkind = \"stall\"\nprocess = \"controller\"\nat = 1.0\nduration = 0.03\n",
    );
    let launch = repo_root().join("examples/python/pd.toml");
    let run = dir.join("rt");
    let o = run_with_venv(
        &venv,
        &[
            "run",
            scenario.to_str().unwrap(),
            "--duration",
            "3",
            "--no-plots",
            "--launch",
            launch.to_str().unwrap(),
            "--out",
            run.to_str().unwrap(),
        ],
    );
    let recorded = report(&run);
    println!(
        "recorded: {}, {} misses: {}",
        recorded["outcome"],
        recorded["deadline_misses"],
        text(&o.stderr)
    );
    assert!(
        recorded["settings"]["launch_file"]
            .as_str()
            .is_some_and(|p| p.ends_with("examples/python/pd.toml")),
        "{}",
        recorded["settings"]
    );
    let out = dir.join("replay");
    let o = run_with_venv(
        &venv,
        &[
            "run",
            "--replay-timing",
            run.to_str().unwrap(),
            "--no-plots",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    let replayed = report(&out);
    let finding = &replayed["replay"];
    println!("replay: {}: {finding}", replayed["outcome"]);
    assert_eq!(
        replayed["settings"]["controller"],
        recorded["settings"]["controller"]
    );
    match finding["identical"].as_bool() {
        Some(true) => {
            assert_eq!(replayed["outcome"], recorded["vehicle_outcome"]);
            assert_eq!(metric_bits(&recorded), metric_bits(&replayed));
        }
        Some(false) => {
            assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
            assert_eq!(replayed["outcome"], "replay_drifted");
            let column = finding["drift"]["column"].as_str().unwrap();
            assert!(!column.is_empty(), "{finding}");
            assert!(text(&o.stderr).contains(column), "{}", text(&o.stderr));
        }
        None => panic!("no replay finding: {replayed}"),
    }
}
