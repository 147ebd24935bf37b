//! A controller quadloop did not write, in Python with the official iceoryx2 package,
//! flies exp1 as the device under test (issue 15, `examples/python/pd_controller.py`). The
//! test makes the pinned environment itself (`examples/python/venv.sh`, under `target/`).

mod common;

use common::*;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The examples' venv, made if needed (once at a time: the process tests' lock is held).
fn venv() -> PathBuf {
    let o = Command::new(root().join("examples/python/venv.sh"))
        .output()
        .expect("examples/python/venv.sh runs");
    assert!(
        o.status.success(),
        "could not make the Python environment (python3 and PyPI are needed):\n{}",
        text(&o.stderr)
    );
    PathBuf::from(text(&o.stdout).trim())
}

/// `quadloop run` with the venv's python3 first on PATH, as pd.toml expects.
fn run_with_venv(venv: &Path, args: &[&str]) -> std::process::Output {
    let path = format!(
        "{}:{}",
        venv.join("bin").display(),
        std::env::var("PATH").unwrap_or_default()
    );
    Command::new(BIN)
        .args(args)
        .env("PATH", path)
        .stdin(std::process::Stdio::null())
        .output()
        .unwrap()
}

#[test]
fn the_python_pd_controller_flies_exp1_in_lockstep() {
    let _serial = serial();
    let venv = venv();
    let dir = TempDir::new("python-pd");
    let out = dir.join("run");
    let launch = root().join("examples/python/pd.toml");
    let started = std::time::Instant::now();
    let o = run_with_venv(
        &venv,
        &[
            "run",
            "exp1",
            "--clock",
            "lockstep",
            "--no-plots",
            "--launch",
            launch.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    );
    let wall = started.elapsed().as_secs_f64();
    assert!(o.status.success(), "{}{}", text(&o.stdout), text(&o.stderr));
    let r = report(&out);
    println!(
        "exp1 (45 s) in lockstep with the Python PD controller: {wall:.1} s wall, {:.2} simulated s a wall s",
        45.0 / r["wall_time_s"].as_f64().unwrap()
    );
    assert_eq!(r["outcome"], "completed", "{}", r["outcome_reason"]);
    assert_eq!(r["tick_accounting"]["recorded"], 45_000);
    let plant = &r["processes"]["role_counters"]["plant"];
    for k in [
        "commands_not_finite",
        "commands_out_of_range",
        "commands_out_of_sequence",
        "deadline_misses",
    ] {
        assert_eq!(plant[k], 0, "{k}: {plant}");
    }
    let rms = &r["metrics"]["rms_error"];
    println!("RMS error: {rms}");
    for (axis, bound) in [("x", 0.05), ("y", 0.05), ("z", 0.1)] {
        let e = rms[axis].as_f64().unwrap();
        assert!(e < bound, "RMS {axis} {e} m");
    }
    let log = std::fs::read_to_string(out.join("controller.log")).unwrap();
    assert!(log.contains("pd_controller: flying run exp1-"), "{log}");
    assert!(r["latency"]["sense_to_actuate"]["count"].as_u64().unwrap() > 40_000);
}
