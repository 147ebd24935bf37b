//! From the entries of a suite file to the cases it runs: each `[[case]]` times the cartesian
//! product of its matrix times its Monte Carlo samples, every one with its own scenario,
//! checked before anything runs (docs/test-suites.md, "Matrices").
//!
//! A matrix or Monte Carlo key is a scenario key by its dotted path (`vehicle.mass`,
//! `vehicle.inertia[2]`, `disturbances[0].start`). Its value is set in the scenario's TOML
//! as written, as if the file had been edited there, and the result is parsed and validated
//! as any scenario file is: a key the scenario does not have is refused by the parser.

use super::draws::{matrix_axes, monte_carlo, product, sample_rows, Axis, Samples};
use super::expect::{self, Expectation};
use super::file::{self, CaseEntry, ClockName, Loaded, Verdict};
use super::keys::{check_key, set_key, Setting};
use replay::recording::Recording;
use role::{RtArg, TransportArg, WaitArg};
use scenario::number::Short;
use scenario::Scenario;
use setup::launch_file::LaunchFile;
use std::path::{Path, PathBuf};

/// One case to run.
#[derive(Debug, Clone)]
pub struct Case {
    /// `name[key=value,...]`: stable, readable, unique in the suite.
    pub id: String,
    /// The id as a directory name (`DIR/cases/<dir_name>`).
    pub dir_name: String,
    /// The `[[case]]` it comes from, and that entry's place in the file.
    pub name: String,
    pub entry: usize,
    pub description: String,
    pub clock: ClockName,
    /// The scenario flown: the file, the overrides, the matrix, the draws, the faults.
    pub scenario: Scenario,
    pub flags: RunFlags,
    pub tags: Vec<String>,
    /// [s] of wall time; None: no limit (an in-process `sim`).
    pub timeout_s: Option<f64>,
    pub expect_verdict: Verdict,
    pub expectations: Vec<Expectation>,
    /// The matrix keys and the sample number, with their values as the id writes them.
    pub params: Vec<(String, String)>,
    /// The values a Monte Carlo sample drew, key and value.
    pub drawn: Vec<(String, String)>,
}

/// The `quadloop run` flags of a case.
#[derive(Debug, Clone, Default)]
pub struct RunFlags {
    pub wait: Option<WaitArg>,
    pub rt: Option<RtArg>,
    pub transport: Option<TransportArg>,
    pub launch: Option<PathBuf>,
    /// `quadloop run --replay-timing`: the recorded run directory the case replays.
    pub replay: Option<PathBuf>,
}

/// [s] The default wall-time limit of a case flown as processes: the start, then 10 s a
/// simulated second in lockstep, 2 s in real time.
pub fn default_timeout_s(clock: ClockName, duration: f64, launch: Option<&LaunchFile>) -> f64 {
    let start = 30.0
        + launch
            .and_then(|l| l.controller.as_ref())
            .map_or(0.0, |x| x.ready_timeout);
    match clock {
        ClockName::Realtime => start + 2.0 * duration,
        _ => start + 10.0 * duration,
    }
}

/// Every case of the suite, in file order; the first bad entry is one line.
pub fn expand(loaded: &Loaded) -> Result<Vec<Case>, String> {
    let origin = loaded.path.display().to_string();
    check_name(&loaded.file.suite.name, "suite").map_err(|e| format!("{origin}: {e}"))?;
    let mut cases = Vec::new();
    let mut total = 0;
    for (index, entry) in loaded.file.cases.iter().enumerate() {
        let at = format!("case[{index}]");
        cases.extend(
            expand_entry(loaded, index, entry, &at, &mut total)
                .map_err(|e| format!("{origin}: {e}"))?,
        );
    }
    let mut seen = std::collections::BTreeSet::new();
    for case in &cases {
        if !seen.insert(case.id.clone()) {
            return Err(format!(
                "{origin}: case[{}].name: {:?}: a second case has the id {:?}",
                case.entry, case.name, case.id
            ));
        }
    }
    let mut dirs = std::collections::BTreeSet::new();
    for case in &mut cases {
        while !dirs.insert(case.dir_name.clone()) {
            case.dir_name.push('_');
        }
    }
    Ok(cases)
}

