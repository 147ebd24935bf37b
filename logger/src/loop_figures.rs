//! Latency, deadline misses and host stalls from the ticks as the logger assembles them:
//! each miss classified by where its time went (`misses.csv`, `report.json`'s
//! `miss_causes`), and the loop's latency and jitter histograms.

use crate::assembler::AssembledTick;
use crate::commands::CommandCounts;
use crate::latency::LatencyFigures;
use crate::misses::{MissCause, MissRecord, MissTiming};
use crate::plan_windows::PlanWindows;
use crate::report::MissCauses;
use bus::topics::{
    COMMAND_FLAG_PREVIOUS_SENT_LATE, COMMAND_FLAG_SKIPPED_LATE, TRUTH_FLAG_MISS,
    TRUTH_FLAG_OVERRUN, TRUTH_FLAG_REJECTED,
};
use bus::{CommandSample, TruthSample};
use role::HOST_STALL_THRESHOLD_NS;

/// What the logger keeps of the previous tick.
#[derive(Debug, Clone, Copy)]
struct PreviousTick {
    seq: u64,
    sensor_stamp: u64,
    command_stamp: u64,
    jitter: u64,
    /// The controller received the sensor sample or computed half a tick late.
    controller_stalled: bool,
    /// The plant integrated this tick as an overrun.
    overrun: bool,
    /// No command for this tick reached the logger (skipped by the controller, or lost).
    command_missing: bool,
    /// Where this tick's time went, should its command turn out to have missed.
    timing: MissTiming,
}

/// [ticks] The most misses that wait for an answer: a controller that stays silent longer
/// (killed for good, stalled) has them stand as classified, "never came", so that the list
/// stays within what it was given when built and a tick never allocates.
pub const MAX_UNANSWERED: usize = 1024;

/// Latency, misses and stalls from the ticks as they come.
pub struct LoopFigures {
    /// The loop's latency and jitter histograms.
    pub latency: LatencyFigures,
    /// Ticks whose command missed its deadline (the plant held the last one).
    pub deadline_misses: u64,
    /// Misses with a host stall on either side ([`MissCause::is_host_stall`]), outside the
    /// fault plan's windows.
    pub host_stall_ticks: u64,
    /// Of those, the stalls on the plant's side ([`MissCause::is_plant_side`]): the host's
    /// whatever the controller (an external one's own delays look like a stall of its).
    pub plant_stall_ticks: u64,
    /// Misses inside the fault plan's windows: the plan's doing.
    pub plan_stall_ticks: u64,
    /// Overruns outside the plan's windows: ticks the host kept the plant from on time.
    pub host_overrun_ticks: u64,
    /// [ns] The latest start of a tick outside the plan's windows (the longest stall the
    /// host put on the plant).
    pub longest_stall_ns: u64,
    /// The commands judged tick by tick ([`crate::commands`]).
    pub commands: CommandCounts,
    /// The ticks the fault plan answers for.
    plan: PlanWindows,
    /// Ticks the plant integrated as overruns.
    pub overruns: u64,
    /// The classified misses, per cause.
    pub causes: MissCauses,
    previous: Option<PreviousTick>,
    /// Misses waiting for the controller's next command to say whether they were its stall:
    /// commands that never came (did it skip them, [`COMMAND_FLAG_SKIPPED_LATE`]?) and a
    /// command that came late for no reason seen (was it stalled between stamping and
    /// sending it, [`COMMAND_FLAG_PREVIOUS_SENT_LATE`]?). At most [`MAX_UNANSWERED`].
    unanswered: Vec<MissRecord>,
    /// Misses classified, for `misses.csv`; the caller takes them.
    pub misses: Vec<MissRecord>,
}

impl LoopFigures {
    /// No tick seen yet, under a fault plan of `plan`; the lists of misses reserved up
    /// front, so that a tick never allocates.
    pub fn new(plan: PlanWindows) -> Self {
        Self {
            latency: LatencyFigures::default(),
            deadline_misses: 0,
            host_stall_ticks: 0,
            plant_stall_ticks: 0,
            plan_stall_ticks: 0,
            host_overrun_ticks: 0,
            longest_stall_ns: 0,
            commands: CommandCounts::default(),
            plan,
            overruns: 0,
            causes: MissCauses::default(),
            previous: None,
            unanswered: Vec::with_capacity(MAX_UNANSWERED),
            misses: Vec::with_capacity(1024),
        }
    }

