//! The sample-fault shim of a publishing port, or of a subscriber of a topic the bench does
//! not publish ([`crate::ports::TopicSubscriber::with_faults_on_receipt`]): invariant I5 of
//! docs/design.md. Sample faults (`drop`, `delay`, `duplicate`, `reorder`, `corrupt`,
//! `freeze` of [`crate::faults`]) are applied between a process and the bus, so the
//! processes' logic is never told.
//!
//! A [`SampleShim`] is built once, when the port is, from the scenario's fault plan and seed;
//! it keeps the faults on its topic only, and there is none at all when no fault targets the
//! topic (the port's fault-free path is one `Option` check). After construction it neither
//! allocates, locks nor prints (docs/conventions.md, habit 6): the delay FIFO holds up to
//! [`DELAY_CAPACITY`] samples, reserved up front.
//!
//! # Semantics
//!
//! Each fault is a stage, and the stages form a chain in plan order: what one stage lets
//! through, in the order it lets it through, is what the next one sees; what the last one
//! lets through is published. A fault hits a sample whose own tick time
//! ([`crate::tick_time`] of its seq) is in the fault's window, until `count` samples have been
//! hit (a reorder counts both samples of a swapped pair). So a `duplicate` before a `drop`
//! gives the drop two samples to judge, a `corrupt` before a `freeze` is frozen corrupted,
//! and a sample a `delay` releases late meets the later stages with its own seq.
//!
//! - `drop`: `every = n` drops the n-th, 2n-th, … sample seen in the window; `probability`
//!   draws one uniform number per sample in the window, from a ChaCha8 stream of its own
//!   (the seed, stream = the fault's index in the plan), so a seed reproduces every drop and
//!   adding a fault changes no other fault's numbers.
//! - `delay`: a sample seq k hit is held and published just before the first sample of seq
//!   ≥ k + ticks (a FIFO: held samples keep their order). A sample not hit (after the window
//!   or the count) is not held: it goes out after the held samples that are due, so at the
//!   end of a window the last `ticks` live samples overtake the last held ones, as when a
//!   link's latency drops. Should [`DELAY_CAPACITY`] samples be held, the oldest goes out
//!   early. Nothing is lost but what is still held when the process ends.
//! - `duplicate`: the sample goes out twice.
//! - `reorder`: a hit sample k is held and goes out right after k+1 (a pair is started only
//!   when the count leaves room for both). If the next sample is not hit (the window or
//!   count ended), the held one goes out first, in order, and is not counted.
//! - `corrupt`: a copy with the named field ([`Topic::field_mut`]) set to the value goes out.
//! - `freeze`: the last sample that passed the stage before the fault hit goes out again,
//!   seq, stamp and all, in place of each hit one. A freeze that hits the very first sample
//!   freezes on it (that first sample goes out, unhit).
//!
//! A delay only releases when a sample is offered to the shim (the shim has no clock of its
//! own): the publisher's next tick.

use crate::topics::Topic;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use scenario::faults::{Fault, Window, MAX_DELAY_TICKS};
use std::collections::VecDeque;

/// [samples] The most samples one `delay` fault holds: a full [`MAX_DELAY_TICKS`] delay of
/// a stream that an earlier `duplicate` doubled.
pub const DELAY_CAPACITY: usize = 2 * (MAX_DELAY_TICKS as usize + 1);

/// The sample faults of one topic, applied to what its port publishes (module docs).
pub struct SampleShim<T: Topic> {
    /// In plan order.
    stages: Vec<Stage<T>>,
}

/// One fault of the plan, with its state.
struct Stage<T> {
    /// `topic.kind`, with `[index in the plan]` when the topic has two of a kind.
    label: String,
    window: Window,
    /// [samples] the most it may hit; `u64::MAX` without a count.
    limit: u64,
    /// [samples] hit so far.
    hit: u64,
    action: Action<T>,
}

enum Action<T> {
    DropEvery {
        every: u64,
        /// [samples] seen in the window
        seen: u64,
    },
    DropRandom {
        probability: f64,
        /// boxed: the other actions are small
        rng: Box<ChaCha8Rng>,
    },
    Delay {
        ticks: u64,
        /// (seq at which it is due, sample), oldest first; never beyond `DELAY_CAPACITY`.
        held: VecDeque<(u64, T)>,
    },
    Duplicate,
    Reorder {
        held: Option<T>,
    },
    Corrupt {
        /// in [`scenario::faults::FaultTopic::fields`]
        field: usize,
        value: f64,
    },
    Freeze {
        /// the last sample through while not hit
        last: Option<T>,
    },
}

