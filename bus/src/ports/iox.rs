//! Ports over iceoryx2 (`--transport iceoryx2`, the design's): each topic is a
//! publish-subscribe service paired with an event service, and a publisher's send always
//! notifies (docs/conventions.md, habit 4). Subscribers copy the fixed-size sample out of shared memory.
//!
//! Quality of service is the same for every opener: a subscriber buffer of up to
//! [`Topic::MAX_BUFFER`] samples, safe overflow (a slow subscriber loses its oldest samples,
//! which it detects by sequence number, and never blocks the publisher: invariant I2), up to
//! two publishers (a restarted process publishes again) and four subscribers.

use super::peers::{Peer, Refusals, RunPeers};
use super::wait::ppoll_readable;
use super::{BusError, Topic};
use crate::names::ServiceNames;
use iceoryx2::identifiers::UniqueNodeId;
use iceoryx2::node::NodeState;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;
use std::cell::Cell;
use std::fmt::Debug;

/// The iceoryx2 service flavour: shared memory between processes, as `ipc::Service`, with
/// loans that do not allocate (ports/iox_service.rs).
pub type Ipc = super::iox_service::Quadloop;

fn err<E: Debug>(what: &str) -> impl FnOnce(E) -> BusError + '_ {
    move |e| BusError(format!("iceoryx2: {what}: {e:?}"))
}

/// One process's iceoryx2 node in a run, and who may be its peers.
pub(super) struct IoxBus {
    node: Node<Ipc>,
    names: ServiceNames,
    peers: RunPeers,
}

/// What each publish-subscribe service of a run admits, as the launcher creates it (with a
/// subscriber buffer of up to [`Topic::MAX_BUFFER`] and a history of [`Topic::HISTORY`]
/// samples): an external process that asks for more is refused by iceoryx2.
pub const MAX_PUBLISHERS: usize = 2;
/// See [`MAX_PUBLISHERS`].
pub const MAX_SUBSCRIBERS: usize = 4;
/// Samples a subscriber may hold borrowed at once; see [`MAX_PUBLISHERS`].
pub const MAX_BORROWED_SAMPLES: usize = 2;
/// Nodes that may open one service, publish-subscribe or event.
pub const MAX_NODES: usize = 8;
/// What each event service (`…/wake`) admits.
pub const MAX_NOTIFIERS: usize = 4;
/// See [`MAX_NOTIFIERS`].
pub const MAX_LISTENERS: usize = 4;

impl IoxBus {
    /// Opens a node for `role` in run `names`, with signal handling left to the process, and
    /// first removes the resources of dead nodes (a run killed with SIGKILL: invariant I3).
    pub(super) fn open(names: ServiceNames, role: &str) -> Result<Self, BusError> {
        quiet();
        remove_dead_nodes();
        let node_name =
            NodeName::new(&format!("{}-{role}", names.run())).map_err(err("node name"))?;
        let node = NodeBuilder::new()
            .name(&node_name)
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<Ipc>()
            .map_err(err("creating the node"))?;
        Ok(Self {
            node,
            names,
            peers: RunPeers::of_role(role),
        })
    }

    pub(super) fn names(&self) -> &ServiceNames {
        &self.names
    }

    fn pubsub<T: Topic>(
        &self,
    ) -> Result<iceoryx2::service::port_factory::publish_subscribe::PortFactory<Ipc, T, ()>, BusError>
    {
        let name: ServiceName = self
            .names
            .topic(T::NAME)
            .as_str()
            .try_into()
            .map_err(err("service name"))?;
        self.node
            .service_builder(&name)
            .publish_subscribe::<T>()
            .enable_safe_overflow(true)
            .subscriber_max_buffer_size(T::MAX_BUFFER)
            .subscriber_max_borrowed_samples(MAX_BORROWED_SAMPLES)
            .history_size(T::HISTORY)
            .max_publishers(MAX_PUBLISHERS)
            .max_subscribers(MAX_SUBSCRIBERS)
            .max_nodes(MAX_NODES)
            .open_or_create()
            .map_err(err(T::NAME))
    }

    fn event<T: Topic>(
        &self,
    ) -> Result<iceoryx2::service::port_factory::event::PortFactory<Ipc>, BusError> {
        let name: ServiceName = self
            .names
            .wake(T::NAME)
            .as_str()
            .try_into()
            .map_err(err("service name"))?;
        self.node
            .service_builder(&name)
            .event()
            .max_notifiers(MAX_NOTIFIERS)
            .max_listeners(MAX_LISTENERS)
            .max_nodes(MAX_NODES)
            .open_or_create()
            .map_err(err(T::NAME))
    }