    /// Records tick k (the ticks in order): its latency and jitter, its miss if its truth
    /// flags one, and what the next tick's miss needs of it.
    pub fn record(&mut self, tick: &AssembledTick) {
        let (jitter, overrun) = self.record_truth(tick);
        if let (Some(sensor), Some(command)) = (&tick.sensor, &tick.command) {
            self.latency
                .hop_sensor
                .record(command.sensor_received_ns.saturating_sub(sensor.stamp_ns));
            self.latency
                .controller_compute
                .record(command.stamp_ns.saturating_sub(command.sensor_received_ns));
            if command.reference_received_ns > 0 {
                self.latency.hop_reference.record(
                    command
                        .reference_received_ns
                        .saturating_sub(command.reference_stamp_ns),
                );
            }
        }
        if let Some(command) = &tick.command {
            self.resolve_unanswered(Some(command));
        }
        let timing = miss_timing(tick, jitter);
        let controller_stalled = timing.sensor_hop_ns.unwrap_or(0) > HOST_STALL_THRESHOLD_NS
            || timing.compute_ns.unwrap_or(0) > HOST_STALL_THRESHOLD_NS;
        self.previous = Some(PreviousTick {
            seq: tick.k,
            sensor_stamp: tick.truth.map_or(0, |t| t.sensor_stamp_ns),
            command_stamp: tick.command.map_or(0, |c| c.stamp_ns),
            jitter,
            controller_stalled,
            overrun,
            command_missing: tick.command.is_none(),
            timing,
        });
    }

    /// What tick k's truth says: its jitter, its overrun, its miss (command_{k-1} late) or
    /// else the latency of command_{k-1}. Returns the jitter [ns] and whether it overran.
    fn record_truth(&mut self, tick: &AssembledTick) -> (u64, bool) {
        let mut jitter = 0;
        let mut overrun = false;
        if let Some(truth) = &tick.truth {
            if truth.tick_deadline_ns > 0 {
                jitter = truth.tick_start_ns.saturating_sub(truth.tick_deadline_ns);
                self.latency.tick_jitter.record(jitter);
            }
            overrun = truth.flags & TRUTH_FLAG_OVERRUN != 0;
            if overrun {
                self.overruns += 1;
            }
            self.judge_tick(tick.k, truth.flags, jitter);
            if truth.flags & TRUTH_FLAG_MISS != 0 {
                self.deadline_misses += 1;
                self.classify_miss(tick.k, jitter);
            } else if let Some(p) = self.previous {
                // truth_k carries the receive stamp of command_{k-1}
                if truth.applied_command_seq == p.seq
                    && p.seq + 1 == tick.k
                    && truth.command_received_ns > 0
                {
                    if p.sensor_stamp > 0 {
                        self.latency
                            .sense_to_actuate
                            .record(truth.command_received_ns.saturating_sub(p.sensor_stamp));
                    }
                    if p.command_stamp > 0 {
                        self.latency
                            .hop_command
                            .record(truth.command_received_ns.saturating_sub(p.command_stamp));
                    }
                }
            }
        }
        (jitter, overrun)
    }

    /// Tick k's share of the verdicts: the latest start outside the plan's windows, and, if
    /// it was integrated on the plant's clock, whether command_{k-1} was rejected.
    #[inline]
    fn judge_tick(&mut self, k: u64, truth_flags: u64, jitter: u64) {
        if self.plan.contains(k) {
            return;
        }
        self.longest_stall_ns = self.longest_stall_ns.max(jitter);
        self.host_overrun_ticks += u64::from(truth_flags & TRUTH_FLAG_OVERRUN != 0);
        if k > 0 && truth_flags & TRUTH_FLAG_OVERRUN == 0 && !self.plan.contains(k - 1) {
            self.commands.judged_ticks += 1;
            self.commands.rejected += u64::from(truth_flags & TRUTH_FLAG_REJECTED != 0);
        }
    }