impl<T: Topic> SampleShim<T> {
    /// The shim for T's topic from the fault plan and the scenario seed; `None` if no fault
    /// targets the topic (or T is not a topic faults may hit).
    ///
    /// # Panics
    /// If a fault for the topic fails [`Fault::check`]: the plan is checked when the scenario
    /// is loaded.
    pub fn new(faults: &[Fault], seed: u64) -> Option<Self> {
        let topic = T::FAULT_TOPIC?;
        let mine = || {
            faults
                .iter()
                .enumerate()
                .filter(move |(_, f)| f.topic() == Some(topic))
        };
        let mut stages = Vec::new();
        for (index, fault) in mine() {
            if let Err((field, message)) = fault.check(true) {
                panic!(
                    "fault {index} ({}) was not checked: {field}: {message}",
                    fault.kind()
                );
            }
            let twins = mine().filter(|(_, f)| f.kind() == fault.kind()).count();
            let label = if twins > 1 {
                format!("{}.{}[{index}]", topic.name(), fault.kind())
            } else {
                format!("{}.{}", topic.name(), fault.kind())
            };
            let action = match fault {
                Fault::Drop {
                    every: Some(every), ..
                } => Action::DropEvery {
                    every: *every,
                    seen: 0,
                },
                Fault::Drop { probability, .. } => {
                    let mut rng = ChaCha8Rng::seed_from_u64(seed);
                    rng.set_stream(index as u64);
                    Action::DropRandom {
                        probability: probability.unwrap_or(0.0),
                        rng: Box::new(rng),
                    }
                }
                Fault::Delay { ticks, .. } => Action::Delay {
                    ticks: u64::from(*ticks),
                    held: VecDeque::with_capacity(DELAY_CAPACITY),
                },
                Fault::Duplicate { .. } => Action::Duplicate,
                Fault::Reorder { .. } => Action::Reorder { held: None },
                Fault::Corrupt { field, value, .. } => Action::Corrupt {
                    field: topic
                        .fields()
                        .iter()
                        .position(|f| f == field)
                        .expect("checked above"),
                    value: value.value(),
                },
                Fault::Freeze { .. } => Action::Freeze { last: None },
                _ => unreachable!("only sample faults have a topic"),
            };
            stages.push(Stage {
                label,
                window: fault.window(),
                limit: fault.count().unwrap_or(u64::MAX),
                hit: 0,
                action,
            });
        }
        (!stages.is_empty()).then_some(Self { stages })
    }

    /// For a publisher restarted in a run under way: replays, publishing nothing, the
    /// samples its earlier lives published (seqs up to `last_seq`), so that each fault's
    /// `count`, an `every` drop's phase and a random drop's draws go on where they were
    /// and the counters tell the whole run's hits; then lets go of what the stages held,
    /// which died with the earlier life (a delay's held samples, a reorder's first, a
    /// freeze's sample). Not on the hot path: once, before the first send.
    pub fn resume(&mut self, last_seq: u64) {
        let first = self
            .stages
            .iter()
            .map(|s| (s.window.at / crate::DT).floor().max(0.0) as u64)
            .min()
            .unwrap_or(0);
        for seq in first.saturating_sub(1)..=last_seq {
            pass(&mut self.stages, seq, Some(&T::with_seq(seq)), &mut |_| {});
        }
        for stage in &mut self.stages {
            match &mut stage.action {
                Action::Delay { held, .. } => held.clear(),
                Action::Reorder { held } => *held = None,
                Action::Freeze { last } => *last = None,
                _ => {}
            }
        }
    }

    /// Offers `sample`, the publisher's newest, and calls `emit` for each sample to publish
    /// now, in order: none, one or several.
    #[inline]
    pub fn apply(&mut self, sample: &T, mut emit: impl FnMut(&T)) {
        pass(&mut self.stages, sample.seq(), Some(sample), &mut emit);
    }

    /// What each fault did, in plan order: (`topic.kind`, samples hit: dropped, delayed,
    /// duplicated, reordered, corrupted or frozen), for the role's exit stats.
    pub fn counters(&self) -> impl Iterator<Item = (&str, u64)> + '_ {
        self.stages.iter().map(|s| (s.label.as_str(), s.hit))
    }
}