    /// A publisher of topic T with a notifier for the topic's event.
    pub(super) fn publisher<T: Topic>(&self) -> Result<IoxPublisher<T>, BusError> {
        let publisher = self
            .pubsub::<T>()?
            .publisher_builder()
            .max_loaned_samples(2)
            .create()
            .map_err(err(T::NAME))?;
        let notifier = self
            .event::<T>()?
            .notifier_builder()
            .create()
            .map_err(err(T::NAME))?;
        Ok(IoxPublisher {
            publisher,
            notifier,
        })
    }

    /// A subscriber of topic T holding up to `buffer` unread samples; with `wake` it also
    /// listens to the topic's event, for event and hybrid waits.
    pub(super) fn subscriber<T: Topic>(
        &self,
        buffer: usize,
        wake: bool,
    ) -> Result<IoxSubscriber<T>, BusError> {
        let service = self.pubsub::<T>()?;
        let subscriber = service
            .subscriber_builder()
            .buffer_size(buffer)
            .create()
            .map_err(err(T::NAME))?;
        let listener = if wake {
            Some(
                self.event::<T>()?
                    .listener_builder()
                    .create()
                    .map_err(err(T::NAME))?,
            )
        } else {
            None
        };
        Ok(IoxSubscriber {
            subscriber,
            listener,
            origin: Origins {
                service,
                peers: self.peers,
                admitted: Cell::new([NO_PUBLISHER; KNOWN_PUBLISHERS]),
                refused: Cell::new([NO_PUBLISHER; KNOWN_PUBLISHERS]),
                refusals: Refusals::default(),
                dropped: Cell::new(0),
            },
        })
    }
}