    /// The misses waiting in `unanswered`, once a command came: the controller's stall when
    /// that command says it skipped samples (or sent the previous command late), else they
    /// stand as classified (commands that never came, or late). `None` at the end of the
    /// run: they stand.
    pub fn resolve_unanswered(&mut self, command: Option<&CommandSample>) {
        let flags = command.map_or(0, |c| c.flags);
        for i in 0..self.unanswered.len() {
            let miss = self.unanswered[i];
            let cause = match miss.cause {
                MissCause::CommandSkipped if flags & COMMAND_FLAG_SKIPPED_LATE != 0 => {
                    MissCause::ControllerSkipped
                }
                MissCause::CommandLate if flags & COMMAND_FLAG_PREVIOUS_SENT_LATE != 0 => {
                    MissCause::ControllerLate
                }
                provisional => provisional,
            };
            self.count(MissRecord { cause, ..miss });
        }
        self.unanswered.clear();
    }

    /// A miss flagged on tick k (command_{k-1} late): where the time went. The first three
    /// causes are host stalls (either side half a tick late, or the aftermath of an overrun).
    fn classify_miss(&mut self, k: u64, jitter: u64) {
        let p = self.previous.filter(|p| p.seq + 1 == k);
        let miss = |cause| MissRecord {
            tick: k.saturating_sub(1),
            cause,
            timing: MissTiming {
                next_plant_late_ns: Some(jitter),
                ..p.map(|p| p.timing).unwrap_or_default()
            },
            in_plan: false,
        };
        if self.unanswered.len() >= MAX_UNANSWERED {
            self.resolve_unanswered(None);
        }
        let cause = if jitter.max(p.map_or(0, |p| p.jitter)) > HOST_STALL_THRESHOLD_NS {
            MissCause::PlantLate
        } else if p.is_some_and(|p| p.controller_stalled) {
            MissCause::ControllerLate
        } else if p.is_some_and(|p| p.overrun) {
            MissCause::AfterOverrun
        } else if p.is_some_and(|p| p.command_missing) {
            // a stall or not: the controller's next command tells (`resolve_unanswered`)
            self.unanswered.push(miss(MissCause::CommandSkipped));
            return;
        } else {
            // the pipeline's own, unless the controller's next command says it was stalled
            // between stamping and sending this one
            self.unanswered.push(miss(MissCause::CommandLate));
            return;
        };
        self.count(miss(cause));
    }

    /// The last tick's miss, which no tick's truth carries: the closing truth's flag (a run
    /// that ended), or the assembler's unflagged miss (a run that stopped), so that
    /// `deadline_misses` counts what the plant counted.
    pub fn close(&mut self, closing: Option<&TruthSample>, unflagged_miss: Option<u64>) {
        let (k, jitter) = match (closing, unflagged_miss) {
            (Some(t), _) if t.flags & TRUTH_FLAG_MISS != 0 => (
                t.seq,
                if t.tick_deadline_ns > 0 {
                    t.tick_start_ns.saturating_sub(t.tick_deadline_ns)
                } else {
                    0
                },
            ),
            (None, Some(k)) => (k + 1, 0),
            _ => return,
        };
        self.deadline_misses += 1;
        self.classify_miss(k, jitter);
    }

    /// Counts a classified miss: the plan's inside its windows, else the host's or the
    /// controller's (its command missing or late); keeps it for `misses.csv`.
    fn count(&mut self, miss: MissRecord) {
        self.causes.count(miss.cause);
        let miss = MissRecord {
            in_plan: self.plan.contains(miss.tick),
            ..miss
        };
        if miss.in_plan {
            self.plan_stall_ticks += 1;
        } else {
            self.host_stall_ticks += u64::from(miss.cause.is_host_stall());
            if miss.cause.is_plant_side() {
                self.plant_stall_ticks += 1;
            } else if matches!(
                miss.cause,
                MissCause::CommandSkipped | MissCause::ControllerSkipped
            ) {
                self.commands.missing += 1;
            } else {
                self.commands.late += 1;
            }
        }
        self.misses.push(miss);
    }

