//! Sample faults (docs/design.md I5) injected into real processes by the shim in the publishing
//! port: each kind, with the counters that must account for it and the behaviour the
//! processes must show (plant rejects and holds, controller holds, failsafe engages, the
//! logger counts every gap). Lockstep where timing does not matter (each missing command
//! costs the plant its 200 ms lockstep timeout, so counts stay small), real time where it
//! does.

mod common;
use common::{exp1_with, quadloop, report, serial, text, Series, TempDir};
use serde_json::Value;
use std::path::Path;

/// Runs `scenario` for `duration` s with `clock` into `dir/name`; returns the report.
fn run(dir: &TempDir, name: &str, scenario: &Path, clock: &str, duration: &str) -> Value {
    let out = dir.join(name);
    let o = quadloop(&[
        "run",
        scenario.to_str().unwrap(),
        "--clock",
        clock,
        "--duration",
        duration,
        "--out",
        out.to_str().unwrap(),
    ]);
    let r = report(&out);
    assert!(
        o.status.success(),
        "{}{}\n{}",
        text(&o.stdout),
        text(&o.stderr),
        r["outcome_reason"]
    );
    assert_eq!(r["outcome"], "completed", "{}", r["outcome_reason"]);
    r
}

fn counter(r: &Value, role: &str, name: &str) -> u64 {
    r["processes"]["role_counters"][role][name]
        .as_u64()
        .unwrap_or_else(|| panic!("no {role}.{name} in {}", r["processes"]["role_counters"]))
}

/// Every tick of the run is accounted for: seen by the logger, and recorded complete but
/// for the `incomplete` ones a fault took a sample of.
fn assert_every_tick(r: &Value, ticks: u64, incomplete: u64) {
    assert_eq!(r["ticks"], ticks, "{}", r["lost_samples"]);
    assert_eq!(counter(r, "logger", "ticks_recorded"), ticks - incomplete);
}

#[test]
fn dropped_commands_are_deadline_misses_and_counted_gaps() {
    let _serial = serial();
    let dir = TempDir::new("fault-drop");
    let s = exp1_with(
        &dir,
        "[[faults]]\nkind = \"drop\"\ntopic = \"command\"\nat = 5.0\nevery = 2\ncount = 3\n",
    );
    let r = run(&dir, "run", &s, "lockstep", "7");
    assert_eq!(counter(&r, "controller", "fault.command.drop"), 3);
    assert_eq!(counter(&r, "plant", "deadline_misses"), 3);
    assert_eq!(r["deadline_misses"], 3);
    // the logger cannot tell a dropped command from one never computed: it is the
    // plant's miss (miss_causes), and the shim's counter above says it was dropped
    assert_eq!(
        r["miss_causes"]["command_skipped"], 3,
        "{}",
        r["miss_causes"]
    );
    // and misses.csv has a row for each, at the ticks dropped (every second one from 5.0 s:
    // 5001, 5003, 5005), with no sensor hop to show
    let misses = std::fs::read_to_string(dir.join("run").join("misses.csv")).unwrap();
    let rows: Vec<Vec<&str>> = misses.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(
        rows[0][..4],
        ["tick", "t", "cause", "host_stall"],
        "{misses}"
    );
    let ticks: Vec<(&str, &str, &str, &str)> =
        rows[1..].iter().map(|r| (r[0], r[2], r[3], r[5])).collect();
    assert_eq!(
        ticks,
        [
            ("5001", "command_skipped", "false", ""),
            ("5003", "command_skipped", "false", ""),
            ("5005", "command_skipped", "false", "")
        ],
        "{misses}"
    );
    assert_eq!(counter(&r, "plant", "failsafe_engaged"), 0);
    assert_every_tick(&r, 7000, 3);
}

