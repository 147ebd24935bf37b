//! Ports over Unix domain sockets (`--transport uds`, issue 6): the same fixed-size sample
//! bytes as on iceoryx2, copied through the kernel instead of shared memory.
//!
//! # Fan-out
//!
//! Each subscriber listens on a SOCK_SEQPACKET socket in the abstract namespace, named after
//! the run, the topic and its role ([`ServiceNames::socket`]). A topic's publisher holds one
//! connection to each of the topic's subscribers ([`Topic::SUBSCRIBERS`], docs/design.md's topic
//! table) and sends every sample down each: one packet a sample and subscriber. It connects
//! when opened, and again at a send for a subscriber not there yet (the processes of a run
//! open their ports in any order) or gone. Abstract names vanish with their socket, so a run
//! leaves nothing behind even when killed (I3), and the run id in the name keeps two runs
//! apart (I4).
//!
//! Why packets on a connection rather than datagrams to a bound address: the kernel caps an
//! unconnected datagram socket's receive queue at `net.unix.max_dgram_qlen` packets (10 by
//! default), fewer than a lockstep reference runs ahead (64). A connected packet is only
//! charged to the sender's send buffer, which each connection asks to be [`SEND_BUFFER`]:
//! capped by `net.core.wmem_max` (212 992 B by default) and doubled by the kernel, it holds
//! some 330 command samples (480 B and the kernel's overhead a packet), more than
//! [`super::UDS_LOGGER_BUFFER`].
//!
//! # Never blocking, never silent
//!
//! Sends are non-blocking (MSG_DONTWAIT, and MSG_NOSIGNAL against SIGPIPE): a full send
//! buffer (a subscriber behind), an absent or a dead subscriber drops the sample for that
//! subscriber and counts it at the sender ([`UdsPublisher::dropped`]); the subscriber sees the
//! gap by sequence number, and the logger counts it as lost (invariant I2). A full buffer
//! drops the newest sample, where iceoryx2's safe overflow drops the oldest.
//!
//! # Waiting
//!
//! The packet is its own wake-up: a blocked wait ppolls the subscriber's socket (the
//! connection, or the listening socket until a publisher has connected), so there is no
//! separate notification to send or to drain. Polling is a non-blocking `recv` each time.
//!
//! Not carried: history for late subscribers (`Topic::HISTORY`) and more than one
//! publisher at a time per subscriber; a subscriber takes the next connection once its
//! publisher hung up.

use super::wait::ppoll_readable;
use super::{BusError, Topic};
use crate::names::{ServiceNames, MAX_SOCKET_NAME};
use std::cell::Cell;
use std::marker::PhantomData;
use std::mem::{size_of, MaybeUninit};
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd, RawFd};

/// [bytes] The send buffer each connection asks for; the kernel caps it at
/// `net.core.wmem_max` and doubles it.
pub const SEND_BUFFER: libc::c_int = 1 << 20;

/// Connections a subscriber's listening socket queues before it accepts one.
const BACKLOG: libc::c_int = 4;

/// No descriptor.
const NONE: RawFd = -1;

fn errno() -> i32 {
    std::io::Error::last_os_error().raw_os_error().unwrap_or(0)
}

/// An abstract-namespace address.
#[derive(Clone, Copy)]
struct Address {
    addr: libc::sockaddr_un,
    len: libc::socklen_t,
}

impl Address {
    fn abstract_name(name: &str) -> Result<Self, BusError> {
        if name.len() > MAX_SOCKET_NAME {
            return Err(BusError(format!(
                "uds: socket name {name:?}: longer than {MAX_SOCKET_NAME} bytes"
            )));
        }
        // SAFETY: sockaddr_un is plain old data; all zeroes is a valid (empty) address.
        let mut addr: libc::sockaddr_un = unsafe { std::mem::zeroed() };
        addr.sun_family = libc::AF_UNIX as libc::sa_family_t;
        // sun_path[0] stays NUL: the abstract namespace
        for (dst, src) in addr.sun_path[1..].iter_mut().zip(name.bytes()) {
            *dst = src as libc::c_char;
        }
        let len = std::mem::offset_of!(libc::sockaddr_un, sun_path) + 1 + name.len();
        Ok(Self {
            addr,
            len: len as libc::socklen_t,
        })
    }

