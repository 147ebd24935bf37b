//! Ports over iceoryx2: each topic is a publish-subscribe service paired with an event
//! service, and a publisher's send always notifies (STYLE habit 4). Subscribers copy the
//! fixed-size sample out of shared memory.
//!
//! Quality of service is the same for every opener ([`Qos`]): a subscriber buffer of up to
//! [`LOGGER_BUFFER`] samples, safe overflow (a slow subscriber loses its oldest samples,
//! which it detects by sequence number, and never blocks the publisher: invariant I2), up to
//! two publishers (a restarted process publishes again) and four subscribers.

use crate::clock::{monotonic_ns, sleep_until};
use crate::faults::{Fault, FaultTopic};
use crate::names::ServiceNames;
use crate::shim::SampleShim;
use iceoryx2::node::NodeState;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use std::cell::RefCell;
use std::fmt::Debug;

/// The iceoryx2 service flavour: shared memory between processes.
pub type Ipc = ipc::Service;

/// Samples the logger may hold unread before it loses the oldest.
pub const LOGGER_BUFFER: usize = 4096;

/// A sample type with its topic name.
pub trait Topic: ZeroCopySend + Copy + Debug + Default + 'static {
    /// The topic (DESIGN.md, "Topics").
    const NAME: &'static str;
    /// The topic as sample faults name it; `None` for a topic faults never hit.
    const FAULT_TOPIC: Option<FaultTopic>;
    /// Samples a subscriber may hold unread (the subscribers' largest buffer).
    const MAX_BUFFER: usize = LOGGER_BUFFER;
    /// Samples a subscriber that joins late receives from before it joined.
    const HISTORY: usize = 0;
    /// Its sequence number (the tick).
    fn seq(&self) -> u64;
    /// The field a `corrupt` fault overwrites: `index` into [`FaultTopic::fields`] of
    /// [`Self::FAULT_TOPIC`].
    ///
    /// # Panics
    /// If `index` is out of that list, or the topic has none.
    fn field_mut(&mut self, index: usize) -> &mut f64;
}

/// `topic! { Type, "name", FaultTopic variant, |sample, index| field }`: a topic whose
/// fields faults may hit, `index` in [`FaultTopic::fields`] order; `topic! { Type, "name" }`:
/// one they never hit. `history = n`: a subscriber that joins late (a restarted process) gets the
/// last n samples: the reference is published up to 64 ticks ahead, before a restarted
/// controller subscribes.
macro_rules! topic {
    ($t:ty, $name:literal, $fault:ident, |$s:ident, $i:ident| $field:expr) => {
        topic! { $t, $name, $fault, |$s, $i| $field, history = 0 }
    };
    ($t:ty, $name:literal, $fault:ident, |$s:ident, $i:ident| $field:expr, history = $h:literal) => {
        impl Topic for $t {
            const NAME: &'static str = $name;
            const HISTORY: usize = $h;
            const FAULT_TOPIC: Option<FaultTopic> = Some(FaultTopic::$fault);
            #[inline]
            fn seq(&self) -> u64 {
                self.seq
            }
            #[inline]
            fn field_mut(&mut self, $i: usize) -> &mut f64 {
                let $s = self;
                $field
            }
        }
    };
    ($t:ty, $name:literal) => {
        impl Topic for $t {
            const NAME: &'static str = $name;
            const FAULT_TOPIC: Option<FaultTopic> = None;
            #[inline]
            fn seq(&self) -> u64 {
                self.seq
            }
            fn field_mut(&mut self, index: usize) -> &mut f64 {
                panic!("topic {} has no fault fields (asked for {index})", $name)
            }
        }
    };
}
topic! { crate::SensorSample, "sensor", Sensor, |s, i| &mut s.measured[i] }
topic! { crate::TruthSample, "truth", Truth, |s, i| &mut s.position[i] }
topic! { crate::ReferenceSample, "reference", Reference, |s, i| match i {
    3 => &mut s.yaw,
    _ => &mut s.position[i],
}, history = 128 }
topic! { crate::CommandSample, "command", Command, |s, i| match i {
    0 => &mut s.thrust,
    1..=3 => &mut s.torque[i - 1],
    _ => &mut s.rotor_speed[i - 4],
} }
topic! { crate::topics::StatusSample, "status" }

