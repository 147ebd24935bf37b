//! Processes not of the run on its iceoryx2 services (docs/design.md, "Who is in the loop").
//! Another user cannot open them (the files' modes); a process of the same user can, and
//! iceoryx2 cannot turn it away. So the run's subscribers drop the samples of its
//! publishers (`bus::ports`, counted as `iox_refused.<topic>`), and the launcher looks at
//! every port on the run's services every [`AUDIT_EVERY_NS`] while the run goes on, and
//! writes each port of a process not of the run into `events.log` once. The report's
//! `refused_peers` counts those processes.

use super::Events;
use bus::ports::{HeldServices, Peer};

/// [ns] How often the launcher looks (its own rounds are 2 ms; a look lists some 30 ports).
const AUDIT_EVERY_NS: u64 = 100_000_000;

/// The processes not of the run seen so far, and what each had open.
#[derive(Default)]
pub(super) struct Intruders {
    seen: Vec<(Peer, Vec<String>)>,
    last_ns: u64,
}

impl Intruders {
    /// Looks again if the last look is [`AUDIT_EVERY_NS`] old at `now`.
    pub(super) fn audit_due(&mut self, held: &HeldServices, now: u64, events: &mut Events) {
        if now.saturating_sub(self.last_ns) >= AUDIT_EVERY_NS {
            self.last_ns = now;
            self.audit(held, events);
        }
    }

    /// Lists the ports now and logs each port of a process not of the run not seen before.
    fn audit(&mut self, held: &HeldServices, events: &mut Events) {
        for (topic, what, peer) in held.foreign_ports() {
            let port = format!("{what} on {topic}");
            let i = match self.seen.iter().position(|(p, _)| p.pid == peer.pid) {
                Some(i) => i,
                None => {
                    self.seen.push((peer, Vec::new()));
                    self.seen.len() - 1
                }
            };
            let ports = &mut self.seen[i].1;
            if !ports.contains(&port) {
                events.add(format!(
                    "security: launcher: iceoryx2: a process not of the run, pid {} uid {}, has a {port}",
                    peer.pid, peer.uid
                ));
                ports.push(port);
            }
        }
    }

    /// The processes not of the run seen on the run's services.
    pub(super) fn count(&self) -> u64 {
        self.seen.len() as u64
    }
}