/// Dropped sensor samples: the controller answers the next one, advances its compensators
/// over the ticks it never saw (`ticks_coasted`), and the plant holds the last command for
/// each. Three single drops from 5.0 s and two in a row at 6.0 s: five ticks in four gaps.
#[test]
fn dropped_sensor_samples_are_coasted_over() {
    let _serial = serial();
    let dir = TempDir::new("fault-drop-sensor");
    let s = exp1_with(
        &dir,
        "[[faults]]\nkind = \"drop\"\ntopic = \"sensor\"\nat = 5.0\nevery = 2\ncount = 3\n\
         [[faults]]\nkind = \"drop\"\ntopic = \"sensor\"\nat = 6.0\nevery = 1\ncount = 2\n",
    );
    let r = run(&dir, "run", &s, "lockstep", "7");
    assert_eq!(counter(&r, "plant", "fault.sensor.drop[0]"), 3);
    assert_eq!(counter(&r, "plant", "fault.sensor.drop[1]"), 2);
    assert_eq!(counter(&r, "controller", "sensor_samples_skipped"), 5);
    assert_eq!(counter(&r, "controller", "ticks_coasted"), 5);
    assert_eq!(counter(&r, "plant", "deadline_misses"), 5);
    assert_eq!(counter(&r, "plant", "failsafe_engaged"), 0);
    assert_every_tick(&r, 7000, 5);
}

#[test]
fn corrupt_commands_are_rejected_and_the_last_valid_one_held() {
    let _serial = serial();
    let dir = TempDir::new("fault-corrupt-command");
    let s = exp1_with(
        &dir,
        "[[faults]]\nkind = \"corrupt\"\ntopic = \"command\"\nat = 5.0\ncount = 2\nfield = \"thrust\"\nvalue = \"nan\"\n\
         [[faults]]\nkind = \"corrupt\"\ntopic = \"command\"\nat = 6.0\ncount = 3\nfield = \"tau_phi\"\nvalue = 1e9\n",
    );
    let r = run(&dir, "run", &s, "lockstep", "7");
    assert_eq!(counter(&r, "controller", "fault.command.corrupt[0]"), 2);
    assert_eq!(counter(&r, "plant", "commands_not_finite"), 2);
    assert_eq!(counter(&r, "plant", "commands_out_of_range"), 3);
    assert_eq!(counter(&r, "plant", "deadline_misses"), 0);
    assert_eq!(counter(&r, "plant", "failsafe_engaged"), 0);
    assert_eq!(r["counters"]["nonfinite_command_ticks"], 2);
    assert!(r["metrics"]["isci"]["u"].as_f64().unwrap().is_finite());
    assert!(r["metrics"]["max_tilt"].as_f64().unwrap() < 0.6);
    assert_every_tick(&r, 7000, 0);
}

/// A NaN attitude reference (eq. 8's φ*, which the plant does not check: a foreign
/// controller may send NaN there) flies on: the run completes, its φ figures are NaN (null in
/// `report.json`, which reads back), and the plant took every command.
#[test]
fn a_nan_attitude_reference_leaves_the_run_whole_and_its_figures_null() {
    let _serial = serial();
    let dir = TempDir::new("fault-nan-attitude-ref");
    let s = exp1_with(
        &dir,
        "[[faults]]\nkind = \"corrupt\"\ntopic = \"command\"\nat = 1.0\ncount = 3\nfield = \"phi_ref\"\nvalue = \"nan\"\n",
    );
    let r = run(&dir, "run", &s, "lockstep", "2");
    assert_eq!(counter(&r, "controller", "fault.command.corrupt"), 3);
    assert_eq!(counter(&r, "plant", "commands_not_finite"), 0);
    assert_eq!(r["metrics"]["itae"]["phi"], Value::Null, "{}", r["metrics"]);
    assert_eq!(r["metrics"]["rms_error"]["phi"], Value::Null);
    assert!(r["metrics"]["itae"]["theta"].as_f64().unwrap().is_finite());
    assert!(r["metrics"]["rms_error"]["z"].as_f64().unwrap() < 0.1);
    assert_every_tick(&r, 2000, 0);
}

