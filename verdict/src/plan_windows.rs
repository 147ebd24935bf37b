//! The ticks the fault plan answers for: a deadline miss, a late tick or an invalid command
//! in them is the plan's doing (a `stall` of the plant, a `drop` of commands), not the
//! host's nor the device under test's (docs/design.md, "The host on trial").
//!
//! A process fault (`kill`, `stall`) or a sample fault (`drop`, `delay`, `duplicate`,
//! `reorder`, `corrupt`, `freeze`) answers for [at, end + [`crate::REACTION_S`]):
//! the window of [`scenario::faults::Window`] and the second after it in which the loop
//! settles, the same interval the report attributes reactions to a fault over. A `kill`'s
//! window lasts until its `restart_after` (wall seconds, taken as simulated ones), and to
//! the end of the run without one: the process is gone by the plan's doing. A fault the
//! plant applies (sensor values, rotors) changes what is measured or flown, not when
//! samples come: it answers for no tick.

use crate::REACTION_S;
use scenario::faults::Fault;

/// The plan's intervals of ticks, [first, end).
#[derive(Debug, Clone, Default)]
pub struct PlanWindows {
    ticks: Vec<(u64, u64)>,
}

impl PlanWindows {
    /// The intervals of `faults` that act on processes or samples.
    pub fn new(faults: &[Fault]) -> Self {
        let ticks = faults
            .iter()
            .filter(|f| f.process().is_some() || f.topic().is_some())
            .map(|f| {
                let window = f.window();
                let end = match f {
                    // a process killed for good is gone to the end by the plan's doing;
                    // one restarted is back after its delay
                    Fault::Kill {
                        at, restart_after, ..
                    } => restart_after.map_or(f64::INFINITY, |r| at + r) + REACTION_S,
                    _ => window.end() + REACTION_S,
                };
                let end_tick = if end.is_finite() {
                    (end / bus::DT).ceil() as u64
                } else {
                    u64::MAX
                };
                ((window.at / bus::DT).floor() as u64, end_tick)
            })
            .collect();
        Self { ticks }
    }

    /// True if tick k is the plan's. Hot path: a scan of the plan's few intervals.
    #[inline]
    pub fn contains(&self, k: u64) -> bool {
        self.ticks
            .iter()
            .any(|(first, end)| k >= *first && k < *end)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(json: &str) -> Vec<Fault> {
        serde_json::from_str(json).unwrap()
    }

    #[test]
    fn a_stall_answers_for_its_window_and_the_second_after() {
        let windows = PlanWindows::new(&plan(
            r#"[{"kind": "stall", "process": "plant", "at": 2.0, "duration": 0.02}]"#,
        ));
        assert!(!windows.contains(1999));
        assert!(windows.contains(2000));
        assert!(windows.contains(3019));
        assert!(!windows.contains(3020));
    }

    #[test]
    fn a_kill_answers_until_its_restart_and_for_good_without_one() {
        let restarted = PlanWindows::new(&plan(
            r#"[{"kind": "kill", "process": "controller", "at": 3.0, "restart_after": 0.5}]"#,
        ));
        assert!(restarted.contains(4499) && !restarted.contains(4500));
        let for_good = PlanWindows::new(&plan(
            r#"[{"kind": "kill", "process": "controller", "at": 3.0}]"#,
        ));
        assert!(!for_good.contains(2999) && for_good.contains(1_000_000));
    }

    #[test]
    fn a_fault_of_the_plant_answers_for_no_tick() {
        let windows = PlanWindows::new(&plan(
            r#"[{"kind": "sensor-noise", "channel": "z", "sigma": 0.1, "at": 1.0}]"#,
        ));
        assert!(!windows.contains(1000) && !windows.contains(u64::MAX - 1));
    }
}
