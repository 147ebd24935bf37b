//! How a run is set up, before anything starts: the launch file ([`launch_file`], which
//! process plays each role, with its settings) and the run's options ([`options`]), with the
//! checks that refuse what a run could not honour. The launcher carries them out; the
//! test-suite engine reads them too (a case names a launch file and flags) to refuse a case
//! before it flies, which is why they sit below both.

pub mod launch_file;
pub mod options;

pub use launch_file::LaunchFile;
pub use options::{RunOptions, ROLES};
