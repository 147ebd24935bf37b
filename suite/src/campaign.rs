//! One campaign: load and check the suite, select its cases, fly them, and write
//! `junit.xml`, `summary.md`, `summary.html` and, last, `results.json`; and `quadloop test
//! merge`, which puts shards' results together.

use super::expand::{self, Case};
use super::file;
use super::results::{self, CaseResult, Results, Status, RESULTS_VERSION};
use super::runner::{self, Keep, RunnerOptions};
use super::select::{self, Shard};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The flags of `quadloop test`.
pub struct TestOptions {
    pub suite: PathBuf,
    pub out: Option<PathBuf>,
    pub jobs: Option<usize>,
    pub filters: Vec<String>,
    pub shard: Option<Shard>,
    pub keep: Keep,
    /// How many times an inconclusive case is flown again.
    pub retries: usize,
}

/// A checked suite and the cases selected from it.
pub struct Prepared {
    pub loaded: file::Loaded,
    pub cases: Vec<Case>,
    /// What the selected cases ask that will have no effect, one line each (once for all the
    /// cases of one `[[case]]`): `quadloop sim` and `run` warn of the same.
    pub warnings: Vec<String>,
}

/// Loads, checks and selects; every error is bad input (one line, exit code 2).
pub fn prepare(opts: &TestOptions) -> Result<Prepared, String> {
    let loaded = file::load(&opts.suite)?;
    if loaded.file.suite.jobs == Some(0) {
        return Err(format!(
            "{}: suite.jobs: 0: at least 1",
            opts.suite.display()
        ));
    }
    let all = expand::expand(&loaded)?;
    select::check_filters(&all, &opts.filters)?;
    let cases = select::select(all, &opts.filters, opts.shard);
    let warnings = plan_warnings(&loaded, &cases);
    Ok(Prepared {
        loaded,
        cases,
        warnings,
    })
}

/// [`sim::scenarios::plan_warnings`] of each case, each warning once per `[[case]]`.
fn plan_warnings(loaded: &file::Loaded, cases: &[Case]) -> Vec<String> {
    let mut seen = std::collections::BTreeSet::new();
    let mut warnings = Vec::new();
    for case in cases {
        let at = format!("case[{}]", case.entry);
        let weights = loaded.file.cases[case.entry]
            .weights
            .is_some()
            .then_some("weights");
        for w in sim::scenarios::plan_warnings(&case.scenario, weights) {
            if seen.insert((case.entry, w.clone())) {
                warnings.push(format!(
                    "{}: {at} ({}): {w}",
                    loaded.path.display(),
                    case.id
                ));
            }
        }
    }
    warnings
}

/// The campaign directory: `--out`, or `runs/test-<suite>-<UTC stamp>`; absent or empty.
pub fn out_dir(opts: &TestOptions, prepared: &Prepared) -> Result<PathBuf, String> {
    let out = opts.out.clone().unwrap_or_else(|| {
        sim::run_dir::default_path(&format!("test-{}", prepared.loaded.file.suite.name))
    });
    sim::run_dir::check_available(&out)?;
    std::fs::create_dir_all(out.join("cases"))
        .map_err(|e| format!("{}: --out: cannot create: {e}", out.display()))?;
    Ok(out)
}

/// Flies the cases into `out`, `finished` seeing each result; then writes every file.
pub fn run(
    opts: &TestOptions,
    prepared: &Prepared,
    out: &Path,
    finished: &(dyn Fn(&CaseResult) + Sync),
) -> Result<Results, String> {
    role::install_stop_handler();
    let started = Instant::now();
    let stamp = humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string();
    let jobs = opts
        .jobs
        .or(prepared.loaded.file.suite.jobs)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let runner_opts = RunnerOptions {
        out: out.to_path_buf(),
        jobs,
        keep: opts.keep,
        retries: opts.retries,
    };
    let cases = runner::run(&prepared.cases, &runner_opts, finished);
    let header = &prepared.loaded.file.suite;
    let results = Results {
        results_version: RESULTS_VERSION,
        quadloop_version: sim::VERSION.to_string(),
        suite: header.name.clone(),
        description: header.description.clone(),
        suite_file: opts.suite.display().to_string(),
        suite_digest: prepared.loaded.digest.clone(),
        seed: header.seed,
        shard: opts.shard.map(|s| s.to_string()),
        filters: opts.filters.clone(),
        started: stamp,
        hostname: hostname(),
        wall_time_s: started.elapsed().as_secs_f64(),
        interrupted: role::stop_requested(),
        merged_shards: Vec::new(),
        cases,
    };
    write_outputs(&results, out, &super::summary::own_link)?;
    Ok(results)
}

/// `junit.xml`, the summaries, then `results.json` (a directory with it is whole).
pub fn write_outputs(
    results: &Results,
    out: &Path,
    link: &dyn Fn(&CaseResult) -> Option<String>,
) -> Result<(), String> {
    let io = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
    let junit = out.join("junit.xml");
    results::write_atomically(&junit, &super::junit::document(results))
        .map_err(|e| io(&junit, e))?;
    super::summary::write(results, out, link)?;
    let json = out.join("results.json");
    let text = serde_json::to_string_pretty(results).map_err(|e| e.to_string())? + "\n";
    results::write_atomically(&json, &text).map_err(|e| io(&json, e))
}

/// 0 when every case passed; 1 when any failed, erred or was not run; else
/// [`EXIT_INCONCLUSIVE`] when some were inconclusive.
pub fn exit_code(results: &Results) -> u8 {
    let judged_against =
        |c: &CaseResult| !matches!(c.status, Status::Passed | Status::Inconclusive);
    if results.cases.iter().any(judged_against) {
        1
    } else if results.count(Status::Inconclusive) > 0 {
        EXIT_INCONCLUSIVE
    } else {
        0
    }
}

