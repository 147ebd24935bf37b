//! Ports: a process's publishers and subscribers of the run's topics, over the run's
//! transport ([`Transport`]): iceoryx2 shared memory (`iox`, the design's) or Unix domain
//! sockets (`uds`, to compare). Both carry the fixed-size `#[repr(C)]` samples as they are,
//! with no serialisation; both wait in the same strategies ([`WaitStrategy`], written once in `ports/wait.rs`); the
//! sample-fault shim sits above either (invariant I5). Below that, a match on the
//! transport: one well-predicted branch a call.
//!
//! A publisher's [`send`](TopicPublisher::send) publishes and wakes the subscribers;
//! [`send_silently`](TopicPublisher::send_silently) and [`wake`](TopicPublisher::wake) split
//! the two where the transport can (iceoryx2: the wake-up is a separate notification; on uds
//! the packet is its own wake-up).

mod iox;
mod iox_service;
mod peers;
mod pooled_rc;
mod uds;
mod wait;

pub use crate::topics::Topic;
pub use crate::transport::Transport;
pub use iox::{
    remove_dead_nodes, HeldServices, Ipc, MAX_BORROWED_SAMPLES, MAX_LISTENERS, MAX_NODES,
    MAX_NOTIFIERS, MAX_PUBLISHERS, MAX_SUBSCRIBERS,
};
pub use peers::{same_user_peers, PEERS_VAR};
pub use uds::{remove_socket_dir, socket_dir, Peer};
pub use wait::{sleep_until_warmed, WaitStrategy};

use crate::names::ServiceNames;
use crate::shim::{SampleShim, DELAY_CAPACITY};
use scenario::faults::Fault;
use std::cell::RefCell;
use std::collections::VecDeque;

/// A failure of the transport, as one sentence naming it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct BusError(pub String);

/// One process's connection to a run's services.
pub struct Bus {
    port: BusPort,
}

enum BusPort {
    Iceoryx2(iox::IoxBus),
    Uds(uds::UdsBus),
}

impl Bus {
    /// Opens the run `names` for `role` over iceoryx2 ([`Bus::open_with`]).
    pub fn open(names: ServiceNames, role: &str) -> Result<Self, BusError> {
        Self::open_with(names, role, Transport::Iceoryx2)
    }

    /// Opens the run `names` for `role` ([`crate::names::roles`]) over `transport`. On
    /// iceoryx2 that is a node with signal handling left to the process, created after the
    /// resources of dead nodes are removed (a run killed with SIGKILL: invariant I3); on uds
    /// nothing is opened until a port is.
    pub fn open_with(
        names: ServiceNames,
        role: &str,
        transport: Transport,
    ) -> Result<Self, BusError> {
        let port = match transport {
            Transport::Iceoryx2 => BusPort::Iceoryx2(iox::IoxBus::open(names, role)?),
            Transport::Uds => BusPort::Uds(uds::UdsBus::open(names, role)?),
        };
        Ok(Self { port })
    }

    /// The run's service names.
    pub fn names(&self) -> &ServiceNames {
        match &self.port {
            BusPort::Iceoryx2(b) => b.names(),
            BusPort::Uds(b) => b.names(),
        }
    }

    /// The transport the ports go over.
    pub fn transport(&self) -> Transport {
        match &self.port {
            BusPort::Iceoryx2(_) => Transport::Iceoryx2,
            BusPort::Uds(_) => Transport::Uds,
        }
    }

    /// Creates every service of the run and holds it open (iceoryx2; None on uds, which has
    /// no services): the launcher does, before it starts any process, so that a process
    /// quadloop did not write only opens them, and so that it can see who has ports on them.
    pub fn hold_services(&self) -> Result<Option<HeldServices>, BusError> {
        match &self.port {
            BusPort::Iceoryx2(b) => b.hold_services().map(Some),
            BusPort::Uds(_) => Ok(None),
        }
    }

    /// A publisher of topic T whose every send wakes the topic's subscribers; give it the
    /// run's sample faults with [`TopicPublisher::with_faults`].
    pub fn publisher<T: Topic>(&self) -> Result<TopicPublisher<T>, BusError> {
        let port = match &self.port {
            BusPort::Iceoryx2(b) => PublisherPort::Iceoryx2(b.publisher()?),
            BusPort::Uds(b) => PublisherPort::Uds(b.publisher()?),
        };
        Ok(TopicPublisher { port, shim: None })
    }

