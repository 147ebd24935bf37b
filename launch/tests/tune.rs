//! `quadloop tune` and `--weights` through the binary: a short tune writes a weights file
//! that `sim` and `run` load and fly to the figures the file states; a seed reproduces it; bad
//! flags and malformed files get one line and exit code 2, and leave no file behind.
//! A tune keeps both cores busy, so each test holds the lock of the real-time tests.

mod common;

use common::{quadloop, report, serial, text, TempDir};
use std::path::Path;

const EXIT_USAGE: i32 = 2;

/// `quadloop tune exp3` with a small swarm into `out`; returns stdout.
fn short_tune(out: &Path, seed: &str) -> String {
    short_tune_on(out, seed, None)
}

/// As [`short_tune`], the swarm evaluated on `threads` threads (rayon's pool) where given.
fn short_tune_on(out: &Path, seed: &str, threads: Option<usize>) -> String {
    let mut command = std::process::Command::new(common::BIN);
    if let Some(n) = threads {
        command.env("RAYON_NUM_THREADS", n.to_string());
    }
    let o = command
        .stdin(std::process::Stdio::null())
        .args([
            "tune",
            "exp3",
            "--particles",
            "6",
            "--iterations",
            "3",
            "--seed",
            seed,
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "tune: {:?}\n{}\n{}",
        o.status,
        text(&o.stdout),
        text(&o.stderr)
    );
    text(&o.stdout)
}

/// `quadloop <command> --gains frozen --weights <weights> --out <run>`; returns the report.
fn fly(weights: &Path, run: &Path, command: &[&str]) -> serde_json::Value {
    let mut args = command.to_vec();
    args.extend([
        "--gains",
        "frozen",
        "--weights",
        weights.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
    ]);
    let o = quadloop(&args);
    assert!(o.status.success(), "{args:?}: {}", text(&o.stderr));
    report(run)
}

fn toml_of(path: &Path) -> toml::Value {
    std::fs::read_to_string(path).unwrap().parse().unwrap()
}

#[test]
fn a_tuned_file_flies_in_sim_to_the_figures_it_states() {
    let _serial = serial();
    let dir = TempDir::new("tune-sim");
    let weights = dir.join("exp3-weights.toml");
    let stdout = short_tune(&weights, "1");
    assert!(
        stdout.contains("6 particles x 3 iterations = 24 runs"),
        "{stdout}"
    );
    let file = toml_of(&weights);
    let best = file["figures"]["best"]["f_o"].as_float().unwrap();
    let start = file["figures"]["start"]["f_o"].as_float().unwrap();
    assert!(
        best < start,
        "a short tune must lower f_o: best {best}, start {start}"
    );
    assert_eq!(file["pso"]["evaluations"].as_integer(), Some(24));
    assert_eq!(file["scenario"].as_str(), Some("exp3"));

    // sim flies the file to the f_o it states
    let run = dir.join("run");
    let r = fly(&weights, &run, &["sim", "exp3", "--no-plots"]);
    assert_eq!(r["gains"], "frozen");
    assert_eq!(
        r["metrics"]["f_o"].as_f64().unwrap().to_bits(),
        best.to_bits()
    );
    // the run directory's scenario carries the tuned networks
    let scenario = toml_of(&run.join("scenario.toml"));
    assert_eq!(
        scenario["controller"]["z"]["networks"],
        file["controller"]["z"]["networks"]
    );

    // and the four processes fly them too: lockstep equals sim (I1)
    let run = dir.join("run-processes");
    let r = fly(&weights, &run, &["run", "exp3", "--clock", "lockstep"]);
    assert_eq!(r["mode"], "run");
    assert_eq!(
        r["metrics"]["f_o"].as_f64().unwrap().to_bits(),
        best.to_bits()
    );
}

/// The same seed gives the same weights bit for bit on any number of cores: one run on one
/// thread, one on two.
#[test]
fn the_same_seed_tunes_the_same_weights() {
    let _serial = serial();
    let dir = TempDir::new("tune-seed");
    let (a, b, c) = (dir.join("a.toml"), dir.join("b.toml"), dir.join("c.toml"));
    short_tune_on(&a, "7", Some(1));
    short_tune_on(&b, "7", Some(2));
    short_tune(&c, "8");
    let (a, b, c) = (toml_of(&a), toml_of(&b), toml_of(&c));
    assert_eq!(a["controller"], b["controller"]);
    assert_eq!(a["figures"], b["figures"]);
    assert_ne!(a["controller"], c["controller"]);
}

/// `quadloop <args>`: exit code 2 and one line on stderr, which is returned.
#[track_caller]
fn rejects(args: &[&str]) -> String {
    let o = quadloop(args);
    let stderr = text(&o.stderr);
    assert_eq!(o.status.code(), Some(EXIT_USAGE), "{args:?}: {stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{args:?}: {stderr}");
    stderr.trim().to_string()
}

#[test]
fn bad_tune_flags_get_one_line_and_write_nothing() {
    let dir = TempDir::new("tune-bad-flags");
    let out = dir.join("w.toml");
    let o = out.to_str().unwrap();
    for (args, expect) in [
        (
            vec!["--bounds", "5,-5"],
            "quadloop: error: command line: --bounds: 5,-5 is not a box",
        ),
        (
            vec!["--bounds", "-5"],
            "quadloop: error: command line: --bounds: 1 value(s) given, 2 needed",
        ),
        (
            vec!["--particles", "1"],
            "quadloop: error: command line: --particles: 1 is too few",
        ),
        (
            vec!["--gains", "fixed"],
            "quadloop: error: command line: --gains: fixed has no networks",
        ),
        (
            vec!["--objective", "lambda=2"],
            "quadloop: error: command line: --objective: \"lambda=2\" has an unknown key",
        ),
        (vec!["--axes", "w"], "quadloop: error: invalid value 'w'"),
    ] {
        let mut all = vec!["tune", "exp3", "--out", o];
        all.extend(args);
        let line = rejects(&all);
        assert!(line.starts_with(expect), "{all:?}: {line}");
        assert!(!out.exists(), "{all:?} left {}", out.display());
    }
}

#[test]
fn a_malformed_weights_file_is_refused_with_its_field_and_value() {
    let _serial = serial();
    let dir = TempDir::new("tune-bad-file");
    let good = dir.join("good.toml");
    short_tune(&good, "1");
    let text = std::fs::read_to_string(&good).unwrap();
    let sim = |name: &str, body: &str| {
        let path = dir.join(name);
        std::fs::write(&path, body).unwrap();
        let run = dir.join(&format!("run-{name}"));
        let line = rejects(&[
            "sim",
            "exp3",
            "--weights",
            path.to_str().unwrap(),
            "--out",
            run.to_str().unwrap(),
        ]);
        assert!(!run.join("report.json").exists());
        (path.to_str().unwrap().to_string(), line)
    };
    let five = text.replacen("weights = [", "weights = [0.5, ", 1);
    let (path, line) = sim("four-plus-one.toml", &five);
    assert_eq!(
        line,
        format!("quadloop: error: {path}: controller.z.networks[0].weights: invalid length 5, expected an array of length 4")
    );
    let first_weight = text.split("weights = [").nth(1).unwrap();
    let first_weight = first_weight.split(',').next().unwrap();
    let inf = text.replacen(&format!("weights = [{first_weight},"), "weights = [inf,", 1);
    let (path, line) = sim("inf.toml", &inf);
    assert_eq!(
        line,
        format!(
            "quadloop: error: {path}: controller.z.networks[0].weights[0]: inf is out of range [-1e6, 1e6]"
        )
    );
    let (path, line) = sim("typo.toml", &text.replacen("[pso]", "[psoo]", 1));
    assert!(
        line.starts_with(&format!("quadloop: error: {path}: ")) && line.contains("psoo"),
        "{line}"
    );
    // exp1's height gains are binomial: exp3's pair networks do not fit them
    let path = good.to_str().unwrap();
    let run = dir.join("run-exp1");
    let line = rejects(&[
        "sim",
        "exp1",
        "--weights",
        path,
        "--out",
        run.to_str().unwrap(),
    ]);
    assert_eq!(
        line,
        format!("quadloop: error: {path}: controller.z.polynomial: \"pair\" does not match the scenario's \"binomial\"")
    );
    let missing = dir.join("missing.toml");
    let line = rejects(&[
        "sim",
        "exp3",
        "--weights",
        missing.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
    ]);
    assert!(
        line.starts_with(&format!(
            "quadloop: error: {}: file: cannot read: ",
            missing.display()
        )),
        "{line}"
    );
}
