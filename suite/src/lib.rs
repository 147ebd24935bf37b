//! `quadloop test SUITE.toml`: fault-injection test suites as data (docs/test-suites.md).
//!
//! - [`file`]: the suite file as written;
//! - [`expand`]: its entries times their matrices and Monte Carlo samples ([`draws`]), as
//!   cases, each key set into the scenario ([`keys`]);
//! - [`expect`]: expectations, paths into `report.json` and their bounds;
//! - [`select`]: `--filter` and `--shard`;
//! - [`window`]: a metric over a window of simulated time;
//! - [`runner`]: flying the cases, in parallel where they may be;
//! - [`results`]: what each case gave, `results.json`;
//! - [`junit`]: the JUnit report, `junit.xml`;
//! - [`summary`]: `summary.md` and `summary.html`;
//! - [`campaign`]: one campaign from the suite file to `results.json`, and `merge`.

pub mod campaign;
pub mod draws;
pub mod expand;
pub mod expect;
pub mod file;
pub mod junit;
pub mod keys;
pub mod results;
pub mod runner;
pub mod select;
pub mod summary;
pub mod window;

/// `text` as a file name: letters, digits and the characters of `kept` stay, every other
/// character becomes `_` (a case's run directory, a histogram's file).
fn file_name_of(text: &str, kept: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || kept.contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}
