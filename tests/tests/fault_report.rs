//! The report's `faults` section from a real closed loop (`quadloop sim`'s libs): a height
//! dropout in Exp. 1 is detected on the tick it hits, the controller holds the measurement
//! on every tick of it, and the vehicle comes back within the tolerance; a small bias goes
//! unseen; faults `sim` does not apply are not reported.

use logger::faults::{FaultReactions, RECOVERY_TOLERANCE_M};
use logger::report::{Outcome, Report};
use scenario::faults::Fault;
use scenario::Scenario;
use sim::evaluate;

fn exp1_with(plan: &str) -> Scenario {
    #[derive(serde::Deserialize)]
    struct Plan {
        faults: Vec<Fault>,
    }
    let mut s = sim::scenarios::built_in("exp1").unwrap().unwrap();
    s.faults = toml::from_str::<Plan>(plan).unwrap().faults;
    s.validate().unwrap();
    s
}

#[test]
fn a_height_dropout_is_detected_held_and_recovered_from() {
    let s = exp1_with(
        r#"
        [[faults]]
        kind = "sensor-dropout"
        channel = "z"
        at = 12.0
        duration = 0.5
    "#,
    );
    let report = evaluate(&s);
    assert_eq!(
        report.outcome,
        Outcome::Completed,
        "{}",
        report.outcome_reason
    );
    assert_eq!(report.faults.len(), 1);
    let f = &report.faults[0];
    assert_eq!(f.kind, "sensor-dropout");
    assert_eq!(f.at_s, 12.0);
    assert_eq!(f.end_s, Some(12.5));
    let detected = f.detected_s.expect("the controller holds a NaN height");
    assert!((detected - 12.0).abs() < 1e-9, "detected at {detected} s");
    assert_eq!(
        f.reactions,
        FaultReactions {
            sensor_held_ticks: 500,
            ..FaultReactions::default()
        }
    );
    let baseline = f.baseline_error_m.expect("the fault hits after 1 s");
    assert!(baseline.is_finite() && baseline >= 0.0);
    assert_eq!(f.tolerance_m, RECOVERY_TOLERANCE_M.max(2.0 * baseline));
    let during = f.max_error_during_m.unwrap();
    let after = f.max_error_after_m.unwrap();
    assert!(during.is_finite() && after.is_finite());
    assert!(f.max_tilt_during_rad.unwrap().is_finite());
    assert!(f.max_tilt_after_rad.unwrap().is_finite());
    let recovery = f.recovery_time_s.expect("recovered before the run's end");
    assert!(
        recovery.is_finite() && recovery >= 0.0,
        "recovery time {recovery} s"
    );
    assert!((f.recovered_s.unwrap() - (12.5 + recovery)).abs() < 1e-9);

    // report.json carries it under its keys and reads back; report.md has the table
    let json = serde_json::to_value(&report).unwrap();
    assert_eq!(json["faults"][0]["reactions"]["sensor_held_ticks"], 500);
    assert_eq!(json["faults"][0]["detected_s"], 12.0);
    let back: Report = serde_json::from_value(json).unwrap();
    assert_eq!(back.faults, report.faults);
    let md = report.to_markdown();
    assert!(md.contains("## Faults"), "{md}");
    assert!(md.contains("sensor-dropout z at 12 s for 0.5 s"), "{md}");
}

#[test]
fn a_fault_free_run_has_an_empty_faults_list_and_no_faults_section() {
    let mut s = sim::scenarios::built_in("exp1").unwrap().unwrap();
    s.duration = 2.0;
    let report = evaluate(&s);
    assert!(report.faults.is_empty());
    let json = serde_json::to_value(&report).unwrap();
    // the key is always there (docs/design.md), so a script can index it without a guard
    assert_eq!(json.get("faults"), Some(&serde_json::json!([])));
    assert!(!report.to_markdown().contains("## Faults"));
}

#[test]
fn a_small_bias_goes_unseen_and_sim_reports_only_what_it_applies() {
    let s = exp1_with(
        r#"
        [[faults]]
        kind = "sensor-bias"
        channel = "x"
        at = 20.0
        duration = 3.0
        bias = 0.05
        [[faults]]
        kind = "corrupt"
        topic = "command"
        at = 15.0
        count = 20
        field = "thrust"
        value = "nan"
    "#,
    );
    let report = evaluate(&s);
    // the corrupt command needs `quadloop run`'s shim: not applied, not reported
    assert_eq!(report.faults.len(), 1, "{:?}", report.faults);
    let f = &report.faults[0];
    assert_eq!(f.kind, "sensor-bias");
    assert_eq!(f.detected_s, None, "{f:?}");
    assert_eq!(f.reactions, FaultReactions::default());
    // the controller tracks the biased x: the true x is 5 cm off
    let during = f.max_error_during_m.unwrap();
    assert!(during > 0.04, "max error during {during} m");
}
