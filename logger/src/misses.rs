//! `misses.csv`: one row per deadline miss of a run, with where that tick's time went, so
//! that every miss can be looked at and not only counted (`report.json`'s `miss_causes`
//! holds the counts).
//!
//! Columns: `tick` (k: command_k did not reach the plant before its give-up, shortly before
//! tick k+1), `t` [s], `cause` (a key of `miss_causes`), `host_stall` (counted in
//! `host_stall_ticks`), then in µs, empty where the sample never came: `plant_late` (tick
//! k started after its deadline by this much), `sensor_hop` (sensor_k sent → received by
//! the controller), `compute` (received → command_k sent), `command_sent` (command_k sent,
//! after tick k's deadline), `next_plant_late` (tick k+1 started after its deadline by
//! this much), and `fault_plan` (inside the fault plan's windows, [`crate::plan_windows`]:
//! the plan's doing, so never a host stall).

use crate::report::MissCauses;
use serde::Serialize;
use std::io::Write;

/// The file's name in the run directory.
pub const FILE: &str = "misses.csv";

/// Why a tick's command missed its deadline: the keys of `miss_causes`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MissCause {
    PlantLate,
    ControllerLate,
    AfterOverrun,
    ControllerSkipped,
    CommandSkipped,
    CommandLate,
}

impl MissCause {
    /// Every cause, in the order of `miss_causes`.
    pub const ALL: [MissCause; 6] = [
        MissCause::PlantLate,
        MissCause::ControllerLate,
        MissCause::AfterOverrun,
        MissCause::ControllerSkipped,
        MissCause::CommandSkipped,
        MissCause::CommandLate,
    ];

    /// The key in `miss_causes` and the `cause` column.
    pub fn name(self) -> &'static str {
        match self {
            MissCause::PlantLate => "plant_late",
            MissCause::ControllerLate => "controller_late",
            MissCause::AfterOverrun => "after_overrun",
            MissCause::ControllerSkipped => "controller_skipped",
            MissCause::CommandSkipped => "command_skipped",
            MissCause::CommandLate => "command_late",
        }
    }

    /// True for the causes that are host stalls (counted in `host_stall_ticks`).
    pub fn is_host_stall(self) -> bool {
        !matches!(self, MissCause::CommandSkipped | MissCause::CommandLate)
    }

    /// True for the host stalls on the plant's side (the plant late, or catching up after an
    /// overrun): the host's whatever controller flies, where a late controller may be its
    /// own doing.
    pub fn is_plant_side(self) -> bool {
        matches!(self, MissCause::PlantLate | MissCause::AfterOverrun)
    }
}

impl MissCauses {
    /// Counts one miss of `cause`.
    pub fn count(&mut self, cause: MissCause) {
        let n = match cause {
            MissCause::PlantLate => &mut self.plant_late,
            MissCause::ControllerLate => &mut self.controller_late,
            MissCause::AfterOverrun => &mut self.after_overrun,
            MissCause::ControllerSkipped => &mut self.controller_skipped,
            MissCause::CommandSkipped => &mut self.command_skipped,
            MissCause::CommandLate => &mut self.command_late,
        };
        *n += 1;
    }
}

/// What the logger knows of one missed tick, in nanoseconds; `None` where it never came.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct MissTiming {
    pub plant_late_ns: Option<u64>,
    pub sensor_hop_ns: Option<u64>,
    pub compute_ns: Option<u64>,
    pub command_sent_ns: Option<u64>,
    pub next_plant_late_ns: Option<u64>,
}

/// One row of `misses.csv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MissRecord {
    pub tick: u64,
    pub cause: MissCause,
    pub timing: MissTiming,
    /// Inside the fault plan's windows ([`crate::plan_windows`]): the plan's, no host stall.
    pub in_plan: bool,
}

#[derive(Serialize)]
struct Row {
    tick: u64,
    t: f64,
    cause: &'static str,
    host_stall: bool,
    plant_late: Option<f64>,
    sensor_hop: Option<f64>,
    compute: Option<f64>,
    command_sent: Option<f64>,
    next_plant_late: Option<f64>,
    fault_plan: bool,
}

/// The header of `misses.csv`, in the order of [`Row`]'s fields.
const COLUMNS: [&str; 10] = [
    "tick",
    "t",
    "cause",
    "host_stall",
    "plant_late",
    "sensor_hop",
    "compute",
    "command_sent",
    "next_plant_late",
    "fault_plan",
];

