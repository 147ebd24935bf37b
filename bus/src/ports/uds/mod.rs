//! Ports over Unix domain sockets (`--transport uds`, issue 6): the same fixed-size sample
//! bytes as on iceoryx2, copied through the kernel instead of shared memory.
//!
//! # Fan-out
//!
//! Each subscriber listens on a SOCK_SEQPACKET socket of its own, a file named after the
//! topic and its role in the run's socket directory ([`socket_dir`]). A topic's publisher
//! holds one connection to each of the topic's subscribers ([`Topic::SUBSCRIBERS`],
//! docs/design.md's topic table) and sends every sample down each: one packet a sample and
//! subscriber. It connects when opened, and again at a send for a subscriber not there yet
//! (the processes of a run open their ports in any order) or gone. The run id in the
//! directory's name keeps two runs apart (I4).
//!
//! # Only the run's own processes (docs/design.md, "Who is in the loop")
//!
//! - The sockets are files in `<root>/<run>/`, where the root is `$XDG_RUNTIME_DIR/quadloop`
//!   or else `/tmp/quadloop-<uid>`. Both directories are made mode 0700 and are refused
//!   unless they are real directories of this user with no access for others, so another
//!   user can neither connect to a socket of the run nor bind its name first.
//! - Both ends check who is on the other end ([`RunPeers`]): the same user, and either
//!   this process, the run's launcher or a process the launcher started. That keeps out an
//!   unrelated process of the same user.
//! - A subscriber accepts every waiting connection at each poll that finds nothing to read
//!   (every drain of its queue ends in one), also while its publisher is connected: a
//!   refused peer is closed at once (it reads EOF), so it neither waits in the listen
//!   backlog nor holds the socket. Every refusal is counted
//!   ([`UdsSubscriber::refused`], [`UdsPublisher::refused`]) and the first
//!   [`super::peers::KEPT_REFUSALS`] peers are kept by pid and uid for the run's report.
//! - The launcher removes the run's directory at its end; a subscriber removes its socket
//!   file when dropped, and the directory once it is empty.
//!
//! Why packets on a connection rather than datagrams to a bound address: the kernel caps an
//! unconnected datagram socket's receive queue at `net.unix.max_dgram_qlen` packets (10 by
//! default), fewer than a lockstep reference runs ahead (64). A connected packet is only
//! charged to the sender's send buffer, which each connection asks to be [`SEND_BUFFER`]:
//! capped by `net.core.wmem_max` (212 992 B by default) and doubled by the kernel, it holds
//! some 330 command samples (480 B and the kernel's overhead a packet), more than
//! [`crate::transport::UDS_LOGGER_BUFFER`].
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
//! The packet is its own wake-up: a blocked wait ppolls the subscriber's connection and its
//! listening socket, so there is no separate notification to send or to drain. Polling is
//! a non-blocking `recv`, and an `accept4` when it finds nothing.
//!
//! Not carried: history for late subscribers (`Topic::HISTORY`) and more than one
//! publisher at a time per subscriber; a subscriber takes the next connection of the run
//! once its publisher hung up.

mod publisher;
mod subscriber;

pub use super::peers::Peer;
use super::peers::{Refusals, RunPeers};
use super::wait::ppoll_any_readable;
use super::{BusError, Topic};
use crate::names::ServiceNames;
pub(crate) use publisher::{Destination, UdsPublisher};
use std::cell::Cell;
use std::ffi::CString;
use std::marker::PhantomData;
use std::mem::{size_of, MaybeUninit};
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd, RawFd};
use std::os::unix::ffi::OsStrExt;
use std::os::unix::fs::{DirBuilderExt, MetadataExt};
use std::path::{Path, PathBuf};
pub(crate) use subscriber::UdsSubscriber;

/// [bytes] The send buffer each connection asks for; the kernel caps it at
/// `net.core.wmem_max` and doubles it.
pub const SEND_BUFFER: libc::c_int = 1 << 20;

/// Connections a subscriber's listening socket queues before it accepts one.
const BACKLOG: libc::c_int = 4;

/// Waiting connections a subscriber accepts at one poll at the most: the backlog, and a few
/// that came while it was emptied; the next poll takes the rest.
const ACCEPTS_PER_POLL: usize = BACKLOG as usize + 4;

/// [bytes] The longest socket path (`sun_path` less its NUL).
const MAX_SOCKET_PATH: usize = 107;

/// No descriptor.
const NONE: RawFd = -1;

fn errno() -> i32 {
    std::io::Error::last_os_error().raw_os_error().unwrap_or(0)
}

