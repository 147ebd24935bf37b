//! Who may be on the other end of a run's ports (docs/design.md, "Who is in the loop"): the
//! same user, and this process, the run's launcher or a process the launcher started (its
//! descendant, so that a launch file's command may be a wrapper script, but not through
//! another role's process: a role starts no one). Both transports ask
//! the same question: uds of a connected socket's peer (SO_PEERCRED), iceoryx2 of the
//! process that created a port on one of the run's services (the pid in its iceoryx2 id).
//!
//! The checks read `/proc` through stack buffers and allocate nothing; the ports call them
//! only for a peer they have not seen before, never each tick.

use crate::names::roles;
use std::cell::Cell;

/// Peers not of the run kept by pid and uid for the report; all of them are counted.
pub const KEPT_REFUSALS: usize = 4;

/// How many generations below the launcher a process of the run may be (a launch file's
/// command through a shell or two).
const MAX_GENERATIONS: usize = 8;

/// A process on the other end of a port.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Peer {
    pub pid: u32,
    pub uid: u32,
}

impl Peer {
    /// The uid of a process that is gone (or was never there).
    const GONE: u32 = u32::MAX;

    /// The process `pid` with the owner of its `/proc` entry as its uid ([`Peer::is_gone`]
    /// when there is none).
    pub fn of_pid(pid: u32) -> Self {
        let mut path = [0u8; 24];
        let mut w = std::io::Cursor::new(&mut path[..]);
        let uid = if std::io::Write::write_fmt(&mut w, format_args!("/proc/{pid}\0")).is_ok() {
            // SAFETY: stat is plain old data; all zeroes is valid.
            let mut st: libc::stat = unsafe { std::mem::zeroed() };
            // SAFETY: a NUL-terminated path in a stack buffer and a stat to fill.
            let rc = unsafe { libc::stat(path.as_ptr().cast(), &mut st) };
            if rc == 0 {
                st.st_uid
            } else {
                Self::GONE
            }
        } else {
            Self::GONE
        };
        Self { pid, uid }
    }

    /// The process has ended: it has no `/proc` entry.
    pub fn is_gone(&self) -> bool {
        self.uid == Self::GONE
    }
}

/// The parent of process `pid` (field 4 of `/proc/<pid>/stat`), read without allocating;
/// None if it is gone or unreadable.
fn parent_of(pid: u32) -> Option<u32> {
    let mut path = [0u8; 32];
    let mut w = std::io::Cursor::new(&mut path[..]);
    std::io::Write::write_fmt(&mut w, format_args!("/proc/{pid}/stat\0")).ok()?;
    let mut text = [0u8; 512];
    // SAFETY: a NUL-terminated path in a stack buffer; the descriptor is closed below.
    let fd = unsafe { libc::open(path.as_ptr().cast(), libc::O_RDONLY | libc::O_CLOEXEC) };
    if fd < 0 {
        return None;
    }
    // SAFETY: a valid descriptor and a buffer of that length.
    let n = unsafe { libc::read(fd, text.as_mut_ptr().cast(), text.len()) };
    // SAFETY: the descriptor opened above, closed once.
    unsafe { libc::close(fd) };
    let text = &text[..usize::try_from(n).ok()?];
    // "<pid> (<comm>) <state> <ppid> …": comm may hold ')' and spaces, so from the last ')'
    let after = &text[text.iter().rposition(|b| *b == b')')? + 1..];
    let mut fields = after.split(|b| *b == b' ').filter(|f| !f.is_empty());
    let ppid = fields.nth(1)?;
    std::str::from_utf8(ppid).ok()?.parse().ok()
}

/// The environment variable that widens who is of the run to every process of the user
/// (`same-user`): for a controller started by hand, under a debugger say, beside a bench
/// started by `quadloop run` or by hand (docs/design.md, "Who is in the loop"). The
/// launcher hands it on to the processes it starts.
pub const PEERS_VAR: &str = "QUADLOOP_PEERS";

/// Who may be on the other end of this process's ports (module docs).
#[derive(Debug, Clone, Copy)]
pub struct RunPeers {
    uid: u32,
    me: u32,
    leader: u32,
    /// [`PEERS_VAR`] is `same-user`: any process of the user is of the run.
    same_user: bool,
}

impl RunPeers {
    /// The peers of a process of `role`: the launcher leads its own run; every other role
    /// was started by the launcher (or, started by hand, by one shell), its parent.
    pub fn of_role(role: &str) -> Self {
        // SAFETY: geteuid, getpid and getppid cannot fail.
        let (uid, me, parent) = unsafe { (libc::geteuid(), libc::getpid(), libc::getppid()) };
        Self {
            uid,
            me: me as u32,
            leader: if role == roles::LAUNCHER { me } else { parent } as u32,
            same_user: same_user_peers(),
        }
    }

    /// Whether `peer` is of the run: this user, and this process, the launcher or one of
    /// the launcher's descendants (up to [`MAX_GENERATIONS`] below it).
    pub fn admits(&self, peer: Peer) -> bool {
        if peer.uid != self.uid {
            return false;
        }
        if self.same_user || peer.pid == self.me || peer.pid == self.leader {
            return true;
        }
        // a descendant of the launcher, but not through this process: a role starts no one
        let mut pid = peer.pid;
        for _ in 0..MAX_GENERATIONS {
            match parent_of(pid) {
                Some(parent) if parent == self.leader => return true,
                Some(parent) if parent == self.me || parent <= 1 => return false,
                Some(parent) => pid = parent,
                None => return false,
            }
        }
        false
    }
}

/// Whether this process was started with [`PEERS_VAR`]`=same-user`.
pub fn same_user_peers() -> bool {
    std::env::var_os(PEERS_VAR).is_some_and(|v| v == "same-user")
}

/// The peers a port found not of the run: how many, and the first [`KEPT_REFUSALS`] of
/// them.
#[derive(Default)]
pub struct Refusals {
    count: Cell<u64>,
    first: Cell<[Peer; KEPT_REFUSALS]>,
}

impl Refusals {
    pub fn add(&self, peer: Peer) {
        let n = self.count.get();
        if (n as usize) < KEPT_REFUSALS {
            let mut first = self.first.get();
            first[n as usize] = peer;
            self.first.set(first);
        }
        self.count.set(n + 1);
    }

    /// (count, the first peers refused).
    pub fn get(&self) -> (u64, Vec<Peer>) {
        let n = self.count.get();
        let kept = (n as usize).min(KEPT_REFUSALS);
        (n, self.first.get()[..kept].to_vec())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn this_process_and_its_children_are_of_the_run_and_its_parent_is_not() {
        let peers = RunPeers::of_role(roles::LAUNCHER);
        // SAFETY: getpid and getppid cannot fail.
        let (me, parent) = unsafe { (libc::getpid() as u32, libc::getppid() as u32) };
        assert!(peers.admits(Peer::of_pid(me)));
        let mut child = std::process::Command::new("sleep")
            .arg("5")
            .spawn()
            .unwrap();
        assert!(
            peers.admits(Peer::of_pid(child.id())),
            "a child of the launcher"
        );
        let _ = child.kill();
        let _ = child.wait();
        assert!(
            !peers.admits(Peer::of_pid(parent)),
            "the launcher's own parent"
        );
        assert!(
            !peers.admits(Peer {
                pid: me,
                uid: peers.uid.wrapping_add(1)
            }),
            "another user"
        );
        assert!(
            !peers.admits(Peer::of_pid(u32::MAX - 1)),
            "a process that is not there"
        );
    }
}
