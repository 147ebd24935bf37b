//! The `quadloop` binary on bad input: exit code 2, one line on stderr that names the
//! file, field and value, and no `report.json` in the `--out` directory. Plus the good path:
//! a short `sim` run writes a complete run directory.
//!
//! Each test works in its own fresh directory under the system temp directory, named after
//! the test and the process id.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_quadloop");

/// The bad input CLI exit code (`EXIT_USAGE` in main.rs).
const EXIT_USAGE: i32 = 2;

/// A fresh, empty directory for one test, removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(test: &str) -> Self {
        let path = std::env::temp_dir().join(format!("quadloop-cli-{test}-{}", std::process::id()));
        if path.exists() {
            fs::remove_dir_all(&path).unwrap();
        }
        fs::create_dir_all(&path).unwrap();
        Self(path)
    }

    fn path(&self) -> &Path {
        &self.0
    }

    /// Writes `name` with `text`; returns its path.
    fn write(&self, name: &str, text: &str) -> PathBuf {
        let path = self.0.join(name);
        fs::write(&path, text).unwrap();
        path
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        #[cfg(unix)]
        {
            // A file without permissions must not stop the clean-up.
            use std::os::unix::fs::PermissionsExt;
            if let Ok(entries) = fs::read_dir(&self.0) {
                for e in entries.flatten() {
                    let _ = fs::set_permissions(e.path(), fs::Permissions::from_mode(0o755));
                }
            }
        }
        let _ = fs::remove_dir_all(&self.0);
    }
}

/// A minimal valid scenario.
const MINIMAL: &str = "name = \"cli\"\nduration = 1.0\n[reference]\nxy = { kind = \"hold\", x = 0.0, y = 0.0 }\nz = { kind = \"constant\", value = 1.0 }\n";

fn quadloop(args: &[&str], cwd: &Path) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(cwd)
        .output()
        .unwrap_or_else(|e| panic!("cannot start {BIN}: {e}"))
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// `quadloop sim <scenario> <extra..> --out <dir>/out` on bad input: exit code 2, stderr one
/// line, no report.json. Returns that line.
#[track_caller]
fn sim_rejects(dir: &TempDir, scenario: &str, extra: &[&str]) -> String {
    sim_rejects_by(Command::new(BIN), dir, scenario, extra)
}

/// [`sim_rejects`] with `command` as the `quadloop` to start (as another user, say).
#[track_caller]
fn sim_rejects_by(mut command: Command, dir: &TempDir, scenario: &str, extra: &[&str]) -> String {
    let out = dir.path().join("out");
    let out_arg = out.to_str().unwrap();
    let mut args = vec!["sim", scenario];
    args.extend_from_slice(extra);
    args.extend_from_slice(&["--out", out_arg]);
    let o = command
        .args(&args)
        .current_dir(dir.path())
        .output()
        .unwrap_or_else(|e| panic!("cannot start {BIN}: {e}"));
    let stderr = text(&o.stderr);
    let stdout = text(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(EXIT_USAGE),
        "quadloop {args:?}: exit status {:?}\nstdout:\n{stdout}\nstderr:\n{stderr}",
        o.status
    );
    assert!(
        !out.join("report.json").exists(),
        "quadloop {args:?} wrote {}",
        out.join("report.json").display()
    );
    let line = stderr.trim();
    assert!(!line.is_empty(), "quadloop {args:?}: nothing on stderr");
    assert_eq!(
        line.lines().count(),
        1,
        "quadloop {args:?}: stderr is not one line:\n{stderr}"
    );
    line.to_string()
}

#[test]
fn sim_of_a_missing_file() {
    let dir = TempDir::new("missing-file");
    let line = sim_rejects(&dir, "/nonexistent/x.toml", &[]);
    assert!(
        line.starts_with("quadloop: error: /nonexistent/x.toml: file: cannot read: "),
        "{line}"
    );
}

#[test]
fn sim_of_a_directory() {
    let dir = TempDir::new("directory");
    let scenario = dir.path().join("scenario.toml");
    fs::create_dir(&scenario).unwrap();
    let name = scenario.to_str().unwrap();
    let line = sim_rejects(&dir, name, &[]);
    assert!(
        line.starts_with(&format!("quadloop: error: {name}: file: cannot read: ")),
        "{line}"
    );
}

