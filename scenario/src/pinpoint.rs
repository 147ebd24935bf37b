//! The key a deserialisation error is about, where serde cannot say it.
//!
//! A table with a `kind` (a fault, a disturbance, a reference) is an internally tagged enum:
//! serde reads it whole before it picks the variant, and an error inside it (a wrong type, an
//! unknown name) carries the path of the table only: `faults[0]: unknown variant `w``.
//! [`pinpoint`] looks in that table for the one value the message quotes and returns the
//! path of its key (`faults[0].channel`). Where the message quotes no value, or more than
//! one key holds it, the table's path stands.

use toml::Value;

/// The path of the one key under `path` in `doc` whose value `message` quotes, if there is
/// exactly one; `path` as serde_path_to_error writes it (`faults[0]`, `reference.psi`).
pub fn pinpoint(doc: &Value, path: &str, message: &str) -> Option<String> {
    let quoted = quoted_value(message)?;
    let table = at_path(doc, path)?;
    let mut found = Vec::new();
    find(table, path, &quoted, &mut found);
    match found.as_slice() {
        [one] => Some(one.clone()),
        _ => None,
    }
}

/// A value serde's messages quote: `string "x"`, `variant `x``, `integer `5``,
/// `floating point `1.5``, `boolean `true``, or an array's `invalid length 3`.
#[derive(Debug, PartialEq)]
enum Quoted {
    Text(String),
    Integer(i64),
    Float(f64),
    Boolean(bool),
    Length(usize),
}

fn quoted_value(message: &str) -> Option<Quoted> {
    let after = |prefix: &str, close: char| {
        let start = message.find(prefix)? + prefix.len();
        let end = message[start..].find(close)?;
        Some(message[start..start + end].to_string())
    };
    if let Some(text) = after("string \"", '"').or_else(|| after("variant `", '`')) {
        return Some(Quoted::Text(text));
    }
    if let Some(n) = after("integer `", '`') {
        return n.parse().ok().map(Quoted::Integer);
    }
    if let Some(x) = after("floating point `", '`') {
        return x.parse().ok().map(Quoted::Float);
    }
    if let Some(b) = after("boolean `", '`') {
        return b.parse().ok().map(Quoted::Boolean);
    }
    after("invalid length ", ',')
        .and_then(|n| n.parse().ok())
        .map(Quoted::Length)
}

/// The value at a serde_path_to_error path: keys separated by `.`, indices as `[n]`.
fn at_path<'a>(doc: &'a Value, path: &str) -> Option<&'a Value> {
    let mut value = doc;
    for part in path.split('.').filter(|p| !p.is_empty()) {
        let (key, indices) = part
            .split_once('[')
            .map_or((part, ""), |(k, rest)| (k, rest));
        if !key.is_empty() {
            value = value.as_table()?.get(key)?;
        }
        for index in indices.split('[').filter(|i| !i.is_empty()) {
            let n: usize = index.trim_end_matches(']').parse().ok()?;
            value = value.as_array()?.get(n)?;
        }
    }
    Some(value)
}

fn find(value: &Value, path: &str, quoted: &Quoted, found: &mut Vec<String>) {
    match value {
        Value::Table(table) => {
            for (key, v) in table {
                find(v, &format!("{path}.{key}"), quoted, found);
            }
        }
        Value::Array(items) => {
            if *quoted == Quoted::Length(items.len()) {
                found.push(path.to_string());
            }
            for (i, v) in items.iter().enumerate() {
                find(v, &format!("{path}[{i}]"), quoted, found);
            }
        }
        leaf if holds(leaf, quoted) => found.push(path.to_string()),
        _ => {}
    }
}

fn holds(leaf: &Value, quoted: &Quoted) -> bool {
    match (leaf, quoted) {
        (Value::String(s), Quoted::Text(q)) => s == q,
        (Value::Integer(i), Quoted::Integer(q)) => i == q,
        (Value::Float(f), Quoted::Float(q)) => f == q,
        (Value::Boolean(b), Quoted::Boolean(q)) => b == q,
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc() -> Value {
        toml::from_str(
            r#"
            [[faults]]
            kind = "sensor-bias"
            channel = "w"
            at = 1.0
            bias = 0.1
            [[faults]]
            kind = "corrupt"
            topic = "command"
            field = "thrust"
            at = "one"
            value = "banana"
            count = 0
            [reference.psi]
            kind = "step"
            at = 2
            value = 2
            "#,
        )
        .unwrap()
    }

    #[test]
    fn finds_the_one_key_whose_value_the_message_quotes() {
        let d = doc();
        let at = |path, message| pinpoint(&d, path, message);
        assert_eq!(
            at("faults[0]", "unknown variant `w`, expected one of `x`, `y`").as_deref(),
            Some("faults[0].channel")
        );
        assert_eq!(
            at("faults[1]", "invalid type: string \"one\", expected f64").as_deref(),
            Some("faults[1].at")
        );
        assert_eq!(
            at(
                "faults[1]",
                "invalid value: string \"banana\", expected a number"
            )
            .as_deref(),
            Some("faults[1].value")
        );
        assert_eq!(
            at(
                "faults[1]",
                "invalid value: integer `0`, expected at least 1"
            )
            .as_deref(),
            Some("faults[1].count")
        );
        let path: Value = toml::from_str(
            "[reference.xy]\nkind = \"bezier-path\"\nsegments = [\n\
             { t1 = 0.0, t2 = 1.0, points = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [2.0, 2.0]] },\n\
             { t1 = 1.0, t2 = 2.0, points = [[2.0, 2.0], [3.0, 2.0], [4.0, 4.0]] },\n]",
        )
        .unwrap();
        assert_eq!(
            pinpoint(&path, "reference.xy", "invalid length 3, expected 4 values").as_deref(),
            Some("reference.xy.segments[1].points")
        );
    }

    #[test]
    fn stands_aside_where_the_value_is_not_unique_or_not_quoted() {
        let d = doc();
        // two keys hold 2
        assert_eq!(
            pinpoint(&d, "reference.psi", "invalid value: integer `2`"),
            None
        );
        // no value quoted
        assert_eq!(
            pinpoint(&d, "faults[0]", "invalid type: sequence, expected f64"),
            None
        );
        // nothing there
        assert_eq!(pinpoint(&d, "faults[5]", "unknown variant `w`"), None);
        assert_eq!(pinpoint(&d, "faults[0]", "unknown variant `q`"), None);
    }
}
