//! What a case entry multiplies into: the axes of `[case.matrix]` and the draws of
//! `[case.monte_carlo]`, seeded from the suite's seed and the case's name, and their product.

use crate::file::{self, fnv1a, CaseEntry, Loaded, WrittenEntry};
use crate::keys::Setting;
use rand::{Rng, SeedableRng};
use scenario::number::Short;

/// One matrix axis: a key and its settings, each with how the id writes it.
pub(crate) struct Axis {
    pub(crate) key: String,
    pub(crate) settings: Vec<(String, Setting)>,
}

/// `[case.matrix]`: lists, or `{ uniform | scale = [lo, hi], samples = n }`.
pub(crate) fn matrix_axes(
    loaded: &Loaded,
    index: usize,
    entry: &CaseEntry,
    at: &str,
) -> Result<Vec<Axis>, String> {
    let mut axes = Vec::new();
    let entries = file::ordered_table(&loaded.text, index, "matrix")
        .map_err(|e| format!("{at}.matrix.{e}"))?;
    for written in entries {
        let where_ = format!("{at}.matrix.{:?}", written.key);
        let settings = match &written.value {
            toml::Value::Array(values) if !values.is_empty() => values
                .iter()
                .zip(&written.elements_as_written)
                .map(|(v, shown)| (shown.clone(), Setting::Value(v.clone())))
                .collect(),
            toml::Value::Table(spec) => {
                let samples = match spec.get("samples") {
                    Some(toml::Value::Integer(n)) if (1..=100_000).contains(n) => *n as usize,
                    other => {
                        return Err(format!(
                            "{where_}.samples: {}: a number of draws in [1, 100000] is needed",
                            other.map_or("missing".into(), |v| v.to_string())
                        ))
                    }
                };
                let draw = Draw::parse(spec, &where_, &["samples"])?;
                (1..=samples)
                    .map(|i| draw.sample(loaded.file.suite.seed, &entry.name, &written.key, i))
                    .collect()
            }
            other => {
                return Err(format!(
                    "{where_}: {other}: a list of values, or {{ uniform = [lo, hi], samples = n }}"
                ))
            }
        };
        axes.push(Axis {
            key: written.key,
            settings,
        });
    }
    Ok(axes)
}

/// `[case.monte_carlo]`: `samples = n` and keys with `{ uniform | scale = [lo, hi] }`.
pub(crate) type Samples = Option<(usize, Vec<(String, Draw)>)>;

pub(crate) fn monte_carlo(
    loaded: &Loaded,
    index: usize,
    entry: &CaseEntry,
    at: &str,
) -> Result<Samples, String> {
    if entry.monte_carlo.is_none() {
        return Ok(None);
    }
    let where_ = format!("{at}.monte_carlo");
    let mut samples = None;
    let mut draws = Vec::new();
    let entries = file::ordered_table(&loaded.text, index, "monte_carlo")
        .map_err(|e| format!("{where_}.{e}"))?;
    for WrittenEntry { key, value, .. } in entries {
        if key == "samples" {
            match value {
                toml::Value::Integer(n) if (1..=100_000).contains(&n) => samples = Some(n as usize),
                other => {
                    return Err(format!(
                        "{where_}.samples: {other}: a number of samples in [1, 100000] is needed"
                    ))
                }
            }
            continue;
        }
        let at_key = format!("{where_}.{key:?}");
        let toml::Value::Table(spec) = &value else {
            return Err(format!(
                "{at_key}: {value}: {{ uniform = [lo, hi] }} or {{ scale = [lo, hi] }}"
            ));
        };
        let mut draw = Draw::parse(spec, &at_key, &[])?;
        draw.seed = loaded.file.suite.seed;
        draw.stream = entry.name.clone();
        draws.push((key, draw));
    }
    let samples = samples.ok_or_else(|| format!("{where_}.samples: missing"))?;
    Ok(Some((samples, draws)))
}

/// Each Monte Carlo sample: its number and, per key, how the id's summary writes the draw
/// and the setting; one row of `None` without Monte Carlo.
pub(crate) type SampleRow = Option<(usize, Vec<(String, String, Setting)>)>;