    fn as_ptr(&self) -> *const libc::sockaddr {
        (&self.addr as *const libc::sockaddr_un).cast()
    }
}

/// A non-blocking, close-on-exec SOCK_SEQPACKET Unix socket.
fn seqpacket_socket() -> Result<RawFd, i32> {
    // SAFETY: plain socket creation.
    let fd = unsafe {
        libc::socket(
            libc::AF_UNIX,
            libc::SOCK_SEQPACKET | libc::SOCK_NONBLOCK | libc::SOCK_CLOEXEC,
            0,
        )
    };
    if fd < 0 {
        Err(errno())
    } else {
        Ok(fd)
    }
}

fn close(fd: RawFd) {
    if fd >= 0 {
        // SAFETY: a descriptor this module opened and owns, closed once (callers reset it).
        unsafe { libc::close(fd) };
    }
}

/// One process's side of a run on uds: its names and its role.
pub(super) struct UdsBus {
    names: ServiceNames,
    role: String,
}

impl UdsBus {
    pub(super) fn open(names: ServiceNames, role: &str) -> Self {
        Self {
            names,
            role: role.to_string(),
        }
    }

    pub(super) fn names(&self) -> &ServiceNames {
        &self.names
    }

    /// A publisher of T with a connection to each of [`Topic::SUBSCRIBERS`], made now for
    /// those already listening and at a later send for the others.
    pub(super) fn publisher<T: Topic>(&self) -> Result<UdsPublisher<T>, BusError> {
        let destinations = T::SUBSCRIBERS
            .iter()
            .map(|role| {
                Ok(Destination {
                    role,
                    address: Address::abstract_name(&self.names.socket(T::NAME, role))?,
                    fd: Cell::new(NONE),
                    connected: Cell::new(false),
                    dropped: Cell::new(0),
                })
            })
            .collect::<Result<Vec<_>, BusError>>()?;
        for d in &destinations {
            d.connect();
        }
        Ok(UdsPublisher {
            destinations,
            _topic: PhantomData,
        })
    }

    /// A subscriber of T, listening at its name for the topic's publisher.
    pub(super) fn subscriber<T: Topic>(&self) -> Result<UdsSubscriber<T>, BusError> {
        let what = |e: String| BusError(format!("uds: {}: {e}", T::NAME));
        if !T::SUBSCRIBERS.contains(&self.role.as_str()) {
            return Err(what(format!(
                "{:?} is not one of its subscribers ({})",
                self.role,
                T::SUBSCRIBERS.join(", ")
            )));
        }
        let name = self.names.socket(T::NAME, &self.role);
        let address = Address::abstract_name(&name)?;
        let fd = seqpacket_socket()
            .map_err(|e| what(format!("socket: {}", std::io::Error::from_raw_os_error(e))))?;
        // SAFETY: a fresh descriptor, owned from here on.
        let listener = unsafe { OwnedFd::from_raw_fd(fd) };
        // SAFETY: a valid socket and address.
        if unsafe { libc::bind(fd, address.as_ptr(), address.len) } != 0 {
            let e = std::io::Error::last_os_error();
            return Err(what(format!("binding @{name}: {e}")));
        }
        // SAFETY: a bound socket.
        if unsafe { libc::listen(fd, BACKLOG) } != 0 {
            let e = std::io::Error::last_os_error();
            return Err(what(format!("listening on @{name}: {e}")));
        }
        Ok(UdsSubscriber {
            listener,
            connection: Cell::new(NONE),
            _topic: PhantomData,
        })
    }
}

/// One subscriber of a publisher's topic: its address and the connection to it.
struct Destination {
    role: &'static str,
    address: Address,
    /// The socket, connected or not yet; [`NONE`] before the first try or after a hang-up.
    fd: Cell<RawFd>,
    connected: Cell<bool>,
    /// Samples not delivered to it.
    dropped: Cell<u64>,
}