/// Only the newest checkpoint matters, and each is 4 KiB.
impl Topic for crate::topics::CheckpointSample {
    const NAME: &'static str = "checkpoint";
    const FAULT_TOPIC: Option<FaultTopic> = None;
    const MAX_BUFFER: usize = 4;
    #[inline]
    fn seq(&self) -> u64 {
        self.seq
    }
    fn field_mut(&mut self, index: usize) -> &mut f64 {
        panic!("topic checkpoint has no fault fields (asked for {index})")
    }
}

/// A failure of the transport, as one sentence.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("iceoryx2: {0}")]
pub struct BusError(pub String);

fn err<E: Debug>(what: &str) -> impl FnOnce(E) -> BusError + '_ {
    move |e| BusError(format!("{what}: {e:?}"))
}

/// One process's connection to a run's services.
pub struct Bus {
    node: Node<Ipc>,
    names: ServiceNames,
}

impl Bus {
    /// Opens a node for `role` in run `names`, with signal handling left to the process, and
    /// first removes the resources of dead nodes (a run killed with SIGKILL: invariant I3).
    pub fn open(names: ServiceNames, role: &str) -> Result<Self, BusError> {
        quiet();
        remove_dead_nodes();
        let node_name =
            NodeName::new(&format!("{}-{role}", names.run())).map_err(err("node name"))?;
        let node = NodeBuilder::new()
            .name(&node_name)
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<Ipc>()
            .map_err(err("creating the node"))?;
        Ok(Self { node, names })
    }

    /// The run's service names.
    pub fn names(&self) -> &ServiceNames {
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
            .subscriber_max_borrowed_samples(2)
            .history_size(T::HISTORY)
            .max_publishers(2)
            .max_subscribers(4)
            .max_nodes(8)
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
            .max_notifiers(4)
            .max_listeners(4)
            .max_nodes(8)
            .open_or_create()
            .map_err(err(T::NAME))
    }

    /// A publisher of topic T whose every send wakes the topic's listeners; give it the
    /// run's sample faults with [`TopicPublisher::with_faults`].
    pub fn publisher<T: Topic>(&self) -> Result<TopicPublisher<T>, BusError> {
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
        Ok(TopicPublisher {
            publisher,
            notifier,
            shim: None,
        })
    }

