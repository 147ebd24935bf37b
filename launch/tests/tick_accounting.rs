//! Every tick accounted for (issue 14, docs/design.md): a real-time run with a dropped
//! reference, a stalled controller and a restarted logger puts each tick in exactly one of
//! `tick_accounting`'s fields, and they add up to `ticks`.

mod common;

use common::*;

const FAULTS: &str = r#"
[[faults]]
kind = "drop"
topic = "reference"
at = 1.0
duration = 0.05
every = 1

[[faults]]
kind = "stall"
process = "controller"
at = 2.0
duration = 0.1

[[faults]]
kind = "kill"
process = "logger"
at = 4.0
restart_after = 0.3
"#;

#[test]
fn every_tick_of_a_run_with_faults_is_counted_once() {
    let _serial = serial();
    let dir = TempDir::new("tick-accounting");
    let scenario = exp1_with(&dir, FAULTS);
    let run = dir.join("run");
    let o = quadloop(&[
        "run",
        scenario.to_str().unwrap(),
        "--duration",
        "7",
        "--out",
        run.to_str().unwrap(),
    ]);
    let r = report(&run);
    // the accounting is what is on trial: every tick flown, whatever the vehicle did. After
    // the dropped references it may stray out of its safety box (the controller holds the
    // reference it had for up to a second: a known weakness); it must not stop early
    let outcome = r["outcome"].as_str().unwrap_or("");
    println!("outcome {outcome}: {}", r["outcome_reason"]);
    assert!(
        matches!(outcome, "completed" | "left_safety_box" | "crashed"),
        "{}{}",
        text(&o.stdout),
        text(&o.stderr)
    );
    assert_eq!(r["ticks"], 7000, "{}", r["outcome_reason"]);
    let a = &r["tick_accounting"];
    let field = |k: &str| a[k].as_u64().unwrap_or_else(|| panic!("{k}: {a}"));
    let sum: u64 = ["recorded", "overrun", "no_command", "lost", "logger_gap"]
        .iter()
        .map(|k| field(k))
        .sum();
    println!("ticks {}: {a}", r["ticks"]);
    assert_eq!(Some(sum), r["ticks"].as_u64(), "{a}");
    // each fault shows where it should
    assert!(field("lost") >= 50, "50 references dropped: {a}");
    assert!(r["lost_samples"]["reference"].as_u64().unwrap() >= 50);
    assert!(field("no_command") > 0, "a 100 ms controller stall: {a}");
    assert!(field("logger_gap") > 0, "a logger down for 0.3 s: {a}");
    assert!(field("logger_gap") <= r["logger_gap_ticks"].as_u64().unwrap());
    assert_eq!(
        field("recorded"),
        r["processes"]["role_counters"]["logger"]["ticks_recorded"]
    );
    // the metrics cover the recorded ticks and those flown on a held command; what they
    // leave out (the gap, the dropped references) is said, and is no more than that
    let left_out = r["metrics_ticks_left_out"]
        .as_u64()
        .expect("metrics_ticks_left_out");
    println!("metrics_ticks_left_out {left_out}");
    assert!(left_out > field("logger_gap"), "{left_out}: {a}");
    assert!(
        left_out <= field("lost") + field("logger_gap"),
        "{left_out}: {a}"
    );
    // an overrun tick that also lost a sample, or fell in the gap, is counted there
    assert!(field("overrun") <= r["overruns"].as_u64().unwrap(), "{a}");
}

/// `sim` records every tick.
#[test]
fn sim_records_every_tick() {
    let dir = TempDir::new("tick-accounting-sim");
    let out = dir.join("sim");
    let o = quadloop(&[
        "sim",
        "exp2",
        "--duration",
        "3",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let r = report(&out);
    assert_eq!(r["tick_accounting"]["recorded"], r["ticks"]);
    assert_eq!(r["ticks"], 3000);
    for k in ["overrun", "no_command", "lost", "logger_gap"] {
        assert_eq!(r["tick_accounting"][k], 0, "{k}");
    }
}