/// `quadloop test`'s exit code when no case failed but some were inconclusive (the host
/// could not keep time): no verdict, neither pass nor fail.
pub const EXIT_INCONCLUSIVE: u8 = 3;

/// `quadloop test merge DIR… --out OUT`: the shards' cases in one `junit.xml`, summary and
/// `results.json`. Shards of one suite only, each case once; OUT absent or empty, as for a
/// campaign.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Results, String> {
    let all = merged(dirs, out)?;
    write_merged(&all, out)?;
    Ok(all)
}

/// The shards in `dirs` as one campaign, its run directories as seen from `out`, which
/// must be absent or empty; nothing written.
pub fn merged(dirs: &[PathBuf], out: &Path) -> Result<Results, String> {
    sim::run_dir::check_available(out)?;
    let mut merged: Option<Results> = None;
    let mut seen = std::collections::BTreeMap::new();
    let mut shards = Vec::new();
    for dir in dirs {
        let mut shard = Results::read(dir)?;
        shards.push(shard.shard.clone().unwrap_or_else(|| "whole".into()));
        for case in &mut shard.cases {
            if let Some(other) = seen.insert(case.id.clone(), dir.clone()) {
                return Err(format!(
                    "{}: case {:?} is also in {}: shards must be disjoint",
                    dir.display(),
                    case.id,
                    other.display()
                ));
            }
            case.run_dir = case.run_dir.as_ref().map(|d| link_from(out, &dir.join(d)));
        }
        merged = Some(match merged {
            None => shard,
            Some(mut all) => {
                same_suite(&all, &shard, dir)?;
                all.cases.extend(shard.cases);
                all.wall_time_s = all.wall_time_s.max(shard.wall_time_s);
                all.interrupted |= shard.interrupted;
                all.started = all.started.min(shard.started);
                all
            }
        });
    }
    let mut all = merged.ok_or("quadloop test merge: no directory given")?;
    all.cases.sort_by(|a, b| a.id.cmp(&b.id));
    all.shard = None;
    all.merged_shards = shards;
    Ok(all)
}

/// Writes a merged campaign's `junit.xml`, summaries and `results.json` into `out`.
pub fn write_merged(all: &Results, out: &Path) -> Result<(), String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: --out: {e}", out.display()))?;
    write_outputs(all, out, &super::summary::own_link)
}

/// Refuses a shard of another suite: another name, another suite file (its text), or
/// another `[suite] seed` (other draws).
fn same_suite(all: &Results, shard: &Results, dir: &Path) -> Result<(), String> {
    let differs = |what: &str, theirs: &str, ours: &str| {
        Err(format!(
            "{}: {what} {theirs}, not {ours}: only shards of one suite merge",
            dir.display()
        ))
    };
    if all.suite != shard.suite {
        return differs(
            "suite",
            &format!("{:?}", shard.suite),
            &format!("{:?}", all.suite),
        );
    }
    let digests = [&all.suite_digest, &shard.suite_digest];
    if digests.iter().all(|d| !d.is_empty()) && digests[0] != digests[1] {
        return differs(
            "a suite file whose text differs:",
            &format!("{} (suite_digest {})", shard.suite_file, shard.suite_digest),
            &format!("{} ({})", all.suite_file, all.suite_digest),
        );
    }
    if all.seed != shard.seed {
        return differs("suite seed", &shard.seed.to_string(), &all.seed.to_string());
    }
    Ok(())
}

/// Whether the merged directories are shards of splits into different numbers of parts
/// (`1/3` and `2/5`), or a shard with a whole campaign: then no split is whole.
pub fn mixed_splits(merged: &Results) -> bool {
    let counts: std::collections::BTreeSet<Option<usize>> = merged
        .merged_shards
        .iter()
        .map(|s| s.parse::<Shard>().ok().map(|s| s.count))
        .collect();
    counts.len() > 1
}

/// The shards of an `I/N` split that a merge lacks (`["3/3"]`), when every directory merged
/// was a shard of the same N; empty otherwise.
pub fn missing_shards(merged: &Results) -> Vec<String> {
    let parsed: Vec<Option<Shard>> = merged
        .merged_shards
        .iter()
        .map(|s| s.parse().ok())
        .collect();
    let Some(Some(first)) = parsed.first() else {
        return Vec::new();
    };
    if parsed
        .iter()
        .any(|s| s.is_none_or(|s| s.count != first.count))
    {
        return Vec::new();
    }
    (1..=first.count)
        .filter(|i| !parsed.iter().flatten().any(|s| s.index == *i))
        .map(|i| format!("{i}/{}", first.count))
        .collect()
}

/// `target` as seen from `from`: relative when both are relative or both absolute and
/// `target` is under `from`'s parent chain; else absolute.
fn link_from(from: &Path, target: &Path) -> String {
    let absolute = |p: &Path| {
        std::fs::canonicalize(p).unwrap_or_else(|_| {
            std::env::current_dir()
                .map(|c| c.join(p))
                .unwrap_or_else(|_| p.to_path_buf())
        })
    };
    let (from, target) = (absolute(from), absolute(target));
    let common = from
        .components()
        .zip(target.components())
        .take_while(|(a, b)| a == b)
        .count();
    let ups = from.components().count() - common;
    let mut rel = PathBuf::new();
    for _ in 0..ups {
        rel.push("..");
    }
    for c in target.components().skip(common) {
        rel.push(c);
    }
    rel.display().to_string()
}

fn hostname() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_string())
        .unwrap_or_default()
}