/// A scenario file without read permission is one line naming it. Root reads any file
/// (CAP_DAC_OVERRIDE), so as root the binary runs as `nobody` (uid and gid 65534, no
/// supplementary groups), from a copy in the test's directory that `nobody` can execute
/// wherever the build lives; the check is said to be skipped only where that is refused.
#[cfg(unix)]
#[test]
fn sim_of_an_unreadable_file() {
    use std::os::unix::fs::PermissionsExt;
    use std::os::unix::process::CommandExt;
    const NOBODY: u32 = 65534;
    let dir = TempDir::new("unreadable");
    let path = dir.write("secret.toml", MINIMAL);
    fs::set_permissions(&path, fs::Permissions::from_mode(0o000)).unwrap();
    let name = path.to_str().unwrap();
    // SAFETY: geteuid has no preconditions and cannot fail.
    let command = if unsafe { libc::geteuid() } == 0 {
        fs::set_permissions(dir.path(), fs::Permissions::from_mode(0o777)).unwrap();
        let exe = dir.path().join("quadloop");
        fs::copy(BIN, &exe).unwrap();
        let mut command = Command::new(&exe);
        // std drops the supplementary groups too (setgroups) when it changes the uid as root
        command.uid(NOBODY).gid(NOBODY);
        let probe = Command::new(&exe)
            .uid(NOBODY)
            .gid(NOBODY)
            .arg("--version")
            .output();
        match probe {
            Ok(o) if o.status.success() => command,
            other => {
                eprintln!(
                    "SKIPPED main check: sim of an unreadable file: running as root, and \
                     {} cannot run as uid {NOBODY}: {other:?}",
                    exe.display()
                );
                return;
            }
        }
    } else {
        if fs::read(&path).is_ok() {
            eprintln!(
                "SKIPPED main check: sim of an unreadable file: {name} is readable without \
                 permissions (CAP_DAC_OVERRIDE without root?)"
            );
            return;
        }
        Command::new(BIN)
    };
    let line = sim_rejects_by(command, &dir, name, &[]);
    assert!(
        line.starts_with(&format!("quadloop: error: {name}: file: cannot read: "))
            && line.ends_with("(os error 13)"),
        "{line}"
    );
}

#[test]
fn sim_of_malformed_toml() {
    let dir = TempDir::new("malformed");
    let path = dir.write("bad.toml", "name = \"cli\"\nduration = = 1.0\n");
    let name = path.to_str().unwrap();
    let line = sim_rejects(&dir, name, &[]);
    assert_eq!(
        line,
        format!("quadloop: error: {name}: line 2, column 12: invalid string expected `\"`, `'`")
    );
}

#[test]
fn sim_of_an_out_of_range_value() {
    let dir = TempDir::new("out-of-range");
    let path = dir.write("mass.toml", &format!("{MINIMAL}[vehicle]\nmass = 0.0\n"));
    let name = path.to_str().unwrap();
    let line = sim_rejects(&dir, name, &[]);
    assert_eq!(
        line,
        format!("quadloop: error: {name}: vehicle.mass: 0 is out of range [0.01, 100]")
    );
}

#[test]
fn sim_of_an_unknown_key() {
    let dir = TempDir::new("unknown-key");
    let path = dir.write("key.toml", &format!("{MINIMAL}[controller]\ntaylor = 1\n"));
    let name = path.to_str().unwrap();
    let line = sim_rejects(&dir, name, &[]);
    assert!(
        line.starts_with(&format!(
            "quadloop: error: {name}: controller.taylor: unknown field `taylor`"
        )),
        "{line}"
    );
}

#[test]
fn sim_of_an_unknown_scenario_name() {
    let dir = TempDir::new("unknown-name");
    let line = sim_rejects(&dir, "exp9", &[]);
    assert_eq!(
        line,
        "quadloop: error: exp9: scenario: no built-in scenario of that name \
         (built-in: exp1, exp2, exp2-case1, exp3, exp4, exp5, exp1-ground, exp4-ground, exp5-ground, yaw-turn) and no such file"
    );
}

#[test]
fn sim_rejects_an_out_of_range_duration_flag() {
    let dir = TempDir::new("duration-range");
    for (value, shown) in [
        ("0", "0"),
        ("1e9", "1e9"),
        ("1e308", "1e308"),
        ("nan", "NaN"),
        ("inf", "inf"),
    ] {
        let line = sim_rejects(&dir, "exp3", &["--duration", value]);
        assert_eq!(
            line,
            format!(
                "quadloop: error: command line: --duration: {shown} is out of range [1e-3, 86400]"
            )
        );
    }
    // `--duration=-1` reaches the check (`--duration -1` does not: see below).
    let line = sim_rejects(&dir, "exp3", &["--duration=-1"]);
    assert_eq!(
        line,
        "quadloop: error: command line: --duration: -1 is out of range [1e-3, 86400]"
    );
}