/// Streams [`MissRecord`]s into a CSV writer.
pub struct MissLog<W: Write> {
    csv: csv::Writer<W>,
}

impl<W: Write> MissLog<W> {
    /// A new file, starting with its header.
    pub fn new(out: W) -> csv::Result<Self> {
        let mut log = Self::resume(out);
        log.csv.write_record(COLUMNS)?;
        Ok(log)
    }

    /// Appending to a file that has its header.
    pub fn resume(out: W) -> Self {
        MissLog {
            csv: csv::WriterBuilder::new()
                .has_headers(false)
                .from_writer(out),
        }
    }

    pub fn record(&mut self, miss: &MissRecord) -> csv::Result<()> {
        let us = |ns: Option<u64>| ns.map(|ns| ns as f64 / 1000.0);
        let t = &miss.timing;
        self.csv.serialize(Row {
            tick: miss.tick,
            // k / 1000 prints as k ms, where k · dt may not (7.3950000000000005)
            t: miss.tick as f64 / 1000.0,
            cause: miss.cause.name(),
            host_stall: miss.cause.is_host_stall() && !miss.in_plan,
            plant_late: us(t.plant_late_ns),
            sensor_hop: us(t.sensor_hop_ns),
            compute: us(t.compute_ns),
            command_sent: us(t.command_sent_ns),
            next_plant_late: us(t.next_plant_late_ns),
            fault_plan: miss.in_plan,
        })
    }

    pub fn flush(&mut self) -> std::io::Result<()> {
        self.csv.flush()
    }

    /// The writer underneath (to measure the file at a snapshot).
    pub fn get_ref(&self) -> &W {
        self.csv.get_ref()
    }

    /// Flushes and hands the writer back.
    pub fn finish(self) -> std::io::Result<W> {
        self.csv
            .into_inner()
            .map_err(|e| std::io::Error::other(e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text(log: MissLog<Vec<u8>>) -> String {
        String::from_utf8(log.finish().unwrap()).unwrap()
    }

    #[test]
    fn a_row_names_its_cause_and_leaves_what_never_came_empty() {
        let mut log = MissLog::new(Vec::new()).unwrap();
        log.record(&MissRecord {
            tick: 2000,
            cause: MissCause::CommandLate,
            timing: MissTiming {
                plant_late_ns: Some(955_100),
                sensor_hop_ns: Some(58_100),
                compute_ns: Some(1_800),
                command_sent_ns: Some(1_015_000),
                next_plant_late_ns: Some(100),
            },
            in_plan: false,
        })
        .unwrap();
        log.record(&MissRecord {
            tick: 7395,
            cause: MissCause::ControllerSkipped,
            timing: MissTiming {
                plant_late_ns: Some(0),
                ..MissTiming::default()
            },
            in_plan: true,
        })
        .unwrap();
        let text = text(log);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines[0],
            "tick,t,cause,host_stall,plant_late,sensor_hop,compute,command_sent,next_plant_late,fault_plan"
        );
        assert_eq!(
            lines[1],
            "2000,2.0,command_late,false,955.1,58.1,1.8,1015.0,0.1,false"
        );
        // a stall of the plan's is no host stall
        assert_eq!(lines[2], "7395,7.395,controller_skipped,false,0.0,,,,,true");
        assert_eq!(lines.len(), 3);
    }

    #[test]
    fn a_run_without_misses_gets_the_header_alone() {
        let text = text(MissLog::new(Vec::new()).unwrap());
        assert_eq!(text.lines().count(), 1);
        assert!(text.starts_with("tick,t,cause,"));
    }

    #[test]
    fn counts_go_to_their_keys_and_only_two_causes_are_the_pipelines() {
        let mut c = MissCauses::default();
        for cause in MissCause::ALL.into_iter().chain([MissCause::CommandLate]) {
            c.count(cause);
        }
        let json = serde_json::to_value(c).unwrap();
        for cause in MissCause::ALL.map(MissCause::name) {
            let n = if cause == "command_late" { 2 } else { 1 };
            assert_eq!(json[cause], n, "{cause}: {json}");
        }
        let pipeline: Vec<_> = MissCause::ALL
            .into_iter()
            .filter(|c| !c.is_host_stall())
            .map(MissCause::name)
            .collect();
        assert_eq!(pipeline, ["command_skipped", "command_late"]);
    }
}
