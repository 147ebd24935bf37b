//! The hand-written Python frames module (`bindings/python/quadloop_frames.py`, docs/frames.md)
//! against the `frames` crate and `frames::kinematics`: every function, for a set of attitudes, rates
//! and torques, to 1e-12. The system `python3` runs `tests/python/frames_check.py`, which
//! first checks the module on its own (round trips, the worked example, NED/FRD), then
//! evaluates the calls it is given as JSON on stdin.
//!
//! Without python3 the test prints `SKIPPED main check: ...` and passes, unless `CI` is set:
//! CI must run it (the habit of `launch/tests/abi.rs`, which needs python3 as well).

use frames::kinematics::TiltTrig;
use nalgebra::Matrix3;
use scenario::PlantModel;
use serde_json::{json, Value};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

const TOL: f64 = 1e-12;

/// Paper angles η away from φ = ±π/2, some outside (−π, π] in ψ.
const ATTITUDES: [[f64; 3]; 9] = [
    [0.0, 0.0, 0.0],
    [0.3, -0.2, 1.1],
    [-0.7, 1.2, -2.9],
    [1.3, -2.5, 3.0],
    [0.01, 0.02, -0.03],
    [-1.4, 0.4, 0.7],
    [0.5, 3.0, -1.5],
    [0.2, 0.1, 4.0],
    [0.0, -0.2, std::f64::consts::FRAC_PI_2],
];

/// Z-Y-X angles (roll, pitch, yaw) away from pitch = ±π/2.
const ZYX: [[f64; 3]; 6] = [
    [0.0, 0.0, 0.0],
    [1.1, -0.1, 0.3],
    [-2.9, 0.6, -0.7],
    [3.0, -1.25, 1.3],
    [-0.03, 0.01, 0.01],
    [0.0, 0.2, std::f64::consts::FRAC_PI_2],
];

/// Quaternions (w, x, y, z), not all normalised, some with w < 0.
const QUATERNIONS: [[f64; 4]; 6] = [
    [1.0, 0.0, 0.0, 0.0],
    [0.9, 0.1, -0.3, 0.2],
    [-0.5, 0.5, 0.5, -0.5],
    [2.0, 0.3, 0.0, -0.4],
    [0.1, 0.0, 0.0, 1.0],
    [0.3, -0.8, 0.2, 0.1],
];

/// Euler rates, body rates and torques, used as any of these.
const VECTORS: [[f64; 3]; 3] = [[0.7, -1.3, 2.1], [0.1, -0.2, 0.05], [-3.0, 0.0, 1.5]];

const MODELS: [PlantModel; 2] = [PlantModel::Paper, PlantModel::RigidBody];

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// One Python call and what the `frames` crate gives for it, flattened (matrices row by row).
struct Call {
    name: &'static str,
    args: Value,
    want: Vec<f64>,
}

fn rows(m: &Matrix3<f64>) -> Value {
    json!((0..3)
        .map(|i| (0..3).map(|j| m[(i, j)]).collect::<Vec<_>>())
        .collect::<Vec<_>>())
}

fn flat(m: &Matrix3<f64>) -> Vec<f64> {
    (0..3)
        .flat_map(|i| (0..3).map(move |j| m[(i, j)]))
        .collect()
}

