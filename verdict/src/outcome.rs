//! How a run ended: `report.json`'s `outcome` and `vehicle_outcome`.

use serde::{Deserialize, Serialize};

/// How a run ended; each variant has one sentence.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Every tick ran.
    Completed,
    /// The closed loop went unstable and the run stopped early.
    Diverged,
    /// The plant process died: the simulated world is gone.
    PlantLost,
    /// Stopped by the user or by a failure of the run itself.
    Aborted,
    /// The host could not keep the loop's time and the run did not complete: no verdict on
    /// the device under test (`report.json`'s `host`; exit code 3).
    HostUnfit,
    /// The device under test did not fly the vehicle: too few ticks had a valid command in
    /// time (`report.json`'s `commands`).
    ControllerFailed,
    /// `--restart` (or a launch file's `restart = "on-failure"`) gave up on a process that
    /// kept ending: more restarts than the limit within its window.
    RestartLimit,
    /// The vehicle hit the ground faster than a landing, or (no ground) fell below its
    /// take-off height ([`crate::crash`]).
    Crashed,
    /// The vehicle left the safety box around its reference ([`crate::crash`]).
    LeftSafetyBox,
    /// `quadloop run --replay-timing`: the replay differed from its recording
    /// (`report.json`'s `replay.drift`; `vehicle_outcome` says what the replayed vehicle did).
    ReplayDrifted,
}

impl Outcome {
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Completed => "completed",
            Outcome::Diverged => "diverged",
            Outcome::PlantLost => "plant_lost",
            Outcome::Aborted => "aborted",
            Outcome::HostUnfit => "host_unfit",
            Outcome::ControllerFailed => "controller_failed",
            Outcome::RestartLimit => "restart_limit",
            Outcome::Crashed => "crashed",
            Outcome::LeftSafetyBox => "left_safety_box",
            Outcome::ReplayDrifted => "replay_drifted",
        }
    }

    /// The default sentence; a run may give a more precise one.
    pub fn sentence(self) -> &'static str {
        match self {
            Outcome::Completed => "every tick of the scenario ran",
            Outcome::Diverged => "the closed loop diverged and the run stopped early",
            Outcome::PlantLost => "the plant process died, so the simulated world ended",
            Outcome::Aborted => "the run was stopped before its end",
            Outcome::HostUnfit => "the host could not keep the loop's time",
            Outcome::ControllerFailed => "the controller did not fly the vehicle",
            Outcome::RestartLimit => "a process kept ending and its restarts gave up",
            Outcome::Crashed => "the vehicle crashed",
            Outcome::LeftSafetyBox => "the vehicle left its safety box",
            Outcome::ReplayDrifted => "the replay differed from its recording",
        }
    }
}