/// A topic's service as held open by the launcher: who is on it.
trait HeldTopic {
    fn name(&self) -> &'static str;
    fn publishers(&self) -> usize;
    fn subscribers(&self) -> usize;
    /// Every port on the topic's two services: (what it is, the node that made it).
    fn ports(&self, each: &mut dyn FnMut(&'static str, UniqueNodeId));
}

struct Held<T: Topic> {
    pubsub: iceoryx2::service::port_factory::publish_subscribe::PortFactory<Ipc, T, ()>,
    event: iceoryx2::service::port_factory::event::PortFactory<Ipc>,
}

impl<T: Topic> HeldTopic for Held<T> {
    fn name(&self) -> &'static str {
        T::NAME
    }
    fn publishers(&self) -> usize {
        self.pubsub.dynamic_config().number_of_publishers()
    }
    fn subscribers(&self) -> usize {
        self.pubsub.dynamic_config().number_of_subscribers()
    }
    fn ports(&self, each: &mut dyn FnMut(&'static str, UniqueNodeId)) {
        let pubsub = self.pubsub.dynamic_config();
        pubsub.list_publishers(|p| {
            each("publisher", p.node_id);
            CallbackProgression::Continue
        });
        pubsub.list_subscribers(|s| {
            each("subscriber", s.node_id);
            CallbackProgression::Continue
        });
        let event = self.event.dynamic_config();
        event.list_notifiers(|n| {
            each("notifier", n.node_id);
            CallbackProgression::Continue
        });
        event.list_listeners(|l| {
            each("listener", l.node_id);
            CallbackProgression::Continue
        });
    }
}

/// Every service of a run, created with the quality of service of the module docs and held
/// open, so that a process quadloop did not start only has to open them; and who has ports
/// on each, from iceoryx2's dynamic configuration.
pub struct HeldServices {
    topics: Vec<Box<dyn HeldTopic>>,
    peers: RunPeers,
}

impl HeldServices {
    /// (publishers, subscribers) on `topic` now; None for a topic not held.
    pub fn ports(&self, topic: &str) -> Option<(usize, usize)> {
        self.topics
            .iter()
            .find(|t| t.name() == topic)
            .map(|t| (t.publishers(), t.subscribers()))
    }

    /// Every port on the run's services that a living process not of the run made (a
    /// process of the same user that opened them: another user cannot, by the files' modes), as
    /// (topic, "publisher" | "subscriber" | "notifier" | "listener", the process). For the
    /// launcher, which calls it while the run goes on (not each tick: it allocates).
    pub fn foreign_ports(&self) -> Vec<(&'static str, &'static str, Peer)> {
        let mut found = Vec::new();
        for topic in &self.topics {
            topic.ports(&mut |what, node| {
                let peer = node_peer(node);
                // a port whose process has ended (SIGKILL leaves it until iceoryx2 cleans
                // up) can neither read nor publish: only the living are judged
                if !peer.is_gone() && !self.peers.admits(peer) {
                    found.push((topic.name(), what, peer));
                }
            });
        }
        found
    }
}

/// The process that made iceoryx2 node `node` (its id holds the pid); pid 0 if unknown.
fn node_peer(node: UniqueNodeId) -> Peer {
    node.pid::<Ipc>().map_or(
        Peer {
            pid: 0,
            uid: u32::MAX,
        },
        |pid| Peer::of_pid(pid.value() as u32),
    )
}

impl IoxBus {
    fn hold<T: Topic>(&self, held: &mut HeldServices) -> Result<(), BusError> {
        held.topics.push(Box::new(Held::<T> {
            pubsub: self.pubsub::<T>()?,
            event: self.event::<T>()?,
        }));
        Ok(())
    }

    /// Creates (or opens) every topic's services and holds them ([`HeldServices`]).
    pub(super) fn hold_services(&self) -> Result<HeldServices, BusError> {
        use crate::topics::{CheckpointSample, StatusSample};
        use crate::{CommandSample, ReferenceSample, SensorSample, StateSample, TruthSample};
        let mut held = HeldServices {
            topics: Vec::new(),
            peers: self.peers,
        };
        self.hold::<SensorSample>(&mut held)?;
        self.hold::<ReferenceSample>(&mut held)?;
        self.hold::<CommandSample>(&mut held)?;
        self.hold::<TruthSample>(&mut held)?;
        self.hold::<StateSample>(&mut held)?;
        self.hold::<StatusSample>(&mut held)?;
        self.hold::<CheckpointSample>(&mut held)?;
        Ok(held)
    }
}

/// iceoryx2 logs warnings (such as "no config file was loaded") to stderr; a process of a
/// run keeps stderr for its own one-line errors.
fn quiet() {
    set_log_level(LogLevel::Error);
}

/// Removes the resources of every dead quadloop node on this host; returns how many.
pub fn remove_dead_nodes() -> usize {
    quiet();
    let mut cleaned = 0;
    let _ = Node::<Ipc>::list(Config::global_config(), |state| {
        if let NodeState::Dead(view) = state {
            if view.try_remove_stale_resources().is_ok() {
                cleaned += 1;
            }
        }
        CallbackProgression::Continue
    });
    cleaned
}

/// Writes samples into loaned shared-memory slots and notifies the topic's listeners.
pub(super) struct IoxPublisher<T: Topic> {
    publisher: Publisher<Ipc, T, ()>,
    notifier: Notifier<Ipc>,
}

impl<T: Topic> IoxPublisher<T> {
    /// One sample into a loaned slot, sent; wakes nobody.
    #[inline]
    pub(super) fn write(&self, value: &T) -> Result<(), BusError> {
        let sample = self.publisher.loan_uninit().map_err(err(T::NAME))?;
        sample.write_payload(*value).send().map_err(err(T::NAME))?;
        Ok(())
    }

    /// Loans a slot and drops it (which reclaims what subscribers released, as a send's
    /// loan does), and updates the connections (as a send does).
    #[inline]
    pub(super) fn warm(&self) {
        drop(self.publisher.loan_uninit());
        let _ = self.publisher.update_connections();
    }

    /// Wakes the topic's listeners.
    #[inline]
    pub(super) fn wake(&self) -> Result<(), BusError> {
        self.notifier.notify().map_err(err(T::NAME))?;
        Ok(())
    }
}

/// Copies samples out of shared memory; with a listener, it can block on the topic's event.
pub(super) struct IoxSubscriber<T: Topic> {
    subscriber: Subscriber<Ipc, T, ()>,
    listener: Option<Listener<Ipc>>,
    origin: Origins<T>,
}

/// Publishers a subscriber remembers having checked, admitted and refused each.
const KNOWN_PUBLISHERS: usize = 4;
/// An empty slot of [`Origins`]' lists (no iceoryx2 id is 0: it holds a pid and a time).
const NO_PUBLISHER: u128 = 0;

/// Where a subscriber's samples come from: each publisher's process is checked once, on its
/// first sample (docs/design.md, "Who is in the loop"); the samples of a publisher not of
/// the run are dropped and counted. The hot path compares the sample's publisher id with
/// the few admitted ones and allocates nothing.
struct Origins<T: Topic> {
    service: iceoryx2::service::port_factory::publish_subscribe::PortFactory<Ipc, T, ()>,
    peers: RunPeers,
    admitted: Cell<[u128; KNOWN_PUBLISHERS]>,
    refused: Cell<[u128; KNOWN_PUBLISHERS]>,
    refusals: Refusals,
    dropped: Cell<u64>,
}

impl<T: Topic> Origins<T> {
    /// Whether the publisher with id `id` is of the run; checked once, then remembered.
    #[inline]
    fn admits(&self, id: u128) -> bool {
        if self.admitted.get().contains(&id) {
            return true;
        }
        if self.refused.get().contains(&id) {
            self.dropped.set(self.dropped.get() + 1);
            return false;
        }
        self.check(id)
    }

    #[cold]
    fn check(&self, id: u128) -> bool {
        let mut peer = Peer {
            pid: 0,
            uid: u32::MAX,
        };
        self.service.dynamic_config().list_publishers(|p| {
            if p.publisher_id.value() == id {
                peer = node_peer(p.node_id);
                CallbackProgression::Stop
            } else {
                CallbackProgression::Continue
            }
        });
        let admitted = self.peers.admits(peer);
        let list = if admitted {
            &self.admitted
        } else {
            self.refusals.add(peer);
            self.dropped.set(self.dropped.get() + 1);
            &self.refused
        };
        // newest first, the oldest forgotten (a restarted process's new publisher)
        let mut ids = list.get();
        ids.rotate_right(1);
        ids[0] = id;
        list.set(ids);
        admitted
    }
}

impl<T: Topic> IoxSubscriber<T> {
    /// The next unread sample of a publisher of the run, if any; samples of others are
    /// dropped ([`Origins`]).
    #[inline]
    pub(super) fn try_recv(&self) -> Result<Option<T>, BusError> {
        loop {
            let Some(sample) = self.subscriber.receive().map_err(err(T::NAME))? else {
                return Ok(None);
            };
            if self.origin.admits(sample.header().publisher_id().value()) {
                return Ok(Some(*sample));
            }
        }
    }

    /// Publishers not of the run whose samples were dropped: (how many publishers, the
    /// first of them, how many samples).
    pub(super) fn refused(&self) -> (u64, Vec<Peer>, u64) {
        let (n, first) = self.origin.refusals.get();
        (n, first, self.origin.dropped.get())
    }

    /// Looks for samples without taking one.
    #[inline]
    pub(super) fn warm(&self) {
        let _ = self.subscriber.has_samples();
    }

    /// Empties the event queue without blocking.
    #[inline]
    pub(super) fn drain_wake_ups(&self) {
        if let Some(l) = &self.listener {
            let _ = l.try_wait(|_| {});
        }
    }

    /// Blocks until the listener has a notification or `timeout_ns` passed. False, at once,
    /// without a listener. The notification is left queued: the sample behind it is read
    /// first, and [`drain_wake_ups`](Self::drain_wake_ups) takes it off the critical path
    /// (the listener is level-triggered, so a wait that found no sample after a wake-up must
    /// drain before it blocks again: `ports/wait.rs` does). Taking it here cost the
    /// critical path a recvfrom before the sample was looked at (strace of the controller).
    ///
    /// ppoll on the listener's socket, precise to the timer (slack 1 ns). The listener's own
    /// `timed_wait` sets SO_RCVTIMEO, which the kernel rounds up to whole jiffies (6–12 ms
    /// late for a sub-millisecond timeout here, `bus/examples/event_timeout.rs`) and which
    /// means "forever" when the timeout rounds to 0 µs: a plant waiting out a missing command
    /// would overrun by ticks, or hang.
    #[inline]
    pub(super) fn block_once(&self, timeout_ns: u64) -> bool {
        let Some(l) = &self.listener else {
            return false;
        };
        // SAFETY: the descriptor stays valid while the listener lives, which outlasts the call.
        let fd = unsafe { l.file_descriptor().native_handle() };
        ppoll_readable(fd, timeout_ns);
        true
    }
}
