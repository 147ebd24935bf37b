//! The `state` topic (`quadloop::StateSample`, for foreign controllers): the plant publishes
//! one every tick and the logger accounts for it like the loop's topics: received, gaps
//! counted as lost, its hop latency in `report.json`, `report.md` and `latency/`.

use std::fs;

mod common;
use common::{quadloop, report, serial, text, TempDir};

/// Two seconds of Exp. 1 in lockstep: a state sample of every tick reached the logger, none
/// lost, each with its hop latency measured; the loop's own figures are as before.
#[test]
fn a_lockstep_run_delivers_a_state_sample_every_tick() {
    let _serial = serial();
    let dir = TempDir::new("state-topic");
    let run = dir.join("run");
    let o = quadloop(&[
        "run",
        "exp1",
        "--clock",
        "lockstep",
        "--duration",
        "2",
        "--no-plots",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}{}", text(&o.stdout), text(&o.stderr));
    let r = report(&run);
    assert_eq!(r["outcome"], "completed", "{}", r["outcome_reason"]);
    let ticks = r["ticks"].as_u64().unwrap();
    assert_eq!(ticks, 2000);
    for topic in ["sensor", "truth", "reference", "command", "state"] {
        assert_eq!(
            r["lost_samples"][topic], 0,
            "{topic}: {}",
            r["lost_samples"]
        );
    }
    // one state sample a tick came, each timed once: no gap, no duplicate
    let hop = &r["latency"]["hop"]["state"];
    assert_eq!(hop["count"], ticks, "{hop}");
    assert!(hop["p50_ns"].as_u64().unwrap() > 0, "{hop}");
    assert_eq!(r["latency"]["hop"]["sensor"]["count"], ticks);
    assert_eq!(r["tick_accounting"]["recorded"], ticks);
    assert_eq!(r["deadline_misses"], 0);
    assert!(run.join("latency/hop_state.hgrm").is_file());
    let md = fs::read_to_string(run.join("report.md")).unwrap();
    assert!(md.contains("| hop state (plant → logger) | 2000 |"), "{md}");
    assert!(md.contains("| lost state | 0 |"), "{md}");
}
