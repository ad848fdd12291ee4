//! Numeric fields of a vehicle file addressed by key, for sweeps: `mass_kg`,
//! `units.dolly.axles[0].x_m`, `units[2].body.length_m`, `units.truck.rear_coupling.x_m`.
//! A unit is named by its `name` (or its index), array elements by `[k]` (0-based).
//!
//! Editing works on the TOML document, before validation, so a changed value goes through every
//! check a hand-edited file would.

// Input-driven code: no indexing that can panic on any input (fuzzed: fuzz/).
#![deny(clippy::indexing_slicing)]

use toml::{Table, Value};

/// A key that does not address a numeric field of the file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}{}", suggest(.suggestions))]
pub struct KeyError {
    /// The key as given.
    pub key: String,
    /// What is wrong.
    pub message: String,
    /// The nearest valid keys, best first.
    pub suggestions: Vec<String>,
}

fn suggest(s: &[String]) -> String {
    if s.is_empty() {
        String::new()
    } else {
        format!("; nearest valid keys: {}", s.join(", "))
    }
}

/// One step of a key: a table field, possibly followed by an array index or unit name.
#[derive(Debug, Clone, PartialEq)]
enum Step {
    Field(String),
    Index(usize),
    UnitName(String),
}

fn parse_key(key: &str) -> Option<Vec<Step>> {
    let mut steps = Vec::new();
    let mut parts = key.split('.').peekable();
    while let Some(part) = parts.next() {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if name.is_empty() {
            return None;
        }
        steps.push(Step::Field(name.to_string()));
        while let Some(r) = rest.strip_prefix('[') {
            let end = r.find(']')?;
            steps.push(Step::Index(r[..end].parse().ok()?));
            rest = &r[end + 1..];
        }
        if !rest.is_empty() {
            return None;
        }
        // `units.<name>`: the unit of that name.
        if name == "units" && !part.contains('[') {
            let unit = parts.next()?;
            steps.push(Step::UnitName(unit.to_string()));
        }
    }
    Some(steps)
}

/// Every numeric field of the file, as keys (units by name).
pub fn numeric_keys(src: &str) -> Result<Vec<String>, String> {
    let doc: Table = src.parse().map_err(|e| format!("{e}"))?;
    let mut out = Vec::new();
    collect(&doc, "", &mut out);
    Ok(out)
}

fn collect(t: &Table, prefix: &str, out: &mut Vec<String>) {
    for (k, v) in t {
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        walk(v, &path, k == "units", out);
    }
}

fn walk(v: &Value, path: &str, units: bool, out: &mut Vec<String>) {
    match v {
        Value::Integer(_) | Value::Float(_) => out.push(path.to_string()),
        Value::Table(t) => collect(t, path, out),
        Value::Array(a) => {
            for (i, e) in a.iter().enumerate() {
                let name = e.get("name").and_then(Value::as_str).filter(|_| units);
                let p = match name {
                    Some(n) => format!("{path}.{n}"),
                    None => format!("{path}[{i}]"),
                };
                walk(e, &p, false, out);
            }
        }
        _ => {}
    }
}

