//! quadloop's launcher, at the top of the workspace: what needs every other crate.
//!
//! - [`run`]: `quadloop run`, the supervisor that starts the four processes (each in the
//!   crate of its name, as the hidden subcommands `quadloop plant|controller|reference|logger`),
//!   watches them, carries out the fault plan's process faults, stops them and composes
//!   `report.json`;
//! - [`dut_check`]: `quadloop dut check`, a device under test flown through a short run;
//! - [`bench_transport`]: `quadloop bench transport`, the loop over iceoryx2 and over Unix
//!   sockets side by side.
//!
//! The command line itself is the binary's (`src/main.rs`, `src/cli.rs`); the in-process loop
//! is the `sim` crate, the suite engine `suite`, the tuner `tune`, the bindings `abi`
//! (docs/design.md, "The map").

pub mod bench_transport;
pub mod dut_check;
pub mod run;