#[test]
fn a_corrupt_sensor_channel_is_held_by_the_controller() {
    let _serial = serial();
    let dir = TempDir::new("fault-corrupt-sensor");
    let s = exp1_with(
        &dir,
        "[[faults]]\nkind = \"corrupt\"\ntopic = \"sensor\"\nat = 5.0\nduration = 0.1\nfield = \"z\"\nvalue = \"inf\"\n",
    );
    let r = run(&dir, "run", &s, "lockstep", "7");
    assert_eq!(counter(&r, "plant", "fault.sensor.corrupt"), 100);
    assert_eq!(counter(&r, "controller", "sensor_channels_held"), 100);
    assert_eq!(counter(&r, "plant", "deadline_misses"), 0);
    assert!(r["metrics"]["max_error"]["z"].as_f64().unwrap() < 0.5);
    assert_every_tick(&r, 7000, 0);
}

/// Dropping `truth` (the logger's topic) never touches the loop; the logger counts the
/// gaps, and the seed reproduces them exactly.
#[test]
fn random_drops_are_reproduced_by_the_seed_and_every_one_is_counted() {
    let _serial = serial();
    let dir = TempDir::new("fault-drop-random");
    let s = exp1_with(
        &dir,
        "[[faults]]\nkind = \"drop\"\ntopic = \"truth\"\nat = 2.0\nduration = 2.0\nprobability = 0.02\n",
    );
    let a = run(&dir, "a", &s, "lockstep", "5");
    let b = run(&dir, "b", &s, "lockstep", "5");
    let dropped = counter(&a, "plant", "fault.truth.drop");
    assert!(dropped > 10 && dropped < 100, "{dropped} of 2000");
    assert_eq!(counter(&b, "plant", "fault.truth.drop"), dropped);
    assert_eq!(a["lost_samples"]["truth"], dropped, "{}", a["lost_samples"]);
    assert_eq!(a["deadline_misses"], 0);
    for topic in ["sensor", "command", "reference"] {
        assert_eq!(a["lost_samples"][topic], 0, "{topic}");
    }
}

#[test]
fn duplicated_sensor_samples_are_answered_once() {
    let _serial = serial();
    let dir = TempDir::new("fault-duplicate");
    let s = exp1_with(
        &dir,
        "[[faults]]\nkind = \"duplicate\"\ntopic = \"sensor\"\nat = 5.0\ncount = 20\n",
    );
    let r = run(&dir, "run", &s, "lockstep", "6");
    assert_eq!(counter(&r, "plant", "fault.sensor.duplicate"), 20);
    assert_eq!(counter(&r, "plant", "deadline_misses"), 0);
    assert_eq!(counter(&r, "plant", "commands_out_of_sequence"), 0);
    let late = r["processes"]["late_or_duplicate_samples"]
        .as_u64()
        .unwrap();
    assert!(late >= 20, "{late}: {}", r["processes"]);
    assert_every_tick(&r, 6000, 0);
}

/// Reordered or delayed commands arrive after their tick: the plant holds the last valid
/// command, counts the miss and drops the stale one; the lockstep timeout keeps the run
/// going (no deadlock).
#[test]
fn reordered_and_delayed_commands_are_misses_not_deadlocks() {
    let _serial = serial();
    let dir = TempDir::new("fault-reorder-delay");
    let s = exp1_with(
        &dir,
        "[[faults]]\nkind = \"reorder\"\ntopic = \"command\"\nat = 5.0\ncount = 4\n\
         [[faults]]\nkind = \"delay\"\ntopic = \"command\"\nat = 6.0\ncount = 2\nticks = 1\n",
    );
    let r = run(&dir, "run", &s, "lockstep", "7");
    let misses = counter(&r, "plant", "deadline_misses");
    assert!((3..=6).contains(&misses), "{misses} misses");
    // a reordered or delayed command comes after the plant gave up on it: late, counted
    // apart from a wrong seq (`dut check` calls each what it is)
    assert!(
        counter(&r, "plant", "commands_late") >= 2,
        "{}",
        r["processes"]
    );
    assert_eq!(counter(&r, "plant", "commands_out_of_sequence"), 0);
    assert_every_tick(&r, 7000, 0);
}

