//! Whether a host can keep quadloop's time (docs/design.md, "The host on trial").
//!
//! A real-time run is a measurement of the device under test only if the host let the loop
//! keep its 1 kHz: on a VM whose hypervisor takes most of the CPU (steal), or on a loaded
//! machine, ticks start late, commands miss their deadline and the closed loop can diverge
//! with no fault of the controller. [`fitness`] judges a run's host from what its processes
//! measured (`report.json`'s `host` object); [`preflight`] measures a host before a run
//! (`quadloop host check`, and the short check a real-time `run` does first).

pub mod fitness;
pub mod preflight;

pub use fitness::{HostFigures, HostReport, Thresholds, THRESHOLDS};