fn expand_entry(
    loaded: &Loaded,
    index: usize,
    entry: &CaseEntry,
    at: &str,
    total: &mut usize,
) -> Result<Vec<Case>, String> {
    check_name(&entry.name, at)?;
    if let Some(recording) = &entry.replay {
        return expand_replay(loaded, index, entry, recording, at).map(|c| vec![c]);
    }
    if entry.scenario.is_empty() {
        return Err(format!(
            "{at}.scenario: missing: give a scenario, or `replay` a recorded run"
        ));
    }
    let scenario_ref = resolve_scenario(&entry.scenario, &loaded.dir);
    let source =
        sim::scenarios::source(&scenario_ref).map_err(|e| format!("{at}.scenario: {e}"))?;
    let base =
        Scenario::parse(&source.text, &source.origin).map_err(|e| format!("{at}.scenario: {e}"))?;
    let written: toml::Table = toml::from_str(&source.text).map_err(|e| {
        format!(
            "{at}.scenario: {}: {}",
            source.origin,
            file::one_line(&e.to_string())
        )
    })?;
    let resolved: toml::Table =
        toml::from_str(&base.to_toml()).expect("a scenario's own TOML parses");
    let launch = match &entry.launch {
        Some(p) => {
            Some(LaunchFile::load(&loaded.dir.join(p)).map_err(|e| format!("{at}.launch: {e}"))?)
        }
        None => None,
    };
    let clock = entry.clock.unwrap_or(if launch.is_some() {
        ClockName::Lockstep
    } else {
        ClockName::Sim
    });
    let flags = run_flags(entry, at, clock, &loaded.dir)?;
    let overrides = case_overrides(entry);
    let axes = matrix_axes(loaded, index, entry, at)?;
    let samples = monte_carlo(loaded, index, entry, at)?;
    check_overlaps(&overrides, &axes, &samples, at)?;
    count_cases(&axes, &samples, at, total)?;
    check_tags(entry, at)?;
    check_matrix_keys(&axes, &samples, (&written, &resolved), &source.origin, at)?;
    let mut cases = Vec::new();
    for combination in product(&axes) {
        for sample in sample_rows(&samples) {
            let mut table = written.clone();
            let mut params = Vec::new();
            for (key, value) in &overrides {
                set_key(&mut table, &resolved, key, &Setting::Value(value.clone()))
                    .map_err(|e| format!("{at}.{key}: {e}"))?;
            }
            for (axis, (shown, setting)) in axes.iter().zip(&combination) {
                set_key(&mut table, &resolved, &axis.key, setting)
                    .map_err(|e| format!("{at}.matrix.{:?}: {e}", axis.key))?;
                params.push((axis.key.clone(), shown.clone()));
            }
            let mut drawn = Vec::new();
            if let Some((number, row)) = &sample {
                for (key, shown, setting) in row {
                    set_key(&mut table, &resolved, key, setting)
                        .map_err(|e| format!("{at}.monte_carlo.{key:?}: {e}"))?;
                    drawn.push((key.clone(), shown.clone()));
                }
                params.push(("sample".into(), number.to_string()));
            }
            let id = case_id(&entry.name, &params);
            let scenario = case_scenario(&table, &source.origin, entry, loaded, at, &id)?;
            check_clock(&scenario, clock, &flags, launch.as_ref(), at)?;
            let expectations = expectations(entry, at, clock, scenario.duration)?;
            cases.push(Case {
                dir_name: dir_name(&id),
                id,
                name: entry.name.clone(),
                entry: index,
                description: entry.description.clone(),
                clock,
                timeout_s: timeout(entry, at, clock, &scenario, launch.as_ref())?,
                scenario,
                flags: flags.clone(),
                tags: entry.tags.clone(),
                expect_verdict: entry.expect_verdict,
                expectations,
                params,
                drawn,
            });
        }
    }
    Ok(cases)
}

