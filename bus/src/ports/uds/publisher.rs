//! The publishing side of a topic on uds: one connection to each subscriber of the topic,
//! every sample sent down each (the parent module's docs: fan-out, never blocking).

use super::*;

/// One subscriber of a publisher's topic: its address and the connection to it.
pub(crate) struct Destination {
    pub(super) role: &'static str,
    pub(super) address: Address,
    pub(super) peers: RunPeers,
    /// The socket, connected or not yet; [`NONE`] before the first try or after a hang-up.
    pub(super) fd: Cell<RawFd>,
    pub(super) connected: Cell<bool>,
    /// Samples not delivered to it.
    pub(super) dropped: Cell<u64>,
    /// The listener last refused, so that one squatter retried at every send counts once.
    pub(super) last_refused: Cell<Option<Peer>>,
}

impl Destination {
    /// Connects if not yet connected, to a listener of the run only (any other is hung up
    /// on and counted in `refused`); true when connected. A subscriber not listening yet
    /// fails at once (ECONNREFUSED), never blocks.
    #[inline]
    pub(super) fn connect(&self, refused: &Refusals) -> bool {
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
        if rc != 0 && errno() != libc::EISCONN {
            return false;
        }
        match admit(&self.peers, self.fd.get()) {
            Ok(()) => self.connected.set(true),
            Err(peer) => {
                if self.last_refused.replace(Some(peer)) != Some(peer) {
                    refused.add(peer);
                }
                self.hang_up();
            }
        }
        self.connected.get()
    }

    /// Forgets a broken connection; the next send connects anew.
    pub(super) fn hang_up(&self) {
        close(self.fd.replace(NONE));
        self.connected.set(false);
    }

    /// Sends `bytes` as one packet, or drops and counts it.
    #[inline]
    pub(super) fn send(&self, bytes: *const libc::c_void, len: usize, refused: &Refusals) {
        if !self.connect(refused) {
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
pub(crate) struct UdsPublisher<T: Topic> {
    pub(super) destinations: Vec<Destination>,
    /// Listeners not of the run that it found at a subscriber's socket path.
    pub(super) refused: Refusals,
    pub(super) _topic: PhantomData<fn(T)>,
}

impl<T: Topic> UdsPublisher<T> {
    /// One packet of the sample's bytes to each subscriber; never blocks, never fails: what
    /// cannot go out is counted in [`dropped`](Self::dropped).
    #[inline]
    pub(crate) fn write(&self, value: &T) {
        let bytes = (value as *const T).cast::<libc::c_void>();
        for d in &self.destinations {
            d.send(bytes, size_of::<T>(), &self.refused);
        }
    }

    /// (subscriber role, samples dropped for it), in [`Topic::SUBSCRIBERS`] order.
    pub(crate) fn dropped(&self) -> impl Iterator<Item = (&'static str, u64)> + '_ {
        self.destinations.iter().map(|d| (d.role, d.dropped.get()))
    }

    /// Listeners refused at a subscriber's path (one retried squatter counts once), and the
    /// first [`KEPT_REFUSALS`] of them.
    pub(crate) fn refused(&self) -> (u64, Vec<Peer>) {
        self.refused.get()
    }
}

impl<T: Topic> Drop for UdsPublisher<T> {
    fn drop(&mut self) {
        for d in &self.destinations {
            d.hang_up();
        }
    }
}