impl Destination {
    /// Connects if not yet connected; true when connected. A subscriber not listening yet
    /// fails at once (ECONNREFUSED), never blocks.
    #[inline]
    fn connect(&self) -> bool {
        if self.connected.get() {
            return true;
        }
        if self.fd.get() == NONE {
            let Ok(fd) = seqpacket_socket() else {
                return false;
            };
            let size = SEND_BUFFER;
            // SAFETY: a valid socket and a c_int option value of its size; a refusal leaves
            // the default buffer.
            unsafe {
                libc::setsockopt(
                    fd,
                    libc::SOL_SOCKET,
                    libc::SO_SNDBUF,
                    (&size as *const libc::c_int).cast(),
                    size_of::<libc::c_int>() as libc::socklen_t,
                )
            };
            self.fd.set(fd);
        }
        // SAFETY: a valid socket and address.
        let rc = unsafe { libc::connect(self.fd.get(), self.address.as_ptr(), self.address.len) };
        if rc == 0 || errno() == libc::EISCONN {
            self.connected.set(true);
        }
        self.connected.get()
    }

    /// Forgets a broken connection; the next send connects anew.
    fn hang_up(&self) {
        close(self.fd.replace(NONE));
        self.connected.set(false);
    }

    /// Sends `bytes` as one packet, or drops and counts it.
    #[inline]
    fn send(&self, bytes: *const libc::c_void, len: usize) {
        if !self.connect() {
            self.dropped.set(self.dropped.get() + 1);
            return;
        }
        loop {
            // SAFETY: `bytes` points to `len` readable bytes (a whole sample); a valid socket.
            let n = unsafe {
                libc::send(
                    self.fd.get(),
                    bytes,
                    len,
                    libc::MSG_DONTWAIT | libc::MSG_NOSIGNAL,
                )
            };
            if n == len as isize {
                return;
            }
            match errno() {
                libc::EINTR if n < 0 => continue,
                // the subscriber is behind: its buffer is full
                libc::EAGAIN if n < 0 => {}
                // gone (EPIPE, ECONNRESET, …): connect again at the next send
                _ => self.hang_up(),
            }
            self.dropped.set(self.dropped.get() + 1);
            return;
        }
    }
}

/// Sends each sample to every subscriber of its topic (module docs: fan-out).
pub(super) struct UdsPublisher<T: Topic> {
    destinations: Vec<Destination>,
    _topic: PhantomData<fn(T)>,
}

impl<T: Topic> UdsPublisher<T> {
    /// One packet of the sample's bytes to each subscriber; never blocks, never fails: what
    /// cannot go out is counted in [`dropped`](Self::dropped).
    #[inline]
    pub(super) fn write(&self, value: &T) {
        let bytes = (value as *const T).cast::<libc::c_void>();
        for d in &self.destinations {
            d.send(bytes, size_of::<T>());
        }
    }

    /// (subscriber role, samples dropped for it), in [`Topic::SUBSCRIBERS`] order.
    pub(super) fn dropped(&self) -> impl Iterator<Item = (&'static str, u64)> + '_ {
        self.destinations.iter().map(|d| (d.role, d.dropped.get()))
    }
}

impl<T: Topic> Drop for UdsPublisher<T> {
    fn drop(&mut self) {
        for d in &self.destinations {
            d.hang_up();
        }
    }
}

/// Receives a topic on its own listening socket (module docs).
pub(super) struct UdsSubscriber<T: Topic> {
    listener: OwnedFd,
    /// The publisher's accepted connection; [`NONE`] before it connected or after it hung up.
    connection: Cell<RawFd>,
    _topic: PhantomData<fn() -> T>,
}

impl<T: Topic> UdsSubscriber<T> {
    /// The connection, accepting a waiting one if there is none yet; [`NONE`] if none.
    #[inline]
    fn connection(&self) -> RawFd {
        let c = self.connection.get();
        if c != NONE {
            return c;
        }
        // SAFETY: a listening non-blocking socket; no peer address wanted.
        let fd = unsafe {
            libc::accept4(
                self.listener.as_raw_fd(),
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                libc::SOCK_NONBLOCK | libc::SOCK_CLOEXEC,
            )
        };
        if fd >= 0 {
            self.connection.set(fd);
            fd
        } else {
            NONE
        }
    }

