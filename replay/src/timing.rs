//! The timing events of a run, tick by tick: `timing.csv` in its run directory
//! (docs/replay.md, "What a run records").
//!
//! A tick with nothing to say has no row: the plant applied command_k over [t_k, t_k+1], and
//! the controller answered sensor_k with reference_k. Otherwise each event of tick k is a row
//! `k,<event>`:
//!
//! | event | tick k |
//! | --- | --- |
//! | `overrun` | the plant woke more than a tick late and integrated k on the held command, without publishing sensor_k |
//! | `held` | command_k had not come in time: the plant flew k on the command it held (a deadline miss) |
//! | `skipped` | the controller never answered sensor_k: it skipped it for a newer one, or was stalled |
//! | `reference_held` | the controller answered sensor_k with an older reference than reference_k |
//! | `unknown` | the logger lost what would say (a lost truth sample, a logger gap): the run cannot be replayed |
//!
//! The last row is `N,end`, N the ticks the logger handed out: a file without it was cut
//! short.

use std::io::Write;
use std::path::Path;

/// The events of one tick, as bits.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TickEvents(u8);

impl TickEvents {
    pub const NONE: Self = Self(0);
    pub const OVERRUN: Self = Self(1);
    pub const HELD: Self = Self(1 << 1);
    pub const SKIPPED: Self = Self(1 << 2);
    pub const REFERENCE_HELD: Self = Self(1 << 3);
    pub const UNKNOWN: Self = Self(1 << 4);

    /// Every event with its name in `timing.csv`, in the order rows are written.
    pub const NAMED: [(Self, &'static str); 5] = [
        (Self::OVERRUN, "overrun"),
        (Self::HELD, "held"),
        (Self::SKIPPED, "skipped"),
        (Self::REFERENCE_HELD, "reference_held"),
        (Self::UNKNOWN, "unknown"),
    ];

    /// Whether every event of `other` is in these.
    #[inline]
    pub fn has(self, other: Self) -> bool {
        self.0 & other.0 == other.0 && other.0 != 0
    }

    /// These and `other`.
    #[inline]
    pub fn with(self, other: Self) -> Self {
        Self(self.0 | other.0)
    }

    /// The controller answered sensor_k: it went out (no overrun) and was not skipped.
    #[inline]
    pub fn answered(self) -> bool {
        !self.has(Self::OVERRUN) && !self.has(Self::SKIPPED)
    }

    /// The event named `name`.
    pub fn named(name: &str) -> Option<Self> {
        Self::NAMED
            .iter()
            .find(|(_, n)| *n == name)
            .map(|(e, _)| *e)
    }
}

/// Writes `timing.csv` as the logger hands ticks out. Off the tick's critical path; a row
/// is formatted into the buffered writer without allocating.
pub struct TimingLog<W: Write> {
    out: W,
}

impl<W: Write> TimingLog<W> {
    /// A new file: the header first.
    pub fn new(mut out: W) -> std::io::Result<Self> {
        writeln!(out, "tick,event")?;
        Ok(Self { out })
    }

    /// Continues a file another writer began (a restarted logger): no header.
    pub fn resume(out: W) -> Self {
        Self { out }
    }

    /// The rows of tick k's events.
    #[inline]
    pub fn record(&mut self, k: u64, events: TickEvents) -> std::io::Result<()> {
        if events == TickEvents::NONE {
            return Ok(());
        }
        for (event, name) in TickEvents::NAMED {
            if events.has(event) {
                writeln!(self.out, "{k},{name}")?;
            }
        }
        Ok(())
    }

    /// The closing row, `ticks,end`; the writer back.
    pub fn finish(mut self, ticks: u64) -> std::io::Result<W> {
        writeln!(self.out, "{ticks},end")?;
        self.out.flush()?;
        Ok(self.out)
    }
}

/// A recorded run's timing, one entry per tick, as the plant and the controller of a replay
/// read it on the hot path (an index, no search).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TimingScript {
    events: Vec<TickEvents>,
}

