//! `summary.md` and `summary.html`: every case with its verdict, its decisive figure and a
//! link to its run; for each matrix, the distribution of every expectation's figure over its
//! cases (min, p50, p95, max), the pass rate and a histogram (docs/test-suites.md,
//! "What a campaign writes").

use super::results::{CaseResult, Results, Status};
use scenario::number::Short;
use std::fmt::Write as _;
use std::path::Path;

/// One expectation over the cases of one `[[case]]` entry.
pub struct Spread {
    pub name: String,
    pub what: String,
    pub bound: [Option<f64>; 2],
    pub bound_text: String,
    pub values: Vec<f64>,
    pub held: usize,
    pub judged: usize,
}

impl Spread {
    /// The nearest-rank quantile q of the values (NaN without any).
    pub fn quantile(&self, q: f64) -> f64 {
        let mut v: Vec<f64> = self
            .values
            .iter()
            .copied()
            .filter(|x| !x.is_nan())
            .collect();
        if v.is_empty() {
            return f64::NAN;
        }
        v.sort_by(f64::total_cmp);
        let rank = ((q * v.len() as f64).ceil() as usize).clamp(1, v.len());
        v[rank - 1]
    }
}

/// The spreads of every entry that has more than one case, in file order of first case.
pub fn spreads(cases: &[CaseResult]) -> Vec<Spread> {
    let mut names: Vec<&str> = Vec::new();
    for c in cases {
        if !names.contains(&c.name.as_str()) {
            names.push(&c.name);
        }
    }
    let mut out = Vec::new();
    for name in names {
        let group: Vec<&CaseResult> = cases.iter().filter(|c| c.name == name).collect();
        if group.len() < 2 {
            continue;
        }
        let width = group
            .iter()
            .map(|c| c.expectations.len())
            .max()
            .unwrap_or(0);
        for j in 0..width {
            let judged: Vec<_> = group.iter().filter_map(|c| c.expectations.get(j)).collect();
            let Some(first) = judged.first() else {
                continue;
            };
            let (bound, bound_text) = match &first.bound {
                super::expect::Bound::Range { min, max } => ([*min, *max], first.bound.describe()),
                other => ([None, None], other.describe()),
            };
            out.push(Spread {
                name: name.to_string(),
                what: match first.window {
                    Some([a, b]) => format!("{} over [{}, {}] s", first.metric, Short(a), Short(b)),
                    None => first.metric.clone(),
                },
                bound,
                bound_text,
                values: judged.iter().filter_map(|j| j.actual.as_f64()).collect(),
                held: judged.iter().filter(|j| j.held).count(),
                judged: judged.len(),
            });
        }
    }
    out
}

/// Writes `summary.md`, the histograms under `plots/` and `summary.html` into `out`; `link`
/// turns a case's run directory into the link the pages show (relative to `out`).
pub fn write(
    results: &Results,
    out: &Path,
    link: &dyn Fn(&CaseResult) -> Option<String>,
) -> Result<(), String> {
    let spreads = spreads(&results.cases);
    let plots = out.join("plots");
    let mut images = Vec::new();
    if spreads.iter().any(|s| !s.values.is_empty()) {
        std::fs::create_dir_all(&plots).map_err(|e| format!("{}: {e}", plots.display()))?;
    }
    for (n, s) in spreads.iter().filter(|s| !s.values.is_empty()).enumerate() {
        let title = format!("{}: {} ({})", s.name, s.what, s.bound_text);
        let [png, _svg] = figures::histogram::Histogram {
            title: &title,
            label: &s.what,
            values: &s.values,
            bounds: s.bound,
        }
        .save(&plots, &plot_name(n + 1, s))?;
        images.push(figures::html::Image {
            png,
            caption: title,
        });
    }
    let md = markdown(results, &spreads, link);
    let md_path = out.join("summary.md");
    super::results::write_atomically(&md_path, &md)
        .map_err(|e| format!("{}: {e}", md_path.display()))?;
    figures::html::write_page_as(
        &out.join("summary.html"),
        &format!("quadloop test: {}", results.suite),
        &md,
        &images,
    )?;
    Ok(())
}

