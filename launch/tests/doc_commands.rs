//! Every command that the README and the user guide show in their ```sh blocks works as
//! written: `tests/doc_commands.py` runs each one from the repository root against this
//! build's binary (its doc comment says how it shortens them and which it skips, and why).

mod common;

use common::*;
use std::process::{Command, Stdio};

#[test]
fn the_commands_of_the_readme_and_the_guide_work_as_written() {
    // the script starts real-time runs and makes the examples' Python venv
    let _serial = serial();
    let o = Command::new("python3")
        .args([
            "tests/doc_commands.py",
            "--quadloop",
            env!("CARGO_BIN_EXE_quadloop"),
        ])
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .stdin(Stdio::null())
        .output()
        .expect("python3 runs");
    let out = text(&o.stdout);
    println!("{out}");
    eprintln!("{}", text(&o.stderr));
    assert!(
        o.status.success(),
        "tests/doc_commands.py failed (its output above): {}",
        out.lines().next_back().unwrap_or("")
    );
}
