//! A case's keys set into the scenario's table as written: dotted keys with `[n]`, a
//! table or list the file leaves to its defaults copied from the scenario in full, each key
//! refused unless the scenario has it.

use crate::expect;
use scenario::Scenario;

/// What a key is set to.
#[derive(Debug, Clone)]
pub(crate) enum Setting {
    Value(toml::Value),
    /// The scenario's own value (a number, or each number of a list) times this factor.
    Scale(f64),
}

/// Sets `key` (dotted, with `[n]`) in `table`, the scenario as written; a table or list the
/// file leaves to its defaults is first copied from `resolved`, the scenario in full.
pub(crate) fn set_key(
    table: &mut toml::Table,
    resolved: &toml::Table,
    key: &str,
    setting: &Setting,
) -> Result<(), String> {
    let path = expect::parse_path(key)?;
    let Some((expect::Step::Key(first), rest)) = path.split_first() else {
        return Err("not a scenario key".into());
    };
    if let (true, Some(expect::Step::Index(i))) = (first == "faults", rest.first()) {
        let len = table
            .get("faults")
            .and_then(toml::Value::as_array)
            .map_or(0, Vec::len);
        if *i >= len {
            return Err(format!(
                "[{i}]: the scenario file has {len} [[faults]]: a matrix varies the scenario's own faults, not the case's [[case.faults]] (to vary a fault, put it in a scenario file)"
            ));
        }
    }
    let below = resolved.get(first.as_str());
    let value = child(table, below, first, rest.is_empty(), setting)?;
    set_in(value, below, rest, setting)
}

/// `table[k]`, made first if absent: from `below` (the full scenario's), else empty.
pub(crate) fn child<'a>(
    table: &'a mut toml::Table,
    below: Option<&toml::Value>,
    k: &str,
    last: bool,
    setting: &Setting,
) -> Result<&'a mut toml::Value, String> {
    if !table.contains_key(k) {
        let start = match (below, last) {
            (Some(v), _) => v.clone(),
            (None, true) if matches!(setting, Setting::Scale(_)) => {
                return Err("not a scenario key with a value to scale".into())
            }
            (None, true) => toml::Value::Boolean(false),
            (None, false) => toml::Value::Table(toml::Table::new()),
        };
        table.insert(k.to_string(), start);
    }
    Ok(table.get_mut(k).expect("inserted"))
}

pub(crate) fn set_in(
    here: &mut toml::Value,
    resolved: Option<&toml::Value>,
    path: &[expect::Step],
    setting: &Setting,
) -> Result<(), String> {
    use crate::expect::Step;
    let Some((step, rest)) = path.split_first() else {
        *here = match setting {
            Setting::Value(v) => v.clone(),
            Setting::Scale(f) => scaled(here, *f)?,
        };
        return Ok(());
    };
    match step {
        Step::Key(k) => {
            let table = here
                .as_table_mut()
                .ok_or_else(|| format!("{k}: its parent is not a table in the scenario"))?;
            let below = resolved.and_then(|r| r.get(k.as_str()));
            let value = child(table, below, k, rest.is_empty(), setting)?;
            set_in(value, below, rest, setting)
        }
        Step::Index(i) => {
            let array = here
                .as_array_mut()
                .ok_or_else(|| format!("[{i}]: not a list in the scenario"))?;
            let len = array.len();
            let item = array
                .get_mut(*i)
                .ok_or_else(|| format!("[{i}]: the list has {len} entries"))?;
            let below = resolved.and_then(|r| r.as_array()).and_then(|a| a.get(*i));
            set_in(item, below, rest, setting)
        }
    }
}

/// Refuses a key the scenario does not have, set alone on the scenario as written.
pub(crate) fn check_key(
    written: &toml::Table,
    resolved: &toml::Table,
    key: &str,
    setting: &Setting,
    origin: &str,
) -> Result<(), String> {
    let mut table = written.clone();
    set_key(&mut table, resolved, key, setting)?;
    match Scenario::from_table(table, origin) {
        Err(e) if e.message.starts_with("unknown field") => Err(format!(
            "not a scenario key (docs/scenarios.md){}: {}: {}",
            scenario_key_of_case_key(key),
            e.field,
            e.message
        )),
        _ => Ok(()),
    }
}

/// A hint for a case key that the scenario spells another way (`model` is `plant.model`).
pub(crate) fn scenario_key_of_case_key(key: &str) -> &'static str {
    match key {
        "model" => "; the plant model's scenario key is \"plant.model\"",
        _ => "",
    }
}

/// A number, or every number of a list, times `factor`.
pub(crate) fn scaled(value: &toml::Value, factor: f64) -> Result<toml::Value, String> {
    match value {
        toml::Value::Float(f) => Ok(toml::Value::Float(f * factor)),
        toml::Value::Integer(i) => Ok(toml::Value::Float(*i as f64 * factor)),
        toml::Value::Array(a) => a
            .iter()
            .map(|v| scaled(v, factor))
            .collect::<Result<_, _>>()
            .map(toml::Value::Array),
        other => Err(format!("{other}: only numbers scale")),
    }
}