    /// A subscriber of topic T holding up to `buffer` unread samples; with `wake` it also
    /// listens to the topic's event, for event and hybrid waits.
    pub fn subscriber<T: Topic>(
        &self,
        buffer: usize,
        wake: bool,
    ) -> Result<TopicSubscriber<T>, BusError> {
        let subscriber = self
            .pubsub::<T>()?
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
        Ok(TopicSubscriber {
            subscriber,
            listener,
        })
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

/// Publishes a topic and notifies its listeners, through the topic's sample faults if the
/// plan has any (invariant I5: [`crate::shim`]).
pub struct TopicPublisher<T: Topic> {
    publisher: Publisher<Ipc, T, ()>,
    notifier: Notifier<Ipc>,
    /// In a `RefCell` so that sending stays `&self`; only the sending thread touches it.
    shim: Option<RefCell<SampleShim<T>>>,
}

impl<T: Topic> TopicPublisher<T> {
    /// Routes every send through the plan's faults on this topic ([`SampleShim::new`]);
    /// with none, the port stays as it was.
    pub fn with_faults(mut self, faults: &[Fault], seed: u64) -> Self {
        self.shim = SampleShim::new(faults, seed).map(RefCell::new);
        self
    }

    /// What each fault on this topic did: (`topic.kind`, samples hit), in plan order; empty
    /// without faults. For the role's exit stats.
    pub fn fault_counters(&self) -> Vec<(String, u64)> {
        self.shim.as_ref().map_or_else(Vec::new, |shim| {
            let shim = shim.borrow();
            shim.counters().map(|(l, n)| (l.to_string(), n)).collect()
        })
    }

    /// Writes `value` into a loaned shared-memory slot, sends it, then wakes the listeners.
    /// Under a sample fault it may publish nothing (then wakes no one), or several samples
    /// (then wakes once, after the last).
    #[inline]
    pub fn send(&self, value: &T) -> Result<(), BusError> {
        if self.publish(value)? {
            self.wake()?;
        }
        Ok(())
    }

    /// Sends without waking anyone: the sample is visible to a polling subscriber at once.
    /// The caller must [`wake`](Self::wake) later if a subscriber may be asleep.
    ///
    /// An iceoryx2 wake-up is a datagram to each listener; waking a listener asleep on the
    /// other vCPU costs the sender 14–20 µs here. On a hybrid wait the subscriber is
    /// polling when the sample is due, so the loop sends first, polls for the answer, and
    /// wakes only if none came within the margin.
    #[inline]
    pub fn send_silently(&self, value: &T) -> Result<(), BusError> {
        self.publish(value).map(|_| ())
    }

    /// Wakes the topic's listeners.
    #[inline]
    pub fn wake(&self) -> Result<(), BusError> {
        self.notifier.notify().map_err(err(T::NAME))?;
        Ok(())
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

    /// One sample into a loaned slot, sent.
    #[inline]
    fn write(&self, value: &T) -> Result<(), BusError> {
        let sample = self.publisher.loan_uninit().map_err(err(T::NAME))?;
        sample.write_payload(*value).send().map_err(err(T::NAME))?;
        Ok(())
    }
}

/// How a process waits for a sample (`--wait`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WaitStrategy {
    /// Block on the topic's event (iceoryx2 listener): no spinning.
    Event,
    /// Busy-poll the subscriber, bounded by the wait's deadline.
    Spin,
    /// Sleep to `margin_ns` before the sample is due, poll until 2 × margin after it is due
    /// (a sleep to a deadline already passed costs about 20 µs here, so it is skipped), then
    /// fall back to the event.
    Hybrid { margin_ns: u64 },
}

impl WaitStrategy {
    /// The default hybrid margin: 100 µs.
    pub const DEFAULT_MARGIN_NS: u64 = 100_000;

    pub fn name(self) -> &'static str {
        match self {
            WaitStrategy::Event => "event",
            WaitStrategy::Spin => "spin",
            WaitStrategy::Hybrid { .. } => "hybrid",
        }
    }

    /// True if the strategy needs the topic's event.
    pub fn wakes(self) -> bool {
        !matches!(self, WaitStrategy::Spin)
    }
}

/// Receives a topic, copying each sample out of shared memory.
pub struct TopicSubscriber<T: Topic> {
    subscriber: Subscriber<Ipc, T, ()>,
    listener: Option<Listener<Ipc>>,
}

impl<T: Topic> TopicSubscriber<T> {
    /// The next unread sample, if any.
    #[inline]
    pub fn try_recv(&self) -> Result<Option<T>, BusError> {
        Ok(self.subscriber.receive().map_err(err(T::NAME))?.map(|s| *s))
    }

    /// Empties the event queue without blocking (after a sample was had by polling).
    #[inline]
    pub fn drain_wake_ups(&self) {
        if let Some(l) = &self.listener {
            let _ = l.try_wait(|_| {});
        }
    }

    /// Waits until `poll` returns Some, or CLOCK_MONOTONIC passes `give_up_ns`. `due_ns` is
    /// when the sample is expected (for the hybrid sleep), if known. `poll` reads the
    /// subscriber (and may keep what it reads).
    pub fn wait<R>(
        &self,
        strategy: WaitStrategy,
        due_ns: Option<u64>,
        give_up_ns: u64,
        poll: impl FnMut(&Self) -> Option<R>,
    ) -> Option<R> {
        self.wait_then(strategy, due_ns, give_up_ns, poll, || {})
    }

