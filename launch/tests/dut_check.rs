//! `quadloop dut check --launch FILE.toml` (issue 15, docs/controller-interface.md): the
//! Python PD example passes; `examples/python/faulty_controller.py` fails with each of its
//! mistakes, and the check says which in plain words, with exit code 2.

mod common;

use common::*;
use std::path::Path;

/// A launch file for faulty_controller.py with `mistake`, in `dir`.
fn faulty(dir: &TempDir, mistake: &str) -> String {
    faulty_launch_file(dir, mistake, "")
}

fn check(venv: &Path, launch: &str, extra: &[&str]) -> (Option<i32>, String, String) {
    let o = run_with_venv(
        venv,
        &[&["dut", "check", "--launch", launch], extra].concat(),
    );
    (o.status.code(), text(&o.stdout), text(&o.stderr))
}

#[test]
fn the_pd_example_passes_and_each_mistake_is_named() {
    let _serial = serial();
    let venv = python_venv();
    let dir = TempDir::new("dut-check");

    let pd = repo_root().join("examples/python/pd.toml");
    let (code, out, err) = check(&venv, pd.to_str().unwrap(), &[]);
    assert_eq!(code, Some(0), "{out}{err}");
    assert!(
        out.contains("ok: every one of 2000 ticks answered in time"),
        "{out}"
    );

    // a payload type one field short: iceoryx2 refuses it, and only the process sees why
    let (code, _, err) = check(&venv, &faulty(&dir, "layout"), &[]);
    assert_eq!(code, Some(2), "{err}");
    for needle in [
        "- it did not start: the controller process ended before the run began",
        "- a publisher on command never appeared",
        "- iceoryx2 said IncompatibleTypes: the type name, size or alignment",
        "the bench offers (iceoryx2 0.10.0,",
        ": quadloop::CommandSample (480 bytes, alignment 8; you publish",
        "  | iceoryx2_ffi_python.PublishSubscribeOpenError: IncompatibleTypes",
    ] {
        assert!(err.contains(needle), "{needle:?} not in\n{err}");
    }

    let short = ["--duration", "0.5", "--timeout", "3"];
    let (code, _, err) = check(&venv, &faulty(&dir, "seq"), &short);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("answers carried the wrong seq"), "{err}");
    assert!(err.contains("the check stopped the run after 3 s"), "{err}");

    let (code, _, err) = check(&venv, &faulty(&dir, "silent"), &short);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("- no answer in time for"), "{err}");
    assert!(!err.contains("wrong seq"), "{err}");

    let (code, _, err) = check(&venv, &faulty(&dir, "crash"), &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("- the run was aborted: the controller process ended during the run"),
        "{err}"
    );
    assert!(
        err.contains("  | RuntimeError: faulty_controller: --mistake crash"),
        "its stderr is relayed:\n{err}"
    );
}

/// Without Python: a process that never opens a port, and bad input.
#[test]
fn a_process_without_ports_and_bad_input_are_told_apart() {
    let _serial = serial();
    let dir = TempDir::new("dut-check-bare");
    let launch = dir.join("sleeper.toml");
    std::fs::write(
        &launch,
        "[controller]\ncommand = [\"sh\", \"-c\", \"echo waiting for nothing >&2; exec sleep 30\"]\nready_timeout = 1.0\n",
    )
    .unwrap();
    let o = quadloop(&["dut", "check", "--launch", launch.to_str().unwrap()]);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    for needle in [
        "- it did not start: the external controller (sh -c echo waiting for nothing >&2; exec sleep 30) was not ready within its ready_timeout of 1 s",
        "- a publisher on command never appeared",
        "- a subscriber of its own on sensor never appeared",
        "- a subscriber of its own on reference never appeared",
        "  | waiting for nothing",
    ] {
        assert!(err.contains(needle), "{needle:?} not in\n{err}");
    }

    let no_controller = dir.join("plant-only.toml");
    std::fs::write(&no_controller, "[plant]\nrt = \"other\"\n").unwrap();
    for (args, start) in [
        (
            vec!["--launch", no_controller.to_str().unwrap()],
            format!(
                "quadloop: error: {}: controller.command: missing",
                no_controller.display()
            ),
        ),
        (
            vec!["--launch", "no/such.toml"],
            "quadloop: error: no/such.toml: file: cannot read".to_string(),
        ),
        (
            vec!["--launch", launch.to_str().unwrap(), "no-such-scenario"],
            "quadloop: error: ".to_string(),
        ),
    ] {
        let o = quadloop(&[&["dut", "check"], args.as_slice()].concat());
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.starts_with(&start) && err.lines().count() == 1,
            "{args:?}: {err}"
        );
    }
}

/// A controller slower than its launch file's `command_timeout`: its answers are called
/// late (not a wrong seq), the check warns that the timeout is below its answer times, and
/// the header names the model and fidelity asked for.
#[test]
fn a_slow_controller_is_called_late_and_the_timeout_below_its_answers_is_named() {
    let _serial = serial();
    let venv = python_venv();
    let dir = TempDir::new("dut-check-slow");
    let launch = faulty_launch_file(&dir, "slow", "command_timeout = 0.002");
    let (code, out, err) = check(
        &venv,
        &launch,
        &[
            "--duration",
            "0.5",
            "--model",
            "rigid-body",
            "--fidelity",
            "rotors",
        ],
    );
    assert_eq!(code, Some(2), "{out}{err}");
    assert!(err.contains("model rigid-body, fidelity rotors"), "{err}");
    assert!(err.contains("answers came late"), "{err}");
    assert!(
        !err.contains("wrong seq"),
        "a late answer is not a wrong seq: {err}"
    );
    assert!(
        err.contains("at or above the launch file's controller.command_timeout (2.0 ms)"),
        "{err}"
    );
}
