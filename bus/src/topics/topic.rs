//! The topics: each sample type with its name, its subscribers (docs/design.md's topic table),
//! what faults may hit in it and what its subscribers may hold.

use crate::names::roles::{CONTROLLER, LAUNCHER, LOGGER, PLANT, REFERENCE};
use crate::transport::LOGGER_BUFFER;
use iceoryx2::prelude::ZeroCopySend;
use scenario::faults::FaultTopic;
use std::fmt::Debug;

/// A sample type with its topic name.
///
/// # Safety
///
/// An implementing type must be `#[repr(C)]`, made of fixed-width integers, `f64`s and
/// fixed arrays of them only, with no padding byte anywhere: then every byte of a value is
/// initialised and every byte pattern of its size is a valid value. The `uds` transport
/// relies on both: it sends a sample's bytes as they are and reads a packet of exactly that
/// size into one (`MaybeUninit::assume_init`). The sample types of `bus::topics` keep the
/// contract, and their sizes and alignments are pinned by tests there.
pub unsafe trait Topic: ZeroCopySend + Copy + Debug + Default + 'static {
    /// The topic (docs/design.md, "Topics").
    const NAME: &'static str;
    /// The roles that subscribe to it ([`crate::names::roles`]), docs/design.md's topic table
    /// plus the reference (which follows the plant's progress on `sensor`) and the launcher.
    /// iceoryx2 needs no such list (a subscriber finds the service); a `uds` publisher sends
    /// each sample to each of these.
    const SUBSCRIBERS: &'static [&'static str];
    /// The topic as sample faults name it; `None` for a topic faults never hit.
    const FAULT_TOPIC: Option<FaultTopic>;
    /// Samples a subscriber may hold unread (the subscribers' largest buffer).
    const MAX_BUFFER: usize = LOGGER_BUFFER;
    /// Samples a subscriber that joins late receives from before it joined.
    const HISTORY: usize = 0;
    /// Its sequence number (the tick).
    fn seq(&self) -> u64;
    /// A default sample with this seq: what a restarted publisher's shim replays
    /// ([`crate::shim::SampleShim::resume`]).
    fn with_seq(seq: u64) -> Self;
    /// The field a `corrupt` fault overwrites: `index` into [`FaultTopic::fields`] of
    /// [`Self::FAULT_TOPIC`].
    ///
    /// # Panics
    /// If `index` is out of that list, or the topic has none.
    fn field_mut(&mut self, index: usize) -> &mut f64;
}

/// `topic! { Type, "name", [subscribers], FaultTopic variant, |sample, index| field }`: a
/// topic whose fields faults may hit, `index` in [`FaultTopic::fields`] order;
/// `topic! { Type, "name", [subscribers] }`: one they never hit. `history = n`: a subscriber
/// that joins late (a restarted process) gets the last n samples: the reference is published
/// up to 64 ticks ahead, before a restarted controller subscribes.
macro_rules! topic {
    ($t:ty, $name:literal, $to:expr, $fault:ident, |$s:ident, $i:ident| $field:expr) => {
        topic! { $t, $name, $to, $fault, |$s, $i| $field, history = 0 }
    };
    ($t:ty, $name:literal, $to:expr, $fault:ident, |$s:ident, $i:ident| $field:expr, history = $h:literal) => {
        // SAFETY: the types of `crate::topics` keep the layout contract of `Topic`.
        unsafe impl Topic for $t {
            const NAME: &'static str = $name;
            const SUBSCRIBERS: &'static [&'static str] = &$to;
            const HISTORY: usize = $h;
            const FAULT_TOPIC: Option<FaultTopic> = Some(FaultTopic::$fault);
            #[inline]
            fn seq(&self) -> u64 {
                self.seq
            }
            fn with_seq(seq: u64) -> Self {
                Self {
                    seq,
                    ..Self::default()
                }
            }
            #[inline]
            fn field_mut(&mut self, $i: usize) -> &mut f64 {
                let $s = self;
                $field
            }
        }
    };
    ($t:ty, $name:literal, $to:expr) => {
        // SAFETY: the types of `crate::topics` keep the layout contract of `Topic`.
        unsafe impl Topic for $t {
            const NAME: &'static str = $name;
            const SUBSCRIBERS: &'static [&'static str] = &$to;
            const FAULT_TOPIC: Option<FaultTopic> = None;
            #[inline]
            fn seq(&self) -> u64 {
                self.seq
            }
            fn with_seq(seq: u64) -> Self {
                Self {
                    seq,
                    ..Self::default()
                }
            }
            fn field_mut(&mut self, index: usize) -> &mut f64 {
                panic!("topic {} has no fault fields (asked for {index})", $name)
            }
        }
    };
}
topic! { crate::SensorSample, "sensor", [CONTROLLER, LOGGER], Sensor, |s, i| &mut s.measured[i] }
topic! { crate::TruthSample, "truth", [LOGGER, REFERENCE], Truth, |s, i| &mut s.position[i] }
topic! { crate::ReferenceSample, "reference", [CONTROLLER, LOGGER], Reference, |s, i| match i {
    3 => &mut s.yaw,
    _ => &mut s.position[i],
}, history = 128 }
topic! { crate::CommandSample, "command", [PLANT, LOGGER], Command, |s, i| match i {
    0 => &mut s.thrust,
    1..=3 => &mut s.torque[i - 1],
    4..=7 => &mut s.rotor_speed[i - 4],
    _ => &mut s.attitude_ref[i - 8],
} }
topic! { crate::topics::StatusSample, "status", [PLANT, LAUNCHER] }
// a foreign controller may subscribe too, on iceoryx2 (which needs no list); uds, which sends
// to each role listed, carries no external controller
topic! { crate::StateSample, "state", [LOGGER] }

/// Only the newest checkpoint matters, and each is 4 KiB.
// SAFETY: `#[repr(C)]` numbers and an f64 array without padding (`crate::topics`).
unsafe impl Topic for crate::topics::CheckpointSample {
    const NAME: &'static str = "checkpoint";
    const SUBSCRIBERS: &'static [&'static str] = &[LAUNCHER];
    const FAULT_TOPIC: Option<FaultTopic> = None;
    const MAX_BUFFER: usize = 4;
    #[inline]
    fn seq(&self) -> u64 {
        self.seq
    }
    fn with_seq(seq: u64) -> Self {
        Self {
            seq,
            ..Self::default()
        }
    }
    fn field_mut(&mut self, index: usize) -> &mut f64 {
        panic!("topic checkpoint has no fault fields (asked for {index})")
    }
}
