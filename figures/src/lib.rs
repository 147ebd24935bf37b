//! What a finished run directory shows people and other tools, drawn from the files the run
//! wrote (`report.json`, `timeseries.csv`, `latency/*.hgrm`, `events.log`), so that `quadloop
//! report` can redraw any run, old or new, and `sim`/`run` draw theirs before `report.json`
//! completes the directory.
//!
//! This is a crate of its own, not a part of `logger`: the logger measures while the loop
//! runs, this renders afterwards, and its dependencies (plotting, fonts, MCAP) stay out of
//! the measuring code.
//!
//! - [`mcap_log`]: `timeseries.csv` as `timeseries.mcap`, for Foxglove and PlotJuggler.

pub mod mcap_log;
