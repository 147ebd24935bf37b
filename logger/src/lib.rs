//! The logger's library: metrics now; latency histograms and report rendering come later.
//!
//! - [`metrics`]: the performance indexes of Section 4.3 (eqs. 41–43) and the error and
//!   effort figures of `report.json`'s `metrics` object (DESIGN.md), accumulated tick by
//!   tick without allocating.
//!
//! # References
//!
//! Yañez-Badillo et al., "Adaptive Robust Motion Control of Quadrotor Systems Using
//! Artificial Neural Networks and Particle Swarm Optimization", Mathematics 2021, 9(19),
//! 2367, Section 4.3.

pub mod metrics;

pub use metrics::{AxisFigures, EffortFigures, Metrics, MetricsSummary};
