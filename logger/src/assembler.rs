//! Joins the topics of a run back into ticks. Samples of one tick arrive on five topics
//! at different times (the reference ahead, the command after the sensor); the assembler
//! keeps them in a ring by sequence number and hands out ticks in order. A tick whose
//! samples have not all come once later ticks are [`MAX_LAG`] ahead is handed out incomplete,
//! and each missing sample is counted as lost on its topic: nothing is lost silently (I2).
//!
//! `state` (for foreign controllers) is waited for and accounted like the others, but a tick
//! is complete, recorded, with the loop's four: a tick whose state sample alone was lost is
//! recorded, and the sample counted in `lost_samples.state`.

use bus::topics::{TRUTH_FLAG_MISS, TRUTH_FLAG_OVERRUN};
use bus::{CommandSample, ReferenceSample, SensorSample, StateSample, TruthSample};
use serde::{Deserialize, Serialize};

/// Ticks the ring holds.
pub const RING: usize = 8192;

/// How far the newest truth may run ahead of an incomplete tick before it is given up.
pub const MAX_LAG: u64 = 1024;

/// Samples lost per topic (sequence gaps at the logger), `report.json`'s `lost_samples`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct LostSamples {
    pub sensor: u64,
    pub truth: u64,
    pub reference: u64,
    pub command: u64,
    /// Absent from runs written before the `state` topic.
    #[serde(default)]
    pub state: u64,
}

impl LostSamples {
    pub fn total(&self) -> u64 {
        self.sensor + self.truth + self.reference + self.command + self.state
    }
}

/// Where every tick handed out went, `report.json`'s `tick_accounting` (docs/design.md,
/// "Every tick accounted for"): each tick is in exactly one of these, so they add up to the
/// ticks handed out.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct TickAccounting {
    /// All four samples of the loop came: a row of `timeseries.csv`, in the metrics (its
    /// `state` sample may be lost, and counted so).
    pub recorded: u64,
    /// Integrated by a plant that fell behind the clock (an overrun): no sensor sample and
    /// no command, by design.
    pub overrun: u64,
    /// The controller sent no command for it (it skipped a late sensor sample, or was
    /// stalled or dead): the plant held the last one, a deadline miss.
    pub no_command: u64,
    /// A sample of it was lost on the way (each one counted in `lost_samples`).
    pub lost: u64,
    /// Incomplete because the logger was down (restarted) when its samples went by.
    pub logger_gap: u64,
}

impl TickAccounting {
    /// The ticks accounted for.
    pub fn total(&self) -> u64 {
        self.recorded + self.overrun + self.no_command + self.lost + self.logger_gap
    }
}

/// One tick's samples; a missing one is None.
#[derive(Debug, Clone, Copy, Default)]
pub struct AssembledTick {
    pub k: u64,
    pub sensor: Option<SensorSample>,
    pub truth: Option<TruthSample>,
    pub reference: Option<ReferenceSample>,
    pub command: Option<CommandSample>,
    pub state: Option<StateSample>,
    /// No command of its own reached the plant (a deadline miss) or it was an overrun: the
    /// plant flew it on the command it held. False for a complete tick, and for one whose
    /// command only the logger lost.
    pub plant_held: bool,
}

impl AssembledTick {
    /// The loop's four samples, if all came.
    pub fn complete(
        &self,
    ) -> Option<(
        &SensorSample,
        &TruthSample,
        &ReferenceSample,
        &CommandSample,
    )> {
        Some((
            self.sensor.as_ref()?,
            self.truth.as_ref()?,
            self.reference.as_ref()?,
            self.command.as_ref()?,
        ))
    }
}

/// The ring of ticks being assembled.
pub struct Assembler {
    slots: Box<[AssembledTick]>,
    next: u64,
    end: u64,
    newest_truth: Option<u64>,
    /// The plant's closing truth_N (the state after the last tick) has come: nothing of the
    /// loop is still on its way once the queues are drained.
    pub closed: bool,
    /// That closing truth: it carries the last tick's miss flag, as truth_{k+1} does tick k's.
    pub closing: Option<TruthSample>,
    /// The plant's last tick of a run that stopped before its closing truth (the plant died
    /// or the run was interrupted), if no command came for it: the plant publishes a tick's
    /// truth after its wait for the command, so it missed, but no later truth says so.
    pub unflagged_miss: Option<u64>,
    /// Lost samples so far.
    pub lost: LostSamples,
    /// Samples that came for a tick already handed out, or twice.
    pub late_or_duplicate: u64,
    /// Where the ticks handed out went.
    pub accounting: TickAccounting,
    /// Ticks before this one that are incomplete were missed by a restarted logger
    /// ([`TickAccounting::logger_gap`]).
    pub gap_until: u64,
}