    /// A subscriber of topic T. On iceoryx2 it holds up to `buffer` unread samples, and with
    /// `wake` it also listens to the topic's event, for event and hybrid waits. On uds the
    /// kernel's send buffer of the connection holds what is unread, and the socket itself is
    /// what a wait blocks on; the process's role must be one of [`Topic::SUBSCRIBERS`].
    pub fn subscriber<T: Topic>(
        &self,
        buffer: usize,
        wake: bool,
    ) -> Result<TopicSubscriber<T>, BusError> {
        let port = match &self.port {
            BusPort::Iceoryx2(b) => SubscriberPort::Iceoryx2(b.subscriber(buffer, wake)?),
            BusPort::Uds(b) => SubscriberPort::Uds(b.subscriber()?),
        };
        Ok(TopicSubscriber {
            port,
            on_receipt: None,
        })
    }
}

/// Publishes a topic and wakes its subscribers, through the topic's sample faults if the
/// plan has any (invariant I5: [`crate::shim`]).
pub struct TopicPublisher<T: Topic> {
    port: PublisherPort<T>,
    /// In a `RefCell` so that sending stays `&self`; only the sending thread touches it.
    shim: Option<RefCell<SampleShim<T>>>,
}

// a port is built once and never moved on the hot path; boxing the large iceoryx2 variant
// would only add a pointer chase to the design's transport
#[allow(clippy::large_enum_variant)]
enum PublisherPort<T: Topic> {
    Iceoryx2(iox::IoxPublisher<T>),
    Uds(uds::UdsPublisher<T>),
}

impl<T: Topic> TopicPublisher<T> {
    /// Routes every send through the plan's faults on this topic ([`SampleShim::new`]);
    /// with none, the port stays as it was.
    pub fn with_faults(mut self, faults: &[Fault], seed: u64) -> Self {
        self.shim = SampleShim::new(faults, seed).map(RefCell::new);
        self
    }

    /// A restarted process's publisher: its faults go on from the samples its earlier
    /// lives published, seqs up to `last_seq` ([`SampleShim::resume`]). Call once, before
    /// the first send.
    pub fn resume_faults(&self, last_seq: u64) {
        if let Some(shim) = &self.shim {
            shim.borrow_mut().resume(last_seq);
        }
    }

    /// What each fault on this topic did: (`topic.kind`, samples hit), in plan order; empty
    /// without faults. For the role's exit stats.
    pub fn fault_counters(&self) -> Vec<(String, u64)> {
        self.shim.as_ref().map_or_else(Vec::new, |shim| {
            let shim = shim.borrow();
            shim.counters().map(|(l, n)| (l.to_string(), n)).collect()
        })
    }

    /// What the transport counted at this publisher: on uds, the samples dropped per
    /// subscriber (`uds_dropped.<topic>.<subscriber>`: a full send buffer, a subscriber
    /// absent or gone); nothing on iceoryx2, whose subscribers lose their oldest instead.
    /// For the role's exit stats.
    pub fn transport_counters(&self) -> Vec<(String, u64)> {
        match &self.port {
            PublisherPort::Iceoryx2(_) => Vec::new(),
            PublisherPort::Uds(p) => p
                .dropped()
                .map(|(to, n)| (format!("uds_dropped.{}.{to}", T::NAME), n))
                .chain([(format!("uds_refused.{}", T::NAME), p.refused().0)])
                .collect(),
        }
    }

    /// The first peers the transport refused at this publisher (uds: a listener at a
    /// subscriber's path that is not of the run), as `uds: <topic>: refused pid P uid U`
    /// lines; all of them are counted in [`transport_counters`](Self::transport_counters).
    pub fn refused_peers(&self) -> Vec<String> {
        match &self.port {
            PublisherPort::Iceoryx2(_) => Vec::new(),
            PublisherPort::Uds(p) => refusal_lines("uds", T::NAME, "listener", &p.refused().1),
        }
    }

    /// Sends `value` and wakes the subscribers. Under a sample fault it may publish nothing
    /// (then wakes no one), or several samples (then wakes once, after the last).
    #[inline]
    pub fn send(&self, value: &T) -> Result<(), BusError> {
        if self.publish(value)? {
            self.wake()?;
        }
        Ok(())
    }

