//! TOML text to the file format's [`VehicleSpec`], and the lines of keys for messages.

use toml::de::{DeTable, DeValue};

use crate::vehicle::error::{VehicleError, VehicleErrors};
use crate::vehicle::spec::VehicleSpec;

pub(super) fn parse(src: &str, file: &str) -> Result<VehicleSpec, VehicleErrors> {
    let located = |span: Option<std::ops::Range<usize>>, path: String, message: String| {
        let (line, column) = match span {
            Some(s) => {
                let (l, c) = line_col(src, s.start);
                (Some(l), Some(c))
            }
            None => (None, None),
        };
        VehicleErrors(vec![VehicleError {
            file: file.to_string(),
            line,
            column,
            path,
            message,
        }])
    };
    let de = toml::de::Deserializer::parse(src)
        .map_err(|e| located(e.span(), String::new(), e.message().to_string()))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let path = if path == "." { String::new() } else { path };
        let inner = e.into_inner();
        let sep = if path.is_empty() { "" } else { ": " };
        located(inner.span(), path, format!("{sep}{}", inner.message()))
    })
}

/// 1-based line and column of byte offset `at`.
pub(super) fn line_col(src: &str, at: usize) -> (usize, usize) {
    let before = &src[..at.min(src.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map_or(0, |p| p + 1) + 1;
    (line, column)
}

/// Line of the key at `path` (`units[1].axles[0].x_m`), or of the deepest part that exists.
pub(super) fn line_of(src: &str, path: &str) -> Option<usize> {
    let doc = DeTable::parse(src).ok()?;
    let mut table: &DeTable = doc.get_ref();
    let mut best: Option<usize> = None;
    for part in path.split('.') {
        let (key, index) = match part.split_once('[') {
            Some((k, rest)) => (k, rest.trim_end_matches(']').parse::<usize>().ok()),
            None => (part, None),
        };
        let (k, v) = table.get_key_value(key)?;
        best = Some(line_col(src, k.span().start).0);
        let mut value = v.get_ref();
        if let Some(i) = index {
            let DeValue::Array(items) = value else {
                return best;
            };
            let item = items.get(i)?;
            best = Some(line_col(src, item.span().start).0);
            value = item.get_ref();
        }
        match value {
            DeValue::Table(t) => table = t,
            _ => return best,
        }
    }
    best
}