/// The user's root of socket directories: `$XDG_RUNTIME_DIR/quadloop` where that is set to
/// an absolute path, else `/tmp/quadloop-<uid>`.
fn socket_root() -> PathBuf {
    match std::env::var_os("XDG_RUNTIME_DIR").map(PathBuf::from) {
        Some(dir) if dir.is_absolute() => dir.join("quadloop"),
        // SAFETY: geteuid cannot fail.
        _ => PathBuf::from(format!("/tmp/quadloop-{}", unsafe { libc::geteuid() })),
    }
}

/// The directory of the run's sockets (module docs): `<root>/<run>`.
pub fn socket_dir(names: &ServiceNames) -> PathBuf {
    socket_root().join(names.socket_dir())
}

/// Makes `dir` mode 0700 if it is not there, then checks that it is a directory (not a
/// link) of this user with no access for anyone else.
fn ensure_private_dir(dir: &Path) -> Result<(), BusError> {
    let at = |e: String| BusError(format!("uds: {}: {e}", dir.display()));
    match std::fs::DirBuilder::new().mode(0o700).create(dir) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
        Err(e) => return Err(at(format!("cannot create the socket directory: {e}"))),
    }
    let meta = std::fs::symlink_metadata(dir).map_err(|e| at(e.to_string()))?;
    // SAFETY: geteuid cannot fail.
    let me = unsafe { libc::geteuid() };
    if !meta.file_type().is_dir() || meta.uid() != me || meta.mode() & 0o077 != 0 {
        return Err(at(format!(
            "not a private directory of uid {me} (a {}, uid {}, mode {:o}): refusing it; \
             remove it or set XDG_RUNTIME_DIR",
            if meta.file_type().is_dir() {
                "directory"
            } else {
                "non-directory"
            },
            meta.uid(),
            meta.mode() & 0o7777
        )));
    }
    Ok(())
}

/// Makes the run's socket directory (and the user's root) private, as the module docs say;
/// each process of a run does so when it opens the bus, whichever comes first.
fn create_socket_dir(names: &ServiceNames) -> Result<PathBuf, BusError> {
    ensure_private_dir(&socket_root())?;
    let dir = socket_dir(names);
    ensure_private_dir(&dir)?;
    Ok(dir)
}

/// Removes the run's socket directory and what is left in it (the launcher, at the run's
/// end: sockets of processes killed without a drop). Nothing there is not an error.
pub fn remove_socket_dir(names: &ServiceNames) -> std::io::Result<()> {
    match std::fs::remove_dir_all(socket_dir(names)) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(e),
        _ => Ok(()),
    }
}

/// A socket file's address.
#[derive(Clone, Copy)]
struct Address {
    addr: libc::sockaddr_un,
    len: libc::socklen_t,
}