/// A sensor frozen for 0.4 s in real time: the controller sees no new sample, the plant no
/// command; after the failsafe's 0.1 s hold it ramps the motors down, and the controller
/// takes over again when the sensor comes back.
#[test]
fn a_frozen_sensor_engages_the_failsafe_and_the_loop_recovers() {
    let _serial = serial();
    let dir = TempDir::new("fault-freeze");
    let s = exp1_with(
        &dir,
        "[[faults]]\nkind = \"freeze\"\ntopic = \"sensor\"\nat = 5.0\nduration = 0.4\n",
    );
    let r = run(&dir, "run", &s, "realtime", "8");
    // the plant publishes a (frozen) sensor sample each tick it is on time for; the ticks
    // it overran waiting for a command are counted as overruns instead
    let frozen = counter(&r, "plant", "fault.sensor.freeze");
    let overruns = counter(&r, "plant", "overruns");
    assert!(
        frozen > 0 && frozen + overruns >= 390,
        "{frozen} frozen, {overruns} overruns"
    );
    // held 0.1 s, then ramped down until the sensor came back at 5.4 s
    let ramped = counter(&r, "plant", "failsafe_ticks");
    let engaged = counter(&r, "plant", "failsafe_engaged");
    assert!(
        engaged >= 1 && ramped >= 250,
        "{engaged} engaged, {ramped} ramped"
    );
    let in_freeze = r["faults"][0]["reactions"]["failsafe_ticks"]
        .as_u64()
        .unwrap();
    assert!(
        in_freeze >= 250,
        "{in_freeze} ticks ramped down in the freeze"
    );
    // a host stall of more than the hold also engages it (seen on CI's shared host, and here
    // with two CPU hogs in 1 of 8 runs): each further engagement needs 100 more ticks
    // without a command than the freeze's 400
    let without_command =
        counter(&r, "plant", "deadline_misses") + counter(&r, "plant", "overruns");
    if engaged == 1 {
        assert!((250..=320).contains(&ramped), "{ramped} ticks ramped down");
    } else {
        assert!(
            without_command >= 390 + 100 * (engaged - 1),
            "{engaged} engagements with {without_command} ticks without a command"
        );
    }
    let skipped = counter(&r, "controller", "sensor_samples_skipped");
    assert!(skipped >= 300, "{skipped} skipped");
    // advanced over the failsafe's hold (100 ticks) of the freeze, and over any host stall
    let coasted = counter(&r, "controller", "ticks_coasted");
    assert!((100..=skipped).contains(&coasted), "{coasted} coasted");
    // the controller saw the frozen samples and knew them stale
    assert!(counter(&r, "controller", "stale_sensor_samples") >= 100);
    assert!(r["metrics"]["max_tilt"].as_f64().unwrap() < 0.6);
    assert_eq!(r["ticks"], 8000);
}

