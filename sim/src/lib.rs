//! quadloop's closed loop in one process, where the processes, the tuner and the test-suite
//! engine can all reach it without reaching up into the launcher.
//!
//! - [`closed_loop`]: reference → plant sensor → controller → plant step, the tick order
//!   written once (invariant I1), shared by `quadloop sim`, the tuner and the tests;
//! - [`flight`]: `quadloop sim`, one scenario flown into a run directory, and the
//!   evaluation of a scenario to its report;
//! - [`run_dir`]: the run directory and its atomic `report.json`, written by `sim` and
//!   `run` alike; [`disk_space`]: what a run will write, checked against the free space;
//! - [`scenarios`]: the built-in scenarios (`scenarios/*.toml`, embedded) and loading one by
//!   name or from a file;
//! - [`experiments`]: the figures of the experiments table (docs/results.md).

pub mod closed_loop;
pub mod disk_space;
pub mod experiments;
pub mod flight;
pub mod run_dir;
pub mod scenarios;

pub use flight::{
    evaluate, evaluate_with, simulate_to_dir, simulate_to_dir_until, Overrides, VERSION,
};
