//! `quadloop test SUITE.toml`: verdicts, exit codes, junit.xml against the shipped XSD,
//! summaries, shards and merge, bad suites, lockstep against its sim twin, Ctrl-C.

mod common;

use common::{junit::validate_junit, serial, text, TempDir, BIN};
use serde_json::Value;
use std::fs;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn write(dir: &TempDir, name: &str, body: &str) -> String {
    let path = dir.join(name);
    fs::write(&path, body).unwrap();
    path.display().to_string()
}

fn test(args: &[&str]) -> Output {
    Command::new(BIN)
        .arg("test")
        .args(args)
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

/// Runs `suite` into `dir/out`, which it returns with the output; the exit code must be `code`.
fn campaign(dir: &TempDir, suite: &str, code: i32) -> (std::path::PathBuf, Output) {
    let out = dir.join("out");
    let o = test(&[suite, "--out", out.to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(code),
        "{}{}",
        text(&o.stdout),
        text(&o.stderr)
    );
    (out, o)
}

fn results(out: &Path) -> Value {
    serde_json::from_str(&fs::read_to_string(out.join("results.json")).unwrap()).unwrap()
}

fn case<'a>(results: &'a Value, id: &str) -> &'a Value {
    results["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["id"] == id)
        .unwrap_or_else(|| panic!("no case {id}"))
}

/// Four sim cases of a matrix, a negative test, an optional expectation that fails and a
/// window: everything passes (exit 0), junit.xml is valid and plain, summaries have the table
/// and the matrix's distribution, and passed cases keep only their report.
const PASSING: &str = r#"
[suite]
name = "passing"
seed = 5

[[case]]
name = "hover"
scenario = "exp1"
duration = 4.0
tags = ["quick"]
[case.matrix]
"vehicle.mass" = [0.90, 1.1]
"controller.tilt_limit" = [0.4, 0.5]
[[case.expect]]
metric = "metrics.rms_error.z"
max = 0.5
[[case.expect]]
metric = "metrics.itae.z"
window = [1.0, 4.0]
min = 0.0
max = 10.0
[[case.expect]]
metric = "metrics.max_error.x"
max = 1e-9
required = false

[[case]]
name = "too-strict"
scenario = "exp1"
duration = 3.0
expect_verdict = "fail"
[[case.expect]]
metric = "metrics.rms_error.z"
max = 1e-6
"#;

#[test]
fn a_passing_suite_exits_0_with_valid_junit_summaries_and_reports_only() {
    let dir = TempDir::new("suite-passing");
    let suite = write(&dir, "suite.toml", PASSING);
    let (out, o) = campaign(&dir, &suite, 0);
    let stdout = text(&o.stdout);
    assert_eq!(
        stdout.lines().filter(|l| l.starts_with("passed ")).count(),
        5,
        "{stdout}"
    );

    let junit = fs::read_to_string(out.join("junit.xml")).unwrap();
    validate_junit(&junit).unwrap();
    let doc = roxmltree::Document::parse(&junit).unwrap();
    assert_eq!(doc.root_element().tag_name().name(), "testsuites");
    let cases: Vec<_> = doc
        .descendants()
        .filter(|n| n.has_tag_name("testcase"))
        .collect();
    assert_eq!(cases.len(), 5);
    for c in &cases {
        assert!(
            !c.children()
                .any(|n| n.has_tag_name("failure") || n.has_tag_name("error")),
            "a passed case has no failure or error: {c:?}"
        );
    }
    let strict = cases
        .iter()
        .find(|c| c.attribute("name") == Some("too-strict"))
        .unwrap();
    let said = strict
        .children()
        .find(|n| n.has_tag_name("system-out"))
        .unwrap()
        .text()
        .unwrap();
    assert!(
        said.contains("failed, as the case expects: metrics.rms_error.z"),
        "{said}"
    );
    assert!(junit.contains(
        "name=\"hover[vehicle.mass=0.90,controller.tilt_limit=0.4].vehicle.mass\" value=\"0.90\""
    ));
    assert!(junit.contains("name=\"too-strict.run_dir\" value=\"cases/too-strict\""));

    let r = results(&out);
    let c = case(&r, "hover[vehicle.mass=1.1,controller.tilt_limit=0.5]");
    assert_eq!(c["status"], "passed");
    assert_eq!(
        c["expectations"][3]["held"], false,
        "the optional one failed"
    );
    let window = c["expectations"][2]["actual"].as_f64().unwrap();
    let whole = fs::read_to_string(
        out.join("cases/hover[vehicle.mass=1.1,controller.tilt_limit=0.5]/report.json"),
    )
    .unwrap();
    let whole: Value = serde_json::from_str(&whole).unwrap();
    assert!(window > 0.0 && window < whole["metrics"]["itae"]["z"].as_f64().unwrap());
    let kept: Vec<String> = fs::read_dir(out.join("cases/too-strict"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        kept.contains(&"report.json".to_string()) && !kept.contains(&"timeseries.csv".to_string()),
        "{kept:?}"
    );

    let md = fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(
        md.contains("**5 cases: 5 passed, 0 failed, 0 errors, 0 skipped**"),
        "{md}"
    );
    assert!(
        md.contains("| hover | `metrics.rms_error.z` | ≤ 0.5 |"),
        "{md}"
    );
    assert!(
        md.contains("| hover | `metrics.max_error.x` | ≤ 1e-9 |") && md.contains("0/4 (0 %)"),
        "{md}"
    );
    let html = fs::read_to_string(out.join("summary.html")).unwrap();
    assert!(html.contains("<table>") && html.contains("data:image/png;base64,"));
    // each histogram is named after its case and figure, numbered as drawn
    let mut plots: Vec<String> = fs::read_dir(out.join("plots"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|n| n.ends_with(".png"))
        .collect();
    plots.sort();
    assert_eq!(
        plots[0], "spread-001-hover-metrics.rms_error.z.png",
        "{plots:?}"
    );
    assert!(plots.iter().all(|p| p.contains("-hover-")), "{plots:?}");
}

/// A required expectation that fails (in sim and in lockstep), a case that passes when it
/// was to fail, and a case that times out: three failures, one error, exit 1; the failed
/// cases keep their time series and figures (a lockstep child writes only its report, the
/// runner draws the rest for a case it keeps).
#[test]
fn failures_and_errors_are_told_apart_and_exit_1() {
    let _serial = serial();
    let dir = TempDir::new("suite-failing");
    let suite = write(
        &dir,
        "suite.toml",
        r#"
[suite]
name = "failing"

[[case]]
name = "strict"
scenario = "exp1"
duration = 2.0
[[case.expect]]
metric = "metrics.rms_error.z"
max = 1e-6

[[case]]
name = "strict-lockstep"
scenario = "exp1"
clock = "lockstep"
duration = 2.0
[[case.expect]]
metric = "metrics.rms_error.z"
max = 1e-6

[[case]]
name = "wrongly-fine"
scenario = "exp1"
duration = 2.0
expect_verdict = "fail"

[[case]]
name = "slow"
scenario = "exp1"
clock = "lockstep"
duration = 40.0
timeout = 0.5
"#,
    );
    let (out, _) = campaign(&dir, &suite, 1);
    let junit = fs::read_to_string(out.join("junit.xml")).unwrap();
    validate_junit(&junit).unwrap();
    assert!(
        junit.contains("<testsuites name=\"failing\" tests=\"4\" failures=\"3\" errors=\"1\""),
        "{junit}"
    );
    let doc = roxmltree::Document::parse(&junit).unwrap();
    let kinds = |name: &str| -> Vec<String> {
        let c = doc
            .descendants()
            .find(|n| n.has_tag_name("testcase") && n.attribute("name") == Some(name))
            .unwrap();
        c.children()
            .filter(|n| n.has_tag_name("failure") || n.has_tag_name("error"))
            .map(|n| {
                format!(
                    "{}:{}",
                    n.tag_name().name(),
                    n.attribute("type").unwrap_or("")
                )
            })
            .collect()
    };
    assert_eq!(kinds("strict"), ["failure:expectation"]);
    assert_eq!(kinds("strict-lockstep"), ["failure:expectation"]);
    assert_eq!(kinds("wrongly-fine"), ["failure:verdict"]);
    assert_eq!(kinds("slow"), ["error:timeout"]);
    assert!(
        junit.contains("metrics.rms_error.z = "),
        "actual against expected"
    );
    let r = results(&out);
    assert_eq!(case(&r, "strict")["artefacts_kept"], true);
    assert!(out.join("cases/strict/timeseries.csv").is_file());
    assert!(out.join("cases/strict/position.png").is_file());
    assert_eq!(case(&r, "strict-lockstep")["artefacts_kept"], true);
    for file in [
        "timeseries.csv",
        "timeseries.mcap",
        "report.html",
        "position.png",
    ] {
        assert!(
            out.join("cases/strict-lockstep").join(file).is_file(),
            "a kept lockstep case has its {file}"
        );
    }
    assert!(
        out.join("cases/slow/report.json").is_file(),
        "the stopped run's report"
    );
    assert!(case(&r, "slow")["message"]
        .as_str()
        .unwrap()
        .starts_with("timed out after 0.5 s"));
}

/// A `sim` case that timed out is kept (`--keep failed`) as the flight that was judged: flown
/// again to the tick where the timeout stopped it, not to its end. A window the flight never
/// reached has no figure, which fails its bound (a negative case whose vehicle diverges
/// early), rather than a figure of 0 or of the whole run.
#[test]
fn a_timed_out_sim_case_keeps_the_judged_flight_and_an_unreached_window_has_no_figure() {
    let _serial = serial();
    let dir = TempDir::new("suite-sim-timeout");
    let suite = write(
        &dir,
        "suite.toml",
        r#"
[suite]
name = "sim-timeout"
jobs = 1

[[case]]
name = "slow"
scenario = "exp4"
timeout = 0.001

[[case]]
name = "lost-early"
scenario = "exp1"
duration = 10.0
fidelity = "rotors"
expect_verdict = "fail"
[[case.faults]]
kind = "rotor-stuck"
rotor = 1
at = 1.0
speed = 0.0
[[case.expect]]
metric = "outcome"
equals = "diverged"
[[case.expect]]
metric = "metrics.rms_error.z"
window = [8.0, 10.0]
max = 1e9
"#,
    );
    let (out, _) = campaign(&dir, &suite, 1);
    let r = results(&out);
    assert_eq!(case(&r, "slow")["status"], "error");
    let kept = common::report(&out.join("cases/slow"));
    assert_eq!(kept["outcome"], "aborted", "{kept}");
    let ticks = kept["ticks"].as_u64().unwrap();
    assert!(ticks < 65_000, "stopped early: {ticks}");
    let rows = fs::read_to_string(out.join("cases/slow/timeseries.csv"))
        .unwrap()
        .lines()
        .count() as u64;
    assert_eq!(rows, ticks + 1, "the header and one row per tick flown");
    let lost = case(&r, "lost-early");
    assert_eq!(lost["verdict"], "fail", "{lost}");
    assert_eq!(lost["status"], "passed", "{lost}");
    let window = &lost["expectations"][1];
    assert_eq!(window["present"], false, "{window}");
    assert_eq!(window["actual"], Value::Null, "{window}");
    assert_eq!(window["held"], false, "{window}");
}

/// Each bad suite: one line naming the file, the key and the value, exit 2, nothing run and
/// no campaign directory made.
#[test]
fn bad_suites_are_one_line_and_exit_2_before_anything_runs() {
    let dir = TempDir::new("suite-bad");
    let head =
        "[suite]\nname = \"bad\"\n[[case]]\nname = \"c\"\nscenario = \"exp1\"\nduration = 5.0\n";
    let bad = [
        ("speling = 1\n", "case[0]", "unknown field `speling`"),
        (
            "[[case.expect]]\nmetric = \"metrics.rms_eror.z\"\nmax = 1.0\n",
            "case[0].expect[0].metric",
            "metrics.rms_eror.z",
        ),
        (
            "[case.matrix]\n\"vehicle.masss\" = [1.0]\n",
            "case[0].matrix.\"vehicle.masss\"",
            "not a scenario key",
        ),
        (
            "[[case.expect]]\nmetric = \"metrics.itae.z\"\nwindow = [2.0, 9.0]\nmax = 1.0\n",
            "case[0].expect[0].window",
            "[2, 9]",
        ),
        (
            "[[case.expect]]\nmetric = \"outcome\"\nequals = \"completed\"\nmax = 1.0\n",
            "case[0].expect[0]",
            "equals and min/max",
        ),
        (
            "[[case.expect]]\nmetric = \"deadline_misses\"\nmax = 1\n",
            "case[0].expect[0].metric",
            "only runs have it",
        ),
        ("clock = \"warp\"\n", "case[0].clock", "warp"),
        (
            "[[case.faults]]\nkind = \"sensor-bias\"\nchannel = \"x\"\nat = 1.0\nbias = 0.1\n[case.matrix]\n\"faults[0].at\" = [1.0, 2.0]\n",
            "case[0].matrix.\"faults[0].at\"",
            "not the case's [[case.faults]]",
        ),
        (
            "[[case.expect]]\nmetric = \"metrics.itae.z\"\nwindow = [5.0, 5.0]\nmax = 1.0\n",
            "case[0].expect[0].window",
            "holds no tick",
        ),
        (
            "[[case.expect]]\nmetric = \"metrics.itae.z\"\nwindow = [0.0, 1.0, 2.0]\nmax = 1.0\n",
            "case[0].expect[0].window",
            "invalid length 3",
        ),
        (
            "[[case.expect]]\nmetric = \"outcome\"\nequals = 5\n",
            "case[0].expect[0].equals",
            "5: \"outcome\" is a string",
        ),
        (
            "seed = 4\n[case.monte_carlo]\nsamples = 2\nseed = { uniform = [1, 100] }\n",
            "case[0].monte_carlo.\"seed\"",
            "also set by the case's own `seed`",
        ),
    ];
    for (tail, path, value) in bad {
        let suite = write(&dir, "bad.toml", &format!("{head}{tail}"));
        let out = dir.join("never");
        let o = test(&[&suite, "--out", out.to_str().unwrap()]);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{tail}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.contains("bad.toml") && err.contains(path) && err.contains(value),
            "{tail}: {err}"
        );
        assert!(!out.exists(), "nothing is made for a bad suite");
        assert!(o.stdout.is_empty());
    }
    let empty = write(&dir, "empty.toml", "[suite]\nname = \"empty\"\n");
    let o = test(&[&empty, "--list"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("empty.toml: case: no [[case]]"),
        "{}",
        text(&o.stderr)
    );
    let good = write(&dir, "good.toml", head);
    for args in [
        &["--shard", "0/2"][..],
        &["--shard", "3/2"],
        &["--filter", "nothing-like-it"],
        &["--filter", "c", "--filter", "nothing-like-it"],
        &["--filter", ""],
    ] {
        let o = test(&[&[good.as_str()], args, &["--list"]].concat());
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(text(&o.stderr).contains(args[0]), "{}", text(&o.stderr));
    }
    // a filter that matches the suite leaves a shard empty, which is no error
    let o = test(&[&good, "--filter", "c", "--shard", "2/2", "--list"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(o.stdout.is_empty());
}

/// `--shard I/N` deals the sorted ids round-robin: disjoint, together the whole, none
/// empty; `--list` prints ids only; shards run apart merge into one valid junit.xml.
#[test]
fn shards_are_disjoint_and_whole_and_merge_back_into_one_report() {
    let dir = TempDir::new("suite-shards");
    let suite = write(
        &dir,
        "suite.toml",
        "[suite]\nname = \"sharded\"\n[[case]]\nname = \"m\"\nscenario = \"exp1\"\nduration = 0.5\ntags = [\"t\"]\n[case.matrix]\nseed = [1, 2, 3, 4, 5, 6, 7]\n[[case]]\nname = \"other\"\nscenario = \"exp2\"\nduration = 0.5\n",
    );
    let list = |args: &[&str]| -> Vec<String> {
        let mut all = vec![suite.as_str(), "--list"];
        all.extend_from_slice(args);
        let o = test(&all);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
        text(&o.stdout).lines().map(str::to_string).collect()
    };
    let whole = list(&[]);
    assert_eq!(whole.len(), 8);
    assert!(whole.windows(2).all(|w| w[0] < w[1]), "sorted: {whole:?}");
    assert_eq!(list(&["--filter", "tag:t"]).len(), 7);
    assert_eq!(list(&["--filter", "other"]), ["other"]);
    let shards: Vec<Vec<String>> = (1..=3)
        .map(|i| list(&["--shard", &format!("{i}/3")]))
        .collect();
    let mut union: Vec<String> = shards.concat();
    union.sort();
    assert_eq!(union, whole, "disjoint and whole");
    assert!(shards.iter().all(|s| !s.is_empty()));
    assert_eq!(
        shards[0],
        [whole[0].clone(), whole[3].clone(), whole[6].clone()]
    );

    let mut dirs = Vec::new();
    for i in 1..=3 {
        let out = dir.join(&format!("shard{i}"));
        let o = test(&[
            &suite,
            "--shard",
            &format!("{i}/3"),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
        dirs.push(out.display().to_string());
    }
    let merged = dir.join("merged");
    let mut args = vec!["merge"];
    args.extend(dirs.iter().map(String::as_str));
    args.extend(["--out", merged.to_str().unwrap()]);
    let o = test(&args);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(o.stderr.is_empty(), "every shard: {}", text(&o.stderr));
    assert_eq!(
        results(&merged)["merged_shards"],
        serde_json::json!(["1/3", "2/3", "3/3"])
    );
    let again = test(&args);
    assert_eq!(
        again.status.code(),
        Some(2),
        "--out must be absent or empty"
    );
    assert!(
        text(&again.stderr).contains("not empty"),
        "{}",
        text(&again.stderr)
    );
    // half a suite is no verdict: exit 1, the missing shard named, nothing written
    let partial = dir.join("partial");
    let halves = [
        "merge",
        &dirs[0],
        &dirs[2],
        "--out",
        partial.to_str().unwrap(),
    ];
    let o = test(&halves);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("without 2/3") && text(&o.stderr).contains("--partial"),
        "a missing shard is named: {}",
        text(&o.stderr)
    );
    assert!(
        !partial.join("results.json").exists(),
        "a merge refused writes nothing"
    );
    // unless asked for
    let o = test(&[&halves[..], &["--partial"]].concat());
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("without 2/3"),
        "{}",
        text(&o.stderr)
    );
    assert!(partial.join("results.json").exists());
    let junit = fs::read_to_string(merged.join("junit.xml")).unwrap();
    validate_junit(&junit).unwrap();
    assert_eq!(junit.matches("<testcase ").count(), 8);
    let md = fs::read_to_string(merged.join("summary.md")).unwrap();
    assert!(
        md.contains("](../shard1/cases/"),
        "links reach the shards' runs: {md}"
    );
    let twice = test(&[
        "merge",
        &dirs[0],
        &dirs[0],
        "--out",
        dir.join("m2").to_str().unwrap(),
    ]);
    assert_eq!(twice.status.code(), Some(2));
    assert!(text(&twice.stderr).contains("shards must be disjoint"));
    // the same suite name in another file (another seed here) is another suite
    let edited = fs::read_to_string(&suite)
        .unwrap()
        .replace("name = \"sharded\"\n", "name = \"sharded\"\nseed = 9\n");
    let other = write(&dir, "other.toml", &edited);
    let other_shard = dir.join("other-shard2");
    let o = test(&[
        &other,
        "--shard",
        "2/3",
        "--out",
        other_shard.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let o = test(&[
        "merge",
        &dirs[0],
        other_shard.to_str().unwrap(),
        "--out",
        dir.join("m3").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("a suite file whose text differs"),
        "{}",
        text(&o.stderr)
    );
}

/// A lockstep case and its sim twin, flown in parallel: the same metrics bit for bit, and
/// the same figure over a window, one from the loop, one from the run's time series. The
/// matrix is a model error (`plant.mass_factor`), which the plant process reads from the
/// run's scenario.toml as the sim reads it from the case.
#[test]
fn lockstep_cases_fly_in_parallel_and_match_their_sim_twins_bit_for_bit() {
    let _serial = serial();
    let dir = TempDir::new("suite-twins");
    let suite = write(
        &dir,
        "suite.toml",
        r#"
[suite]
name = "twins"
jobs = 2

[[case]]
name = "twin"
scenario = "exp1"
duration = 6.0
[case.matrix]
"plant.mass_factor" = [0.95, 1.05]
[[case.expect]]
metric = "metrics.rms_error.x"
window = [2.0, 5.5]
max = 1.0

[[case]]
name = "twin-lockstep"
scenario = "exp1"
clock = "lockstep"
duration = 6.0
[case.matrix]
"plant.mass_factor" = [0.95, 1.05]
[[case.expect]]
metric = "metrics.rms_error.x"
window = [2.0, 5.5]
max = 1.0
[[case.expect]]
metric = "tick_accounting.lost"
equals = 0
"#,
    );
    let (out, _) = campaign(&dir, &suite, 0);
    let r = results(&out);
    for mass in ["0.95", "1.05"] {
        let sim = case(&r, &format!("twin[plant.mass_factor={mass}]"));
        let lock = case(&r, &format!("twin-lockstep[plant.mass_factor={mass}]"));
        let bits = |c: &Value| c["expectations"][1]["actual"].as_f64().unwrap().to_bits();
        assert_eq!(bits(sim), bits(lock), "window figure, mass {mass}");
        let report = |c: &Value| common::report(&out.join(c["run_dir"].as_str().unwrap()));
        assert_eq!(
            common::metric_bits(&report(sim)),
            common::metric_bits(&report(lock))
        );
        assert!(!out
            .join(lock["run_dir"].as_str().unwrap())
            .join("timeseries.csv")
            .exists());
    }
    let namespaces: Vec<String> = ["0.95", "1.05"]
        .iter()
        .map(|m| {
            let log = fs::read_to_string(out.join(format!(
                "cases/twin-lockstep[plant.mass_factor={m}]/events.log"
            )))
            .unwrap();
            log.split("namespace ")
                .nth(1)
                .unwrap()
                .split(',')
                .next()
                .unwrap()
                .to_string()
        })
        .collect();
    assert_ne!(namespaces[0], namespaces[1], "each case its own namespace");
}

/// Processes of the run with `needle` in their command line.
fn processes_with(needle: &str) -> Vec<String> {
    let mut found = Vec::new();
    for entry in fs::read_dir("/proc").unwrap().flatten() {
        if let Ok(cmd) = fs::read(entry.path().join("cmdline")) {
            let cmd = String::from_utf8_lossy(&cmd).replace('\0', " ");
            if cmd.contains(needle) && !cmd.contains("cargo") {
                found.push(cmd);
            }
        }
    }
    found
}

/// SIGINT in the middle of a campaign: the runner stops at once, its running case's
/// processes are gone with their namespace, and the results so far are written: the cases
/// done keep their verdicts, the rest are errors (interrupted) or skipped; exit code 1.
#[test]
fn ctrl_c_stops_the_campaign_leaves_nothing_behind_and_writes_the_results_so_far() {
    let _serial = serial();
    let dir = TempDir::new("suite-ctrl-c");
    let suite = write(
        &dir,
        "suite.toml",
        "[suite]\nname = \"stopped\"\njobs = 1\n[[case]]\nname = \"first\"\nscenario = \"exp1\"\nclock = \"lockstep\"\nduration = 1.0\n[[case]]\nname = \"long\"\nscenario = \"exp1\"\nclock = \"lockstep\"\nduration = 45.0\n[case.matrix]\nseed = [1, 2, 3]\n",
    );
    let out = dir.join("out");
    let mut child = Command::new(BIN)
        .args(["test", &suite, "--out", out.to_str().unwrap()])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // the sorted ids: first, then long[seed=1]: wait until long[seed=1] flies
    let started = Instant::now();
    let long_log = out.join("cases/long[seed=1]/events.log");
    while !fs::read_to_string(&long_log).is_ok_and(|l| l.contains("t0 = ")) {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "the second case never started"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let namespace = fs::read_to_string(&long_log)
        .unwrap()
        .split("namespace ")
        .nth(1)
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .to_string();
    assert!(
        !processes_with(&namespace).is_empty(),
        "the case's processes run"
    );
    // SAFETY: kill(2) of our own child.
    unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
    let stopping = Instant::now();
    let status = child.wait().unwrap();
    assert!(
        stopping.elapsed() < Duration::from_secs(15),
        "stopped at once"
    );
    assert_eq!(status.code(), Some(1));
    assert!(
        processes_with(&namespace).is_empty(),
        "{:?}",
        processes_with(&namespace)
    );
    let r = results(&out);
    assert_eq!(r["interrupted"], true);
    assert_eq!(case(&r, "first")["status"], "passed");
    assert_eq!(case(&r, "long[seed=1]")["status"], "error");
    assert!(case(&r, "long[seed=1]")["message"]
        .as_str()
        .unwrap()
        .starts_with("interrupted"));
    assert_eq!(case(&r, "long[seed=3]")["status"], "skipped");
    // a case not run has no directory, so nothing points at one
    assert_eq!(case(&r, "long[seed=3]")["run_dir"], Value::Null);
    assert!(!out.join("cases/long[seed=3]").exists());
    let summary = fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(!summary.contains("long%5Bseed=3%5D"), "{summary}");
    validate_junit(&fs::read_to_string(out.join("junit.xml")).unwrap()).unwrap();
    let report = common::report(&out.join("cases/long[seed=1]"));
    assert_eq!(
        report["outcome"], "aborted",
        "the stopped run wrote its report"
    );
    let stopped = case(&r, "long[seed=1]");
    assert_eq!(
        stopped["outcome"], "aborted",
        "results.json says what the run did"
    );
    assert_eq!(
        stopped["artefacts_kept"], false,
        "nothing was drawn after Ctrl-C"
    );
}

/// The suites in `suites/` check before they run, with the cases they say; the paper's
/// (sim only, a second) passes against the README's figures. smoke.toml is run whole by
/// `.ci/run`; faults.toml and monte-carlo.toml are checked here, run by hand.
#[test]
fn the_shipped_suites_are_valid_and_the_papers_figures_hold() {
    let suites = common::repo_root().join("suites");
    for (file, cases) in [
        ("paper.toml", 10),
        ("faults.toml", 21),
        ("smoke.toml", 14),
        ("monte-carlo.toml", 100),
    ] {
        let path = suites.join(file);
        let o = test(&[path.to_str().unwrap(), "--list"]);
        assert_eq!(o.status.code(), Some(0), "{file}: {}", text(&o.stderr));
        assert_eq!(text(&o.stdout).lines().count(), cases, "{file}");
    }
    let dir = TempDir::new("suite-paper");
    let out = dir.join("out");
    let paper = suites.join("paper.toml");
    let o = test(&[paper.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}{}",
        text(&o.stdout),
        text(&o.stderr)
    );
    let r = results(&out);
    assert!(r["cases"]
        .as_array()
        .unwrap()
        .iter()
        .all(|c| c["expectations"].as_array().unwrap().len() == 10));
}

/// A device under test that dies before the run begins is an error (`aborted`), not a
/// failed verdict: there was no flight to judge it on.
#[test]
fn a_device_under_test_that_never_starts_is_an_error_not_a_failure() {
    let _serial = serial();
    let dir = TempDir::new("suite-dut-dead");
    write(&dir, "dead.toml", "[controller]\ncommand = [\"sh\", \"-c\", \"echo no such controller >&2; exit 3\"]\nready_timeout = 2.0\n");
    let suite = write(
        &dir,
        "suite.toml",
        "[suite]\nname = \"dut\"\n[[case]]\nname = \"dead\"\nscenario = \"exp1\"\nlaunch = \"dead.toml\"\nduration = 2.0\n",
    );
    let (out, _) = campaign(&dir, &suite, 1);
    let r = results(&out);
    let c = case(&r, "dead");
    assert_eq!(c["status"], "error");
    assert_eq!(c["clock"], "lockstep", "a launch file's default clock");
    assert!(
        c["launch"].as_str().unwrap().ends_with("dead.toml"),
        "the device under test is named: {c}"
    );
    assert!(
        !out.join("cases/dead/logger.state").exists(),
        "an aborted run leaves no logger snapshot"
    );
    assert!(
        c["message"]
            .as_str()
            .unwrap()
            .starts_with("the run was aborted"),
        "{c}"
    );
    let junit = fs::read_to_string(out.join("junit.xml")).unwrap();
    validate_junit(&junit).unwrap();
    assert!(junit.contains("<error type=\"aborted\""), "{junit}");
    assert!(junit.contains("<property name=\"dead.launch\""), "{junit}");
}
