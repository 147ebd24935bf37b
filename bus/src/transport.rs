//! Which transport carries a run's samples (`--transport`): iceoryx2 shared memory, the
//! design's (docs/design.md, "Topics"), or Unix domain sockets, to compare against (issue 6).
//! Both carry the very same fixed-size `#[repr(C)]` sample bytes, and both wait in the same
//! strategies ([`crate::ports::WaitStrategy`]); what differs is below the ports.

/// Samples the logger may hold unread before it loses the oldest, on iceoryx2.
pub const LOGGER_BUFFER: usize = 4096;

/// Samples of a topic the logger is sure to be able to hold unread on uds: what one
/// connection's send buffer holds at the least (`ports/uds.rs`, module docs).
pub const UDS_LOGGER_BUFFER: usize = 256;

/// The transport of a run's ports ([`crate::ports::Bus::open_with`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Transport {
    /// iceoryx2 publish-subscribe in shared memory, with an event service per topic for
    /// wake-ups ([`crate::ports`]).
    #[default]
    Iceoryx2,
    /// A Unix SOCK_SEQPACKET connection per topic and subscriber, the samples copied through
    /// the kernel ([`crate::ports`]'s `uds` module).
    Uds,
}

impl Transport {
    /// Every transport, in the order a comparison lists them.
    pub const ALL: [Transport; 2] = [Transport::Iceoryx2, Transport::Uds];

    /// Its name on the command line and in `report.json`'s `settings.transport`.
    pub const fn name(self) -> &'static str {
        match self {
            Transport::Iceoryx2 => "iceoryx2",
            Transport::Uds => "uds",
        }
    }

    /// [samples] How many samples of a topic the logger may hold unread before it loses
    /// some: a lockstep plant keeps within half of it of the logger's progress, and the
    /// logger reports its progress every eighth of it (invariant I2: nothing lost in a
    /// fault-free lockstep run).
    pub const fn logger_buffer(self) -> usize {
        match self {
            Transport::Iceoryx2 => LOGGER_BUFFER,
            Transport::Uds => UDS_LOGGER_BUFFER,
        }
    }

    /// Whether the transport carries what a run needs beyond the loop: the fault shim's
    /// plans, the reference's history for a late subscriber, and processes restarted into
    /// a run under way. Runs that need them are refused on a transport without.
    pub const fn carries_faults_and_restarts(self) -> bool {
        matches!(self, Transport::Iceoryx2)
    }
}

impl std::fmt::Display for Transport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