/// Runs stage `stages[0]` on `input` (None: no sample reached it this tick) and the rest
/// of the chain on what it lets through; `now` is the seq offered to the shim.
fn pass<T: Topic>(stages: &mut [Stage<T>], now: u64, input: Option<&T>, emit: &mut dyn FnMut(&T)) {
    let Some((stage, rest)) = stages.split_first_mut() else {
        if let Some(sample) = input {
            emit(sample);
        }
        return;
    };
    let mut through = 0;
    stage.step(now, input, &mut |sample| {
        through += 1;
        pass(rest, now, Some(sample), emit);
    });
    if through == 0 {
        // a later delay still releases what is due
        pass(rest, now, None, emit);
    }
}

impl<T: Topic> Stage<T> {
    /// This stage's fault on `input`; `out` gets what goes through, in order.
    fn step(&mut self, now: u64, input: Option<&T>, out: &mut dyn FnMut(&T)) {
        let in_window = input.is_some_and(|s| self.window.contains(crate::tick_time(s.seq())));
        let left = self.limit - self.hit;
        let hits = in_window && left > 0;
        match &mut self.action {
            Action::DropEvery { every, seen } => {
                if let Some(sample) = input {
                    if hits {
                        *seen += 1;
                    }
                    if hits && *seen % *every == 0 {
                        self.hit += 1;
                    } else {
                        out(sample);
                    }
                }
            }
            Action::DropRandom { probability, rng } => {
                if let Some(sample) = input {
                    if hits && rng.random::<f64>() < *probability {
                        self.hit += 1;
                    } else {
                        out(sample);
                    }
                }
            }
            Action::Delay { ticks, held } => {
                while let Some(&(due, sample)) = held.front() {
                    if due > now {
                        break;
                    }
                    held.pop_front();
                    out(&sample);
                }
                if let Some(sample) = input {
                    if hits {
                        if held.len() == DELAY_CAPACITY {
                            let (_, oldest) = held.pop_front().expect("full");
                            out(&oldest);
                        }
                        held.push_back((sample.seq().saturating_add(*ticks), *sample));
                        self.hit += 1;
                    } else {
                        out(sample);
                    }
                }
            }
            Action::Duplicate => {
                if let Some(sample) = input {
                    out(sample);
                    if hits {
                        out(sample);
                        self.hit += 1;
                    }
                }
            }
            Action::Reorder { held } => match (held.take(), input) {
                (None, Some(sample)) if in_window && left >= 2 => *held = Some(*sample),
                (None, Some(sample)) => out(sample),
                (Some(first), Some(sample)) if in_window => {
                    out(sample);
                    out(&first);
                    self.hit += 2;
                }
                (Some(first), Some(sample)) => {
                    out(&first);
                    out(sample);
                }
                (first, None) => *held = first,
            },
            Action::Corrupt { field, value } => {
                if let Some(sample) = input {
                    if hits {
                        let mut corrupted = *sample;
                        *corrupted.field_mut(*field) = *value;
                        out(&corrupted);
                        self.hit += 1;
                    } else {
                        out(sample);
                    }
                }
            }
            Action::Freeze { last } => {
                if let Some(sample) = input {
                    match *last {
                        Some(frozen) if hits => {
                            out(&frozen);
                            self.hit += 1;
                        }
                        _ => {
                            *last = Some(*sample);
                            out(sample);
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{CommandSample, ReferenceSample, SensorSample, TruthSample};
    use scenario::faults::{CorruptValue, FaultTopic, SpecialValue};

    /// A sensor sample of tick k whose x reads k.
    fn sensor(k: u64) -> SensorSample {
        let mut s = SensorSample {
            seq: k,
            stamp_ns: 1000 + k,
            ..Default::default()
        };
        s.measured[0] = k as f64;
        s
    }

    /// Offers sensor samples 0..n and returns what was published.
    fn run(faults: &[Fault], seed: u64, n: u64) -> Vec<SensorSample> {
        let mut shim = SampleShim::<SensorSample>::new(faults, seed).expect("a sensor fault");
        let mut out = Vec::new();
        for k in 0..n {
            shim.apply(&sensor(k), |s| out.push(*s));
        }
        out
    }

    fn seqs(samples: &[SensorSample]) -> Vec<u64> {
        samples.iter().map(|s| s.seq).collect()
    }

    fn counters(faults: &[Fault], n: u64) -> Vec<(String, u64)> {
        let mut shim = SampleShim::<SensorSample>::new(faults, 0).unwrap();
        for k in 0..n {
            shim.apply(&sensor(k), |_| {});
        }
        shim.counters().map(|(l, c)| (l.to_string(), c)).collect()
    }

    /// Ticks [from, from + len) as a window.
    fn ticks(from: u64, len: u64) -> (f64, Option<f64>) {
        (crate::tick_time(from), Some(len as f64 * crate::DT))
    }

    fn drop_every(every: u64, from: u64, len: u64, count: Option<u64>) -> Fault {
        let (at, duration) = ticks(from, len);
        Fault::Drop {
            topic: FaultTopic::Sensor,
            at,
            duration,
            count,
            probability: None,
            every: Some(every),
        }
    }

    fn drop_probability(p: f64) -> Fault {
        Fault::Drop {
            topic: FaultTopic::Sensor,
            at: 0.0,
            duration: None,
            count: None,
            probability: Some(p),
            every: None,
        }
    }

    fn delay(ticks_late: u32, from: u64, len: u64) -> Fault {
        let (at, duration) = ticks(from, len);
        Fault::Delay {
            topic: FaultTopic::Sensor,
            at,
            duration,
            count: None,
            ticks: ticks_late,
        }
    }

    #[test]
    fn no_fault_for_the_topic_gives_no_shim() {
        let command_drop = Fault::Drop {
            topic: FaultTopic::Command,
            at: 0.0,
            duration: None,
            count: None,
            probability: None,
            every: Some(2),
        };
        let plant_fault = Fault::SensorDropout {
            channel: scenario::faults::Channel::X,
            at: 0.0,
            duration: None,
        };
        let plan = [command_drop, plant_fault];
        assert!(SampleShim::<SensorSample>::new(&plan, 1).is_none());
        assert!(SampleShim::<SensorSample>::new(&[], 1).is_none());
        assert!(SampleShim::<crate::topics::StatusSample>::new(&plan, 1).is_none());
        assert!(SampleShim::<CommandSample>::new(&plan, 1).is_some());
    }

    #[test]
    fn drop_every_third_in_the_window() {
        let out = run(&[drop_every(3, 10, 10, None)], 0, 25);
        let expected: Vec<u64> = (0..25).filter(|k| ![12, 15, 18].contains(k)).collect();
        assert_eq!(seqs(&out), expected);
        assert_eq!(out[12], sensor(13), "what goes through is unchanged");
    }

    /// A restarted publisher's shim goes on from what its earlier life published: the same
    /// samples are hit as in one life, and the count is the run's, not the life's.
    #[test]
    fn a_resumed_shim_goes_on_where_the_earlier_life_stopped() {
        let plans = [
            vec![drop_every(1, 5, 100, Some(4))],
            vec![drop_every(3, 2, 100, None)],
            vec![drop_probability(0.3)],
        ];
        for plan in plans {
            let one_life = run(&plan, 9, 40);
            // the earlier life published 0..=6; the new one starts at 7
            let mut first = SampleShim::<SensorSample>::new(&plan, 9).unwrap();
            let mut out = Vec::new();
            for k in 0..=6 {
                first.apply(&sensor(k), |s| out.push(*s));
            }
            let mut second = SampleShim::<SensorSample>::new(&plan, 9).unwrap();
            second.resume(6);
            for k in 7..40 {
                second.apply(&sensor(k), |s| out.push(*s));
            }
            assert_eq!(seqs(&out), seqs(&one_life), "{plan:?}");
            let total: u64 = second.counters().map(|(_, n)| n).sum();
            assert_eq!(
                total,
                40 - one_life.len() as u64,
                "the run's hits: {plan:?}"
            );
        }
        // what a delay held died with the earlier life: nothing of it comes out
        let plan = [delay(3, 0, 100)];
        let mut resumed = SampleShim::<SensorSample>::new(&plan, 0).unwrap();
        resumed.resume(10);
        let mut out = Vec::new();
        for k in 11..20 {
            resumed.apply(&sensor(k), |s| out.push(*s));
        }
        assert!(
            out.iter().all(|s| *s == sensor(s.seq)),
            "only real samples: {out:?}"
        );
    }

    #[test]
    fn drop_stops_at_its_count() {
        let out = run(&[drop_every(1, 5, 100, Some(4))], 0, 20);
        let expected: Vec<u64> = (0..20).filter(|k| !(5..9).contains(k)).collect();
        assert_eq!(seqs(&out), expected);
        let plan = [drop_every(1, 5, 100, Some(4))];
        assert_eq!(counters(&plan, 20), vec![("sensor.drop".to_string(), 4)]);
    }

    #[test]
    fn drop_with_probability_is_reproduced_by_its_seed() {
        let plan = [drop_probability(0.5)];
        let a = seqs(&run(&plan, 42, 1000));
        assert_eq!(a, seqs(&run(&plan, 42, 1000)), "same seed, same drops");
        assert_ne!(a, seqs(&run(&plan, 43, 1000)), "another seed, other drops");
        assert!((400..600).contains(&a.len()), "{} of 1000 kept", a.len());
        assert_eq!(run(&[drop_probability(0.0)], 7, 100).len(), 100);
        assert!(run(&[drop_probability(1.0)], 7, 100).is_empty());
    }

    #[test]
    fn delay_keeps_order_and_loses_nothing() {
        // ticks 5..10 are held 3 ticks; 10 and later are not held
        let out = run(&[delay(3, 5, 5)], 0, 20);
        let expected = [
            0, 1, 2, 3, 4, // before the window
            // 5..=7 held, nothing out
            5, // at 8
            6, // at 9
            7, 10, // at 10: 7 is due, then 10 (not held)
            8, 11, // at 11
            9, 12, // at 12
            13, 14, 15, 16, 17, 18, 19,
        ];
        assert_eq!(seqs(&out), expected);
        assert_eq!(out[5], sensor(5), "a held sample is published as it was");
        assert_eq!(counters(&[delay(3, 5, 5)], 20)[0].1, 5);
        // an open window holds everything 3 ticks
        let open = seqs(&run(&[delay(3, 0, 1_000_000)], 0, 20));
        assert_eq!(open, (0..17).collect::<Vec<_>>());
    }

    #[test]
    fn duplicate_publishes_twice_in_the_window() {
        let (at, duration) = ticks(2, 3);
        let plan = [Fault::Duplicate {
            topic: FaultTopic::Sensor,
            at,
            duration,
            count: None,
        }];
        assert_eq!(seqs(&run(&plan, 0, 7)), [0, 1, 2, 2, 3, 3, 4, 4, 5, 6]);
        assert_eq!(
            counters(&plan, 7),
            vec![("sensor.duplicate".to_string(), 3)]
        );
    }

    #[test]
    fn reorder_swaps_pairs_and_loses_nothing() {
        let reorder = |from, len, count| {
            let (at, duration) = ticks(from, len);
            [Fault::Reorder {
                topic: FaultTopic::Sensor,
                at,
                duration,
                count,
            }]
        };
        // ticks 2..7: pairs (2,3) and (4,5) swap; 6 is held as the window ends, and goes
        // out in order with 7
        assert_eq!(
            seqs(&run(&reorder(2, 5, None), 0, 10)),
            [0, 1, 3, 2, 5, 4, 6, 7, 8, 9]
        );
        assert_eq!(counters(&reorder(2, 5, None), 10)[0].1, 4);
        // a count of 3 leaves room for one pair only
        assert_eq!(
            seqs(&run(&reorder(2, 100, Some(3)), 0, 8)),
            [0, 1, 3, 2, 4, 5, 6, 7]
        );
    }

    #[test]
    fn corrupt_writes_the_named_field_in_the_window_only() {
        let (at, duration) = ticks(3, 2);
        let plan = [Fault::Corrupt {
            topic: FaultTopic::Sensor,
            at,
            duration,
            count: None,
            field: "theta".into(),
            value: CorruptValue::Special(SpecialValue::Nan),
        }];
        let out = run(&plan, 0, 8);
        assert_eq!(seqs(&out), (0..8).collect::<Vec<_>>());
        for (k, s) in out.iter().enumerate() {
            let k = k as u64;
            if (3..5).contains(&k) {
                assert!(s.measured[4].is_nan(), "tick {k}");
                let mut rest = *s;
                rest.measured[4] = 0.0;
                assert_eq!(rest, sensor(k), "only theta changes, tick {k}");
            } else {
                assert_eq!(*s, sensor(k), "tick {k}");
            }
        }
    }

    #[test]
    fn freeze_repeats_the_last_sample_then_resumes() {
        let (at, duration) = ticks(4, 3);
        let plan = [Fault::Freeze {
            topic: FaultTopic::Sensor,
            at,
            duration,
            count: None,
        }];
        let out = run(&plan, 0, 9);
        assert_eq!(seqs(&out), [0, 1, 2, 3, 3, 3, 3, 7, 8]);
        assert!(
            out[4..7].iter().all(|s| *s == sensor(3)),
            "seq, stamp and all"
        );
        assert_eq!(counters(&plan, 9)[0].1, 3);
        // from the first sample: frozen on it
        let (at, duration) = ticks(0, 3);
        let from_start = [Fault::Freeze {
            topic: FaultTopic::Sensor,
            at,
            duration,
            count: None,
        }];
        assert_eq!(seqs(&run(&from_start, 0, 5)), [0, 0, 0, 3, 4]);
    }

    #[test]
    fn faults_chain_in_plan_order() {
        let (at, duration) = ticks(0, 100);
        let duplicate = Fault::Duplicate {
            topic: FaultTopic::Sensor,
            at,
            duration,
            count: None,
        };
        // the drop sees both copies: every second one is dropped
        let out = run(&[duplicate.clone(), drop_every(2, 0, 100, None)], 0, 4);
        assert_eq!(seqs(&out), [0, 1, 2, 3]);
        // the other way round the drop halves the stream, then what is left doubles
        let out = run(&[drop_every(2, 0, 100, None), duplicate], 0, 4);
        assert_eq!(seqs(&out), [0, 0, 2, 2]);
        // a drop before a delay: the delay still releases on a tick it got nothing
        let out = run(&[drop_every(1, 5, 1, None), delay(2, 0, 4)], 0, 8);
        assert_eq!(seqs(&out), [0, 1, 2, 4, 3, 6, 7]);
    }

    #[test]
    fn two_of_a_kind_are_told_apart() {
        let plan = [drop_every(2, 0, 10, None), drop_every(3, 20, 10, None)];
        let names: Vec<String> = counters(&plan, 30).into_iter().map(|c| c.0).collect();
        assert_eq!(names, ["sensor.drop[0]", "sensor.drop[1]"]);
    }

    /// `field_mut` follows [`FaultTopic::fields`] for each topic.
    #[test]
    fn field_mut_follows_the_field_names() {
        fn numbered<T: Topic>(topic: FaultTopic) -> T {
            assert_eq!(T::FAULT_TOPIC, Some(topic));
            let mut sample = T::default();
            for i in 0..topic.fields().len() {
                *sample.field_mut(i) = (i + 1) as f64;
            }
            sample
        }
        let s: SensorSample = numbered(FaultTopic::Sensor);
        assert_eq!(s.measured, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let t: TruthSample = numbered(FaultTopic::Truth);
        assert_eq!(t.position, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        assert_eq!(t.velocity, [0.0; 6]);
        let r: ReferenceSample = numbered(FaultTopic::Reference);
        assert_eq!((r.position, r.yaw), ([1.0, 2.0, 3.0], 4.0));
        let c: CommandSample = numbered(FaultTopic::Command);
        assert_eq!(
            (c.thrust, c.torque, c.rotor_speed),
            (1.0, [2.0, 3.0, 4.0], [5.0, 6.0, 7.0, 8.0])
        );
        assert_eq!(crate::topics::StatusSample::FAULT_TOPIC, None);
    }

    /// docs/conventions.md, habit 6: once built, the shim allocates nothing, whatever it holds.
    #[test]
    fn apply_does_not_allocate() {
        let (at, duration) = ticks(0, 5000);
        let plan = [
            Fault::Duplicate {
                topic: FaultTopic::Sensor,
                at,
                duration,
                count: None,
            },
            delay(MAX_DELAY_TICKS, 0, 5000),
            Fault::Reorder {
                topic: FaultTopic::Sensor,
                at,
                duration,
                count: None,
            },
            drop_probability(0.3),
            Fault::Corrupt {
                topic: FaultTopic::Sensor,
                at,
                duration,
                count: None,
                field: "z".into(),
                value: CorruptValue::Number(1e9),
            },
            Fault::Freeze {
                topic: FaultTopic::Sensor,
                at: 3.0,
                duration: Some(1.0),
                count: None,
            },
        ];
        let mut shim = SampleShim::<SensorSample>::new(&plan, 5).unwrap();
        let mut published = 0u64;
        let before = alloc_count::on_this_thread();
        for k in 0..10_000 {
            shim.apply(&sensor(k), |_| published += 1);
        }
        assert_eq!(alloc_count::on_this_thread(), before);
        assert!(published > 5000, "{published}");
    }

    #[global_allocator]
    static GLOBAL: crate::alloc_count::CountingAllocator = crate::alloc_count::CountingAllocator;
    use crate::alloc_count;
}
