//! Runs every built-in experiment (the paper's set-ups and their `-ground` variants) with
//! fixed and adaptive gains and prints the README's experiment table: ITAE, ISCI, RMS and
//! max error per axis, the 3-D RMS error, the max tilt over the whole run and after the
//! first second. `tests/tests/experiments_table.rs` pins the README's copy to these figures.
//!
//! Run: `cargo run --release -p sim --example experiments_table`

use scenario::GainsMode;
use sim::experiments::fly;
use sim::scenarios::{built_in, BUILT_IN};

fn main() {
    println!("| scenario | gains | ITAE x | ITAE y | ITAE z | ISCI u [N² s] | RMS x / y / z [m] | RMS 3-D [m] | max x / y / z [m] | max \\|e_ψ\\| [rad] | max tilt [rad] | after 1 s [rad] | M_p z [%] | f_o |");
    println!("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |");
    for (name, _) in BUILT_IN {
        for mode in [GainsMode::Fixed, GainsMode::Adaptive] {
            let mut s = built_in(name).unwrap().unwrap();
            s.gains = mode;
            let f = fly(&s);
            let r = &f.report;
            let m = &r.metrics;
            let outcome = if r.outcome == logger::report::Outcome::Completed {
                String::new()
            } else {
                format!(" ({})", r.outcome.name())
            };
            println!(
                "| {name} ({:.0} s) | {}{outcome} | {:.3} | {:.3} | {:.3} | {:.1} | {:.4} / {:.4} / {:.4} | {:.4} | {:.3} / {:.3} / {:.3} | {:.3} | {:.3} | {:.3} | {:.1} | {:.2} |",
                s.duration,
                mode.name(),
                m.itae.x,
                m.itae.y,
                m.itae.z,
                m.isci.u,
                m.rms_error.x,
                m.rms_error.y,
                m.rms_error.z,
                f.rms_3d,
                m.max_error.x,
                m.max_error.y,
                m.max_error.z,
                m.max_error.psi,
                m.max_tilt,
                f.max_tilt_after_first_second,
                m.overshoot_z,
                m.f_o
            );
        }
    }
}
