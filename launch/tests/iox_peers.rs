//! Only the run's own processes get into an iceoryx2 loop (docs/design.md, "Who is in the
//! loop"): an unrelated process of the same user (this test) that opens the run's services
//! while a lockstep run flies, reads its sensor samples and publishes commands with the right
//! seq and zero thrust, is found by the launcher and logged, its commands are dropped by the
//! plant and the logger and counted, and the run flies as `sim` flies it, bit for bit.

mod common;

use bus::ports::Bus;
use bus::{CommandSample, SensorSample};
use common::*;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

/// `quadloop run exp1 --clock lockstep` into `run`, nothing recorded, with or without
/// `QUADLOOP_PEERS=same-user`.
fn lockstep_exp1(run: &std::path::Path, duration: &str, same_user: bool) -> Child {
    let mut cmd = Command::new(BIN);
    cmd.args(["run", "exp1", "--clock", "lockstep", "--duration", duration])
        .args(["--record", "none", "--no-plots", "--out"])
        .arg(run)
        .stdin(Stdio::null())
        .stdout(Stdio::null());
    if same_user {
        cmd.env(bus::ports::PEERS_VAR, "same-user");
    } else {
        cmd.env_remove(bus::ports::PEERS_VAR);
    }
    cmd.spawn().unwrap()
}

/// `QUADLOOP_PEERS=same-user` for this process's own ports; set after the launcher child
/// is spawned (which is given the variable, or not, explicitly).
fn admit_everyone_of_this_user() {
    std::env::set_var(bus::ports::PEERS_VAR, "same-user");
}

#[test]
fn a_stranger_on_the_services_is_found_and_its_commands_are_dropped() {
    let _serial = serial();
    let dir = TempDir::new("iox-peers");
    let run = dir.join("run");
    let duration = "8";
    let mut child = lockstep_exp1(&run, duration, false);
    let names = run_names(&wait_for_event(&run, "t0 = "));
    // the stray's own ports take the run's processes for peers (else its subscriber would
    // drop the plant's samples: the plant is not of the stray's run)
    admit_everyone_of_this_user();
    let stray = Bus::open(names, "stray").expect("a process of the same user opens the run");
    let sensor = stray.subscriber::<SensorSample>(8, false).unwrap();
    let command = stray.publisher::<CommandSample>().unwrap();

    // answer every sensor sample seen first, with thrust 0: the vehicle would fall
    let mut sent = 0u64;
    let status = until_exit(&mut child, 120, || {
        while let Ok(Some(s)) = sensor.try_recv() {
            let c = CommandSample {
                seq: s.seq,
                thrust: 0.0,
                ..CommandSample::default()
            };
            if command.send(&c).is_ok() {
                sent += 1;
            }
        }
        std::thread::sleep(Duration::from_micros(200));
    });
    assert!(status.success(), "{status}");
    assert!(sent > 100, "the stranger answered {sent} sensor samples");
    drop((sensor, command, stray));

    let r = report(&run);
    assert_eq!(r["outcome"], "completed", "{}", r["outcome_reason"]);
    assert_eq!(r["refused_peers"], 1, "this process, once");
    let plant = &r["processes"]["role_counters"]["plant"];
    assert_eq!(plant["iox_refused.command"], 1, "{plant}");
    assert!(
        plant["iox_refused_samples.command"].as_u64().unwrap() > 0,
        "{plant}"
    );
    assert_eq!(plant["commands_out_of_sequence"], 0, "{plant}");
    let events = std::fs::read_to_string(run.join("events.log")).unwrap();
    let me = std::process::id();
    for port in ["subscriber on sensor", "publisher on command"] {
        assert!(
            events.contains(&format!("a process not of the run, pid {me} uid "))
                && events.contains(port),
            "{port}: {events}"
        );
    }
    assert!(
        events.contains(&format!(
            "security: plant: iceoryx2: command: refused publisher pid {me}"
        )),
        "{events}"
    );

    // nothing of the stranger's got into the flight
    let sim = dir.join("sim");
    let o = quadloop(
        &["sim", "exp1", "--duration", duration, "--no-plots"]
            .into_iter()
            .chain(["--out", sim.to_str().unwrap()])
            .collect::<Vec<_>>(),
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(metric_bits(&report(&sim)), metric_bits(&r));
}

/// With `QUADLOOP_PEERS=same-user` (a controller started by hand, under a debugger) every
/// process of the user is of the run: the same reader is not reported, and the log says why.
#[test]
fn same_user_peers_admit_a_process_started_by_hand() {
    let _serial = serial();
    let dir = TempDir::new("iox-peers-same-user");
    let run = dir.join("run");
    let mut child = lockstep_exp1(&run, "4", true);
    let names = run_names(&wait_for_event(&run, "t0 = "));
    admit_everyone_of_this_user();
    let reader = Bus::open(names, "by-hand").unwrap();
    let sensor = reader.subscriber::<SensorSample>(8, false).unwrap();
    let mut read = 0;
    let status = until_exit(&mut child, 120, || {
        while let Ok(Some(_)) = sensor.try_recv() {
            read += 1;
        }
        std::thread::sleep(Duration::from_millis(1));
    });
    assert!(status.success(), "{status}");
    assert!(read > 0);
    let r = report(&run);
    assert_eq!(r["outcome"], "completed", "{}", r["outcome_reason"]);
    assert_eq!(r["refused_peers"], 0);
    let events = std::fs::read_to_string(run.join("events.log")).unwrap();
    assert!(events.contains("QUADLOOP_PEERS=same-user"), "{events}");
    assert!(!events.contains("not of the run, pid"), "{events}");
}