pub(crate) fn sample_rows(samples: &Samples) -> Vec<SampleRow> {
    let Some((n, draws)) = samples else {
        return vec![None];
    };
    (1..=*n)
        .map(|i| {
            let row = draws
                .iter()
                .map(|(key, draw)| {
                    let (shown, setting) = draw.sample(draw.seed, &draw.stream, key, i);
                    (key.clone(), shown, setting)
                })
                .collect();
            Some((i, row))
        })
        .collect()
}

/// A random value: uniform in [lo, hi] (integers if both bounds are), or the scenario's value
/// scaled by a factor uniform in [lo, hi].
#[derive(Debug, Clone)]
pub(crate) struct Draw {
    scale: bool,
    lo: toml::Value,
    hi: toml::Value,
    /// Set by [`monte_carlo`]'s caller: the suite seed and the case name.
    seed: u64,
    stream: String,
}

impl Draw {
    pub(crate) fn parse(spec: &toml::Table, at: &str, also: &[&str]) -> Result<Self, String> {
        for key in spec.keys() {
            if !["uniform", "scale"].contains(&key.as_str()) && !also.contains(&key.as_str()) {
                return Err(format!(
                    "{at}.{key}: unknown key (expected uniform, scale{})",
                    also.iter().map(|k| format!(", {k}")).collect::<String>()
                ));
            }
        }
        let (scale, bounds) = match (spec.get("uniform"), spec.get("scale")) {
            (Some(b), None) => (false, b),
            (None, Some(b)) => (true, b),
            _ => {
                return Err(format!(
                    "{at}: give one of uniform = [lo, hi] or scale = [lo, hi]"
                ))
            }
        };
        let key = if scale { "scale" } else { "uniform" };
        let pair = bounds
            .as_array()
            .filter(|a| a.len() == 2)
            .ok_or_else(|| format!("{at}.{key}: {bounds}: two bounds [lo, hi] are needed"))?;
        let (lo, hi) = (pair[0].clone(), pair[1].clone());
        let ok = match (&lo, &hi) {
            (toml::Value::Integer(a), toml::Value::Integer(b)) => a <= b && !scale,
            _ => match (number(&lo), number(&hi)) {
                (Some(a), Some(b)) => a <= b && a.is_finite() && b.is_finite(),
                _ => false,
            },
        };
        if !ok {
            return Err(format!("{at}.{key}: {bounds}: needs two numbers, lo ≤ hi"));
        }
        Ok(Self {
            scale,
            lo,
            hi,
            seed: 0,
            stream: String::new(),
        })
    }

    /// A setting of the draw's kind, to check its key with.
    pub(crate) fn first_setting(&self) -> Setting {
        self.sample(self.seed, &self.stream, "", 1).1
    }

    /// Draw number `i` (from 1) of `key` in case `name`: its own stream of the suite seed,
    /// so that a draw does not change when other keys or more samples are added.
    pub(crate) fn sample(
        &self,
        suite_seed: u64,
        name: &str,
        key: &str,
        i: usize,
    ) -> (String, Setting) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(
            suite_seed ^ fnv1a(&format!("{name}\0{key}\0{i}")),
        );
        if let (toml::Value::Integer(a), toml::Value::Integer(b)) = (&self.lo, &self.hi) {
            let v = rng.random_range(*a..=*b);
            return (v.to_string(), Setting::Value(toml::Value::Integer(v)));
        }
        let (a, b) = (
            number(&self.lo).unwrap_or(0.0),
            number(&self.hi).unwrap_or(0.0),
        );
        // the value used is the value the id writes
        let v = super::results::six_significant(a + (b - a) * rng.random::<f64>());
        if self.scale {
            (format!("x{}", Short(v)), Setting::Scale(v))
        } else {
            (Short(v).to_string(), Setting::Value(toml::Value::Float(v)))
        }
    }
}

pub(crate) fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(f) => Some(*f),
        _ => None,
    }
}

/// Every combination of the axes' settings, the last axis fastest.
pub(crate) fn product(axes: &[Axis]) -> Vec<Vec<(String, Setting)>> {
    let mut rows: Vec<Vec<(String, Setting)>> = vec![Vec::new()];
    for axis in axes {
        rows = rows
            .into_iter()
            .flat_map(|row| {
                axis.settings.iter().map(move |s| {
                    let mut next = row.clone();
                    next.push(s.clone());
                    next
                })
            })
            .collect();
    }
    rows
}