impl Assembler {
    /// Assembles ticks `first` .. `end`.
    pub fn new(first: u64, end: u64) -> Self {
        let mut slots = vec![AssembledTick::default(); RING].into_boxed_slice();
        for (i, s) in slots.iter_mut().enumerate() {
            s.k = u64::MAX - i as u64;
        }
        Self {
            slots,
            next: first,
            end,
            newest_truth: None,
            closed: false,
            closing: None,
            unflagged_miss: None,
            lost: LostSamples::default(),
            late_or_duplicate: 0,
            accounting: TickAccounting::default(),
            gap_until: 0,
        }
    }

    /// The next tick to hand out.
    pub fn next_tick(&self) -> u64 {
        self.next
    }

    /// The slot for tick k, or None if k is not in the window [next, next + RING).
    fn slot(&mut self, k: u64) -> Option<&mut AssembledTick> {
        if k < self.next || k >= self.next + RING as u64 || k >= self.end {
            self.late_or_duplicate += 1;
            return None;
        }
        let slot = &mut self.slots[(k % RING as u64) as usize];
        if slot.k != k {
            *slot = AssembledTick {
                k,
                ..AssembledTick::default()
            };
        }
        Some(slot)
    }

    pub fn push_sensor(&mut self, s: SensorSample) {
        let duplicate = match self.slot(s.seq) {
            Some(slot) if slot.sensor.is_some() => true,
            Some(slot) => {
                slot.sensor = Some(s);
                false
            }
            None => false,
        };
        self.late_or_duplicate += u64::from(duplicate);
    }

    pub fn push_truth(&mut self, s: TruthSample) {
        if s.seq == self.end {
            self.closed = true;
            self.closing = Some(s);
            return;
        }
        self.newest_truth = Some(self.newest_truth.map_or(s.seq, |n| n.max(s.seq)));
        let duplicate = match self.slot(s.seq) {
            Some(slot) if slot.truth.is_some() => true,
            Some(slot) => {
                slot.truth = Some(s);
                false
            }
            None => false,
        };
        self.late_or_duplicate += u64::from(duplicate);
    }

    pub fn push_reference(&mut self, s: ReferenceSample) {
        let duplicate = match self.slot(s.seq) {
            Some(slot) if slot.reference.is_some() => true,
            Some(slot) => {
                slot.reference = Some(s);
                false
            }
            None => false,
        };
        self.late_or_duplicate += u64::from(duplicate);
    }

    pub fn push_command(&mut self, s: CommandSample) {
        let duplicate = match self.slot(s.seq) {
            Some(slot) if slot.command.is_some() => true,
            Some(slot) => {
                slot.command = Some(s);
                false
            }
            None => false,
        };
        self.late_or_duplicate += u64::from(duplicate);
    }

    pub fn push_state(&mut self, s: StateSample) {
        let duplicate = match self.slot(s.seq) {
            Some(slot) if slot.state.is_some() => true,
            Some(slot) => {
                slot.state = Some(s);
                false
            }
            None => false,
        };
        self.late_or_duplicate += u64::from(duplicate);
    }

