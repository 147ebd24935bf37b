//! The figures of the README's experiment table: one whole `sim` run of a scenario, with
//! its report and what the report leaves out (the tilt after the first second, the
//! tilt-limited ticks, where the run ends against the path). Shared by the
//! `experiments_table` example, which prints the table, and the tests that pin it.

use crate::closed_loop::{Tick, TickObserver};
use bus::topics::COMMAND_FLAG_TILT_LIMITED;
use logger::metrics::cos_tilt;
use logger::report::Report;
use scenario::Scenario;

/// [s] The start-up second that the tilt bound of Exps. 4 and 5 leaves out: their paths
/// start moving at 0.6 and 0.87 m/s from a vehicle at rest.
pub const FIRST_SECOND: f64 = 1.0;

/// One run's figures.
#[derive(Debug, Clone)]
pub struct ExperimentFigures {
    /// The run's report, as `quadloop sim` writes it.
    pub report: Report,
    /// [m] √(rms_x² + rms_y² + rms_z²) over the whole run.
    pub rms_3d: f64,
    /// [rad] the largest tilt acos(cos φ cos θ) from t = [`FIRST_SECOND`] on.
    pub max_tilt_after_first_second: f64,
    /// [-] ticks whose attitude references eq. (8) had to limit.
    pub tilt_limited_ticks: u64,
    /// [m] horizontal distance of the vehicle from the reference at the last tick.
    pub end_distance_xy: f64,
}

/// What the report does not keep, gathered tick by tick.
struct Extras {
    first_second_ticks: u64,
    min_cos_tilt_after: f64,
    tilt_limited_ticks: u64,
    end_distance_xy: f64,
}

impl TickObserver for Extras {
    fn record(&mut self, tick: &Tick<'_>) -> bool {
        if tick.k >= self.first_second_ticks {
            self.min_cos_tilt_after = self.min_cos_tilt_after.min(cos_tilt(tick.truth));
        }
        if tick.command.flags & COMMAND_FLAG_TILT_LIMITED != 0 {
            self.tilt_limited_ticks += 1;
        }
        let (p, r) = (tick.truth.position, tick.reference.position);
        self.end_distance_xy = (p[0] - r[0]).hypot(p[1] - r[1]);
        true
    }
}

/// Flies `scenario` in one process, in its own gain mode, as `quadloop sim` does.
pub fn fly(scenario: &Scenario) -> ExperimentFigures {
    let mut extras = Extras {
        first_second_ticks: (FIRST_SECOND / bus::DT).round() as u64,
        min_cos_tilt_after: 1.0,
        tilt_limited_ticks: 0,
        end_distance_xy: f64::NAN,
    };
    let report = crate::flight::evaluate_with(scenario, &mut extras);
    let rms = &report.metrics.rms_error;
    ExperimentFigures {
        rms_3d: (rms.x * rms.x + rms.y * rms.y + rms.z * rms.z).sqrt(),
        max_tilt_after_first_second: extras.min_cos_tilt_after.acos(),
        tilt_limited_ticks: extras.tilt_limited_ticks,
        end_distance_xy: extras.end_distance_xy,
        report,
    }
}