/// A case that replays a recorded run (`replay = "DIR"`, docs/test-suites.md, "Replays"):
/// the run directory flown again in lockstep with its recorded timing (`quadloop run
/// --replay-timing`, docs/replay.md), judged by the case's expectations, so that a
/// divergence seen once on a noisy host becomes a regression test. What decides the flight
/// comes from the recording: a key of the case that would change it is refused.
///
/// The one case of `entry`, which replays `recording` (relative to the suite file).
fn expand_replay(
    loaded: &Loaded,
    index: usize,
    entry: &CaseEntry,
    recording: &Path,
    at: &str,
) -> Result<Case, String> {
    refuse_flight_keys(entry, at)?;
    let dir = loaded.dir.join(recording);
    let rec = Recording::open(&dir, sim::VERSION).map_err(|e| format!("{at}.replay: {e}"))?;
    let scenario = sim::scenarios::load(&rec.scenario.display().to_string())
        .map_err(|e| format!("{at}.replay: {e}"))?;
    let clock = ClockName::Lockstep;
    let flags = run_flags(entry, at, clock, &loaded.dir)?;
    Ok(Case {
        dir_name: dir_name(&entry.name),
        id: entry.name.clone(),
        name: entry.name.clone(),
        entry: index,
        description: entry.description.clone(),
        clock,
        timeout_s: timeout(entry, at, clock, &scenario, None)?,
        expectations: expectations(entry, at, clock, scenario.duration)?,
        scenario,
        flags,
        tags: entry.tags.clone(),
        expect_verdict: entry.expect_verdict,
        params: Vec::new(),
        drawn: Vec::new(),
    })
}

/// The keys a replay takes from its recording, or cannot have.
fn refuse_flight_keys(entry: &CaseEntry, at: &str) -> Result<(), String> {
    let set = [
        ("scenario", !entry.scenario.is_empty()),
        ("duration", entry.duration.is_some()),
        ("gains", entry.gains.is_some()),
        ("fidelity", entry.fidelity.is_some()),
        ("model", entry.model.is_some()),
        ("seed", entry.seed.is_some()),
        ("weights", entry.weights.is_some()),
        ("launch", entry.launch.is_some()),
        ("faults", !entry.faults.is_empty()),
        ("matrix", !entry.matrix.is_empty()),
        ("monte_carlo", entry.monte_carlo.is_some()),
        (
            "clock",
            entry.clock.is_some_and(|c| c != ClockName::Lockstep),
        ),
    ];
    match set.iter().find(|(_, is_set)| *is_set) {
        Some((key, _)) => Err(format!(
            "{at}.{key}: a replay takes it from its recording (`replay`): remove it"
        )),
        None => Ok(()),
    }
}

/// Adds the entry's cases (its matrix times its samples) to `total`, refusing more than
/// [`MAX_CASES`] in the entry or in the suite.
fn count_cases(
    axes: &[Axis],
    samples: &Samples,
    at: &str,
    total: &mut usize,
) -> Result<(), String> {
    let count = axes
        .iter()
        .map(|a| a.settings.len())
        .chain(samples.iter().map(|(n, _)| *n))
        .try_fold(1usize, |n, k| n.checked_mul(k))
        .filter(|n| *n <= MAX_CASES)
        .ok_or_else(|| {
            format!("{at}.matrix: the matrix and its samples make more than {MAX_CASES} cases")
        })?;
    if *total + count > MAX_CASES {
        return Err(format!(
            "{at}: {} cases so far with this one's {count}: a suite holds at most {MAX_CASES}",
            *total + count
        ));
    }
    *total += count;
    Ok(())
}

/// Refuses an empty tag.
fn check_tags(entry: &CaseEntry, at: &str) -> Result<(), String> {
    for (j, tag) in entry.tags.iter().enumerate() {
        if tag.trim().is_empty() {
            return Err(format!(
                "{at}.tags[{j}]: {tag:?}: a tag is not empty (`--filter tag:T` selects by it)"
            ));
        }
    }
    Ok(())
}

