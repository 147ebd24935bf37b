//! The executor of the fault plan's process faults (`[[faults]]` of kind kill and stall):
//! each hits its process at its tick, SIGKILL (with a restart when the plan gives
//! `restart_after`) or SIGSTOP, and a stall ends with SIGCONT. The faults on samples are
//! the fault shim's, in the processes themselves.

use super::supervisor::{signal, Process};
use super::Events;
use scenario::faults::Fault;
use scenario::Scenario;

/// A process fault of the plan and how far it got.
struct PlannedProcessFault {
    fault: Fault,
    /// The tick it hits.
    at_tick: u64,
    state: PlanState,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum PlanState {
    Pending,
    /// SIGSTOPped, SIGCONT due at this CLOCK_MONOTONIC [ns].
    Stalled(u64),
    Done,
}

/// The plan's process faults, in the scenario's order, and how far each got.
pub(super) struct FaultPlan {
    faults: Vec<PlannedProcessFault>,
}

impl FaultPlan {
    /// The process faults of `scenario`, none applied yet.
    pub(super) fn new(scenario: &Scenario) -> Self {
        let faults = scenario
            .faults
            .iter()
            .filter(|f| f.process().is_some())
            .map(|f| PlannedProcessFault {
                fault: f.clone(),
                at_tick: f.at_tick(),
                state: PlanState::Pending,
            })
            .collect();
        FaultPlan { faults }
    }

    /// No process fault at all (a replay, whose timing holds what they did).
    pub(super) fn none() -> Self {
        FaultPlan { faults: Vec::new() }
    }

    /// Applies what is due at CLOCK_MONOTONIC `now` [ns], the loop being at `tick_now`: the
    /// faults whose tick has come hit their process, the stalls whose time is over end
    /// with SIGCONT. `processes` is the run's table, in [`setup::ROLES`] order.
    pub(super) fn apply(
        &mut self,
        now: u64,
        tick_now: u64,
        processes: &mut [Process],
        events: &mut Events,
    ) {
        for planned in self.faults.iter_mut() {
            let process = planned.fault.process().expect("process faults only");
            let i = Process::index(process);
            let p = &mut processes[i];
            match planned.state {
                PlanState::Pending if tick_now >= planned.at_tick => {
                    planned.hit(p, now, tick_now, events);
                }
                PlanState::Stalled(until) if now >= until => {
                    signal(&p.child, libc::SIGCONT);
                    planned.state = PlanState::Done;
                    events.add(format!(
                        "fault: {} ended: SIGCONT at t = {:.3} s",
                        planned.fault.describe(),
                        bus::tick_time(tick_now)
                    ));
                }
                _ => {}
            }
        }
    }

    /// Sends SIGCONT to every process still stalled, as the run stops: a stalled process
    /// cannot stop.
    pub(super) fn release_stalled(&mut self, processes: &[Process]) {
        for planned in self.faults.iter_mut() {
            if let PlanState::Stalled(_) = planned.state {
                let i = Process::index(planned.fault.process().expect("process fault"));
                signal(&processes[i].child, libc::SIGCONT);
                planned.state = PlanState::Done;
            }
        }
    }
}

impl PlannedProcessFault {
    /// The fault hits `p`, its process, at `now` [ns] (tick `tick_now`): a kill marks when,
    /// and when to start it again if the plan says so; a stall marks when it ends. A process
    /// that is not running is left alone, and the fault is done.
    fn hit(&mut self, p: &mut Process, now: u64, tick_now: u64, events: &mut Events) {
        if p.exit.is_some() {
            events.add(format!(
                "fault: {}: not applied, the {} process is not running",
                self.fault.describe(),
                p.role
            ));
            self.state = PlanState::Done;
            return;
        }
        match &self.fault {
            Fault::Kill { restart_after, .. } => {
                signal(&p.child, libc::SIGKILL);
                p.killed_at_ns = Some(now);
                p.restart_at_ns = restart_after.map(|r| now + (r * 1e9) as u64);
                self.state = PlanState::Done;
            }
            Fault::Stall { duration, .. } => {
                signal(&p.child, libc::SIGSTOP);
                self.state = PlanState::Stalled(now + (duration * 1e9) as u64);
            }
            _ => unreachable!("process faults only"),
        }
        events.add(format!(
            "fault: {} hit at t = {:.3} s (pid {})",
            self.fault.describe(),
            bus::tick_time(tick_now),
            p.child.id()
        ));
    }
}
