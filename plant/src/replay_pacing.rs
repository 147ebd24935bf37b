//! The plant of a lockstep replay (docs/replay.md): it flies each tick as the recording's
//! `timing.csv` says the real-time plant did. An `overrun` tick is integrated on the held
//! command without a sensor sample; a `held` tick publishes its sensor sample but flies on
//! the held command, without waiting for the answer; every other tick waits for its command,
//! as lockstep does.
//!
//! The controller may fall behind over `held` ticks, which do not wait: the plant keeps
//! within [`LEAD`] ticks of the commands it has heard, so that the controller's queues of
//! sensor samples and references never overflow.

use replay::{TickEvents, TimingScript};

pub use replay::{LEAD, REPLAY_BUFFER};

/// The recording's timing, and which answered tick each tick must wait to hear of.
pub struct ReplayPacing {
    script: TimingScript,
    /// For each tick k, the newest tick j ≤ k − [`LEAD`] the controller answered.
    owed: Vec<Option<u64>>,
    /// The newest command seq heard.
    pub newest_heard: Option<u64>,
}

impl ReplayPacing {
    /// Pacing by `script` (built before t0: the hot path only indexes it).
    pub fn new(script: TimingScript) -> Self {
        let mut owed = Vec::with_capacity(script.ticks() as usize);
        let mut newest_answered = None;
        for k in 0..script.ticks() {
            if k >= LEAD && script.at(k - LEAD).answered() {
                newest_answered = Some(k - LEAD);
            }
            owed.push(newest_answered);
        }
        Self {
            script,
            owed,
            newest_heard: None,
        }
    }

    /// Tick k's events in the recording.
    #[inline]
    pub fn events(&self, k: u64) -> TickEvents {
        self.script.at(k)
    }

    /// The command the plant must have heard before it publishes sensor_k, if not yet heard.
    #[inline]
    pub fn still_owed(&self, k: u64) -> Option<u64> {
        let owed = self.owed.get(k as usize).copied().flatten()?;
        match self.newest_heard {
            Some(heard) if heard >= owed => None,
            _ => Some(owed),
        }
    }

    /// A command of seq `seq` was heard.
    #[inline]
    pub fn heard(&mut self, seq: u64) {
        self.newest_heard = Some(self.newest_heard.map_or(seq, |h| h.max(seq)));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plant_waits_only_for_commands_the_controller_sent() {
        let mut events = vec![TickEvents::NONE; 400];
        for e in &mut events[10..300] {
            *e = TickEvents::HELD.with(TickEvents::SKIPPED); // a stalled controller
        }
        let mut p = ReplayPacing::new(TimingScript::from_events(events));
        assert_eq!(p.still_owed(LEAD - 1), None, "nothing owed before the lead");
        assert_eq!(p.still_owed(LEAD), Some(0));
        p.heard(9);
        // over the stall nothing more is owed than tick 9's answer
        assert_eq!(p.still_owed(10 + LEAD), None);
        assert_eq!(p.still_owed(299 + LEAD), None);
        assert_eq!(p.still_owed(300 + LEAD), Some(300));
        p.heard(5); // a late one changes nothing
        assert_eq!(p.newest_heard, Some(9));
    }
}