/// clap's own errors already exit with 2 and write no run directory; the one-line rule is
/// checked by the ignored tests below.
#[test]
fn bad_flags_exit_with_2_and_write_nothing() {
    let dir = TempDir::new("bad-flags");
    for extra in [
        ["--duration", "-1"],
        ["--duration", "abc"],
        ["--gains", "bogus"],
        ["--fidelity", "bogus"],
    ] {
        let out = dir.path().join("out");
        let o = quadloop(
            &[
                "sim",
                "exp3",
                extra[0],
                extra[1],
                "--out",
                out.to_str().unwrap(),
            ],
            dir.path(),
        );
        assert_eq!(
            o.status.code(),
            Some(EXIT_USAGE),
            "{extra:?}: {}",
            text(&o.stderr)
        );
        assert!(!out.exists(), "{extra:?} created {}", out.display());
        assert!(o.stdout.is_empty(), "{extra:?}: {}", text(&o.stdout));
    }
}

#[test]
fn sim_rejects_a_negative_duration_flag_in_one_line() {
    let dir = TempDir::new("duration-negative");
    let line = sim_rejects(&dir, "exp3", &["--duration", "-1"]);
    assert!(line.contains("--duration") && line.contains("-1"), "{line}");
}

#[test]
fn sim_rejects_a_non_numeric_duration_flag_in_one_line() {
    let dir = TempDir::new("duration-abc");
    let line = sim_rejects(&dir, "exp3", &["--duration", "abc"]);
    assert!(
        line.contains("--duration") && line.contains("abc"),
        "{line}"
    );
}

#[test]
fn sim_rejects_a_bogus_gains_flag_in_one_line() {
    let dir = TempDir::new("gains-bogus");
    let line = sim_rejects(&dir, "exp3", &["--gains", "bogus"]);
    assert!(line.contains("--gains") && line.contains("bogus"), "{line}");
}

#[test]
fn sim_rejects_a_bogus_fidelity_flag_in_one_line() {
    let dir = TempDir::new("fidelity-bogus");
    let line = sim_rejects(&dir, "exp3", &["--fidelity", "bogus"]);
    assert!(
        line.contains("--fidelity") && line.contains("bogus"),
        "{line}"
    );
}

/// A seed above i64::MAX passes clap (u64) and validation, then `Scenario::to_toml` panics
/// (TOML integers are i64) after the run directory is created: exit 101, a backtrace.
#[test]
fn sim_rejects_a_seed_toml_cannot_hold() {
    let dir = TempDir::new("seed-too-large");
    let line = sim_rejects(
        &dir,
        "exp3",
        &["--seed", "18446744073709551615", "--duration", "0.01"],
    );
    assert!(
        line.contains("seed") && line.contains("18446744073709551615"),
        "{line}"
    );
}

/// The same seed for the swarm: refused before the search, not after it, when the weights
/// file is written (it ran the whole search, then panicked with exit 101).
#[test]
fn tune_rejects_a_seed_toml_cannot_hold_before_it_searches() {
    let dir = TempDir::new("tune-seed-too-large");
    let out = dir.path().join("w.toml");
    let o = quadloop(
        &[
            "tune",
            "exp3",
            "--seed",
            "18446744073709551615",
            "--out",
            out.to_str().unwrap(),
        ],
        dir.path(),
    );
    let stderr = text(&o.stderr);
    assert_eq!(o.status.code(), Some(EXIT_USAGE), "{stderr}");
    assert_eq!(
        stderr.trim_end(),
        "quadloop: error: command line: --seed: 18446744073709551615 is out of range \
         [0, 9223372036854775807] (a TOML integer)"
    );
    assert!(!out.exists(), "a weights file was written");
}

