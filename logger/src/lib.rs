//! The logger's library: metrics, the run report and the time series.
//!
//! - [`metrics`]: the performance indexes of Section 4.3 (eqs. 41–43) and the error and
//!   effort figures of `report.json`'s `metrics` object (docs/design.md), accumulated tick by
//!   tick without allocating;
//!   its integrals kept exact by [`compensated`] sums;
//! - [`assembler`]: joins the four topics back into ticks, counting every lost sample;
//! - [`faults`]: the `faults` section of the report: per fault of the plan, detection,
//!   reactions, errors during and after it, recovery;
//! - [`latency`]: HdrHistogram latency and jitter figures, `.hgrm` files;
//! - [`loop_figures`]: the loop's latency figures and each deadline miss classified by
//!   where its time went, from the ticks as they come;
//! - [`misses`]: `misses.csv`, a row per deadline miss with where its time went;
//! - [`recorder`]: metrics, counters and time series of every tick, shared by `sim` and
//!   the logger process;
//! - [`report`]: `report.json` (docs/design.md's contract) and `report.md`;
//! - [`timeseries`]: `timeseries.csv`, one row a tick;
//! - [`process`]: the logger process, `quadloop logger`.
//!
//! # References
//!
//! Yañez-Badillo et al., "Adaptive Robust Motion Control of Quadrotor Systems Using
//! Artificial Neural Networks and Particle Swarm Optimization", Mathematics 2021, 9(19),
//! 2367, Section 4.3.

pub mod assembler;
pub mod compensated;
pub mod faults;
pub mod latency;
pub mod loop_figures;
pub mod metrics;
pub mod misses;
pub mod process;
pub mod recorder;
pub mod recording;
pub mod report;
pub mod timeseries;
pub mod timing_events;

pub use metrics::{AxisFigures, EffortFigures, Metrics, MetricsSummary};

// the verdict's parts, where the logger's users have always found them
pub use verdict::{commands, crash, outcome, plan_windows};