/// Refuses a matrix or Monte Carlo key the scenario does not have, each set alone on the
/// scenario as written (`tables`: as written, and in full).
fn check_matrix_keys(
    axes: &[Axis],
    samples: &Samples,
    (written, resolved): (&toml::Table, &toml::Table),
    origin: &str,
    at: &str,
) -> Result<(), String> {
    let keys = axes.iter().map(|a| {
        (
            format!("matrix.{:?}", a.key),
            &a.key,
            a.settings[0].1.clone(),
        )
    });
    let drawn_keys = samples
        .iter()
        .flat_map(|(_, d)| d)
        .map(|(k, d)| (format!("monte_carlo.{k:?}"), k, d.first_setting()));
    for (place, key, setting) in keys.chain(drawn_keys) {
        check_key(written, resolved, key, &setting, origin)
            .map_err(|e| format!("{at}.{place}: {e}"))?;
    }
    Ok(())
}

/// The most cases a suite expands to: matrices multiply fast, and each case is a few KB of
/// memory before anything flies.
pub const MAX_CASES: usize = 100_000;

/// Refuses a scenario key set in two places (the case's own keys, its matrix, its Monte
/// Carlo draws), or a key inside another's (`vehicle.inertia[2]` and `vehicle.inertia`):
/// one would silently win, and the id would show a value that did not fly.
fn check_overlaps(
    overrides: &[(&'static str, toml::Value)],
    axes: &[Axis],
    samples: &Samples,
    at: &str,
) -> Result<(), String> {
    let mut seen: Vec<(String, &str)> = overrides
        .iter()
        .map(|(k, _)| (format!("the case's own `{k}`"), *k))
        .collect();
    let later = axes
        .iter()
        .map(|a| (format!("matrix.{:?}", a.key), a.key.as_str()))
        .chain(
            samples
                .iter()
                .flat_map(|(_, draws)| draws)
                .map(|(k, _)| (format!("monte_carlo.{k:?}"), k.as_str())),
        );
    for (place, key) in later {
        if let Some((other, _)) = seen.iter().find(|(_, k)| paths_overlap(k, key)) {
            return Err(format!(
                "{at}.{place}: also set by {other}: set it in one place"
            ));
        }
        seen.push((place, key));
    }
    Ok(())
}

/// Whether one dotted path is the other or holds it (`a.b` holds `a.b.c` and `a.b[1]`).
fn paths_overlap(a: &str, b: &str) -> bool {
    let holds = |outer: &str, inner: &str| {
        inner
            .strip_prefix(outer)
            .is_some_and(|rest| rest.is_empty() || rest.starts_with(['.', '[']))
    };
    holds(a, b) || holds(b, a)
}

fn check_name(name: &str, at: &str) -> Result<(), String> {
    if name.is_empty() || name.contains(['[', ']', '/', '\n']) {
        return Err(format!(
            "{at}.name: {name:?}: must be non-empty, without [, ], / or a line break"
        ));
    }
    Ok(())
}

/// A built-in name as it is; a path relative to the suite file's directory.
fn resolve_scenario(scenario: &str, dir: &Path) -> String {
    if sim::scenarios::BUILT_IN.iter().any(|(n, _)| *n == scenario) {
        return scenario.to_string();
    }
    dir.join(scenario).display().to_string()
}

/// The case's own duration, gains, fidelity, model and seed, set in the scenario like
/// matrix keys.
fn case_overrides(entry: &CaseEntry) -> Vec<(&'static str, toml::Value)> {
    let mut set = Vec::new();
    if let Some(d) = entry.duration {
        set.push(("duration", toml::Value::Float(d)));
    }
    if let Some(g) = entry.gains {
        set.push(("gains", toml::Value::String(g.name().into())));
    }
    if let Some(f) = entry.fidelity {
        set.push(("fidelity", toml::Value::String(f.name().into())));
    }
    if let Some(m) = entry.model {
        set.push(("plant.model", toml::Value::String(m.name().into())));
    }
    if let Some(s) = entry.seed {
        set.push(("seed", toml::Value::Integer(s.min(i64::MAX as u64) as i64)));
    }
    set
}

fn run_flags(
    entry: &CaseEntry,
    at: &str,
    clock: ClockName,
    dir: &Path,
) -> Result<RunFlags, String> {
    fn pick<T: clap::ValueEnum>(
        value: &Option<String>,
        at: &str,
        key: &str,
    ) -> Result<Option<T>, String> {
        let Some(text) = value else {
            return Ok(None);
        };
        T::from_str(text, false).map(Some).map_err(|_| {
            let names: Vec<String> = T::value_variants()
                .iter()
                .filter_map(|v| v.to_possible_value().map(|p| p.get_name().to_string()))
                .collect();
            format!("{at}.{key}: {text:?}: not one of {}", names.join(", "))
        })
    }
    let flags = RunFlags {
        wait: pick(&entry.wait, at, "wait")?,
        rt: pick(&entry.rt, at, "rt")?,
        transport: pick(&entry.transport, at, "transport")?,
        launch: entry.launch.as_ref().map(|p| dir.join(p)),
        replay: entry.replay.as_ref().map(|p| dir.join(p)),
    };
    if clock == ClockName::Sim {
        for (key, set) in [
            ("launch", flags.launch.is_some()),
            ("wait", flags.wait.is_some()),
            ("rt", flags.rt.is_some()),
            ("transport", flags.transport.is_some()),
        ] {
            if set {
                return Err(format!(
                    "{at}.{key}: applies to processes: clock \"lockstep\" or \"realtime\", and this case is clock \"sim\""
                ));
            }
        }
    }
    Ok(flags)
}

/// `name[k=v,...]`, or the name alone.
pub fn case_id(name: &str, params: &[(String, String)]) -> String {
    if params.is_empty() {
        return name.to_string();
    }
    let inner: Vec<String> = params.iter().map(|(k, v)| format!("{k}={v}")).collect();
    format!("{name}[{}]", inner.join(","))
}

/// The id with what a directory name should not hold replaced by `_`.
fn dir_name(id: &str) -> String {
    super::file_name_of(id, "._-+=,[]")
}

/// The edited scenario parsed and checked, then the weights and the case's faults.
fn case_scenario(
    table: &toml::Table,
    origin: &str,
    entry: &CaseEntry,
    loaded: &Loaded,
    at: &str,
    id: &str,
) -> Result<Scenario, String> {
    let mut scenario = Scenario::from_table(table.clone(), origin).map_err(|e| {
        format!(
            "{at} ({id}): the scenario as the case sets it: {}: {}",
            e.field, e.message
        )
    })?;
    if let Some(w) = &entry.weights {
        let overrides = sim::Overrides {
            weights: Some(loaded.dir.join(w)),
            ..Default::default()
        };
        scenario = overrides
            .apply(scenario)
            .map_err(|e| format!("{at}.weights: {e}"))?;
    }
    let first = scenario.faults.len();
    scenario.faults.extend(entry.faults.iter().cloned());
    scenario.validate().map_err(|(field, message)| {
        let field = match field
            .strip_prefix("faults[")
            .and_then(|r| r.split_once(']'))
        {
            Some((n, rest)) => match n.parse::<usize>() {
                Ok(n) if n >= first => format!("faults[{}]{rest}", n - first),
                _ => format!("scenario {field}"),
            },
            None => format!("scenario {field}"),
        };
        format!("{at}.{field}: {message}")
    })?;
    Ok(scenario)
}

/// What only processes can fly; and what `quadloop run` itself would refuse.
fn check_clock(
    scenario: &Scenario,
    clock: ClockName,
    flags: &RunFlags,
    launch: Option<&LaunchFile>,
    at: &str,
) -> Result<(), String> {
    if clock == ClockName::Sim {
        if let Some((i, f)) = scenario
            .faults
            .iter()
            .enumerate()
            .find(|(_, f)| !f.in_plant())
        {
            return Err(format!(
                "{at}: fault {:?} ({}, faults[{i}] of the scenario as flown) needs processes: clock \"lockstep\" or \"realtime\"",
                f.describe(),
                scenario.name
            ));
        }
        return Ok(());
    }
    let options = setup::RunOptions {
        clock: role::ClockArg::Lockstep,
        wait: flags.wait.unwrap_or(WaitArg::Hybrid),
        margin_us: None,
        rt: flags.rt.unwrap_or(RtArg::Other),
        cores: Vec::new(),
        live: false,
        restart: false,
        fresh_restart: false,
        plots: false,
        report_only: false,
        transport: flags
            .transport
            .unwrap_or(TransportArg::Iceoryx2)
            .transport(),
        recording: Default::default(),
        launch: launch.cloned(),
        replay_of: None,
    };
    options
        .check(scenario)
        .map_err(|e| format!("{at}: {}", e.strip_prefix("command line: ").unwrap_or(&e)))
}

fn expectations(
    entry: &CaseEntry,
    at: &str,
    clock: ClockName,
    duration: f64,
) -> Result<Vec<Expectation>, String> {
    let mut list = Vec::new();
    if !entry.expect.iter().any(|e| e.metric == "outcome") {
        // a case that bounds the commands itself loosens the run's own bound, which
        // `controller_failed` stands for: the vehicle's outcome is then what it expects
        let own_command_bound = entry
            .expect
            .iter()
            .any(|e| e.metric.starts_with("commands."));
        list.push(if own_command_bound {
            Expectation::vehicle_completed()
        } else {
            Expectation::completed()
        });
    }
    for (j, e) in entry.expect.iter().enumerate() {
        list.push(expect::check(
            e,
            &format!("{at}.expect[{j}]"),
            clock,
            duration,
        )?);
    }
    Ok(list)
}

fn timeout(
    entry: &CaseEntry,
    at: &str,
    clock: ClockName,
    scenario: &Scenario,
    launch: Option<&LaunchFile>,
) -> Result<Option<f64>, String> {
    match entry.timeout {
        Some(t) if t > 0.0 && t.is_finite() => Ok(Some(t)),
        Some(t) => Err(format!(
            "{at}.timeout: {}: must be a positive number of seconds",
            Short(t)
        )),
        None if clock == ClockName::Sim => Ok(None),
        None => Ok(Some(default_timeout_s(clock, scenario.duration, launch))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::file::fnv1a;

    fn loaded(text: &str) -> Loaded {
        let dir = std::env::temp_dir();
        let path = dir.join("suite-under-test.toml");
        let file = scenario::parse_toml(text, "s.toml").unwrap();
        Loaded {
            path,
            dir,
            file,
            text: text.to_string(),
            digest: format!("{:016x}", fnv1a(text)),
        }
    }

    const HEAD: &str = "[suite]\nname = \"s\"\nseed = 7\n[[case]]\nname = \"c\"\nscenario = \"exp1\"\nduration = 2.0\n";

    #[test]
    fn a_matrix_is_the_cartesian_product_with_readable_ids_in_file_order() {
        let cases = expand(&loaded(&format!(
            "{HEAD}[case.matrix]\nseed = [1, 2]\n\"vehicle.mass\" = [0.90, 1.1]\n"
        )))
        .unwrap();
        let ids: Vec<&str> = cases.iter().map(|c| c.id.as_str()).collect();
        assert_eq!(
            ids,
            [
                "c[seed=1,vehicle.mass=0.90]",
                "c[seed=1,vehicle.mass=1.1]",
                "c[seed=2,vehicle.mass=0.90]",
                "c[seed=2,vehicle.mass=1.1]"
            ]
        );
        assert_eq!(cases[3].scenario.seed, 2);
        assert_eq!(cases[3].scenario.vehicle.mass, 1.1);
        assert_eq!(cases[0].scenario.duration, 2.0);
    }

    #[test]
    fn draws_are_reproducible_in_range_and_independent_of_the_number_of_samples() {
        let spread = |n: usize| {
            expand(&loaded(&format!(
                "{HEAD}[case.monte_carlo]\nsamples = {n}\n\"vehicle.mass\" = {{ uniform = [0.88, 1.08] }}\n\"vehicle.inertia\" = {{ scale = [0.9, 1.1] }}\n"
            )))
            .unwrap()
        };
        let (five, ten) = (spread(5), spread(10));
        assert_eq!(ten.len(), 10);
        assert_eq!(ten[9].id, "c[sample=10]");
        for (a, b) in five.iter().zip(&ten) {
            assert_eq!(a.scenario.vehicle, b.scenario.vehicle);
        }
        let masses: Vec<f64> = ten.iter().map(|c| c.scenario.vehicle.mass).collect();
        assert!(
            masses.iter().all(|m| (0.88..=1.08).contains(m)),
            "{masses:?}"
        );
        assert!(masses.windows(2).any(|w| w[0] != w[1]));
        let j = ten[0].scenario.vehicle.inertia;
        let factor = j[0] / 0.012450;
        assert!((0.9..=1.1).contains(&factor) && (j[2] / 0.024752 - factor).abs() < 1e-12);
        let grid = expand(&loaded(&format!(
            "{HEAD}[case.matrix]\n\"vehicle.mass\" = {{ uniform = [0.88, 1.08], samples = 3 }}\n"
        )))
        .unwrap();
        assert_eq!(grid.len(), 3);
        let shown = grid[0].params[0].1.clone();
        assert_eq!(shown.parse::<f64>().unwrap(), grid[0].scenario.vehicle.mass);
    }

    #[test]
    fn a_dotted_key_without_quotes_is_the_quoted_key() {
        let cases = expand(&loaded(&format!(
            "{HEAD}[case.matrix]\nvehicle.mass = [0.9, 1.1]\n"
        )))
        .unwrap();
        let masses: Vec<f64> = cases.iter().map(|c| c.scenario.vehicle.mass).collect();
        assert_eq!(masses, [0.9, 1.1]);
        assert_eq!(cases[1].id, "c[vehicle.mass=1.1]");
    }

    #[test]
    fn bad_entries_name_the_key_and_the_value() {
        let cases = [
            (
                "[case.matrix]\n\"vehicle.masss\" = [1.0]\n",
                "case[0].matrix.\"vehicle.masss\": not a scenario key",
            ),
            (
                "[case.matrix]\n\"vehicle.mass\" = [500.0]\n",
                "vehicle.mass",
            ),
            (
                "[case.matrix]\nmodel = [\"paper\", \"rigid-body\"]\n",
                "not a scenario key (docs/scenarios.md); the plant model's scenario key is \"plant.model\"",
            ),
            (
                "[case.matrix]\n\"vehicle.mass\" = 3\n",
                "case[0].matrix.\"vehicle.mass\": 3",
            ),
            (
                "[case.matrix]\nduration = [1.0]\n",
                "case[0].matrix.\"duration\": also set",
            ),
            (
                "[case.matrix]\n\"vehicle.inertia[5]\" = [1.0]\n",
                "the list has 3 entries",
            ),
            (
                "[[case.expect]]\nmetric = \"metrics.itae.z\"\nwindow = [1.0, 3.0]\nmax = 1.0\n",
                "case[0].expect[0].window: [1, 3]",
            ),
            (
                "[[case.faults]]\nkind = \"kill\"\nprocess = \"controller\"\nat = 1.0\n",
                "needs processes",
            ),
            ("wait = \"event\"\n", "case[0].wait: applies to processes"),
            (
                "[case.monte_carlo]\nsamples = 2\nduration = { uniform = [1.0, 2.0] }\n",
                "case[0].monte_carlo.\"duration\": also set by the case's own `duration`",
            ),
            (
                "[case.matrix]\n\"plant.mass_factor\" = [1.0]\n[case.monte_carlo]\nsamples = 2\n\"plant.mass_factor\" = { uniform = [0.9, 1.1] }\n",
                "case[0].monte_carlo.\"plant.mass_factor\": also set by matrix.\"plant.mass_factor\"",
            ),
            (
                "[case.matrix]\n\"vehicle.inertia[2]\" = [0.02]\n\"vehicle.inertia\" = [[0.01, 0.01, 0.02]]\n",
                "case[0].matrix.\"vehicle.inertia\": also set by matrix.\"vehicle.inertia[2]\"",
            ),
            (
                "[case.matrix]\nseed = { uniform = [1, 9], samples = 1000 }\n\"plant.mass_factor\" = { uniform = [0.9, 1.1], samples = 1000 }\n",
                "case[0].matrix: the matrix and its samples make more than 100000 cases",
            ),
            ("tags = [\"\"]\n", "case[0].tags[0]: \"\": a tag is not empty"),
        ];
        for (tail, needle) in cases {
            let e = expand(&loaded(&format!("{HEAD}{tail}"))).unwrap_err();
            assert!(e.contains(needle), "{tail}: {e}");
            assert!(!e.contains('\n'), "{e}");
        }
    }
}