#[test]
fn sim_of_exp3_for_one_second_writes_a_complete_run_directory() {
    let dir = TempDir::new("exp3-ok");
    let out = dir.path().join("ok");
    let o = quadloop(
        &[
            "sim",
            "exp3",
            "--duration",
            "1",
            "--out",
            out.to_str().unwrap(),
        ],
        dir.path(),
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "stdout:\n{}\nstderr:\n{}",
        text(&o.stdout),
        text(&o.stderr)
    );
    for file in [
        "report.json",
        "report.md",
        "timeseries.csv",
        "scenario.toml",
    ] {
        assert!(
            out.join(file).is_file(),
            "{file} missing from {}",
            out.display()
        );
    }
    let json = fs::read_to_string(out.join("report.json")).unwrap();
    let report: serde_json::Value =
        serde_json::from_str(&json).unwrap_or_else(|e| panic!("report.json: {e}\n{json}"));
    for key in [
        "schema_version",
        "quadloop_version",
        "scenario",
        "mode",
        "clock",
        "gains",
        "fidelity",
        "duration_s",
        "ticks",
        "wall_time_s",
        "outcome",
        "outcome_reason",
        "metrics",
    ] {
        assert!(
            report.get(key).is_some(),
            "report.json lacks {key}:\n{json}"
        );
    }
    let metrics = &report["metrics"];
    for key in [
        "itae",
        "itse",
        "rms_error",
        "max_error",
        "isci",
        "overshoot_z",
        "f_o",
        "max_tilt",
    ] {
        assert!(
            metrics.get(key).is_some(),
            "report.json metrics lack {key}:\n{json}"
        );
    }
    assert_eq!(report["ticks"], 1000);
    assert_eq!(report["scenario"], "exp3");
    assert_eq!(report["mode"], "sim");
    assert_eq!(report["outcome"], "completed");
    assert_eq!(report["duration_s"], 1.0);
    // The run directory's scenario is the resolved one, with the override.
    let resolved = fs::read_to_string(out.join("scenario.toml")).unwrap();
    let scenario =
        scenario::Scenario::parse(&resolved, "scenario.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scenario.duration, 1.0);
    assert_eq!(scenario.name, "exp3");
}

/// The files of a run directory, by name.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// A run that diverges (rotor 1 stops at 1 s in rotors fidelity: the vehicle tips past
/// 80°) is still written completely, every file a completed run has, figures included,
/// with outcome `diverged`, and exits 1, with the reason on stderr (README, "a run that
/// diverges is still written completely, with outcome `diverged`, and exits 1").
#[test]
fn sim_of_a_diverging_scenario_writes_a_complete_run_directory_and_exits_1() {
    let dir = TempDir::new("diverging");
    let scenario = format!(
        "name = \"tips\"\nduration = 4.0\nfidelity = \"rotors\"\n{}",
        &MINIMAL[MINIMAL.find("[reference]").unwrap()..]
    );
    let held = dir.write("held.toml", &scenario);
    let tips = dir.write(
        "tips.toml",
        &format!(
            "{scenario}[[faults]]\nkind = \"rotor-stuck\"\nrotor = 1\nat = 1.0\nspeed = 0.0\n"
        ),
    );
    let sim = |scenario: &Path, out: &str| {
        let out = dir.path().join(out);
        let o = quadloop(
            &[
                "sim",
                scenario.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
            dir.path(),
        );
        (o, out)
    };
    let (o, completed) = sim(&held, "completed");
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let (o, out) = sim(&tips, "diverged");
    let stderr = text(&o.stderr);
    assert_eq!(
        o.status.code(),
        Some(1),
        "stdout:\n{}\nstderr:\n{stderr}",
        text(&o.stdout)
    );
    let last = stderr.lines().last().unwrap_or_default();
    assert!(
        last.starts_with("quadloop: diverged: the vehicle tilted past 80 degrees at t = "),
        "{stderr}"
    );
    assert_eq!(
        listing(&out),
        listing(&completed),
        "the diverged run directory lacks files"
    );
    let json = fs::read_to_string(out.join("report.json")).unwrap();
    let report: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(report["outcome"], "diverged", "{json}");
    assert_eq!(report["mode"], "sim");
    let reason = report["outcome_reason"].as_str().unwrap();
    assert!(
        reason.starts_with("the vehicle tilted past 80 degrees at t = "),
        "{reason}"
    );
    let duration = report["duration_s"].as_f64().unwrap();
    assert!(duration > 1.0 && duration < 4.0, "diverged at {duration} s");
    let ticks = report["ticks"].as_u64().unwrap();
    assert_eq!(ticks, (duration * 1000.0).round() as u64);
    let rows = fs::read_to_string(out.join("timeseries.csv"))
        .unwrap()
        .lines()
        .count() as u64;
    assert_eq!(
        rows,
        ticks + 1,
        "one header, one row a tick up to the divergence"
    );
    let tilt = report["metrics"]["max_tilt"].as_f64().unwrap();
    assert!(
        tilt > 1.0 && tilt < std::f64::consts::FRAC_PI_2,
        "max tilt {tilt}"
    );
    assert!(
        report["faults"][0]["recovered_s"].is_null(),
        "{}",
        report["faults"]
    );
    let md = fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("| outcome | diverged: the vehicle tilted past 80 degrees"),
        "{md}"
    );
}

#[test]
fn scenarios_lists_every_built_in_scenario() {
    let dir = TempDir::new("scenarios");
    let o = quadloop(&["scenarios"], dir.path());
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let stdout = text(&o.stdout);
    let names: Vec<&str> = stdout
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    for name in ["exp1", "exp2", "exp2-case1", "exp3", "exp4", "exp5"] {
        assert!(names.contains(&name), "{name} not listed:\n{stdout}");
    }
    assert!(!stdout.contains("broken"), "{stdout}");
}

#[test]
fn sim_help_exits_0() {
    let dir = TempDir::new("help");
    let o = quadloop(&["sim", "--help"], dir.path());
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let stdout = text(&o.stdout);
    for flag in ["--out", "--duration", "--gains", "--fidelity", "--seed"] {
        assert!(stdout.contains(flag), "{flag} missing from help:\n{stdout}");
    }
}

/// `quadloop run` and each process role answer bad input the way `sim` does: one line on
/// stderr, exit code 2, and no run directory that looks complete (no report.json).
#[test]
fn run_and_every_role_reject_bad_input_in_one_line_with_exit_2() {
    let dir = TempDir::new("bad-run-and-roles");
    let bad = dir.write(
        "bad.toml",
        "name = \"x\"\nduration = -1.0\n[reference]\nxy = { kind = \"hold\", x = 0.0, y = 0.0 }\nz = { kind = \"constant\", value = 1.0 }\n",
    );
    let malformed = dir.write("malformed.toml", "name = \"x\"\nduration = [\n");
    let bad_fault = dir.write(
        "bad-fault.toml",
        "name = \"x\"\nduration = 1.0\n[reference]\nxy = { kind = \"hold\", x = 0.0, y = 0.0 }\nz = { kind = \"constant\", value = 1.0 }\n[[faults]]\nkind = \"delay\"\ntopic = \"command\"\nat = 0.5\nticks = 0\n",
    );
    let missing = dir.path().join("missing.toml");
    let good = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/exp3.toml");
    let out = dir.path().join("out");
    let (bad, malformed, bad_fault, missing, good, out_s) = (
        bad.to_str().unwrap(),
        malformed.to_str().unwrap(),
        bad_fault.to_str().unwrap(),
        missing.to_str().unwrap(),
        good.to_str().unwrap(),
        out.to_str().unwrap(),
    );
    let mut cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["run", missing, "--out", out_s], "missing.toml"),
        (vec!["run", malformed, "--out", out_s], "malformed.toml"),
        (vec!["run", bad, "--out", out_s], "duration"),
        (vec!["run", bad_fault, "--out", out_s], "faults[0].ticks"),
        (
            vec!["run", "exp3", "--clock", "bogus", "--out", out_s],
            "--clock",
        ),
        (
            vec!["run", "exp3", "--cores", "999", "--out", out_s],
            "--cores",
        ),
        (
            vec!["run", "exp3", "--margin-us", "abc", "--out", out_s],
            "--margin-us",
        ),
        (
            vec!["run", "exp3", "--duration", "0", "--out", out_s],
            "duration",
        ),
    ];
    for role in ["plant", "controller", "reference"] {
        cases.push((
            vec![role, "--scenario", missing, "--namespace", "t"],
            "missing.toml",
        ));
        cases.push((
            vec![role, "--scenario", bad, "--namespace", "t"],
            "duration",
        ));
        cases.push((
            vec![role, "--scenario", good, "--namespace", "a/b"],
            "--namespace",
        ));
        cases.push((vec![role, "--namespace", "t"], "--scenario"));
    }
    cases.push((
        vec![
            "logger",
            "--scenario",
            bad_fault,
            "--namespace",
            "t",
            "--out",
            out_s,
        ],
        "faults[0].ticks",
    ));
    for (args, names) in &cases {
        let o = quadloop(args, dir.path());
        let stderr = text(&o.stderr);
        assert_eq!(o.status.code(), Some(EXIT_USAGE), "{args:?}: {stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{args:?}: {stderr}");
        assert!(
            stderr.contains(names),
            "{args:?}: {stderr} does not name {names}"
        );
        assert!(!out.join("report.json").exists(), "{args:?} left a report");
    }
}