    /// Sends without waking anyone, where the transport can: the sample is visible to a
    /// polling subscriber at once. The caller must [`wake`](Self::wake) later if a
    /// subscriber may be asleep.
    ///
    /// An iceoryx2 wake-up is a datagram to each listener; waking a listener asleep on the
    /// other vCPU costs the sender 14–20 µs here. On a hybrid wait the subscriber is
    /// polling when the sample is due, so the loop sends first, polls for the answer, and
    /// wakes only if none came within the margin. On uds the packet wakes a blocked
    /// subscriber as it arrives: this is [`send`](Self::send).
    #[inline]
    pub fn send_silently(&self, value: &T) -> Result<(), BusError> {
        self.publish(value).map(|_| ())
    }

    /// Walks the send path without sending (iceoryx2: loans a slot and returns it, and
    /// looks for new subscribers; uds: nothing), so that the next send finds it in the cache.
    /// For a process that knows when it will send, after a sleep has let other work evict it.
    #[inline]
    pub fn warm(&self) {
        match &self.port {
            PublisherPort::Iceoryx2(p) => p.warm(),
            PublisherPort::Uds(_) => {}
        }
    }

    /// Wakes the topic's subscribers (iceoryx2: notifies its listeners; uds: nothing to do,
    /// the packets woke them).
    #[inline]
    pub fn wake(&self) -> Result<(), BusError> {
        match &self.port {
            PublisherPort::Iceoryx2(p) => p.wake(),
            PublisherPort::Uds(_) => Ok(()),
        }
    }

    /// Publishes `value`, or what the shim makes of it; true if anything went out. After a
    /// failed publish the shim's other samples are still tried; the first error is returned.
    #[inline]
    fn publish(&self, value: &T) -> Result<bool, BusError> {
        let Some(shim) = &self.shim else {
            self.write(value)?;
            return Ok(true);
        };
        let mut published = false;
        let mut result = Ok(());
        shim.borrow_mut()
            .apply(value, |sample| match self.write(sample) {
                Ok(()) => published = true,
                Err(e) => {
                    if result.is_ok() {
                        result = Err(e);
                    }
                }
            });
        result.map(|()| published)
    }

    /// One sample out, waking nobody.
    #[inline]
    fn write(&self, value: &T) -> Result<(), BusError> {
        match &self.port {
            PublisherPort::Iceoryx2(p) => p.write(value),
            PublisherPort::Uds(p) => {
                p.write(value);
                Ok(())
            }
        }
    }
}

/// Receives a topic, copying each sample out of the transport; waits in the strategies of
/// `ports/wait.rs`.
pub struct TopicSubscriber<T: Topic> {
    port: SubscriberPort<T>,
    /// The topic's sample faults applied as samples are received, for a topic whose
    /// publisher is not the bench's ([`with_faults_on_receipt`](Self::with_faults_on_receipt)).
    on_receipt: Option<RefCell<ReceiptShim<T>>>,
}

/// [samples] What a receipt shim may hold ready to read: every delay stage full, released at
/// once and duplicated, with room to spare.
const RECEIPT_CAPACITY: usize = 4 * DELAY_CAPACITY + 16;

/// A [`SampleShim`] on the receiving side, with what it let through and not yet read.
struct ReceiptShim<T: Topic> {
    shim: SampleShim<T>,
    /// Oldest first; never beyond [`RECEIPT_CAPACITY`], reserved up front.
    ready: VecDeque<T>,
    /// [samples] The oldest ready ones lost because `ready` was full (counted, as iceoryx2's
    /// own buffer would lose them).
    overflowed: u64,
}

impl<T: Topic> ReceiptShim<T> {
    /// Offers a received sample to the faults and keeps what they let through.
    fn offer(&mut self, sample: &T) {
        let (ready, overflowed) = (&mut self.ready, &mut self.overflowed);
        self.shim.apply(sample, |out| {
            if ready.len() == RECEIPT_CAPACITY {
                ready.pop_front();
                *overflowed += 1;
            }
            ready.push_back(*out);
        });
    }
}

// as `PublisherPort`: built once, never moved on the hot path
#[allow(clippy::large_enum_variant)]
enum SubscriberPort<T: Topic> {
    Iceoryx2(iox::IoxSubscriber<T>),
    Uds(uds::UdsSubscriber<T>),
}