    /// The next unread sample, if any: one non-blocking `recv`. A packet of another size
    /// (no publisher of this topic sends one) is skipped; a hung-up publisher is let go, and
    /// the next connection taken.
    #[inline]
    pub(super) fn try_recv(&self) -> Option<T> {
        loop {
            let fd = self.connection();
            if fd == NONE {
                return None;
            }
            let mut value = MaybeUninit::<T>::uninit();
            // SAFETY: room for one T; MSG_TRUNC makes recv return the packet's whole length,
            // so a packet of another size is told apart.
            let n = unsafe {
                libc::recv(
                    fd,
                    value.as_mut_ptr().cast(),
                    size_of::<T>(),
                    libc::MSG_DONTWAIT | libc::MSG_TRUNC,
                )
            };
            if n == size_of::<T>() as isize {
                // SAFETY: a whole T's bytes were written, and every byte pattern of a sample
                // is a valid one (the safety contract of the unsafe trait `Topic`).
                return Some(unsafe { value.assume_init() });
            }
            if n > 0 {
                continue;
            }
            if n < 0 {
                match errno() {
                    libc::EAGAIN => return None,
                    libc::EINTR => continue,
                    _ => {}
                }
            }
            // 0: the publisher hung up (its queued packets came first); or the connection
            // broke: listen for the next one
            close(self.connection.replace(NONE));
        }
    }

    /// Blocks until a packet (or a publisher's connection, or its hang-up) is there, or
    /// `timeout_ns` passed.
    #[inline]
    pub(super) fn block_once(&self, timeout_ns: u64) {
        let fd = match self.connection() {
            NONE => self.listener.as_raw_fd(),
            fd => fd,
        };
        ppoll_readable(fd, timeout_ns);
    }
}

impl<T: Topic> Drop for UdsSubscriber<T> {
    fn drop(&mut self) {
        close(self.connection.replace(NONE));
    }
}

#[cfg(test)]
mod tests {
    use crate::alloc_count;
    use crate::clock::monotonic_ns;
    use crate::names::{roles, ServiceNames};
    use crate::ports::{Bus, Topic, Transport, WaitStrategy, UDS_LOGGER_BUFFER};
    use crate::{CommandSample, SensorSample, TruthSample};

    fn names(test: &str) -> ServiceNames {
        ServiceNames::new(&format!("uds-{test}-{}", std::process::id())).unwrap()
    }

    fn bus(names: &ServiceNames, role: &str) -> Bus {
        Bus::open_with(names.clone(), role, Transport::Uds).unwrap()
    }

    fn sensor(k: u64) -> SensorSample {
        SensorSample {
            seq: k,
            stamp_ns: 1000 + k,
            measured: [k as f64, -1.5, 2.25, 1e-300, f64::MAX, -0.0],
        }
    }

    fn bytes<T>(v: &T) -> &[u8] {
        // SAFETY: a sample's bytes, read only (no padding in the pinned layouts).
        unsafe { std::slice::from_raw_parts((v as *const T).cast(), std::mem::size_of::<T>()) }
    }

    /// The publisher's drop counter for `to`.
    fn dropped<T: Topic>(p: &crate::ports::TopicPublisher<T>, to: &str) -> u64 {
        let key = format!("uds_dropped.{}.{to}", T::NAME);
        p.transport_counters()
            .into_iter()
            .find(|(k, _)| *k == key)
            .map(|(_, n)| n)
            .unwrap_or_else(|| panic!("no {key}"))
    }

    #[test]
    fn a_sample_goes_between_two_sockets_byte_for_byte() {
        let n = names("one");
        let plant = bus(&n, roles::PLANT);
        let sub = plant.subscriber::<CommandSample>(16, true).unwrap();
        let publisher = bus(&n, roles::CONTROLLER)
            .publisher::<CommandSample>()
            .unwrap();
        let mut c = CommandSample {
            seq: 7,
            stamp_ns: 123,
            thrust: 9.81,
            ..Default::default()
        };
        c.rotor_speed = [1.0, 2.0, 3.0, 4.0];
        c.gain_params[5] = [0.5, f64::NAN, -3.0];
        assert!(sub.try_recv().unwrap().is_none());
        publisher.send(&c).unwrap();
        let got = sub.try_recv().unwrap().expect("the sample");
        assert_eq!(bytes(&got), bytes(&c));
        assert!(sub.try_recv().unwrap().is_none());
        assert_eq!(dropped(&publisher, roles::PLANT), 0);
        // the logger, the topic's other subscriber, is not there: counted, not an error
        assert_eq!(dropped(&publisher, roles::LOGGER), 1);
    }