    /// The next tick, if complete (its state sample too), or if it is given up: later truths
    /// are `MAX_LAG` ahead, or `flush` says nothing more will come (then only up to the
    /// newest truth: the ticks the plant produced).
    pub fn pop(&mut self, flush: bool) -> Option<AssembledTick> {
        if self.next >= self.end {
            return None;
        }
        let k = self.next;
        let idx = (k % RING as u64) as usize;
        let present = self.slots[idx].k == k;
        let mut tick = if present {
            self.slots[idx]
        } else {
            AssembledTick {
                k,
                ..AssembledTick::default()
            }
        };
        let complete = tick.complete().is_some();
        let ready = complete && tick.state.is_some();
        let overtaken = self.newest_truth.is_some_and(|n| n >= k + MAX_LAG);
        // a flush gives up what the plant produced and never came; ticks the plant never
        // reached (it died, the run stopped) are not handed out at all
        let produced = self.newest_truth.is_some_and(|n| n >= k);
        if !(ready || overtaken || (flush && produced)) {
            return None;
        }
        let lost_before = self.lost.total();
        // an overrun tick has no state sample either, by design
        let overrun = tick
            .truth
            .is_some_and(|t| t.flags & TRUTH_FLAG_OVERRUN != 0);
        self.lost.state += u64::from(tick.state.is_none() && !overrun);
        let mut overrun_or_missed = (false, false);
        if !complete {
            // an overrun tick has no sensor or command by design (docs/design.md, "Clocks")
            if tick.truth.is_none() {
                self.lost.truth += 1;
            }
            if tick.reference.is_none() {
                self.lost.reference += 1;
            }
            // a command the controller never sent (it skipped a late sensor sample) is a
            // deadline miss, flagged on the next truth (the closing one after the last
            // tick), not a lost sample; so is the missing command of a stopped run's last tick
            let next = &self.slots[((k + 1) % RING as u64) as usize];
            let next_truth = if k + 1 == self.end {
                self.closing
            } else {
                next.truth.filter(|_| next.k == k + 1)
            };
            let stopped_here = flush && !self.closed && self.newest_truth == Some(k);
            let flagged = next_truth.is_some_and(|t| t.flags & TRUTH_FLAG_MISS != 0);
            let missed =
                flagged || (stopped_here && tick.truth.is_some() && tick.command.is_none());
            if missed && !flagged {
                self.unflagged_miss = Some(k);
            }
            if !overrun {
                self.lost.sensor += u64::from(tick.sensor.is_none());
                self.lost.command += u64::from(tick.command.is_none() && !missed);
            }
            overrun_or_missed = (overrun, missed);
            tick.plant_held = tick.truth.is_some() && (overrun || missed);
        }
        let a = &mut self.accounting;
        let counter = match overrun_or_missed {
            _ if complete => &mut a.recorded,
            _ if k < self.gap_until => &mut a.logger_gap,
            _ if self.lost.total() > lost_before => &mut a.lost,
            (true, _) => &mut a.overrun,
            _ => &mut a.no_command,
        };
        *counter += 1;
        self.slots[idx].k = u64::MAX;
        self.next += 1;
        Some(tick)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn push_all(a: &mut Assembler, k: u64, skip: &str) {
        if skip != "sensor" {
            a.push_sensor(SensorSample {
                seq: k,
                ..Default::default()
            });
        }
        if skip != "truth" {
            a.push_truth(TruthSample {
                seq: k,
                ..Default::default()
            });
        }
        if skip != "reference" {
            a.push_reference(ReferenceSample {
                seq: k,
                ..Default::default()
            });
        }
        if skip != "command" {
            a.push_command(CommandSample {
                seq: k,
                ..Default::default()
            });
        }
        if skip != "state" {
            a.push_state(StateSample {
                seq: k,
                ..Default::default()
            });
        }
    }

    #[test]
    fn hands_out_complete_ticks_in_order_whatever_the_arrival_order() {
        let mut a = Assembler::new(0, 100);
        for k in (0..10).rev() {
            push_all(&mut a, k, "");
        }
        for k in 0..10 {
            let t = a.pop(false).unwrap();
            assert_eq!(t.k, k);
            assert!(t.complete().is_some());
        }
        assert!(a.pop(false).is_none());
        assert_eq!(a.lost, LostSamples::default());
    }

    #[test]
    fn waits_for_a_missing_sample_then_counts_it_lost() {
        let mut a = Assembler::new(0, 10_000);
        push_all(&mut a, 0, "command");
        assert!(a.pop(false).is_none(), "tick 0 waits for its command");
        for k in 1..MAX_LAG {
            push_all(&mut a, k, "");
        }
        assert!(a.pop(false).is_none());
        push_all(&mut a, MAX_LAG, "");
        let t = a.pop(false).unwrap();
        assert_eq!((t.k, t.command.is_none()), (0, true));
        assert_eq!(
            a.lost,
            LostSamples {
                command: 1,
                ..Default::default()
            }
        );
        // the rest is complete
        for k in 1..=MAX_LAG {
            assert_eq!(a.pop(false).unwrap().k, k);
        }
    }

    #[test]
    fn flush_gives_up_what_the_plant_produced_and_counts_it() {
        let mut a = Assembler::new(0, 5);
        push_all(&mut a, 0, "");
        push_all(&mut a, 1, "reference");
        a.push_truth(TruthSample {
            seq: 3,
            ..Default::default()
        });
        let mut n = 0;
        while a.pop(true).is_some() {
            n += 1;
        }
        // ticks 0..=3 were produced (truth_3 came); tick 4 never was, so it is not lost;
        // tick 3's command is the plant's last miss (its truth came after the wait)
        assert_eq!((n, a.next_tick()), (4, 4));
        assert_eq!(
            a.lost,
            LostSamples {
                sensor: 2,
                truth: 1,
                reference: 3,
                command: 1,
                state: 2
            }
        );
        assert_eq!(a.unflagged_miss, Some(3));
    }

    #[test]
    fn late_and_duplicate_samples_are_counted_not_stored() {
        let mut a = Assembler::new(0, 100);
        push_all(&mut a, 0, "");
        a.pop(false).unwrap();
        a.push_truth(TruthSample {
            seq: 0,
            ..Default::default()
        });
        a.push_truth(TruthSample {
            seq: 101,
            ..Default::default()
        });
        assert_eq!(a.late_or_duplicate, 2);
        // a second sample for a tick still being assembled is a duplicate: the first stays
        let first = SensorSample {
            seq: 5,
            stamp_ns: 1,
            ..Default::default()
        };
        a.push_sensor(first);
        a.push_sensor(SensorSample {
            stamp_ns: 2,
            ..first
        });
        assert_eq!(a.late_or_duplicate, 3);
        // truth_N, the state after the last tick, closes the run instead
        assert!(!a.closed);
        a.push_truth(TruthSample {
            seq: 100,
            ..Default::default()
        });
        assert!(a.closed);
        assert_eq!(a.late_or_duplicate, 3);
    }

    /// Every tick handed out lands in exactly one account, so they add up to the ticks.
    #[test]
    fn every_tick_is_accounted_for_once() {
        let mut a = Assembler::new(0, 100);
        a.gap_until = 2;
        let truth = |k, flags| TruthSample {
            seq: k,
            flags,
            ..Default::default()
        };
        // 0: only its truth came (the logger was down); 1: complete though in the gap
        a.push_truth(truth(0, 0));
        push_all(&mut a, 1, "");
        // 2: recorded; 3: overrun (no sensor, no command); 4: the controller skipped it,
        // so truth_5 flags the miss; 5: its reference was lost
        push_all(&mut a, 2, "");
        a.push_truth(truth(3, TRUTH_FLAG_OVERRUN));
        a.push_reference(ReferenceSample {
            seq: 3,
            ..Default::default()
        });
        push_all(&mut a, 4, "command");
        push_all(&mut a, 5, "reference");
        a.slot(5).unwrap().truth = Some(truth(5, TRUTH_FLAG_MISS));
        push_all(&mut a, 6, "");
        while a.pop(true).is_some() {}
        assert_eq!(
            a.accounting,
            TickAccounting {
                recorded: 3,
                overrun: 1,
                no_command: 1,
                lost: 1,
                logger_gap: 1,
            }
        );
        assert_eq!(a.accounting.total(), a.next_tick());
        assert_eq!(
            a.lost,
            LostSamples {
                sensor: 1,
                truth: 0,
                reference: 2,
                command: 1,
                state: 1
            }
        );
    }

    /// The last tick's missing command is a miss, not a loss: in a run that ended, the
    /// closing truth flags it; in a run that stopped, the plant's last truth came after its
    /// wait for the command.
    #[test]
    fn the_last_ticks_missing_command_is_a_miss_not_a_loss() {
        let ended = |closing_flags| {
            let mut a = Assembler::new(0, 3);
            push_all(&mut a, 0, "");
            push_all(&mut a, 1, "");
            push_all(&mut a, 2, "command");
            a.push_truth(TruthSample {
                seq: 3,
                flags: closing_flags,
                ..Default::default()
            });
            while a.pop(true).is_some() {}
            a
        };
        let a = ended(TRUTH_FLAG_MISS);
        assert_eq!(
            (a.lost, a.accounting.no_command),
            (LostSamples::default(), 1)
        );
        assert_eq!(a.unflagged_miss, None, "the closing truth carries it");
        // no flag: the command was sent and did not come
        let a = ended(0);
        assert_eq!((a.lost.command, a.accounting.lost), (1, 1));

        let mut a = Assembler::new(0, 100);
        push_all(&mut a, 0, "");
        push_all(&mut a, 1, "command");
        while a.pop(true).is_some() {}
        assert_eq!(
            a.next_tick(),
            2,
            "ticks the plant never reached are not handed out"
        );
        assert_eq!(
            (a.lost, a.accounting.no_command),
            (LostSamples::default(), 1)
        );
        assert_eq!(a.unflagged_miss, Some(1));
    }

    /// A tick waits for its state sample as for the others; one that never comes is counted
    /// lost on `state`, and the tick, whose loop samples all came, is still recorded.
    #[test]
    fn a_lost_state_sample_is_counted_and_its_tick_recorded() {
        let mut a = Assembler::new(0, 10_000);
        push_all(&mut a, 0, "state");
        assert!(a.pop(false).is_none(), "tick 0 waits for its state");
        for k in 1..=MAX_LAG {
            push_all(&mut a, k, "");
        }
        let t = a.pop(false).unwrap();
        assert_eq!(
            (t.k, t.state.is_none(), t.complete().is_some()),
            (0, true, true)
        );
        assert_eq!(
            a.lost,
            LostSamples {
                state: 1,
                ..Default::default()
            }
        );
        assert_eq!(a.accounting.recorded, 1);
        // an overrun tick has none by design
        let mut a = Assembler::new(0, 3);
        a.push_truth(TruthSample {
            seq: 0,
            flags: TRUTH_FLAG_OVERRUN,
            ..Default::default()
        });
        a.push_reference(ReferenceSample::default());
        while a.pop(true).is_some() {}
        assert_eq!((a.lost, a.accounting.overrun), (LostSamples::default(), 1));
    }
}
