//! Exp. 3 as the paper's Table 4 compares it: the take-off step with ζ_c, ω_c, P_c of eq. (45)
//! from the networks, untrained and with the weights PSO trained, with and without online
//! learning. Prints the README's markdown table. The weights files:
//! - `scenarios/exp3-weights.toml`: `quadloop tune exp3 --seed 1` (evaluations frozen, as
//!   Algorithm 1);
//! - `scenarios/exp3-weights-adaptive.toml`: `quadloop tune exp3 --seed 1 --gains adaptive`
//!   (evaluations with online learning on).
//!
//! Run: `cargo run --release -p tune --example table4`

use scenario::weights::WeightsFile;
use scenario::GainsMode;
use sim::scenarios::built_in;
use std::path::PathBuf;

fn main() {
    let load = |name: &str| {
        let path = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios")).join(name);
        let file = WeightsFile::load(&path).unwrap_or_else(|e| {
            eprintln!("table4: {e}");
            std::process::exit(2)
        });
        (file, path.display().to_string())
    };
    let for_frozen = load("exp3-weights.toml");
    let for_adaptive = load("exp3-weights-adaptive.toml");
    let untrained = built_in("exp3").unwrap().unwrap();
    let step = match untrained.reference.z {
        scenario::ScalarReference::Step { from, to, .. } => to - from,
        _ => f64::NAN,
    };
    println!(
        "| Exp. 3 ({} s, {:.0} m step) | ISCI u [N² s] | ITAE z [m s²] | M_p [%] | f_o |",
        untrained.duration, step
    );
    println!("| --- | ---: | ---: | ---: | ---: |");
    println!("| paper, fixed (Table 4) | 6418.1 | 423.9004 | – | – |");
    println!("| paper, adaptive (Table 4) | 6414.0 | 422.9049 | – | – |");
    let rows = [
        (
            "untrained, fixed middles (`--gains fixed`)",
            GainsMode::Fixed,
            None,
        ),
        ("untrained, frozen (weights 0)", GainsMode::Frozen, None),
        ("untrained, adaptive", GainsMode::Adaptive, None),
        (
            "trained frozen, run frozen: the paper's \"fixed\"",
            GainsMode::Frozen,
            Some(&for_frozen),
        ),
        (
            "trained frozen, run adaptive: the paper's \"adaptive\"",
            GainsMode::Adaptive,
            Some(&for_frozen),
        ),
        (
            "trained adaptive, run adaptive",
            GainsMode::Adaptive,
            Some(&for_adaptive),
        ),
    ];
    for (label, mode, weights) in rows {
        let mut s = untrained.clone();
        if let Some((file, origin)) = weights {
            file.apply(&mut s, origin).unwrap_or_else(|e| {
                eprintln!("table4: {e}");
                std::process::exit(2)
            });
        }
        s.gains = mode;
        let r = sim::evaluate(&s);
        let m = &r.metrics;
        println!(
            "| {label} | {:.1} | {:.4} | {:.2} | {:.3} |",
            m.isci.u, m.itae.z, m.overshoot_z, m.f_o
        );
    }
}