    #[test]
    fn fan_out_reaches_every_subscriber_of_the_topic() {
        let n = names("fan-out");
        let controller = bus(&n, roles::CONTROLLER);
        let logger = bus(&n, roles::LOGGER);
        let to_controller = controller.subscriber::<SensorSample>(8, true).unwrap();
        let to_logger = logger.subscriber::<SensorSample>(4096, false).unwrap();
        let publisher = bus(&n, roles::PLANT).publisher::<SensorSample>().unwrap();
        for k in 0..10 {
            publisher.send(&sensor(k)).unwrap();
        }
        for sub in [&to_controller, &to_logger] {
            let seqs: Vec<u64> = std::iter::from_fn(|| sub.try_recv().unwrap())
                .map(|s| {
                    assert_eq!(bytes(&s), bytes(&sensor(s.seq)));
                    s.seq
                })
                .collect();
            assert_eq!(seqs, (0..10).collect::<Vec<_>>());
        }
        assert_eq!(dropped(&publisher, roles::CONTROLLER), 0);
        assert_eq!(dropped(&publisher, roles::LOGGER), 0);
    }

    /// A subscriber that never reads fills its connection's send buffer: the publisher drops
    /// the newest samples and counts them, without blocking; what was queued is intact and
    /// in order, at least [`UDS_LOGGER_BUFFER`] samples of the largest loop topic; once read,
    /// samples flow again.
    #[test]
    fn a_full_buffer_is_a_drop_counted_at_the_sender_never_a_block() {
        let n = names("full");
        let sub = bus(&n, roles::PLANT)
            .subscriber::<CommandSample>(16, false)
            .unwrap();
        let publisher = bus(&n, roles::CONTROLLER)
            .publisher::<CommandSample>()
            .unwrap();
        let started = monotonic_ns();
        let mut sent = 0u64;
        while dropped(&publisher, roles::PLANT) < 5 && sent < 1_000_000 {
            publisher
                .send(&CommandSample {
                    seq: sent,
                    ..Default::default()
                })
                .unwrap();
            sent += 1;
        }
        let dropped_now = dropped(&publisher, roles::PLANT);
        assert_eq!(dropped_now, 5, "no drop in {sent} samples");
        assert!(monotonic_ns() - started < 5_000_000_000);
        let got: Vec<u64> = std::iter::from_fn(|| sub.try_recv().unwrap())
            .map(|c| c.seq)
            .collect();
        assert_eq!(got.len() as u64, sent - dropped_now);
        assert_eq!(got, (0..got.len() as u64).collect::<Vec<_>>());
        assert!(got.len() >= UDS_LOGGER_BUFFER, "holds {} only", got.len());
        publisher
            .send(&CommandSample {
                seq: sent,
                ..Default::default()
            })
            .unwrap();
        assert_eq!(sub.try_recv().unwrap().map(|c| c.seq), Some(sent));
        assert_eq!(dropped(&publisher, roles::PLANT), dropped_now);
    }

    /// Abstract names: nothing in the file system, and gone with their socket.
    #[test]
    fn nothing_is_left_behind_after_drop() {
        let n = names("left");
        let listed = || {
            std::fs::read_to_string("/proc/net/unix")
                .unwrap()
                .lines()
                .filter(|l| l.contains(&format!("@quadloop/{}/", n.run())))
                .count()
        };
        {
            let logger = bus(&n, roles::LOGGER);
            let _a = logger.subscriber::<TruthSample>(16, false).unwrap();
            let _b = logger.subscriber::<SensorSample>(16, false).unwrap();
            let p = bus(&n, roles::PLANT).publisher::<TruthSample>().unwrap();
            p.send(&TruthSample::default()).unwrap();
            assert!(listed() >= 2);
            // a second subscriber of one role is refused while the first listens
            let again = logger.subscriber::<TruthSample>(16, false);
            assert!(again.is_err_and(|e| e.0.contains("Address already in use")));
        }
        assert_eq!(listed(), 0, "sockets of the run remain");
        let tmp_hits = std::fs::read_dir(std::env::temp_dir())
            .unwrap()
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().contains(n.run()))
            .count();
        assert_eq!(tmp_hits, 0);
        // the same name binds again
        let logger = bus(&n, roles::LOGGER);
        assert!(logger.subscriber::<TruthSample>(16, false).is_ok());
    }