/// Sensor and actuator faults run in the plant process as they do in `sim`: a lockstep run
/// with a height dropout, x noise and a weak rotor (rotors fidelity) equals `sim` of the
/// same scenario bit for bit (I1 holds under plant faults), and the controller held exactly
/// the dropout's ticks.
#[test]
fn plant_faults_in_the_plant_process_equal_sim() {
    let _serial = serial();
    let dir = TempDir::new("fault-plant");
    let s = exp1_with(
        &dir,
        "[[faults]]\nkind = \"sensor-dropout\"\nchannel = \"z\"\nat = 5.0\nduration = 0.2\n\
         [[faults]]\nkind = \"sensor-noise\"\nchannel = \"x\"\nat = 6.0\nduration = 1.0\nsigma = 0.005\n\
         [[faults]]\nkind = \"rotor-efficiency\"\nrotor = 3\nat = 7.0\nefficiency = 0.8\n",
    );
    let rotors = std::fs::read_to_string(&s)
        .unwrap()
        .replace("fidelity = \"ideal\"", "fidelity = \"rotors\"");
    std::fs::write(&s, rotors).unwrap();
    let scenario = s.to_str().unwrap();
    let r = run(&dir, "run", &s, "lockstep", "9");
    let sim = dir.join("sim");
    let o = quadloop(&[
        "sim",
        scenario,
        "--duration",
        "9",
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(counter(&r, "controller", "sensor_channels_held"), 200);
    let rs = report(&sim);
    assert_eq!(
        rs["metrics"], r["metrics"],
        "lockstep with plant faults differs from sim"
    );
    assert_eq!(rs["faults"], r["faults"]);
    assert_every_tick(&r, 9000, 0);
}

/// `sensor-drift` end to end (docs/scenarios.md: "rate · (t − at) added" on [at, at +
/// duration)): in a lockstep run of Exp. 1 with x drifting at 2 cm/s from 4 s for 2 s, every
/// row's measured x is the true x plus exactly that inside the window and the true x
/// outside, every other channel reads true; the controller, which is not told, follows the
/// measurement, so the true x error grows to −2 cm/s · (t − 4 s) meanwhile; no guard holds
/// it (4 cm back in one tick is under the 100 units/s bound) and the report gives the fault
/// its largest error, undetected by design. The plant process does what `sim` does: the
/// same time series, byte for byte.
#[test]
fn a_sensor_drift_grows_as_specified_and_the_vehicle_follows_it() {
    let _serial = serial();
    let dir = TempDir::new("fault-drift");
    let (at, duration, rate) = (4.0, 2.0, 0.02);
    let s = exp1_with(
        &dir,
        &format!(
            "[[faults]]\nkind = \"sensor-drift\"\nchannel = \"x\"\nat = {at:?}\nduration = {duration:?}\nrate = {rate:?}\n"
        ),
    );
    let r = run(&dir, "run", &s, "lockstep", "8");
    assert_every_tick(&r, 8000, 0);
    let series = Series::read(&dir.join("run"));
    let col = |name: &str| series.column(name);
    let (x, x_meas, x_ref) = (col("x"), col("x_meas"), col("x_ref"));
    let others: Vec<(usize, usize)> = ["y", "z", "phi", "theta", "psi"]
        .iter()
        .map(|a| (col(a), col(&format!("{a}_meas"))))
        .collect();
    let drift = |t: f64| rate * (t - at);
    for &k in series.rows.keys() {
        let t = bus::tick_time(k);
        let measured = series.value(k, x_meas) - series.value(k, x);
        if t >= at && t < at + duration {
            assert!(
                (measured - drift(t)).abs() < 1e-12,
                "t = {t}: x measured {measured} off the truth, drift {}",
                drift(t)
            );
        } else {
            assert_eq!(
                measured, 0.0,
                "t = {t}: x measured off the truth outside the fault"
            );
        }
        for &(truth, meas) in &others {
            assert_eq!(series.value(k, meas), series.value(k, truth), "t = {t}");
        }
    }
    // the loop tracks the drifting measurement: the true error is the drift's opposite
    let true_error = |k: u64| series.value(k, x) - series.value(k, x_ref);
    let last = 5999;
    let full = drift(bus::tick_time(last));
    assert!(true_error(3999).abs() < 0.1 * full, "{}", true_error(3999));
    assert!(
        (true_error(last) + full).abs() < 0.1 * full,
        "true x error {} at the window's end, drift {full}",
        true_error(last)
    );
    assert!(
        true_error(7999).abs() < 0.1 * full,
        "not back: {}",
        true_error(7999)
    );
    assert_eq!(counter(&r, "controller", "sensor_channels_held"), 0);
    let fault = &r["faults"][0];
    assert_eq!(
        (
            fault["kind"].as_str(),
            fault["at_s"].as_f64(),
            fault["end_s"].as_f64()
        ),
        (Some("sensor-drift"), Some(at), Some(at + duration)),
        "{fault}"
    );
    assert!(fault["detected_s"].is_null(), "{fault}");
    assert_eq!(fault["reactions"]["sensor_held_ticks"], 0, "{fault}");
    let during = fault["max_error_during_m"].as_f64().unwrap();
    assert!(
        (during - rate * duration).abs() < 0.1 * rate * duration,
        "largest error during the drift {during}"
    );

    let sim = dir.join("sim");
    let o = quadloop(&[
        "sim",
        s.to_str().unwrap(),
        "--duration",
        "8",
        "--no-plots",
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        std::fs::read(sim.join("timeseries.csv")).unwrap()
            == std::fs::read(dir.join("run").join("timeseries.csv")).unwrap(),
        "the plant process drifts otherwise than sim"
    );
    assert_eq!(report(&sim)["faults"], r["faults"]);
}
