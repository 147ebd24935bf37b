//! quadloop's top: the in-process closed loop (the tick order written once), the run
//! directory, the built-in scenarios and the subcommands of the `quadloop` binary.
//!
//! - [`abi`]: `quadloop abi`, the bindings for controllers in Python and C/C++;
//! - [`closed_loop`]: reference → plant sensor → controller → plant step, shared by
//!   `quadloop sim`, the tuner and the tests;
//! - [`sim`]: `quadloop sim`, writing a run directory;
//! - [`run_dir`]: the run directory and its atomic `report.json`;
//! - [`scenarios`]: the embedded `scenarios/*.toml`;
//! - [`run`]: `quadloop run`, the launcher that starts, supervises and stops them;
//! - [`launch_file`]: `--launch FILE.toml`, which process plays each role;
//! - [`dut_check`]: `quadloop dut check`, a device under test flown through a short run;
//! - [`bench_transport`]: `quadloop bench transport`, the loop over iceoryx2 and over Unix
//!   sockets side by side;
//! - [`pso`]: particle swarm optimisation over a box (argmin, in parallel);
//! - [`tune`]: `quadloop tune`, the networks' offline training of Section 4.3.

pub mod bench_transport;
pub mod dut_check;
pub mod run;