/// `spread-001-<case>-<figure>`: numbered in the order they are drawn, named after
/// what it shows, with characters other than letters, digits, `.`, `_` and `-` as `_`.
fn plot_name(n: usize, s: &Spread) -> String {
    let safe = |text: &str| super::file_name_of(text, "._-");
    format!("spread-{n:03}-{}-{}", safe(&s.name), safe(&s.what))
}

/// The Markdown of the summary.
pub fn markdown(
    results: &Results,
    spreads: &[Spread],
    link: &dyn Fn(&CaseResult) -> Option<String>,
) -> String {
    let mut md = format!("# quadloop test: {}\n\n", results.suite);
    if !results.description.is_empty() {
        let _ = writeln!(md, "{}\n", results.description);
    }
    let _ = writeln!(
        md,
        "**{} cases: {} passed, {} failed, {} errors, {}{} skipped**{}\n",
        results.cases.len(),
        results.count(Status::Passed),
        results.count(Status::Failed),
        results.count(Status::Error),
        results.inconclusive_count(),
        results.count(Status::Skipped),
        if results.interrupted {
            " (interrupted)"
        } else {
            ""
        }
    );
    let _ = writeln!(
        md,
        "Suite `{}`, seed {}{}, started {} on {}, {:.1} s of wall time; quadloop {}.\n",
        results.suite_file,
        results.seed,
        results
            .shard
            .as_ref()
            .map_or(String::new(), |s| format!(", shard {s}")),
        results.started,
        results.hostname,
        results.wall_time_s,
        results.quadloop_version
    );
    md.push_str("## Cases\n\n| case | clock | verdict | expected | result | decisive figure | run |\n| --- | --- | --- | --- | --- | --- | --- |\n");
    for c in &results.cases {
        let _ = writeln!(
            md,
            "| `{}` | {} | {} | {} | {} | {} | {} |",
            c.id,
            c.clock,
            c.verdict.map_or("–", |v| v.name()),
            c.expect_verdict.name(),
            mark(c.status),
            cell(&c.decisive()),
            link(c).map_or("–".to_string(), |l| format!("[report]({l})"))
        );
    }
    if !spreads.is_empty() {
        md.push_str("\n## Matrices\n\nEach expectation's figure over the cases of one `[[case]]`.\n\n| case | figure | bound | min | p50 | p95 | max | held |\n| --- | --- | --- | ---: | ---: | ---: | ---: | ---: |\n");
        for s in spreads {
            let q = |x: f64| {
                if x.is_nan() {
                    "–".to_string()
                } else {
                    Short(super::results::six_significant(x)).to_string()
                }
            };
            let _ = writeln!(
                md,
                "| {} | `{}` | {} | {} | {} | {} | {} | {}/{} ({:.0} %) |",
                cell(&s.name),
                s.what,
                cell(&s.bound_text),
                q(s.quantile(0.0)),
                q(s.quantile(0.5)),
                q(s.quantile(0.95)),
                q(s.quantile(1.0)),
                s.held,
                s.judged,
                100.0 * s.held as f64 / s.judged.max(1) as f64
            );
        }
    }
    md
}

fn mark(status: Status) -> &'static str {
    match status {
        Status::Passed => "passed",
        Status::Failed => "**FAILED**",
        Status::Error => "**ERROR**",
        Status::Skipped => "skipped",
        Status::Inconclusive => "**INCONCLUSIVE**",
    }
}

/// Text for a table cell.
fn cell(text: &str) -> String {
    text.replace('|', "\\|").replace('\n', " ")
}

/// The run directory's report, relative to `out`, for a campaign written in `out`; None
/// for a case not run.
pub fn own_link(case: &CaseResult) -> Option<String> {
    let path = format!("{}/report.md", case.run_dir.as_ref()?);
    // a Markdown link's destination: brackets and spaces percent-encoded
    Some(
        path.replace('%', "%25")
            .replace(' ', "%20")
            .replace('[', "%5B")
            .replace(']', "%5D"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_are_nearest_rank() {
        let s = Spread {
            name: "n".into(),
            what: "w".into(),
            bound: [None, None],
            bound_text: String::new(),
            values: (1..=20).map(f64::from).collect(),
            held: 0,
            judged: 0,
        };
        assert_eq!(s.quantile(0.0), 1.0);
        assert_eq!(s.quantile(0.5), 10.0);
        assert_eq!(s.quantile(0.95), 19.0);
        assert_eq!(s.quantile(1.0), 20.0);
    }
}
