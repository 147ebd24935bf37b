//! The experiment table of `docs/results.md` is what the built-in experiments fly: every
//! row's whole-run RMS errors and max tilt within 5 % of the table (and half a unit of its
//! last printed digit), and the bounds the paper's set-ups and their ground variants must
//! keep. A change that moves a figure must update `docs/results.md` in the same commit
//! (`cargo run --release -p sim --example experiments_table` prints the table).

use scenario::GainsMode;
use sim::experiments::{fly, ExperimentFigures};
use sim::scenarios::{built_in, BUILT_IN};

const BEGIN: &str = "<!-- experiments-table:begin -->";
const END: &str = "<!-- experiments-table:end -->";

fn figures(name: &str, mode: GainsMode) -> ExperimentFigures {
    let mut s = built_in(name).unwrap().unwrap();
    s.gains = mode;
    fly(&s)
}

/// One row of the results page's table: (scenario, gains) → the cells by column name.
struct Row {
    scenario: String,
    gains: String,
    cells: Vec<(String, String)>,
}

impl Row {
    fn cell(&self, column: &str) -> &str {
        &self
            .cells
            .iter()
            .find(|(c, _)| c == column)
            .unwrap_or_else(|| panic!("docs/results.md table: no column {column:?}"))
            .1
    }

    /// The figures of a cell that holds `a / b / c`, or one figure.
    fn numbers(&self, column: &str) -> Vec<(f64, f64)> {
        self.cell(column)
            .split('/')
            .map(|v| {
                let v = v.trim();
                let decimals = v.split_once('.').map_or(0, |(_, d)| d.len());
                let value: f64 = v.parse().unwrap_or_else(|_| {
                    panic!("docs/results.md table: {column}: {v:?} is no number")
                });
                (value, 0.5 * 10f64.powi(-(decimals as i32)))
            })
            .collect()
    }
}

fn results_rows() -> Vec<Row> {
    let results =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/results.md"))
            .expect("docs/results.md");
    let start = results
        .find(BEGIN)
        .expect("docs/results.md: experiments-table markers")
        + BEGIN.len();
    let end = results[start..]
        .find(END)
        .expect("docs/results.md: end marker")
        + start;
    let split = |line: &str| -> Vec<String> {
        line.trim()
            .trim_matches('|')
            .replace("\\|", "¦")
            .split('|')
            .map(|c| c.trim().to_string())
            .collect()
    };
    let mut lines = results[start..end].lines().filter(|l| l.starts_with('|'));
    let header = split(lines.next().expect("docs/results.md table: header"));
    lines
        .skip(1)
        .map(|line| {
            let cells: Vec<(String, String)> = header.iter().cloned().zip(split(line)).collect();
            let scenario = cells[0].1.split(' ').next().unwrap().to_string();
            Row {
                scenario,
                gains: cells[1].1.clone(),
                cells,
            }
        })
        .collect()
}

fn check(what: &str, column: &str, table: (f64, f64), actual: f64, failures: &mut Vec<String>) {
    let (value, half_unit) = table;
    if (actual - value).abs() > 0.05 * value.abs() + half_unit {
        failures.push(format!(
            "{what}: {column} is {actual:.5}, docs/results.md says {value}"
        ));
    }
}