/// The value at `key`, if it is a number in the file.
pub fn get_number(src: &str, key: &str) -> Option<f64> {
    let doc: Table = src.parse().ok()?;
    let steps = parse_key(key)?;
    let (first, rest) = steps.split_first()?;
    let mut v: &Value = doc.get(match first {
        Step::Field(f) => f.as_str(),
        _ => return None,
    })?;
    for s in rest {
        v = match s {
            Step::Field(f) => v.get(f.as_str())?,
            Step::Index(i) => v.as_array()?.get(*i)?,
            Step::UnitName(n) => v
                .as_array()?
                .iter()
                .find(|u| u.get("name").and_then(Value::as_str) == Some(n))?,
        };
    }
    match v {
        Value::Float(x) => Some(*x),
        Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// The file with the number at `key` set to `value`. The field may be absent if its table
/// exists (an optional key at its default); the vehicle-file validation then says whether the
/// field is one. Returns the new text and whether the field was added.
pub fn set_number(src: &str, key: &str, value: f64) -> Result<(String, bool), KeyError> {
    let err = |message: String| KeyError {
        key: key.to_string(),
        message,
        suggestions: nearest(src, key),
    };
    let mut doc: Table = src
        .parse()
        .map_err(|e| err(format!("the vehicle file does not parse: {e}")))?;
    let steps = parse_key(key).ok_or_else(|| {
        err(format!(
            "`{key}` is not a key (fields joined by `.`, array elements as `[k]`, units by name)"
        ))
    })?;
    let (last, parents) = steps.split_last().expect("a key has a step");
    let Step::Field(leaf) = last else {
        return Err(err(format!("`{key}` addresses a table, not a number")));
    };
    let mut root = Value::Table(std::mem::take(&mut doc));
    let mut cur: &mut Value = &mut root;
    for s in parents {
        cur = match s {
            Step::Field(f) => cur
                .get_mut(f.as_str())
                .ok_or_else(|| err(format!("no `{f}` in `{key}`")))?,
            Step::Index(i) => {
                let a = cur
                    .as_array_mut()
                    .ok_or_else(|| err(format!("`[{i}]` in `{key}` indexes a non-array")))?;
                let len = a.len();
                a.get_mut(*i)
                    .ok_or_else(|| err(format!("index {i} in `{key}`: there are {len}")))?
            }
            Step::UnitName(n) => cur
                .as_array_mut()
                .ok_or_else(|| err(format!("`units` is not an array in `{key}`")))?
                .iter_mut()
                .find(|u| u.get("name").and_then(Value::as_str) == Some(n.as_str()))
                .ok_or_else(|| err(format!("no unit named `{n}`")))?,
        };
    }
    let table = cur
        .as_table_mut()
        .ok_or_else(|| err(format!("`{key}`: its parent is not a table")))?;
    let added = match table.get(leaf.as_str()) {
        Some(Value::Float(_) | Value::Integer(_)) => false,
        Some(_) => return Err(err(format!("`{key}` is not a number in the file"))),
        None => true,
    };
    table.insert(leaf.clone(), Value::Float(value));
    let Value::Table(doc) = root else {
        unreachable!("the root is a table")
    };
    Ok((doc.to_string(), added))
}

/// The numeric keys of the file nearest to `key` (Jaro–Winkler similarity), best first.
pub fn nearest(src: &str, key: &str) -> Vec<String> {
    let Ok(keys) = numeric_keys(src) else {
        return Vec::new();
    };
    let mut scored: Vec<(f64, String)> = keys
        .into_iter()
        .map(|k| (strsim::jaro_winkler(key, &k), k))
        .collect();
    scored.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    scored.into_iter().take(5).map(|(_, k)| k).collect()
}

#[cfg(test)]
#[allow(clippy::indexing_slicing)]
mod tests {
    use super::*;

    const SRC: &str = r#"
name = "t"
[[units]]
name = "truck"
mass_kg = 1000
[[units.axles]]
x_m = 1.0
[[units.axles]]
x_m = 4.5
[[units]]
name = "dolly"
mass_kg = 200.0
body = { length_m = 5.0, width_m = 2.5 }
"#;

    #[test]
    fn keys_address_units_by_name_and_axles_by_index() {
        let keys = numeric_keys(SRC).unwrap();
        assert!(
            keys.contains(&"units.truck.axles[1].x_m".to_string()),
            "{keys:?}"
        );
        assert!(keys.contains(&"units.dolly.body.length_m".to_string()));
        assert_eq!(get_number(SRC, "units.truck.axles[1].x_m"), Some(4.5));
        assert_eq!(get_number(SRC, "units[1].mass_kg"), Some(200.0));
        assert_eq!(get_number(SRC, "units.truck.mass_kg"), Some(1000.0));
        let (text, added) = set_number(SRC, "units.dolly.body.length_m", 6.25).unwrap();
        assert!(!added);
        assert_eq!(get_number(&text, "units.dolly.body.length_m"), Some(6.25));
        assert_eq!(get_number(&text, "units.truck.axles[0].x_m"), Some(1.0));
        let (text, added) =
            set_number(SRC, "units.truck.axles[0].roll_centre_height_m", 0.6).unwrap();
        assert!(added);
        assert_eq!(
            get_number(&text, "units.truck.axles[0].roll_centre_height_m"),
            Some(0.6)
        );
    }

    #[test]
    fn a_wrong_key_names_the_nearest_valid_ones() {
        let e = set_number(SRC, "units.dolly.axle[0].x_m", 1.0).unwrap_err();
        assert!(e.message.contains("no `axle`"), "{e}");
        let e = set_number(SRC, "units.lorry.mass_kg", 1.0).unwrap_err();
        assert!(e.to_string().contains("no unit named `lorry`"), "{e}");
        assert!(e.suggestions.iter().any(|s| s.ends_with("mass_kg")), "{e}");
        let e = set_number(SRC, "units.truck.axles[5].x_m", 1.0).unwrap_err();
        assert!(
            e.message.contains("index 5") && e.message.contains("there are 2"),
            "{e}"
        );
        assert!(set_number(SRC, "name", 1.0).is_err());
    }
}