    /// Ports open in any order: a publisher before its subscriber connects at a later send;
    /// a subscriber whose publisher hung up takes the next one.
    #[test]
    fn publisher_and_subscriber_meet_in_either_order() {
        let n = names("order");
        let plant = bus(&n, roles::PLANT);
        let publisher = plant.publisher::<SensorSample>().unwrap();
        publisher.send(&sensor(0)).unwrap();
        assert_eq!(dropped(&publisher, roles::CONTROLLER), 1);
        let sub = bus(&n, roles::CONTROLLER)
            .subscriber::<SensorSample>(8, true)
            .unwrap();
        publisher.send(&sensor(1)).unwrap();
        assert_eq!(sub.try_recv().unwrap().map(|s| s.seq), Some(1));
        publisher.send(&sensor(2)).unwrap();
        drop(publisher);
        // what was sent before the hang-up still comes, then nothing, without spinning
        assert_eq!(sub.try_recv().unwrap().map(|s| s.seq), Some(2));
        assert!(sub.try_recv().unwrap().is_none());
        let t = monotonic_ns();
        let got = sub.wait(WaitStrategy::Event, None, t + 20_000_000, |s| {
            s.try_recv().unwrap()
        });
        assert!(got.is_none() && monotonic_ns() - t >= 20_000_000);
        let again = plant.publisher::<SensorSample>().unwrap();
        again.send(&sensor(3)).unwrap();
        assert_eq!(sub.try_recv().unwrap().map(|s| s.seq), Some(3));
    }

    /// An event wait blocks on the socket and wakes on the packet; with nothing coming it
    /// gives up on time (ppoll, not jiffies).
    #[test]
    fn an_event_wait_wakes_on_the_packet_and_gives_up_on_time() {
        let n = names("event");
        let sub = bus(&n, roles::CONTROLLER)
            .subscriber::<SensorSample>(8, true)
            .unwrap();
        let n2 = n.clone();
        let sender = std::thread::spawn(move || {
            let p = bus(&n2, roles::PLANT).publisher::<SensorSample>().unwrap();
            std::thread::sleep(std::time::Duration::from_millis(30));
            p.send(&sensor(42)).unwrap();
            std::thread::sleep(std::time::Duration::from_millis(100));
        });
        let t = monotonic_ns();
        let got = sub.wait(WaitStrategy::Event, None, t + 5_000_000_000, |s| {
            s.try_recv().unwrap()
        });
        let waited = monotonic_ns() - t;
        assert_eq!(got.map(|s| s.seq), Some(42));
        assert!((25_000_000..2_000_000_000).contains(&waited), "{waited} ns");
        let mut late = Vec::new();
        for _ in 0..20 {
            let give_up = monotonic_ns() + 1_000_000;
            let got = sub.wait(WaitStrategy::Event, None, give_up, |s| {
                s.try_recv().unwrap()
            });
            assert!(got.is_none());
            late.push(monotonic_ns() - give_up);
        }
        late.sort_unstable();
        assert!(
            late[10] < 2_000_000,
            "a 1 ms wait returned {} ns late",
            late[10]
        );
        sender.join().unwrap();
    }

    #[test]
    fn a_role_outside_the_topic_table_is_refused() {
        let n = names("role");
        let e = bus(&n, roles::PLANT)
            .subscriber::<TruthSample>(8, false)
            .err()
            .unwrap();
        assert_eq!(
            e.0,
            "uds: truth: \"plant\" is not one of its subscribers (logger, reference)"
        );
    }

    /// STYLE habit 6: the hot path (send, fan-out, drops, receive, polls) allocates nothing.
    #[test]
    fn sending_and_receiving_allocate_nothing() {
        let n = names("alloc");
        let sub = bus(&n, roles::CONTROLLER)
            .subscriber::<SensorSample>(8, true)
            .unwrap();
        let publisher = bus(&n, roles::PLANT).publisher::<SensorSample>().unwrap();
        publisher.send(&sensor(0)).unwrap();
        let _ = sub.try_recv().unwrap();
        let before = alloc_count::on_this_thread();
        for k in 1..2000 {
            publisher.send_silently(&sensor(k)).unwrap();
            publisher.wake().unwrap();
            let got = sub.wait(
                WaitStrategy::Hybrid { margin_ns: 1000 },
                Some(monotonic_ns()),
                monotonic_ns() + 1_000_000_000,
                |s| s.try_recv().unwrap(),
            );
            assert_eq!(got.map(|s| s.seq), Some(k));
            sub.drain_wake_ups();
        }
        assert_eq!(alloc_count::on_this_thread(), before);
    }
}