impl Address {
    fn path(path: &Path) -> Result<Self, BusError> {
        let bytes = path.as_os_str().as_bytes();
        if bytes.len() > MAX_SOCKET_PATH {
            return Err(BusError(format!(
                "uds: {}: a socket path longer than {MAX_SOCKET_PATH} bytes; set \
                 XDG_RUNTIME_DIR to a shorter directory",
                path.display()
            )));
        }
        // SAFETY: sockaddr_un is plain old data; all zeroes is a valid (empty) address.
        let mut addr: libc::sockaddr_un = unsafe { std::mem::zeroed() };
        addr.sun_family = libc::AF_UNIX as libc::sa_family_t;
        for (dst, src) in addr.sun_path.iter_mut().zip(bytes) {
            *dst = *src as libc::c_char;
        }
        let len = std::mem::offset_of!(libc::sockaddr_un, sun_path) + bytes.len() + 1;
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

/// The process on the other end of connected socket `fd`, as the kernel saw it connect
/// (SO_PEERCRED).
fn peer_of(fd: RawFd) -> Option<Peer> {
    // SAFETY: ucred is plain old data; all zeroes is valid.
    let mut cred: libc::ucred = unsafe { std::mem::zeroed() };
    let mut len = size_of::<libc::ucred>() as libc::socklen_t;
    // SAFETY: a valid socket, and a ucred-sized buffer with its length.
    let rc = unsafe {
        libc::getsockopt(
            fd,
            libc::SOL_SOCKET,
            libc::SO_PEERCRED,
            (&mut cred as *mut libc::ucred).cast(),
            &mut len,
        )
    };
    (rc == 0).then_some(Peer {
        pid: cred.pid as u32,
        uid: cred.uid,
    })
}

/// Ok if the peer of connected socket `fd` is one of the run's, else who it is.
fn admit(peers: &RunPeers, fd: RawFd) -> Result<(), Peer> {
    let peer = peer_of(fd).unwrap_or(Peer {
        pid: 0,
        uid: u32::MAX,
    });
    if peers.admits(peer) {
        Ok(())
    } else {
        Err(peer)
    }
}

/// One process's side of a run on uds: its names, its role and who may be its peers.
pub(super) struct UdsBus {
    names: ServiceNames,
    role: String,
    dir: PathBuf,
    peers: RunPeers,
}

impl UdsBus {
    /// Opens the run for `role`, making the run's socket directory private if no other
    /// process of the run has yet.
    pub(super) fn open(names: ServiceNames, role: &str) -> Result<Self, BusError> {
        let dir = create_socket_dir(&names)?;
        Ok(Self {
            names,
            role: role.to_string(),
            dir,
            peers: RunPeers::of_role(role),
        })
    }

    pub(super) fn names(&self) -> &ServiceNames {
        &self.names
    }

    fn socket_path(&self, topic: &str, role: &str) -> PathBuf {
        self.dir.join(self.names.socket_file(topic, role))
    }

    /// A publisher of T with a connection to each of [`Topic::SUBSCRIBERS`], made now for
    /// those already listening and at a later send for the others.
    pub(super) fn publisher<T: Topic>(&self) -> Result<UdsPublisher<T>, BusError> {
        let destinations = T::SUBSCRIBERS
            .iter()
            .map(|role| {
                Ok(Destination {
                    role,
                    address: Address::path(&self.socket_path(T::NAME, role))?,
                    peers: self.peers,
                    fd: Cell::new(NONE),
                    connected: Cell::new(false),
                    dropped: Cell::new(0),
                    last_refused: Cell::new(None),
                })
            })
            .collect::<Result<Vec<_>, BusError>>()?;
        let publisher = UdsPublisher {
            destinations,
            refused: Refusals::default(),
            _topic: PhantomData,
        };
        for d in &publisher.destinations {
            d.connect(&publisher.refused);
        }
        Ok(publisher)
    }

    /// A subscriber of T, listening at its socket file for the topic's publisher.
    pub(super) fn subscriber<T: Topic>(&self) -> Result<UdsSubscriber<T>, BusError> {
        let what = |e: String| BusError(format!("uds: {}: {e}", T::NAME));
        if !T::SUBSCRIBERS.contains(&self.role.as_str()) {
            return Err(what(format!(
                "{:?} is not one of its subscribers ({})",
                self.role,
                T::SUBSCRIBERS.join(", ")
            )));
        }
        let path = self.socket_path(T::NAME, &self.role);
        let address = Address::path(&path)?;
        let fd = seqpacket_socket()
            .map_err(|e| what(format!("socket: {}", std::io::Error::from_raw_os_error(e))))?;
        // SAFETY: a fresh descriptor, owned from here on.
        let listener = unsafe { OwnedFd::from_raw_fd(fd) };
        // SAFETY: a valid socket and address.
        if unsafe { libc::bind(fd, address.as_ptr(), address.len) } != 0 {
            let e = std::io::Error::last_os_error();
            return Err(what(format!("binding {}: {e}", path.display())));
        }
        let c_path = CString::new(path.as_os_str().as_bytes()).expect("no NUL in a run path");
        // SAFETY: a bound socket.
        if unsafe { libc::listen(fd, BACKLOG) } != 0 {
            let e = std::io::Error::last_os_error();
            // SAFETY: the NUL-terminated path just bound.
            unsafe { libc::unlink(c_path.as_ptr()) };
            return Err(what(format!("listening on {}: {e}", path.display())));
        }
        Ok(UdsSubscriber {
            listener,
            path: c_path,
            dir: CString::new(self.dir.as_os_str().as_bytes()).expect("no NUL in a run path"),
            peers: self.peers,
            connection: Cell::new(NONE),
            pending: Cell::new(NONE),
            refused: Refusals::default(),
            _topic: PhantomData,
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::alloc_count;
    use crate::clock::monotonic_ns;
    use crate::names::{roles, ServiceNames};
    use crate::ports::{Bus, Topic, Transport, WaitStrategy};
    use crate::transport::UDS_LOGGER_BUFFER;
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

    /// The run's sockets are files in a private directory, gone with their subscribers.
    #[test]
    fn nothing_is_left_behind_after_drop() {
        use std::os::unix::fs::MetadataExt;
        let n = names("left");
        let dir = super::socket_dir(&n);
        {
            let logger = bus(&n, roles::LOGGER);
            let _a = logger.subscriber::<TruthSample>(16, false).unwrap();
            let _b = logger.subscriber::<SensorSample>(16, false).unwrap();
            let p = bus(&n, roles::PLANT).publisher::<TruthSample>().unwrap();
            p.send(&TruthSample::default()).unwrap();
            for d in [&dir, &dir.parent().unwrap().to_path_buf()] {
                let meta = std::fs::symlink_metadata(d).unwrap();
                assert_eq!(meta.mode() & 0o777, 0o700, "{}", d.display());
            }
            assert!(dir.join("truth.logger").exists() && dir.join("sensor.logger").exists());
            // a second subscriber of one role is refused while the first listens
            let again = logger.subscriber::<TruthSample>(16, false);
            assert!(again.is_err_and(|e| e.0.contains("Address already in use")));
        }
        assert!(!dir.exists(), "{} remains", dir.display());
        // the same name binds again
        let logger = bus(&n, roles::LOGGER);
        assert!(logger.subscriber::<TruthSample>(16, false).is_ok());
    }

    /// A socket directory others could open is refused, with the reason, not used.
    #[test]
    fn a_directory_open_to_others_is_refused() {
        use std::os::unix::fs::PermissionsExt;
        let dir = std::env::temp_dir().join(format!("quadloop-open-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o755)).unwrap();
        let e = super::ensure_private_dir(&dir).unwrap_err().0;
        assert!(
            e.contains("not a private directory") && e.contains("mode 755"),
            "{e}"
        );
        std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700)).unwrap();
        assert!(super::ensure_private_dir(&dir).is_ok());
        std::fs::remove_dir(&dir).unwrap();
    }

    /// Runs `child` in a forked process (it may only make async-signal-safe calls) and
    /// calls `meanwhile` until the child exits; the child's exit code.
    fn in_child(child: impl FnOnce() -> i32, mut meanwhile: impl FnMut()) -> i32 {
        // SAFETY: the child makes only async-signal-safe calls and ends in _exit.
        let pid = unsafe { libc::fork() };
        assert!(pid >= 0);
        if pid == 0 {
            let code = child();
            // SAFETY: ends the forked child without running the parent's destructors.
            unsafe { libc::_exit(code) };
        }
        let deadline = monotonic_ns() + 10_000_000_000;
        loop {
            let mut status = 0;
            // SAFETY: our child's pid.
            if unsafe { libc::waitpid(pid, &mut status, libc::WNOHANG) } == pid {
                return libc::WEXITSTATUS(status);
            }
            assert!(monotonic_ns() < deadline, "the child did not end");
            meanwhile();
            std::thread::sleep(std::time::Duration::from_micros(200));
        }
    }

    /// In a child: connects to `address`; 0 if the connection is then closed on it (EOF)
    /// within 2 s, 10 + errno if the connect fails, 3 if it stays open, 4 if data comes.
    fn connect_and_expect_eof(address: super::Address) -> i32 {
        // SAFETY: plain socket calls on a fresh descriptor and a copied address.
        unsafe {
            let fd = libc::socket(libc::AF_UNIX, libc::SOCK_SEQPACKET, 0);
            if libc::connect(fd, address.as_ptr(), address.len) != 0 {
                return 10 + *libc::__errno_location();
            }
            let mut pollfd = libc::pollfd {
                fd,
                events: libc::POLLIN,
                revents: 0,
            };
            if libc::poll(&mut pollfd, 1, 2000) != 1 {
                return 3;
            }
            let mut byte = [0u8; 1024];
            match libc::recv(fd, byte.as_mut_ptr().cast(), byte.len(), 0) {
                0 => 0,
                _ => 4,
            }
        }
    }

    fn address_of(n: &ServiceNames, topic: &str, role: &str) -> super::Address {
        super::Address::path(&super::socket_dir(n).join(n.socket_file(topic, role))).unwrap()
    }

    /// A process of the same user that is not of the run (here a child of the test, which
    /// is neither the run's launcher nor one of its children) is closed on at once, also
    /// while the real publisher is connected, and counted; the loop's samples keep coming.
    #[test]
    fn a_peer_not_of_the_run_reads_eof_at_once_and_is_counted() {
        let n = names("stranger");
        let sub = bus(&n, roles::PLANT)
            .subscriber::<CommandSample>(16, false)
            .unwrap();
        let publisher = bus(&n, roles::CONTROLLER)
            .publisher::<CommandSample>()
            .unwrap();
        let command = |seq| CommandSample {
            seq,
            ..Default::default()
        };
        publisher.send(&command(0)).unwrap();
        assert_eq!(sub.try_recv().unwrap().map(|c| c.seq), Some(0));
        let address = address_of(&n, "command", roles::PLANT);
        let mut seq = 0;
        let mut got = vec![0];
        let code = in_child(
            || connect_and_expect_eof(address),
            || {
                seq += 1;
                publisher.send(&command(seq)).unwrap();
                got.extend(std::iter::from_fn(|| sub.try_recv().unwrap()).map(|c| c.seq));
            },
        );
        assert_eq!(
            code, 0,
            "the stranger was not closed on (3: still open, 4: data)"
        );
        got.extend(std::iter::from_fn(|| sub.try_recv().unwrap()).map(|c| c.seq));
        assert_eq!(
            got,
            (0..=seq).collect::<Vec<_>>(),
            "samples lost or reordered"
        );
        let counters = sub.transport_counters();
        assert_eq!(counters, vec![("uds_refused.command".to_string(), 1)]);
        let lines = sub.refused_peers();
        assert_eq!(lines.len(), 1);
        // SAFETY: getuid cannot fail.
        let uid = unsafe { libc::getuid() };
        assert!(lines[0].ends_with(&format!(" uid {uid}")), "{}", lines[0]);
        assert_eq!(dropped(&publisher, roles::PLANT), 0);
    }

    /// Another user cannot reach the run's sockets at all: the directory is its owner's
    /// only (needs root, to become another user).
    #[test]
    fn another_user_cannot_connect() {
        // SAFETY: geteuid cannot fail.
        if unsafe { libc::geteuid() } != 0 {
            eprintln!("SKIPPED main check: not root, so no process of another uid can be made");
            return;
        }
        let n = names("other-uid");
        let sub = bus(&n, roles::PLANT)
            .subscriber::<CommandSample>(16, false)
            .unwrap();
        let address = address_of(&n, "command", roles::PLANT);
        let code = in_child(
            || {
                // SAFETY: dropping to nobody in the forked child.
                if unsafe { libc::setgid(65534) != 0 || libc::setuid(65534) != 0 } {
                    return 2;
                }
                connect_and_expect_eof(address)
            },
            || {
                let _ = sub.try_recv();
            },
        );
        assert_eq!(
            code,
            10 + libc::EACCES,
            "uid 65534 was not stopped by the directory"
        );
    }

    /// A listener at a subscriber's path that is not of the run (a squatter) gets no
    /// sample: the publisher hangs up on it, drops the samples and counts it once.
    #[test]
    fn a_publisher_refuses_a_listener_not_of_the_run() {
        let n = names("squatter");
        let _ = bus(&n, roles::CONTROLLER); // makes the directory
        let address = address_of(&n, "sensor", roles::CONTROLLER);
        let (mut sent, mut counters, mut lines) = (0, Vec::new(), Vec::new());
        let mut publisher = None;
        let code = in_child(
            || {
                // SAFETY: plain socket calls; the child listens until the parent kills it.
                unsafe {
                    let fd = libc::socket(libc::AF_UNIX, libc::SOCK_SEQPACKET, 0);
                    if libc::bind(fd, address.as_ptr(), address.len) != 0
                        || libc::listen(fd, 4) != 0
                    {
                        return 2;
                    }
                    libc::sleep(1);
                    let c = libc::accept(fd, std::ptr::null_mut(), std::ptr::null_mut());
                    let mut buf = [0u8; 64];
                    // whatever came before the publisher hung up
                    let n = libc::recv(c, buf.as_mut_ptr().cast(), 64, libc::MSG_DONTWAIT);
                    i32::from(n > 0)
                }
            },
            || {
                if !super::socket_dir(&n).join("sensor.controller").exists() {
                    return;
                }
                let p = publisher.get_or_insert_with(|| bus(&n, roles::PLANT).publisher().unwrap());
                p.send(&sensor(sent)).unwrap();
                sent += 1;
                counters = p.transport_counters();
                lines = p.refused_peers();
            },
        );
        assert_eq!(code, 0, "the squatter read a sample");
        assert!(sent > 1);
        assert!(
            counters.contains(&("uds_refused.sensor".to_string(), 1)),
            "{counters:?}"
        );
        assert!(counters.contains(&("uds_dropped.sensor.controller".to_string(), sent)));
        assert!(
            lines[0].starts_with("uds: sensor: refused listener pid "),
            "{lines:?}"
        );
        super::remove_socket_dir(&n).unwrap();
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

    /// docs/conventions.md, habit 6: the hot path (send, fan-out, drops, receive, polls) allocates nothing.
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