    /// [`wait`](Self::wait), calling `before_blocking` once if the wait is about to block on
    /// the event (after the hybrid poll window, or at once for `event`): the moment to wake
    /// the peer whose sample was sent silently.
    ///
    /// A sample had by polling leaves its wake-up queued: call
    /// [`drain_wake_ups`](Self::drain_wake_ups) once the answer is out (a syscall of a few
    /// µs, kept off the critical path), or the next blocking wait returns at once.
    pub fn wait_then<R>(
        &self,
        strategy: WaitStrategy,
        due_ns: Option<u64>,
        give_up_ns: u64,
        mut poll: impl FnMut(&Self) -> Option<R>,
        before_blocking: impl FnOnce(),
    ) -> Option<R> {
        if let Some(r) = poll(self) {
            return Some(r);
        }
        match strategy {
            WaitStrategy::Spin => self.spin(give_up_ns, &mut poll),
            WaitStrategy::Event => {
                before_blocking();
                self.block(give_up_ns, &mut poll)
            }
            WaitStrategy::Hybrid { margin_ns } => {
                if let Some(due) = due_ns {
                    let wake_at = due.saturating_sub(margin_ns).min(give_up_ns);
                    if wake_at > monotonic_ns() {
                        sleep_until(wake_at);
                    }
                }
                let spin_until = monotonic_ns()
                    .max(due_ns.unwrap_or(0))
                    .saturating_add(2 * margin_ns)
                    .min(give_up_ns);
                if let Some(r) = self.spin(spin_until, &mut poll) {
                    return Some(r);
                }
                before_blocking();
                self.block(give_up_ns, &mut poll)
            }
        }
    }

    fn spin<R>(&self, until_ns: u64, poll: &mut impl FnMut(&Self) -> Option<R>) -> Option<R> {
        loop {
            if let Some(r) = poll(self) {
                return Some(r);
            }
            if monotonic_ns() >= until_ns {
                return None;
            }
            std::hint::spin_loop();
        }
    }

    fn block<R>(&self, give_up_ns: u64, poll: &mut impl FnMut(&Self) -> Option<R>) -> Option<R> {
        loop {
            if let Some(r) = poll(self) {
                return Some(r);
            }
            let now = monotonic_ns();
            if now >= give_up_ns {
                return None;
            }
            match &self.listener {
                Some(l) => {
                    // in slices, so that a notification the socket might not show costs at most
                    // a slice; an A/B with and without slices measured the same misses
                    wait_readable(l, (give_up_ns - now).min(BLOCK_SLICE_NS));
                    // take what queued, so the next wait blocks again (level-triggered)
                    let _ = l.try_wait(|_| {});
                }
                None => sleep_until(now + 50_000),
            }
        }
    }
}

/// [ns] The longest a blocked wait sleeps before it looks at the samples again.
const BLOCK_SLICE_NS: u64 = 250_000;

/// Blocks until the listener has a notification or `timeout_ns` passed: ppoll on the
/// listener's socket, precise to the timer (slack 1 ns). The listener's own `timed_wait`
/// sets SO_RCVTIMEO, which the kernel rounds up to whole jiffies (6–12 ms late for a
/// sub-millisecond timeout here, `bus/examples/event_timeout.rs`) and which means "forever"
/// when the timeout rounds to 0 µs: a plant waiting out a missing command would overrun by
/// ticks, or hang.
fn wait_readable(listener: &Listener<Ipc>, timeout_ns: u64) {
    // SAFETY: the descriptor stays valid while the listener lives, which outlasts the call.
    let fd = unsafe { listener.file_descriptor().native_handle() };
    let mut pollfd = libc::pollfd {
        fd,
        events: libc::POLLIN,
        revents: 0,
    };
    let timeout = libc::timespec {
        tv_sec: (timeout_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (timeout_ns % 1_000_000_000) as libc::c_long,
    };
    // SAFETY: one valid pollfd, a valid timespec, no signal mask change.
    unsafe { libc::ppoll(&mut pollfd, 1, &timeout, std::ptr::null()) };
}
