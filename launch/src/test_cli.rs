//! `quadloop test` on the command line: flags into [`suite::campaign::TestOptions`],
//! `--list`, a progress bar on a terminal (one line per finished case otherwise), the
//! campaign's totals, and `quadloop test merge`.

use super::EXIT_USAGE;
use crate::cli::{TestArgs, TestCommand, TestMergeArgs};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::{IsTerminal, Write};
use std::process::ExitCode;
use suite::campaign::{self, TestOptions};
use suite::results::{CaseResult, Results, Status};

/// Runs `quadloop test`: 0 every case passed, 1 some did not, 2 bad input, 3 no case failed
/// but some were inconclusive (docs/test-suites.md, "Inconclusive cases").
pub fn main(args: &TestArgs) -> ExitCode {
    let usage = |e: String| {
        eprintln!("quadloop: error: {e}");
        ExitCode::from(EXIT_USAGE)
    };
    if let Some(TestCommand::Merge(m)) = &args.merge {
        return merge(m);
    }
    let Some(suite) = args.suite.clone() else {
        return usage("command line: SUITE.toml: missing".into());
    };
    let shard = match args.shard.as_deref().map(str::parse).transpose() {
        Ok(s) => s,
        Err(e) => return usage(e),
    };
    if args.jobs == Some(0) {
        return usage("command line: --jobs: 0: at least 1".into());
    }
    let opts = TestOptions {
        suite,
        out: args.out.clone(),
        jobs: args.jobs,
        filters: args.filter.clone(),
        shard,
        keep: args.keep,
        retries: args.retries,
    };
    let prepared = match campaign::prepare(&opts) {
        Ok(p) => p,
        Err(e) => return usage(e),
    };
    for warning in &prepared.warnings {
        eprintln!("quadloop: warning: {warning}");
    }
    if args.list {
        let mut stdout = std::io::stdout().lock();
        for case in &prepared.cases {
            let _ = writeln!(stdout, "{}", case.id);
        }
        return ExitCode::SUCCESS;
    }
    let out = match campaign::out_dir(&opts, &prepared) {
        Ok(o) => o,
        Err(e) => return usage(e),
    };
    let progress = Progress::new(prepared.cases.len() as u64);
    let finished = |r: &CaseResult| progress.finished(r);
    match campaign::run(&opts, &prepared, &out, &finished) {
        Ok(results) => {
            progress.done();
            totals(&results, &out)
        }
        Err(e) => {
            progress.done();
            eprintln!("quadloop: error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// `quadloop test merge`: 0 every case passed, 1 some did not or shards are missing (unless
/// `--partial`), 2 bad input, 3 inconclusive cases only.
fn merge(m: &TestMergeArgs) -> ExitCode {
    let results = match campaign::merged(&m.dirs, &m.out) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("quadloop: error: {e}");
            return ExitCode::from(EXIT_USAGE);
        }
    };
    let missing = campaign::missing_shards(&results);
    if campaign::mixed_splits(&results) {
        eprintln!(
            "quadloop: warning: merged {}: parts of different splits, which need not add up to the suite",
            results.merged_shards.join(", ")
        );
    } else if !missing.is_empty() && !m.partial {
        eprintln!(
            "quadloop: error: merged {} shards, without {}: not the whole suite, so no verdict (--partial merges them anyway)",
            results.merged_shards.len(),
            missing.join(", ")
        );
        return ExitCode::FAILURE;
    } else if !missing.is_empty() {
        eprintln!(
            "quadloop: warning: --partial: merged {} shards, without {}: the merged report is not the whole suite",
            results.merged_shards.len(),
            missing.join(", ")
        );
    }
    if let Err(e) = campaign::write_merged(&results, &m.out) {
        eprintln!("quadloop: error: {e}");
        return ExitCode::FAILURE;
    }
    totals(&results, &m.out)
}

/// A bar on a terminal (stderr), else a line a case (stdout).
struct Progress {
    bar: Option<ProgressBar>,
}

impl Progress {
    fn new(total: u64) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
            if let Ok(style) = ProgressStyle::with_template(
                "{bar:40} {pos}/{len} cases, {elapsed} elapsed, ~{eta} left  {msg}",
            ) {
                bar.set_style(style);
            }
            bar
        });
        Self { bar }
    }

    fn finished(&self, r: &CaseResult) {
        let line = format!(
            "{:<7} {}  ({:.2} s)  {}",
            r.status.name(),
            r.id,
            r.wall_time_s,
            r.decisive()
        );
        match &self.bar {
            Some(bar) => {
                // a terminal sees what went wrong as it goes; passes only move the bar
                if r.status != Status::Passed {
                    bar.println(line);
                }
                bar.inc(1);
            }
            None => {
                let _ = writeln!(std::io::stdout().lock(), "{line}");
            }
        }
    }

    fn done(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

/// The totals and the files; exit code 0 only when every case passed
/// ([`campaign::exit_code`]).
fn totals(results: &Results, out: &std::path::Path) -> ExitCode {
    let mut stdout = std::io::stdout().lock();
    let _ = writeln!(
        stdout,
        "{}: {} cases: {} passed, {} failed, {} errors, {}{} skipped in {:.1} s{}",
        results.suite,
        results.cases.len(),
        results.count(Status::Passed),
        results.count(Status::Failed),
        results.count(Status::Error),
        results.inconclusive_count(),
        results.count(Status::Skipped),
        results.wall_time_s,
        if results.interrupted {
            " (interrupted)"
        } else {
            ""
        }
    );
    for file in ["junit.xml", "summary.html", "summary.md", "results.json"] {
        let _ = writeln!(stdout, "  {}", out.join(file).display());
    }
    ExitCode::from(campaign::exit_code(results))
}