impl<T: Topic> TopicSubscriber<T> {
    /// Applies the plan's faults on this topic to what this subscriber receives, as
    /// [`SampleShim`] does to what a publisher sends: for a topic that an external process
    /// publishes, which has no bench-side publisher to shim. Every subscriber of the topic
    /// given the same plan and seed sees the same faulted stream (the shim is deterministic
    /// in what it is offered). A delay releases when the next sample is received, as it
    /// releases at the publisher's next send. With no fault on the topic, the port stays as
    /// it was.
    pub fn with_faults_on_receipt(mut self, faults: &[Fault], seed: u64) -> Self {
        self.on_receipt = SampleShim::new(faults, seed).map(|shim| {
            RefCell::new(ReceiptShim {
                shim,
                ready: VecDeque::with_capacity(RECEIPT_CAPACITY),
                overflowed: 0,
            })
        });
        self
    }

    /// What each fault applied on receipt did, as [`TopicPublisher::fault_counters`] gives
    /// them, and `fault.<topic>.receipt_overflow` should any sample have been lost to a full
    /// ready queue; empty without faults on receipt.
    pub fn fault_counters(&self) -> Vec<(String, u64)> {
        self.on_receipt.as_ref().map_or_else(Vec::new, |r| {
            let r = r.borrow();
            let overflow =
                (r.overflowed > 0).then(|| (format!("{}.receipt_overflow", T::NAME), r.overflowed));
            r.shim
                .counters()
                .map(|(l, n)| (l.to_string(), n))
                .chain(overflow)
                .collect()
        })
    }

    /// The next unread sample, if any (through the faults on receipt, if any).
    #[inline]
    pub fn try_recv(&self) -> Result<Option<T>, BusError> {
        let Some(on_receipt) = &self.on_receipt else {
            return self.recv_from_port();
        };
        let mut on_receipt = on_receipt.borrow_mut();
        loop {
            if let Some(sample) = on_receipt.ready.pop_front() {
                return Ok(Some(sample));
            }
            match self.recv_from_port()? {
                Some(sample) => on_receipt.offer(&sample),
                None => return Ok(None),
            }
        }
    }

    #[inline]
    fn recv_from_port(&self) -> Result<Option<T>, BusError> {
        match &self.port {
            SubscriberPort::Iceoryx2(s) => s.try_recv(),
            SubscriberPort::Uds(s) => Ok(s.try_recv()),
        }
    }

    /// What the transport counted at this subscriber: the peers not of the run it refused,
    /// on uds at its socket (`uds_refused.<topic>`), on iceoryx2 the publishers whose samples
    /// it dropped (`iox_refused.<topic>`, and the samples `iox_refused_samples.<topic>`). For
    /// the role's exit stats.
    pub fn transport_counters(&self) -> Vec<(String, u64)> {
        match &self.port {
            SubscriberPort::Iceoryx2(s) => {
                let (publishers, _, samples) = s.refused();
                vec![
                    (format!("iox_refused.{}", T::NAME), publishers),
                    (format!("iox_refused_samples.{}", T::NAME), samples),
                ]
            }
            SubscriberPort::Uds(s) => vec![(format!("uds_refused.{}", T::NAME), s.refused().0)],
        }
    }

    /// The first peers this subscriber refused, as [`TopicPublisher::refused_peers`] gives
    /// them (iceoryx2: `iceoryx2: <topic>: refused publisher pid P uid U`).
    pub fn refused_peers(&self) -> Vec<String> {
        match &self.port {
            SubscriberPort::Iceoryx2(s) => {
                refusal_lines("iceoryx2", T::NAME, "publisher", &s.refused().1)
            }
            SubscriberPort::Uds(s) => refusal_lines("uds", T::NAME, "peer", &s.refused().1),
        }
    }

    /// Looks at the queue without taking anything (iceoryx2; uds: nothing), so that the
    /// next read finds it in the cache; see [`TopicPublisher::warm`].
    #[inline]
    pub fn warm(&self) {
        match &self.port {
            SubscriberPort::Iceoryx2(s) => s.warm(),
            SubscriberPort::Uds(_) => {}
        }
    }

