//! Runs every built-in scenario with fixed and adaptive gains and prints the markdown table
//! of the README: ITAE, ISCI, RMS and max error per axis, max tilt.
//!
//! Run: `cargo run --release -p launch --example experiments_table`

use bus::scenario::GainsMode;
use launch::scenarios::{built_in, BUILT_IN};

fn main() {
    println!("| scenario | gains | ITAE x | ITAE y | ITAE z | ISCI u [N² s] | RMS x / y / z [m] | max x / y / z [m] | max tilt [rad] | M_p z [%] | f_o |");
    println!("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |");
    for (name, _) in BUILT_IN {
        for mode in [GainsMode::Fixed, GainsMode::Adaptive] {
            let mut s = built_in(name).unwrap().unwrap();
            s.gains = mode;
            let r = launch::sim::evaluate(&s);
            let m = &r.metrics;
            println!(
                "| {name} ({:.0} s) | {}{} | {:.3} | {:.3} | {:.3} | {:.1} | {:.3} / {:.3} / {:.3} | {:.3} / {:.3} / {:.3} | {:.3} | {:.1} | {:.2} |",
                s.duration,
                mode.name(),
                if r.outcome == logger::report::Outcome::Completed { String::new() } else { format!(" ({})", r.outcome.name()) },
                m.itae.x,
                m.itae.y,
                m.itae.z,
                m.isci.u,
                m.rms_error.x,
                m.rms_error.y,
                m.rms_error.z,
                m.max_error.x,
                m.max_error.y,
                m.max_error.z,
                m.max_tilt,
                m.overshoot_z,
                m.f_o
            );
        }
    }
}
