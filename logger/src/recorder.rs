//! What every run records tick by tick, in process or in the logger process: the metrics,
//! the counters of notable ticks, the faults' figures, and the time series.

use crate::crash::CrashWatch;
use crate::faults::FaultTracker;
use crate::metrics::Metrics;
use crate::recording::Recording;
use crate::report::Counters;
use crate::timeseries::TimeseriesWriter;
use bus::topics::{
    COMMAND_FLAG_IDLE, COMMAND_FLAG_ROTOR_SATURATED, COMMAND_FLAG_TILT_LIMITED,
    TRUTH_FLAG_FAILSAFE, TRUTH_FLAG_ON_GROUND, TRUTH_FLAG_REJECTED,
};
use bus::{CommandSample, ReferenceSample, SensorSample, TruthSample};
use scenario::Scenario;
use std::io::Write;

/// Metrics, counters, the faults' figures and an optional `timeseries.csv`.
pub struct TickRecorder<W: Write> {
    pub metrics: Metrics,
    pub counters: Counters,
    /// One accumulator per fault of the scenario's plan (`report.json`'s `faults`).
    pub faults: FaultTracker,
    /// The first crash of the flight, if any.
    pub crash: CrashWatch,
    pub timeseries: Option<TimeseriesWriter<W>>,
    /// Ticks recorded into the metrics (every one, whatever the time series keeps).
    pub recorded: u64,
    /// Which of them the time series keeps.
    pub recording: Recording,
    /// The last command whose u and τ were finite, and the last reference: what the plant
    /// flew a tick on when its own command was invalid or never came.
    held: (CommandSample, ReferenceSample),
}

impl<W: Write> TickRecorder<W> {
    pub fn new(scenario: &Scenario, timeseries: Option<TimeseriesWriter<W>>) -> Self {
        Self {
            metrics: Metrics::new(scenario.objective),
            counters: Counters::default(),
            faults: FaultTracker::new(&scenario.faults),
            crash: CrashWatch::new(scenario.plant.ground),
            timeseries,
            recorded: 0,
            recording: Recording::All,
            held: Default::default(),
        }
    }

    /// Records tick k; fails only if the time series cannot be written.
    #[inline]
    pub fn record(
        &mut self,
        k: u64,
        sensor: &SensorSample,
        truth: &TruthSample,
        reference: &ReferenceSample,
        command: &CommandSample,
    ) -> csv::Result<()> {
        let cos_tilt = crate::metrics::cos_tilt(truth);
        self.record_with_cos_tilt(k, sensor, truth, reference, command, cos_tilt)
    }

    /// [`TickRecorder::record`] with [`crate::metrics::cos_tilt`]`(truth)` already taken by
    /// the caller (the in-process loop has the plant's cos φ and cos θ).
    #[inline]
    pub fn record_with_cos_tilt(
        &mut self,
        k: u64,
        sensor: &SensorSample,
        truth: &TruthSample,
        reference: &ReferenceSample,
        command: &CommandSample,
        cos_tilt: f64,
    ) -> csv::Result<()> {
        self.recorded += 1;
        let finite = command.thrust.is_finite() && command.torque.iter().all(|t| t.is_finite());
        if finite {
            self.held.0 = *command;
        }
        self.held.1 = *reference;
        // a corrupt command is not flown: the plant holds the last valid one (`plant.failsafe`)
        let flown = if finite { command } else { &self.held.0 };
        self.metrics
            .record_with_cos_tilt(k, truth, reference, flown, cos_tilt);
        self.faults
            .record_with_cos_tilt(k, truth, reference, command, cos_tilt);
        self.crash.record(k, truth, reference);
        let c = &mut self.counters;
        c.tilt_limited_ticks += u64::from(command.flags & COMMAND_FLAG_TILT_LIMITED != 0);
        c.rotor_saturated_ticks += u64::from(command.flags & COMMAND_FLAG_ROTOR_SATURATED != 0);
        c.idle_ticks += u64::from(command.flags & COMMAND_FLAG_IDLE != 0);
        c.on_ground_ticks += u64::from(truth.flags & TRUTH_FLAG_ON_GROUND != 0);
        c.nonfinite_command_ticks += u64::from(!finite);
        c.rejected_command_ticks += u64::from(truth.flags & TRUTH_FLAG_REJECTED != 0);
        c.failsafe_ticks += u64::from(truth.flags & TRUTH_FLAG_FAILSAFE != 0);
        match &mut self.timeseries {
            Some(ts) if self.recording.keeps(k) => {
                ts.write(bus::tick_time(k), sensor, truth, reference, command)
            }
            _ => Ok(()),
        }
    }

    /// Tick k, which the plant flew on the command it held (its own never came, or an
    /// overrun: [`crate::assembler::AssembledTick::plant_held`]): into the metrics, with the
    /// last valid command and the tick's reference (else the last), and into the faults'
    /// figures. Not a row of the time series: it has no command to show.
    #[inline]
    pub fn record_held(
        &mut self,
        k: u64,
        truth: &TruthSample,
        reference: Option<&ReferenceSample>,
    ) {
        if let Some(reference) = reference {
            self.held.1 = *reference;
        }
        let (command, reference) = (&self.held.0, &self.held.1);
        self.metrics.record(k, truth, reference, command);
        self.faults.record_without_command(k, truth, reference);
        self.crash.record(k, truth, reference);
    }
}