    /// Empties the wake-up queue without blocking (after a sample was had by polling); on
    /// uds the samples are the wake-ups, so there is nothing to empty.
    #[inline]
    pub fn drain_wake_ups(&self) {
        match &self.port {
            SubscriberPort::Iceoryx2(s) => s.drain_wake_ups(),
            SubscriberPort::Uds(_) => {}
        }
    }

    /// Blocks until a sample may have come or `timeout_ns` passed, for the blocking
    /// strategies; false, at once, if the port has nothing to block on (an iceoryx2
    /// subscriber opened without `wake`).
    #[inline]
    fn block_once(&self, timeout_ns: u64) -> bool {
        match &self.port {
            SubscriberPort::Iceoryx2(s) => s.block_once(timeout_ns),
            SubscriberPort::Uds(s) => {
                s.block_once(timeout_ns);
                true
            }
        }
    }
}

/// `<transport>: <topic>: refused <what> pid P uid U`, one line a peer.
fn refusal_lines(transport: &str, topic: &str, what: &str, peers: &[peers::Peer]) -> Vec<String> {
    peers
        .iter()
        .map(|p| {
            format!(
                "{transport}: {topic}: refused {what} pid {} uid {}",
                p.pid, p.uid
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::CommandSample;
    use scenario::faults::FaultTopic;

    fn command(k: u64) -> CommandSample {
        CommandSample {
            seq: k,
            thrust: k as f64,
            ..Default::default()
        }
    }

    /// Ticks [from, from + len) as (at, duration).
    fn window(from: u64, len: u64) -> (f64, Option<f64>) {
        (crate::tick_time(from), Some(len as f64 * crate::DT))
    }

    /// What a receipt shim lets a reader have, tick by tick, equals what the sending shim
    /// publishes, in the same ticks: a delay releases at the next sample either way.
    #[test]
    fn faults_on_receipt_give_the_stream_faults_on_sending_give() {
        let (at, duration) = window(3, 6);
        let plan = [
            Fault::Duplicate {
                topic: FaultTopic::Command,
                at,
                duration,
                count: Some(2),
            },
            Fault::Delay {
                topic: FaultTopic::Command,
                at,
                duration,
                count: None,
                ticks: 2,
            },
            Fault::Drop {
                topic: FaultTopic::Command,
                at: crate::tick_time(12),
                duration: None,
                count: Some(2),
                probability: Some(0.5),
                every: None,
            },
        ];
        let mut sending = SampleShim::<CommandSample>::new(&plan, 7).unwrap();
        let mut receipt = ReceiptShim {
            shim: SampleShim::<CommandSample>::new(&plan, 7).unwrap(),
            ready: VecDeque::with_capacity(RECEIPT_CAPACITY),
            overflowed: 0,
        };
        for k in 0..30 {
            let mut sent = Vec::new();
            sending.apply(&command(k), |c| sent.push((c.seq, c.thrust)));
            receipt.offer(&command(k));
            let read: Vec<_> = receipt.ready.drain(..).map(|c| (c.seq, c.thrust)).collect();
            assert_eq!(read, sent, "tick {k}");
        }
        let counts = |s: &SampleShim<CommandSample>| -> Vec<(String, u64)> {
            s.counters().map(|(l, n)| (l.to_string(), n)).collect()
        };
        assert_eq!(counts(&receipt.shim), counts(&sending));
        assert_eq!(counts(&sending)[0], ("command.duplicate".to_string(), 2));
    }

    /// A ready queue that is never read loses its oldest sample, and counts it.
    #[test]
    fn a_full_receipt_queue_counts_what_it_loses() {
        let plan = [Fault::Duplicate {
            topic: FaultTopic::Command,
            at: 0.0,
            duration: None,
            count: None,
        }];
        let mut receipt = ReceiptShim {
            shim: SampleShim::<CommandSample>::new(&plan, 0).unwrap(),
            ready: VecDeque::with_capacity(RECEIPT_CAPACITY),
            overflowed: 0,
        };
        let n = RECEIPT_CAPACITY as u64;
        for k in 0..n {
            receipt.offer(&command(k));
        }
        assert_eq!(receipt.ready.len(), RECEIPT_CAPACITY);
        assert_eq!(receipt.overflowed, n);
        assert_eq!(receipt.ready.front().unwrap().seq, n / 2, "the oldest went");
    }
}
