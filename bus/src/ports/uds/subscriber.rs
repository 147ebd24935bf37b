//! The subscribing side of a topic on uds: its own listening socket, the connection of its
//! publisher, and the refusal of every peer not of the run (the parent module's docs).

use super::*;

/// Receives a topic on its own listening socket (module docs).
pub(crate) struct UdsSubscriber<T: Topic> {
    pub(super) listener: OwnedFd,
    /// The socket file, removed at drop, and the run's directory, removed if then empty.
    pub(super) path: CString,
    pub(super) dir: CString,
    pub(super) peers: RunPeers,
    /// The publisher's accepted connection; [`NONE`] before it connected or after it hung up.
    pub(super) connection: Cell<RawFd>,
    /// A second connection of the run, taken once the first hangs up; [`NONE`] if none.
    pub(super) pending: Cell<RawFd>,
    pub(super) refused: Refusals,
    pub(super) _topic: PhantomData<fn() -> T>,
}

impl<T: Topic> UdsSubscriber<T> {
    /// Accepts what waits at the listening socket: a peer of the run becomes the connection
    /// (or the pending one, the newest kept), any other is closed at once and counted.
    #[inline]
    pub(super) fn admit_waiting(&self) {
        for _ in 0..ACCEPTS_PER_POLL {
            // SAFETY: a listening non-blocking socket; no peer address wanted.
            let fd = unsafe {
                libc::accept4(
                    self.listener.as_raw_fd(),
                    std::ptr::null_mut(),
                    std::ptr::null_mut(),
                    libc::SOCK_NONBLOCK | libc::SOCK_CLOEXEC,
                )
            };
            if fd < 0 {
                return;
            }
            match admit(&self.peers, fd) {
                Ok(()) if self.connection.get() == NONE => self.connection.set(fd),
                Ok(()) => close(self.pending.replace(fd)),
                Err(peer) => {
                    self.refused.add(peer);
                    close(fd);
                }
            }
        }
    }

    /// The next unread sample, if any: one non-blocking `recv`. The waiting connections are
    /// seen to whenever nothing is there to read, so each poll that comes back empty (every
    /// drain of the queue ends in one) also empties the listen backlog, and a sample read
    /// costs no extra syscall. A packet of another size (no publisher of this topic sends
    /// one) is skipped; a hung-up publisher is let go, and the pending connection taken.
    #[inline]
    pub(crate) fn try_recv(&self) -> Option<T> {
        loop {
            let fd = self.connection.get();
            if fd == NONE {
                self.admit_waiting();
                if self.connection.get() == NONE {
                    return None;
                }
                continue;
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
                    libc::EAGAIN => {
                        self.admit_waiting();
                        return None;
                    }
                    libc::EINTR => continue,
                    _ => {}
                }
            }
            // 0: the publisher hung up (its queued packets came first); or the connection
            // broke: take the pending one, if any
            close(self.connection.replace(self.pending.replace(NONE)));
        }
    }

    /// Blocks until a packet, a connection or a hang-up is there, or `timeout_ns` passed.
    #[inline]
    pub(crate) fn block_once(&self, timeout_ns: u64) {
        ppoll_any_readable(
            [self.listener.as_raw_fd(), self.connection.get()],
            timeout_ns,
        );
    }

    /// Peers refused at the listening socket, and the first [`KEPT_REFUSALS`] of them.
    pub(crate) fn refused(&self) -> (u64, Vec<Peer>) {
        self.refused.get()
    }
}

impl<T: Topic> Drop for UdsSubscriber<T> {
    fn drop(&mut self) {
        close(self.connection.replace(NONE));
        close(self.pending.replace(NONE));
        // SAFETY: NUL-terminated paths this subscriber made; rmdir fails while others remain.
        unsafe {
            libc::unlink(self.path.as_ptr());
            libc::rmdir(self.dir.as_ptr());
        }
    }
}