    /// The misses per cause with those still waiting for an answer counted as they stand
    /// (what a snapshot keeps: a restarted logger cannot learn what they were).
    pub fn causes_as_they_stand(&self) -> MissCauses {
        self.unanswered
            .iter()
            .fold(self.causes, |mut causes, miss| {
                causes.count(miss.cause);
                causes
            })
    }
}

/// Where tick k's time went (its plant's lateness, the sensor hop, the controller's compute,
/// when its command was sent), should its command turn out to have missed.
fn miss_timing(tick: &AssembledTick, jitter: u64) -> MissTiming {
    MissTiming {
        plant_late_ns: tick
            .truth
            .filter(|t| t.tick_deadline_ns > 0)
            .map(|_| jitter),
        sensor_hop_ns: tick
            .sensor
            .zip(tick.command)
            .map(|(sensor, command)| command.sensor_received_ns.saturating_sub(sensor.stamp_ns)),
        compute_ns: tick
            .command
            .map(|c| c.stamp_ns.saturating_sub(c.sensor_received_ns)),
        command_sent_ns: tick.command.zip(tick.truth).and_then(|(c, t)| {
            (t.tick_deadline_ns > 0).then(|| c.stamp_ns.saturating_sub(t.tick_deadline_ns))
        }),
        next_plant_late_ns: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bus::SensorSample;

    fn figures() -> LoopFigures {
        LoopFigures::new(PlanWindows::default())
    }

    /// The figures after recording `ticks` in order.
    fn fed(ticks: &[AssembledTick]) -> LoopFigures {
        let mut f = figures();
        for tick in ticks {
            f.record(tick);
        }
        f
    }

    /// Tick k as the logger assembles it: on time (1 µs jitter); `miss` flags command_{k-1}
    /// late; `command` is the flags of command_k, or no command.
    fn tick(k: u64, miss: bool, command: Option<u64>) -> AssembledTick {
        let t0 = 1_000_000_000 + k * 1_000_000;
        let truth = TruthSample {
            seq: k,
            tick_deadline_ns: t0,
            tick_start_ns: t0 + 1_000,
            sensor_stamp_ns: t0 + 2_000,
            flags: if miss { TRUTH_FLAG_MISS } else { 0 },
            ..TruthSample::default()
        };
        let sensor = SensorSample {
            seq: k,
            stamp_ns: t0 + 2_000,
            ..SensorSample::default()
        };
        AssembledTick {
            k,
            sensor: Some(sensor),
            truth: Some(truth),
            reference: None,
            command: command.map(|flags| CommandSample {
                seq: k,
                flags,
                sensor_received_ns: t0 + 3_000,
                stamp_ns: t0 + 4_000,
                ..CommandSample::default()
            }),
            state: None,
            plant_held: false,
        }
    }

    /// Tick k with the plant starting `late` after its deadline and the controller
    /// receiving sensor_k `hop` after it was sent.
    fn late_tick(k: u64, miss: bool, late: u64, hop: u64) -> AssembledTick {
        let mut t = tick(k, miss, Some(0));
        let deadline = t.truth.unwrap().tick_deadline_ns;
        let sent = deadline + late;
        t.truth = t.truth.map(|truth| TruthSample {
            tick_start_ns: sent,
            sensor_stamp_ns: sent,
            ..truth
        });
        t.sensor = t.sensor.map(|sensor| SensorSample {
            stamp_ns: sent,
            ..sensor
        });
        t.command = t.command.map(|c| CommandSample {
            sensor_received_ns: sent + hop,
            stamp_ns: sent + hop + 2_000,
            ..c
        });
        t
    }

    #[test]
    fn a_stall_of_the_plan_is_the_plans_and_the_host_is_judged_outside_it() {
        let plan: Vec<scenario::faults::Fault> = serde_json::from_str(
            r#"[{"kind": "stall", "process": "plant", "at": 0.0, "duration": 0.001}]"#,
        )
        .unwrap();
        // the plan answers for ticks 0..1001 (its window and the second after)
        let mut f = LoopFigures::new(PlanWindows::new(&plan));
        for tick in [
            late_tick(0, false, 1_000, 3_000),
            late_tick(1, false, 955_000, 58_000),
            late_tick(2, true, 1_000, 3_000),
            late_tick(1001, false, 1_000, 3_000),
            late_tick(1002, false, 955_000, 58_000),
            late_tick(1003, true, 1_000, 3_000),
        ] {
            f.record(&tick);
        }
        assert_eq!(f.deadline_misses, 2);
        assert_eq!((f.plan_stall_ticks, f.host_stall_ticks), (1, 1));
        assert_eq!(f.plant_stall_ticks, 1);
        assert_eq!(
            f.longest_stall_ns, 955_000,
            "the plan's late start is not the host's"
        );
        assert!(f.misses[0].in_plan && !f.misses[1].in_plan);
        // the plant's lateness is not the controller's: judged, not counted against it
        assert_eq!(f.commands.judged_ticks, 2);
        assert_eq!((f.commands.missing, f.commands.late), (0, 0));
    }

    #[test]
    fn rejected_missing_and_late_commands_are_counted_against_the_controller() {
        let mut rejected = tick(1, false, Some(0));
        rejected.truth = rejected.truth.map(|t| TruthSample {
            flags: TRUTH_FLAG_REJECTED,
            ..t
        });
        let f = fed(&[
            tick(0, false, Some(0)),
            rejected,
            // command 2 never comes, command 3 comes late (a miss of the pipeline's own)
            tick(2, false, None),
            tick(3, true, Some(0)),
            late_tick(4, true, 1_000, 3_000),
            tick(5, false, Some(0)),
        ]);
        assert_eq!(f.commands.judged_ticks, 5);
        assert_eq!(f.commands.rejected, 1);
        assert_eq!(
            (f.commands.missing, f.commands.late),
            (1, 1),
            "{:?}",
            f.misses
        );
    }

    #[test]
    fn a_plant_starting_half_a_tick_late_is_a_host_stall_and_every_miss_is_logged_with_its_timing()
    {
        let f = fed(&[
            late_tick(0, false, 1_000, 3_000),
            // tick 1: the plant woke 955 µs late; its command came after the give-up
            late_tick(1, false, 955_000, 58_000),
            late_tick(2, true, 1_000, 3_000),
            // tick 3: 490 µs late, and 489 µs to the controller: the command went out after
            // the give-up with nobody half a tick late, a miss of the pipeline's own
            late_tick(3, false, 490_000, 489_000),
            late_tick(4, true, 1_000, 3_000),
        ]);
        assert_eq!((f.deadline_misses, f.host_stall_ticks), (2, 1));
        assert_eq!((f.causes.plant_late, f.causes.command_late), (1, 1));
        let ticks: Vec<_> = f.misses.iter().map(|m| (m.tick, m.cause)).collect();
        assert_eq!(
            ticks,
            [(1, MissCause::PlantLate), (3, MissCause::CommandLate)]
        );
        let t = f.misses[0].timing;
        assert_eq!(t.plant_late_ns, Some(955_000));
        assert_eq!(t.sensor_hop_ns, Some(58_000));
        assert_eq!(t.compute_ns, Some(2_000));
        assert_eq!(t.command_sent_ns, Some(955_000 + 58_000 + 2_000));
        assert_eq!(t.next_plant_late_ns, Some(1_000));
    }

    /// The last tick's miss is counted from the closing truth, or, in a run that stopped,
    /// from the assembler's word, once; a closing truth without the flag adds nothing.
    #[test]
    fn the_last_ticks_miss_is_counted_once() {
        let closing = |miss| tick(3, miss, None).truth.unwrap();
        let ticks = [
            tick(0, false, Some(0)),
            tick(1, false, Some(0)),
            tick(2, false, None),
        ];
        for (closing, unflagged, misses) in [
            (Some(closing(true)), None, 1),
            (Some(closing(false)), None, 0),
            (None, Some(2), 1),
            (None, None, 0),
        ] {
            let mut f = fed(&ticks);
            f.close(closing.as_ref(), unflagged);
            f.resolve_unanswered(None);
            assert_eq!(f.deadline_misses, misses);
            let logged: Vec<_> = f.misses.iter().map(|m| (m.tick, m.cause)).collect();
            let want = if misses == 1 {
                vec![(2, MissCause::CommandSkipped)]
            } else {
                vec![]
            };
            assert_eq!(logged, want);
        }
    }

    #[test]
    fn a_command_the_controller_says_it_sent_late_is_its_stall() {
        let f = fed(&[
            tick(0, false, Some(0)),
            // command 1 stamped on time, yet it missed: no one was seen half a tick late
            tick(1, false, Some(0)),
            tick(2, true, Some(COMMAND_FLAG_PREVIOUS_SENT_LATE)),
        ]);
        assert_eq!((f.deadline_misses, f.host_stall_ticks), (1, 1));
        assert_eq!((f.causes.controller_late, f.causes.command_late), (1, 0));
        assert_eq!(f.misses[0].tick, 1);
        // without the flag it stays the pipeline's own
        let f = fed(&[
            tick(0, false, Some(0)),
            tick(1, false, Some(0)),
            tick(2, true, Some(0)),
        ]);
        assert_eq!((f.causes.controller_late, f.causes.command_late), (0, 1));
        assert_eq!(f.host_stall_ticks, 0);
    }

    #[test]
    fn a_skip_the_controller_owns_up_to_is_a_host_stall_and_a_lost_command_is_not() {
        // the controller came late to sample 1 and answered 2: tick 2 flags the miss
        let f = fed(&[
            tick(0, false, Some(0)),
            tick(1, false, None),
            tick(2, true, Some(COMMAND_FLAG_SKIPPED_LATE)),
            tick(3, false, Some(0)),
        ]);
        assert_eq!((f.deadline_misses, f.host_stall_ticks), (1, 1));
        assert_eq!(
            (f.causes.controller_skipped, f.causes.command_skipped),
            (1, 0)
        );

        // command 1 was lost on the way (a dropped sample): command 2 says nothing of a skip
        let f = fed(&[
            tick(0, false, Some(0)),
            tick(1, false, None),
            tick(2, true, Some(0)),
        ]);
        assert_eq!((f.deadline_misses, f.host_stall_ticks), (1, 0));
        assert_eq!(
            (f.causes.controller_skipped, f.causes.command_skipped),
            (0, 1)
        );

        // two skipped in a row, then an answer that owns up to both
        let f = fed(&[
            tick(0, false, Some(0)),
            tick(1, false, None),
            tick(2, true, None),
            tick(3, true, Some(COMMAND_FLAG_SKIPPED_LATE)),
        ]);
        assert_eq!((f.causes.controller_skipped, f.host_stall_ticks), (2, 2));
        let logged: Vec<_> = f.misses.iter().map(|m| (m.tick, m.cause)).collect();
        assert_eq!(
            logged,
            [
                (1, MissCause::ControllerSkipped),
                (2, MissCause::ControllerSkipped)
            ]
        );

        // the run ends before any answer: never came
        let mut f = fed(&[
            tick(0, false, Some(0)),
            tick(1, false, None),
            tick(2, true, None),
        ]);
        f.resolve_unanswered(None);
        assert_eq!((f.causes.command_skipped, f.host_stall_ticks), (1, 0));
    }

    /// A controller gone for good: one miss a tick, none answered. The waiting list stays
    /// within its bound, and every miss is still counted once.
    #[test]
    fn misses_without_an_answer_stay_bounded_and_every_one_is_counted() {
        let mut f = figures();
        f.record(&tick(0, false, Some(0)));
        let silent = 10 * MAX_UNANSWERED as u64;
        for k in 1..=silent {
            f.record(&tick(k, k > 1, None));
            assert!(
                f.unanswered.len() <= MAX_UNANSWERED,
                "tick {k}: {}",
                f.unanswered.len()
            );
        }
        f.resolve_unanswered(None);
        assert_eq!(f.deadline_misses, silent - 1);
        assert_eq!(f.causes.command_skipped, silent - 1);
        assert_eq!(f.misses.len() as u64, silent - 1);
        assert!(f.unanswered.is_empty());
    }
}