impl TimingScript {
    /// Reads `timing.csv` at `path`; a bad row is one line naming the file, the line and
    /// the field.
    pub fn load(path: &Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
        Self::parse(&text).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// Parses the text of `timing.csv`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut lines = text.lines().enumerate();
        match lines.next() {
            Some((_, "tick,event")) => {}
            other => {
                return Err(format!(
                    "line 1: {:?}: not the header `tick,event`",
                    other.map_or("", |(_, l)| l)
                ))
            }
        }
        let mut rows: Vec<(u64, TickEvents)> = Vec::new();
        for (i, line) in lines {
            let at = i + 1;
            let (tick, event) = line
                .split_once(',')
                .ok_or_else(|| format!("line {at}: {line:?}: not `tick,event`"))?;
            let tick: u64 = tick
                .parse()
                .map_err(|_| format!("line {at}: tick: {tick:?}: not a tick number"))?;
            if event == "end" {
                return Self::from_rows(rows, tick, at);
            }
            let event = TickEvents::named(event).ok_or_else(|| {
                format!(
                    "line {at}: event: {event:?}: not one of overrun, held, skipped, reference_held, unknown, end"
                )
            })?;
            rows.push((tick, event));
        }
        Err("no closing `N,end` row: the file was cut short".into())
    }

    fn from_rows(
        rows: Vec<(u64, TickEvents)>,
        ticks: u64,
        end_line: usize,
    ) -> Result<Self, String> {
        let mut events = vec![TickEvents::NONE; ticks as usize];
        for (tick, event) in rows {
            let slot = events.get_mut(tick as usize).ok_or_else(|| {
                format!("tick: {tick}: past the recording's {ticks} ticks (line {end_line})")
            })?;
            *slot = slot.with(event);
        }
        Ok(Self { events })
    }

    /// [`TimingScript::load`] of the path a replay's process was given (`--replay-timing`);
    /// None outside a replay.
    pub fn load_if(path: Option<&Path>) -> Result<Option<Self>, String> {
        path.map(Self::load).transpose()
    }

    /// A script of the events of each tick, in order (tests).
    pub fn from_events(events: Vec<TickEvents>) -> Self {
        Self { events }
    }

    /// [ticks] The ticks the recording handed out.
    pub fn ticks(&self) -> u64 {
        self.events.len() as u64
    }

    /// The events of tick k (none past the end).
    #[inline]
    pub fn at(&self, k: u64) -> TickEvents {
        self.events.get(k as usize).copied().unwrap_or_default()
    }

    /// The ticks with `event`.
    pub fn count(&self, event: TickEvents) -> u64 {
        self.events.iter().filter(|e| e.has(event)).count() as u64
    }

    /// The first tick with `event`.
    pub fn first(&self, event: TickEvents) -> Option<u64> {
        self.events
            .iter()
            .position(|e| e.has(event))
            .map(|k| k as u64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn written(ticks: &[(u64, TickEvents)], n: u64) -> String {
        let mut log = TimingLog::new(Vec::new()).unwrap();
        for (k, e) in ticks {
            log.record(*k, *e).unwrap();
        }
        String::from_utf8(log.finish(n).unwrap()).unwrap()
    }

    #[test]
    fn a_written_log_reads_back_tick_by_tick() {
        let both = TickEvents::HELD.with(TickEvents::SKIPPED);
        let text = written(
            &[
                (3, TickEvents::OVERRUN),
                (4, both),
                (5, TickEvents::NONE),
                (9, TickEvents::REFERENCE_HELD),
            ],
            10,
        );
        assert_eq!(
            text,
            "tick,event\n3,overrun\n4,held\n4,skipped\n9,reference_held\n10,end\n"
        );
        let s = TimingScript::parse(&text).unwrap();
        assert_eq!(s.ticks(), 10);
        assert_eq!(s.at(3), TickEvents::OVERRUN);
        assert_eq!(s.at(4), both);
        assert!(s.at(4).has(TickEvents::HELD) && !s.at(4).has(TickEvents::OVERRUN));
        assert_eq!(s.at(5), TickEvents::NONE);
        assert_eq!(s.count(TickEvents::HELD), 1);
        assert_eq!(s.first(TickEvents::REFERENCE_HELD), Some(9));
        assert_eq!(s.at(99), TickEvents::NONE);
    }

    #[test]
    fn a_cut_or_tampered_file_is_one_line_naming_the_line_and_field() {
        let cut = "tick,event\n3,held\n";
        assert!(TimingScript::parse(cut).unwrap_err().contains("cut short"));
        let bad_event = "tick,event\n3,hold\n10,end\n";
        let e = TimingScript::parse(bad_event).unwrap_err();
        assert!(e.starts_with("line 2: event: \"hold\""), "{e}");
        let bad_tick = "tick,event\nx,held\n10,end\n";
        assert!(TimingScript::parse(bad_tick)
            .unwrap_err()
            .starts_with("line 2: tick"));
        let past = "tick,event\n12,held\n10,end\n";
        assert!(TimingScript::parse(past)
            .unwrap_err()
            .contains("past the recording"));
        assert!(TimingScript::parse("k,e\n").unwrap_err().contains("header"));
        assert!(!TickEvents::NONE.has(TickEvents::NONE));
    }
}
