//! Which cases a run of the suite flies: `--filter TEXT|tag:T` and `--shard I/N`
//! (docs/test-suites.md, "Selecting and sharding").

use super::expand::Case;

/// `--shard I/N`: the I-th of N disjoint parts, I from 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        let bad = || {
            format!("command line: --shard: {text:?}: I/N with 1 ≤ I ≤ N is needed (Kubernetes: $((JOB_COMPLETION_INDEX + 1))/N)")
        };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Whether `case` matches one filter: `tag:T` a tag, else a part of the id.
fn matches(case: &Case, filter: &str) -> bool {
    match filter.strip_prefix("tag:") {
        Some(tag) => case.tags.iter().any(|t| t == tag),
        None => case.id.contains(filter),
    }
}

/// Refuses a filter that can match nothing by its form (empty, `tag:` without a tag) or
/// that matches none of `cases` (the whole suite, before a shard is taken): one typo among
/// several filters would otherwise go unnoticed. The error is one line naming the filter.
pub fn check_filters(cases: &[Case], filters: &[String]) -> Result<(), String> {
    for filter in filters {
        if filter.is_empty() || filter == "tag:" {
            return Err(format!(
                "command line: --filter: {filter:?}: give a part of an id, or tag:T"
            ));
        }
        if !cases.iter().any(|c| matches(c, filter)) {
            return Err(format!(
                "command line: --filter: {filter}: matches none of the suite's {} cases",
                cases.len()
            ));
        }
    }
    Ok(())
}

/// The cases that match any of `filters` (all without one), then this shard of them:
/// the ids sorted and dealt round-robin, so that shards are disjoint, together the whole,
/// and none is empty while there are at least N cases. The order returned is the sorted one.
pub fn select(cases: Vec<Case>, filters: &[String], shard: Option<Shard>) -> Vec<Case> {
    let mut chosen: Vec<Case> = cases
        .into_iter()
        .filter(|c| filters.is_empty() || filters.iter().any(|f| matches(c, f)))
        .collect();
    chosen.sort_by(|a, b| a.id.cmp(&b.id));
    match shard {
        None => chosen,
        Some(s) => chosen
            .into_iter()
            .enumerate()
            .filter(|(i, _)| i % s.count == s.index - 1)
            .map(|(_, c)| c)
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_from_one_to_n_and_refuse_the_rest() {
        assert_eq!(
            "2/3".parse::<Shard>().unwrap(),
            Shard { index: 2, count: 3 }
        );
        for bad in ["0/3", "4/3", "1", "a/b", "1/0", ""] {
            let e = bad.parse::<Shard>().unwrap_err();
            assert!(e.starts_with("command line: --shard: "), "{e}");
        }
    }
}
