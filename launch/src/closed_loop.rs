//! The in-process closed loop: the tick order written once (DESIGN.md, "Time"), shared by
//! `quadloop sim`, the PSO tuner and the tests.
//!
//! At tick k: the reference generator fills reference_k; the plant publishes sensor_k and
//! truth_k for state x_k; the controller computes command_k from sensor_k and reference_k;
//! an observer records the tick; the plant integrates [t_k, t_k+1] with command_k.

use bus::scenario::{GainsMode, PlaneReference, Scenario};
use bus::{CommandSample, ReferenceSample, SensorSample, TruthSample};
use controller::Controller;
use logger::report::Outcome;
use plant::Plant;
use reference::ReferenceGenerator;
use std::time::Instant;

/// Everything one tick produced.
#[derive(Debug, Clone, Copy)]
pub struct Tick<'a> {
    pub k: u64,
    pub sensor: &'a SensorSample,
    pub truth: &'a TruthSample,
    pub reference: &'a ReferenceSample,
    pub command: &'a CommandSample,
}

/// Receives every tick; returns false to stop the run early (an aborted run).
pub trait TickObserver {
    fn record(&mut self, tick: &Tick<'_>) -> bool;
}

/// An observer that keeps nothing.
pub struct Discard;

impl TickObserver for Discard {
    fn record(&mut self, _: &Tick<'_>) -> bool {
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

/// The vehicle's initial pose (x, y, z, φ, θ, ψ): the scenario's `[start]`, defaulting to
/// the reference at t = 0 on the plane and in yaw, and to the ground (z = 0) in height
/// (PAPER-NOTES, "Initial conditions").
pub fn start_pose(scenario: &Scenario, reference: &ReferenceGenerator) -> [f64; 6] {
    let (p, yaw) = reference.at(0.0);
    let s = &scenario.start;
    [s.x.unwrap_or(p[0]), s.y.unwrap_or(p[1]), s.z.unwrap_or(0.0), 0.0, 0.0, s.psi.unwrap_or(yaw)]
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
        let plant = Plant::new(scenario, start_pose(scenario, &reference));
        let controller = Controller::new(scenario, mode);
        Self { reference, plant, controller, ticks: scenario.ticks() }
    }

    /// Runs every tick of the scenario through `observer`.
    pub fn run(&mut self, observer: &mut impl TickObserver) -> LoopResult {
        let started = Instant::now();
        let mut sensor = SensorSample::default();
        let mut truth = TruthSample::default();
        let mut reference = ReferenceSample::default();
        let mut command = CommandSample::default();
        let mut outcome = (Outcome::Completed, Outcome::Completed.sentence().to_string());
        let mut k = 0;
        while k < self.ticks {
            if let Some(d) = self.plant.divergence() {
                outcome = (Outcome::Diverged, format!("{} at t = {:.3} s", d.sentence(), bus::tick_time(k)));
                break;
            }
            self.reference.fill(k, &mut reference);
            self.plant.sense(&mut sensor);
            self.plant.truth(&mut truth);
            self.controller.step(&sensor, &reference, &mut command);
            let tick = Tick { k, sensor: &sensor, truth: &truth, reference: &reference, command: &command };
            if !observer.record(&tick) {
                k += 1;
                outcome = (Outcome::Aborted, format!("stopped at t = {:.3} s", bus::tick_time(k)));
                break;
            }
            if !(command.thrust.is_finite() && command.torque.iter().all(|t| t.is_finite())) {
                k += 1;
                outcome = (Outcome::Diverged, format!("the controller commanded a non-finite input at t = {:.3} s", bus::tick_time(k - 1)));
                break;
            }
            self.plant.step(Some((&command, 0)));
            k += 1;
        }
        LoopResult { outcome: outcome.0, reason: outcome.1, ticks: k, wall_time_s: started.elapsed().as_secs_f64() }
    }
}

/// True for references that hold a point on the plane (used by tests and reports).
pub fn holds_position(scenario: &Scenario) -> bool {
    matches!(scenario.reference.xy, PlaneReference::Hold { .. })
}
