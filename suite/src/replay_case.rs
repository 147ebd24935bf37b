//! A suite case that replays a recorded run (`replay = "DIR"` in a `[[case]]`,
//! docs/test-suites.md, "Replays"): the run directory is flown again in lockstep with its
//! recorded timing (`quadloop run --replay-timing`, docs/replay.md), and the case's
//! expectations judge the replay. A divergence seen once on a noisy host so becomes a
//! regression test. Everything that decides the flight comes from the recording: a key of
//! the case that would change it is refused.

use crate::expand::{dir_name, expectations, run_flags, timeout, Case};
use crate::file::{CaseEntry, ClockName, Loaded};
use replay::recording::Recording;
use std::path::Path;

/// The one case of `entry`, which replays `recording` (relative to the suite file).
pub fn expand(
    loaded: &Loaded,
    index: usize,
    entry: &CaseEntry,
    recording: &Path,
    at: &str,
) -> Result<Case, String> {
    refuse_flight_keys(entry, at)?;
    let dir = loaded.dir.join(recording);
    let rec = Recording::open(&dir, sim::VERSION).map_err(|e| format!("{at}.replay: {e}"))?;
    let scenario = sim::scenarios::load(&rec.scenario.display().to_string())
        .map_err(|e| format!("{at}.replay: {e}"))?;
    let clock = ClockName::Lockstep;
    let flags = run_flags(entry, at, clock, &loaded.dir)?;
    Ok(Case {
        dir_name: dir_name(&entry.name),
        id: entry.name.clone(),
        name: entry.name.clone(),
        entry: index,
        description: entry.description.clone(),
        clock,
        timeout_s: timeout(entry, at, clock, &scenario, None)?,
        expectations: expectations(entry, at, clock, scenario.duration)?,
        scenario,
        flags,
        tags: entry.tags.clone(),
        expect_verdict: entry.expect_verdict,
        params: Vec::new(),
        drawn: Vec::new(),
    })
}

/// The keys a replay takes from its recording, or cannot have.
fn refuse_flight_keys(entry: &CaseEntry, at: &str) -> Result<(), String> {
    let set = [
        ("scenario", !entry.scenario.is_empty()),
        ("duration", entry.duration.is_some()),
        ("gains", entry.gains.is_some()),
        ("fidelity", entry.fidelity.is_some()),
        ("model", entry.model.is_some()),
        ("seed", entry.seed.is_some()),
        ("weights", entry.weights.is_some()),
        ("launch", entry.launch.is_some()),
        ("faults", !entry.faults.is_empty()),
        ("matrix", !entry.matrix.is_empty()),
        ("monte_carlo", entry.monte_carlo.is_some()),
        (
            "clock",
            entry.clock.is_some_and(|c| c != ClockName::Lockstep),
        ),
    ];
    match set.iter().find(|(_, is_set)| *is_set) {
        Some((key, _)) => Err(format!(
            "{at}.{key}: a replay takes it from its recording (`replay`): remove it"
        )),
        None => Ok(()),
    }
}
