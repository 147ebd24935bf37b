//! The two plant models (docs/frames.md): `rigid-body` is `paper` wherever the attitude
//! stays level and unyawed, and only the yaw-frame eq. (8) flies a path through a large
//! yaw turn on it.

use logger::report::{Outcome, Report};
use scenario::{Eq8Frame, Fidelity, PlantModel, Scenario};
use sim::evaluate;
use sim::scenarios::built_in;

fn scenario(name: &str) -> Scenario {
    built_in(name).unwrap().unwrap()
}

fn with_model(mut s: Scenario, model: PlantModel) -> Scenario {
    s.plant.model = model;
    s
}

/// Every metric of the two reports, pairwise.
fn metric_pairs(a: &Report, b: &Report) -> Vec<(String, f64, f64)> {
    let (a, b) = (
        serde_json::to_value(a.metrics).unwrap(),
        serde_json::to_value(b.metrics).unwrap(),
    );
    let mut pairs = Vec::new();
    for (key, value) in a.as_object().unwrap() {
        match value {
            serde_json::Value::Object(axes) => {
                for (axis, v) in axes {
                    let w = &b[key][axis];
                    pairs.push((
                        format!("{key}.{axis}"),
                        v.as_f64().unwrap(),
                        w.as_f64().unwrap(),
                    ));
                }
            }
            v => pairs.push((key.clone(), v.as_f64().unwrap(), b[key].as_f64().unwrap())),
        }
    }
    pairs
}

/// Exp. 2 and 3 fly straight up and down: φ, θ and ψ stay exactly 0, where the rigid
/// body's R(η) and W(η) are the paper's, so every metric agrees to 1e-9 relative.
#[test]
fn exp2_and_exp3_give_the_same_metrics_under_both_models() {
    for name in ["exp2", "exp2-case1", "exp3"] {
        for fidelity in [Fidelity::Ideal, Fidelity::Rotors] {
            let mut s = scenario(name);
            s.fidelity = fidelity;
            let paper = evaluate(&with_model(s.clone(), PlantModel::Paper));
            let rigid = evaluate(&with_model(s, PlantModel::RigidBody));
            assert_eq!(paper.outcome, Outcome::Completed, "{name}");
            assert_eq!(rigid.outcome, Outcome::Completed, "{name}");
            assert_eq!(
                (paper.model.as_str(), rigid.model.as_str()),
                ("paper", "rigid-body")
            );
            for (metric, p, r) in metric_pairs(&paper, &rigid) {
                assert!(
                    (p - r).abs() <= 1e-9 * p.abs().max(r.abs()),
                    "{name} {fidelity:?} {metric}: paper {p}, rigid-body {r}"
                );
            }
        }
    }
}

/// Exp. 1, 4 and 5 yaw a little: the models differ, but the paper's controller flies both.
#[test]
fn the_paper_controller_flies_exp1_exp4_exp5_on_the_rigid_body() {
    for name in ["exp1", "exp4", "exp5"] {
        let paper = evaluate(&scenario(name));
        let rigid = evaluate(&with_model(scenario(name), PlantModel::RigidBody));
        assert_eq!(
            rigid.outcome,
            Outcome::Completed,
            "{name}: {}",
            rigid.outcome_reason
        );
        let differ = metric_pairs(&paper, &rigid).iter().any(|(_, p, r)| p != r);
        assert!(differ, "{name}: ψ ≠ 0 should make the models differ");
        for (axis, p, r) in [
            ("x", paper.metrics.rms_error.x, rigid.metrics.rms_error.x),
            ("y", paper.metrics.rms_error.y, rigid.metrics.rms_error.y),
            ("z", paper.metrics.rms_error.z, rigid.metrics.rms_error.z),
        ] {
            assert!(
                (r - p).abs() < 0.05 * p + 1e-4,
                "{name} RMS {axis}: paper {p}, rigid-body {r}"
            );
        }
    }
}

/// The largest horizontal tracking error [m].
fn max_plane_error(r: &Report) -> f64 {
    r.metrics.max_error.x.max(r.metrics.max_error.y)
}

/// `yaw-turn` turns the heading through 180° on Exp. 1's path. On the rigid body, eq. (8)
/// in the yaw frame keeps to the path within centimetres; eq. (8) as printed (world
/// frame) loses it once ψ passes 90°, where its lateral feedback changes sign. On the
/// paper's plant, which ignores yaw, the printed eq. (8) is right. Both fidelities.
#[test]
fn a_large_yaw_turn_stays_on_the_path_only_with_the_rotated_eq_8() {
    for fidelity in [Fidelity::Rotors, Fidelity::Ideal] {
        let mut turn = scenario("yaw-turn");
        turn.fidelity = fidelity;
        assert_eq!(turn.plant.model, PlantModel::RigidBody);
        assert!(turn.eq8_in_yaw_frame());

        let rotated = evaluate(&turn);
        assert_eq!(
            rotated.outcome,
            Outcome::Completed,
            "{}",
            rotated.outcome_reason
        );
        let on_path = max_plane_error(&rotated);
        assert!(
            on_path < 0.1,
            "{fidelity:?}: rotated eq. (8) max plane error {on_path} m"
        );

        let mut printed = turn.clone();
        printed.controller.eq8_frame = Eq8Frame::World;
        printed.duration = 24.0;
        let unrotated = evaluate(&printed);
        let off_path = max_plane_error(&unrotated);
        assert!(
            unrotated.outcome == Outcome::Diverged || off_path > 5.0,
            "{fidelity:?}: world-frame eq. (8) should leave the path: {off_path} m, {}",
            unrotated.outcome_reason
        );

        let mut paper = printed;
        paper.plant.model = PlantModel::Paper;
        paper.duration = turn.duration;
        let ignores_yaw = evaluate(&paper);
        assert_eq!(ignores_yaw.outcome, Outcome::Completed);
        let error = max_plane_error(&ignores_yaw);
        assert!(
            error < 0.1,
            "{fidelity:?}: paper plant, printed eq. (8): {error} m"
        );
        eprintln!(
            "yaw-turn {fidelity:?}: max plane error {on_path:.4} m rotated, {off_path:.1} m \
             world frame (24 s), {error:.4} m on the paper plant"
        );
    }
}
