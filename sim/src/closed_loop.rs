//! The in-process closed loop: the tick order written once (docs/design.md, "Time"), shared by
//! `quadloop sim`, the PSO tuner and the tests.
//!
//! At tick k: the reference generator fills reference_k; the plant publishes sensor_k and
//! truth_k for state x_k; the controller computes command_k from sensor_k and reference_k;
//! an observer records the tick; the plant integrates [t_k, t_k+1] with command_k.

use bus::{CommandSample, ReferenceSample, SensorSample, TruthSample};
use controller::Controller;
use logger::report::Outcome;
use plant::Plant;
use reference::ReferenceGenerator;
use scenario::{GainsMode, Scenario};
use std::time::Instant;

/// Everything one tick produced.
#[derive(Debug, Clone, Copy)]
pub struct Tick<'a> {
    pub k: u64,
    pub sensor: &'a SensorSample,
    pub truth: &'a TruthSample,
    pub reference: &'a ReferenceSample,
    pub command: &'a CommandSample,
    /// [-] `logger::metrics::cos_tilt(truth)`, from the cos φ and cos θ the plant already
    /// took for its state.
    pub cos_tilt: f64,
}

/// Receives every tick; returns false to stop the run early (an aborted run).
pub trait TickObserver {
    fn record(&mut self, tick: &Tick<'_>) -> bool;
}

/// No observer: the run only ends at its last tick or when the plant is lost.
impl TickObserver for () {
    #[inline]
    fn record(&mut self, _tick: &Tick<'_>) -> bool {
        true
    }
}

/// How a closed-loop run ended.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopResult {
    pub outcome: Outcome,
    /// One sentence.
    pub reason: String,
    /// Ticks recorded.
    pub ticks: u64,
    /// [s] wall time of the loop.
    pub wall_time_s: f64,
}

/// The scenario as it ran, for the run directory's `scenario.toml`: `[start]` filled in with
/// the pose the vehicle started from ([`reference::start_pose`]), so that the copy names every value
/// and flies the same run again.
pub fn as_ran(scenario: &Scenario) -> Scenario {
    let [x, y, z, _, _, psi] =
        reference::start_pose(scenario, &ReferenceGenerator::new(&scenario.reference));
    let mut copy = scenario.clone();
    copy.start = scenario::StartSpec {
        x: Some(x),
        y: Some(y),
        z: Some(z),
        psi: Some(psi),
    };
    copy
}

/// The four samples of one tick, owned by the caller and reused every tick.
#[derive(Debug, Clone, Copy, Default)]
pub struct Samples {
    pub sensor: SensorSample,
    pub truth: TruthSample,
    pub reference: ReferenceSample,
    pub command: CommandSample,
}

/// The three parts of the loop, built from a scenario.
pub struct ClosedLoop {
    pub reference: ReferenceGenerator,
    pub plant: Plant,
    pub controller: Controller,
    ticks: u64,
}

impl ClosedLoop {
    /// Builds the loop with gains from `mode`.
    pub fn new(scenario: &Scenario, mode: GainsMode) -> Self {
        let reference = ReferenceGenerator::new(&scenario.reference);
        let plant = Plant::new(scenario, reference::start_pose(scenario, &reference));
        let controller = Controller::new(scenario, mode);
        Self {
            reference,
            plant,
            controller,
            ticks: scenario.ticks(),
        }
    }

    /// First half of tick k (the plant's current tick): reference_k, sensor_k, truth_k and
    /// command_k into `samples`.
    #[inline]
    pub fn sense_and_control(&mut self, samples: &mut Samples) {
        let k = self.plant.tick();
        self.reference.fill(k, &mut samples.reference);
        self.plant.sense(&mut samples.sensor);
        self.plant.truth(&mut samples.truth);
        self.controller
            .step(&samples.sensor, &samples.reference, &mut samples.command);
    }

    /// Second half of tick k: the plant integrates [t_k, t_k+1] with command_k.
    #[inline]
    pub fn actuate(&mut self, samples: &Samples) {
        self.plant.step(Some((&samples.command, 0)));
    }

    /// Runs every tick of the scenario through `observer`.
    pub fn run(&mut self, observer: &mut impl TickObserver) -> LoopResult {
        let started = Instant::now();
        let mut samples = Samples::default();
        let mut outcome = None;
        while self.plant.tick() < self.ticks {
            let k = self.plant.tick();
            if let Some(d) = self.plant.divergence() {
                outcome = Some((
                    Outcome::Diverged,
                    format!("{} at t = {:.3} s", d.sentence(), bus::tick_time(k)),
                ));
                break;
            }
            self.sense_and_control(&mut samples);
            let tick = Tick {
                k,
                sensor: &samples.sensor,
                truth: &samples.truth,
                reference: &samples.reference,
                command: &samples.command,
                cos_tilt: logger::metrics::cos_tilt_of(self.plant.tilt_factor()),
            };
            let keep_going = observer.record(&tick);
            let c = &samples.command;
            if !(c.thrust.is_finite() && c.torque.iter().all(|t| t.is_finite())) {
                outcome = Some((
                    Outcome::Diverged,
                    format!(
                        "the controller commanded a non-finite input at t = {:.3} s",
                        bus::tick_time(k)
                    ),
                ));
            } else if !keep_going {
                outcome = Some((
                    Outcome::Aborted,
                    format!("stopped at t = {:.3} s", bus::tick_time(k)),
                ));
            }
            self.actuate(&samples);
            if outcome.is_some() {
                break;
            }
        }
        let (outcome, reason) = outcome.unwrap_or_else(|| {
            (
                Outcome::Completed,
                Outcome::Completed.sentence().to_string(),
            )
        });
        // every tick the observer saw was also integrated, so the plant's tick counts them
        LoopResult {
            outcome,
            reason,
            ticks: self.plant.tick(),
            wall_time_s: started.elapsed().as_secs_f64(),
        }
    }
}