#[test]
fn the_results_table_is_what_the_experiments_fly() {
    let rows = results_rows();
    let mut failures = Vec::new();
    for (name, _) in BUILT_IN {
        for mode in [GainsMode::Fixed, GainsMode::Adaptive] {
            let what = format!("{name}, {} gains", mode.name());
            let Some(row) = rows
                .iter()
                .find(|r| r.scenario == *name && r.gains == mode.name())
            else {
                failures.push(format!("{what}: no row in docs/results.md's table"));
                continue;
            };
            let f = figures(name, mode);
            let m = &f.report.metrics;
            let rms = row.numbers("RMS x / y / z [m]");
            for (i, actual) in [m.rms_error.x, m.rms_error.y, m.rms_error.z]
                .into_iter()
                .enumerate()
            {
                check(
                    &what,
                    ["RMS x", "RMS y", "RMS z"][i],
                    rms[i],
                    actual,
                    &mut failures,
                );
            }
            check(
                &what,
                "RMS 3-D",
                row.numbers("RMS 3-D [m]")[0],
                f.rms_3d,
                &mut failures,
            );
            check(
                &what,
                "max tilt",
                row.numbers("max tilt [rad]")[0],
                m.max_tilt,
                &mut failures,
            );
            check(
                &what,
                "max tilt after 1 s",
                row.numbers("after 1 s [rad]")[0],
                f.max_tilt_after_first_second,
                &mut failures,
            );
        }
    }
    assert!(
        failures.is_empty(),
        "the experiment table of docs/results.md no longer matches (rerun the experiments_table example):\n{}",
        failures.join("\n")
    );
}

/// The paper's set-ups (Section 4.1: no ground, every loop from t = 0) in both gain modes:
/// the bounds of the issue that asked for them, 1.5× what a plain fixed-gain implementation
/// of the same equations reaches.
#[test]
fn the_papers_set_ups_track_from_the_first_tick() {
    // (scenario, max tilt over the whole run, after the first second, 3-D RMS, max |e_ψ|)
    let bounds = [
        ("exp1", 0.27, 0.27, 0.042, f64::INFINITY),
        ("exp4", f64::INFINITY, 0.10, 0.0084, 0.10),
        ("exp5", f64::INFINITY, 0.14, 0.025, f64::INFINITY),
    ];
    for (name, tilt, tilt_after, rms_3d, psi) in bounds {
        for mode in [GainsMode::Fixed, GainsMode::Adaptive] {
            let f = figures(name, mode);
            let m = &f.report.metrics;
            let what = format!("{name}, {} gains", mode.name());
            eprintln!(
                "{what}: max tilt {:.3}, after 1 s {:.3} rad, 3-D RMS {:.4} m, max |e_ψ| {:.3} rad",
                m.max_tilt, f.max_tilt_after_first_second, f.rms_3d, m.max_error.psi
            );
            assert_eq!(
                f.report.outcome,
                logger::report::Outcome::Completed,
                "{what}"
            );
            assert!(m.max_tilt <= tilt, "{what}: max tilt {}", m.max_tilt);
            assert!(
                f.max_tilt_after_first_second <= tilt_after,
                "{what}: max tilt after 1 s {}",
                f.max_tilt_after_first_second
            );
            assert!(f.rms_3d <= rms_3d, "{what}: 3-D RMS {}", f.rms_3d);
            assert!(
                m.max_error.psi <= psi,
                "{what}: max |e_ψ| {}",
                m.max_error.psi
            );
        }
    }
}

/// With ground contact the path waits for the vehicle to be in the air: no tick needs the
/// tilt limit, the tilt stays under half of it, and the run ends within 5 cm of where the
/// path ends.
#[test]
fn the_ground_variants_fly_the_path_only_in_the_air() {
    for name in ["exp1-ground", "exp4-ground", "exp5-ground"] {
        let limit = built_in(name).unwrap().unwrap().controller.tilt_limit;
        for mode in [GainsMode::Fixed, GainsMode::Adaptive] {
            let f = figures(name, mode);
            let what = format!("{name}, {} gains", mode.name());
            eprintln!(
                "{what}: max tilt {:.3} rad (limit {limit}), {} tilt-limited ticks, ends {:.4} m off",
                f.report.metrics.max_tilt, f.tilt_limited_ticks, f.end_distance_xy
            );
            assert_eq!(
                f.report.outcome,
                logger::report::Outcome::Completed,
                "{what}"
            );
            assert_eq!(f.tilt_limited_ticks, 0, "{what}");
            assert!(f.report.metrics.max_tilt < 0.5 * limit, "{what}");
            assert!(f.end_distance_xy < 0.05, "{what}: {} m", f.end_distance_xy);
        }
    }
}