fn calls() -> Vec<Call> {
    let mut calls = Vec::new();
    let mut call = |name, args: Value, want: Vec<f64>| calls.push(Call { name, args, want });

    // Matrices to read angles from: those of the attitudes, and two that are not rotations,
    // so that the entries each function reads, and its clamping, are pinned.
    let mut matrices: Vec<Matrix3<f64>> = ATTITUDES.map(frames::matrix_from_euler).to_vec();
    matrices.extend(ZYX.map(frames::matrix_from_zyx));
    matrices.push(Matrix3::new(0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, -0.8, 0.9));
    matrices.push(Matrix3::new(
        -0.3, 0.6, 0.2, 0.5, -0.4, 0.1, -1.3, 1.2, -0.7,
    ));

    for eta in ATTITUDES {
        call(
            "matrix_from_euler",
            json!([eta]),
            flat(&frames::matrix_from_euler(eta)),
        );
        call(
            "quaternion_from_euler",
            json!([eta]),
            frames::quaternion_from_euler(eta).to_vec(),
        );
        call(
            "zyx_from_euler",
            json!([eta]),
            frames::zyx_from_euler(eta).to_vec(),
        );
        for v in VECTORS {
            call(
                "body_rates",
                json!([eta, v]),
                frames::body_rates(eta, v).to_vec(),
            );
            call(
                "euler_rates",
                json!([eta, v]),
                frames::euler_rates(eta, v).to_vec(),
            );
        }
        for model in MODELS {
            let t = TiltTrig::of(eta[0], eta[1]);
            call(
                "rate_matrix",
                json!([model.name(), eta]),
                flat(&t.rate_matrix(model)),
            );
            call(
                "rate_matrix_inverse",
                json!([model.name(), eta]),
                flat(&t.rate_matrix_inverse(model)),
            );
            for v in VECTORS {
                call(
                    "generalised_torque",
                    json!([model.name(), eta, v]),
                    frames::generalised_torque(model, eta, v).to_vec(),
                );
                call(
                    "body_torque",
                    json!([model.name(), eta, v]),
                    frames::body_torque(model, eta, v).to_vec(),
                );
            }
        }
    }
    for rpy in ZYX {
        call(
            "matrix_from_zyx",
            json!([rpy]),
            flat(&frames::matrix_from_zyx(rpy)),
        );
        call(
            "quaternion_from_zyx",
            json!([rpy]),
            frames::quaternion_from_zyx(rpy).to_vec(),
        );
        call(
            "euler_from_zyx",
            json!([rpy]),
            frames::euler_from_zyx(rpy).to_vec(),
        );
    }
    let mut quaternions = QUATERNIONS.to_vec();
    quaternions.extend(ATTITUDES.map(frames::quaternion_from_euler));
    for q in quaternions {
        call(
            "matrix_from_quaternion",
            json!([q]),
            flat(&frames::matrix_from_quaternion(q)),
        );
        call(
            "euler_from_quaternion",
            json!([q]),
            frames::euler_from_quaternion(q).to_vec(),
        );
        call(
            "zyx_from_quaternion",
            json!([q]),
            frames::zyx_from_quaternion(q).to_vec(),
        );
    }
    for m in &matrices {
        call(
            "euler_from_matrix",
            json!([rows(m)]),
            frames::euler_from_matrix(m).to_vec(),
        );
        call(
            "zyx_from_matrix",
            json!([rows(m)]),
            frames::zyx_from_matrix(m).to_vec(),
        );
    }
    calls
}

/// Whether python3 runs here; if not, says so loudly, and fails under CI.
fn have_python() -> bool {
    let found = Command::new("python3")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !found {
        eprintln!(
            "SKIPPED main check: bindings/python/quadloop_frames.py against the frames crate: \
             no python3 on PATH"
        );
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must have python3 to check bindings/python/quadloop_frames.py"
        );
    }
    found
}

#[test]
fn python_frames_agree_with_bus_frames() {
    if !have_python() {
        return;
    }
    let calls = calls();
    let input: Vec<Value> = calls
        .iter()
        .map(|c| json!({"fn": c.name, "args": c.args}))
        .collect();
    let mut child = Command::new("python3")
        .arg(repo().join("tests/python/frames_check.py"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(serde_json::to_string(&input).unwrap().as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "frames_check.py failed:\n{stderr}");
    let got: Vec<Vec<f64>> = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("frames_check.py's output: {e}\n{stderr}"));
    assert_eq!(got.len(), calls.len());

    let mut wrong = Vec::new();
    for (c, got) in calls.iter().zip(&got) {
        let agree =
            got.len() == c.want.len() && got.iter().zip(&c.want).all(|(g, w)| (g - w).abs() <= TOL);
        if !agree {
            wrong.push(format!(
                "{}({}): Python {got:?}, Rust {:?}",
                c.name, c.args, c.want
            ));
        }
    }
    assert!(
        wrong.is_empty(),
        "{} of {} calls disagree:\n{}",
        wrong.len(),
        calls.len(),
        wrong.join("\n")
    );
    eprintln!(
        "{} calls agree with the frames crate to {TOL:e}",
        calls.len()
    );
}

/// Every function the `frames` crate has is in the Python module (under the same name), and the
/// module imports nothing but `math`: it must run without a virtual environment.
#[test]
fn python_module_has_every_function_and_only_the_standard_library() {
    let python =
        std::fs::read_to_string(repo().join("bindings/python/quadloop_frames.py")).unwrap();
    let rust = std::fs::read_to_string(repo().join("frames/src/lib.rs")).unwrap();
    let public: Vec<&str> = rust
        .lines()
        .filter_map(|l| l.strip_prefix("pub fn "))
        .map(|l| l.split('(').next().unwrap())
        .collect();
    assert!(public.len() >= 14, "{public:?}");
    for name in public {
        assert!(
            python.contains(&format!("\ndef {name}(")),
            "frames::{name} is missing from quadloop_frames.py"
        );
    }
    let imports: Vec<&str> = python
        .lines()
        .filter(|l| l.starts_with("import ") || l.starts_with("from "))
        .collect();
    assert_eq!(imports, ["import math"]);
}
