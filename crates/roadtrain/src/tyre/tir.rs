//! Reader of Tyre Property Files (`.tir`, the TNO/ADAMS "TeimOrbit" format): `[SECTION]`
//! headers, `KEY = value` lines, comments after `$` or `!`, and table sections (`[SHAPE]`,
//! `[BOTTOMING_CURVE]`, …) whose rows are numbers. Values with a dimension are converted to SI
//! by the `[UNITS]` section.

// Input-driven code: no indexing that can panic on any input (fuzzed: fuzz/).
#![deny(clippy::indexing_slicing)]

use crate::number::clip;
use std::collections::BTreeMap;

/// A value of a `.tir` key.
#[derive(Debug, Clone, PartialEq)]
pub enum TirValue {
    /// A number (converted to SI where the key has a dimension).
    Number(f64),
    /// A quoted string.
    Text(String),
}

/// A parsed `.tir` file: section → key → (value, line number).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TirFile {
    /// Keys by section, both upper case.
    pub sections: BTreeMap<String, BTreeMap<String, (TirValue, usize)>>,
}

/// A problem with a `.tir` file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{message}", line.map(|l| format!("line {l}: ")).unwrap_or_default())]
pub struct TirError {
    /// 1-based line, where the problem has one.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

fn err(line: usize, message: String) -> TirError {
    TirError {
        line: Some(line),
        message,
    }
}

/// Sections whose lines are table rows, not keys.
const TABLE_SECTIONS: [&str; 4] = [
    "SHAPE",
    "BOTTOMING_CURVE",
    "LOADED_RADIUS",
    "DEFLECTION_LOAD_CURVE",
];

/// The physical dimension of a key, as powers of (length, force, angle, mass, time).
fn dimension(key: &str) -> [i32; 5] {
    match key {
        "FNOMIN" | "FZMIN" | "FZMAX" => [0, 1, 0, 0, 0],
        "UNLOADED_RADIUS" | "WIDTH" | "RIM_RADIUS" | "RIM_WIDTH" => [1, 0, 0, 0, 0],
        "VERTICAL_STIFFNESS" => [-1, 1, 0, 0, 0],
        "VERTICAL_DAMPING" => [-1, 1, 0, 0, 1],
        "LONGVL" | "VXLOW" => [1, 0, 0, 0, -1],
        "ALPMIN" | "ALPMAX" | "CAMMIN" | "CAMMAX" => [0, 0, 1, 0, 0],
        "MASS" => [0, 0, 0, 1, 0],
        _ => [0; 5],
    }
}

fn unit_factor(kind: &str, name: &str) -> Option<f64> {
    let n = name.to_ascii_lowercase();
    Some(match (kind, n.as_str()) {
        ("LENGTH", "meter" | "metre" | "m") => 1.0,
        ("LENGTH", "millimeter" | "millimetre" | "mm") => 1e-3,
        ("LENGTH", "centimeter" | "centimetre" | "cm") => 1e-2,
        ("LENGTH", "inch" | "in") => 0.0254,
        ("LENGTH", "foot" | "ft") => 0.3048,
        ("FORCE", "newton" | "n") => 1.0,
        ("FORCE", "kilonewton" | "kn") => 1e3,
        ("FORCE", "pound_force" | "lbf" | "poundforce") => 4.448_221_615_260_5,
        ("FORCE", "kilogram_force" | "kgf") => 9.806_65,
        ("ANGLE", "radian" | "radians" | "rad") => 1.0,
        ("ANGLE", "degree" | "degrees" | "deg") => std::f64::consts::PI / 180.0,
        ("MASS", "kg" | "kilogram") => 1.0,
        ("MASS", "gram" | "g") => 1e-3,
        ("MASS", "tonne" | "t") => 1e3,
        ("MASS", "pound_mass" | "lbm") => 0.453_592_37,
        ("TIME", "second" | "s" | "sec") => 1.0,
        ("TIME", "millisecond" | "ms") => 1e-3,
        ("TIME", "minute" | "min") => 60.0,
        ("TIME", "hour" | "h") => 3600.0,
        _ => return None,
    })
}

impl TirFile {
    /// Parses the text of a `.tir` file.
    pub fn parse(src: &str) -> Result<TirFile, TirError> {
        let src = src.strip_prefix('\u{feff}').unwrap_or(src);
        if let Some(at) = src.find('\0') {
            let line = src[..at].matches('\n').count() + 1;
            return Err(err(
                line,
                format!("a NUL byte at byte {at}: this is not a text file"),
            ));
        }
        let mut file = TirFile::default();
        let mut section: Option<String> = None;
        for (k, raw) in src.lines().enumerate() {
            let line = k + 1;
            let text = strip_comment(raw).trim();
            if text.is_empty() {
                continue;
            }
            if let Some(rest) = text.strip_prefix('[') {
                let name = rest
                    .strip_suffix(']')
                    .ok_or_else(|| err(line, format!("section header `{text}` lacks its `]`")))?
                    .trim()
                    .to_ascii_uppercase();
                file.sections.entry(name.clone()).or_default();
                section = Some(name);
                continue;
            }
            let Some(sec) = section.as_deref() else {
                // The text itself is not echoed: a file that does not start as a .tir file
                // may be any file a vehicle text names (its content is not the user's input).
                return Err(err(
                    line,
                    "text before any [SECTION] header: this is not a tyre property (.tir) file"
                        .into(),
                ));
            };
            if TABLE_SECTIONS.contains(&sec) {
                if text.starts_with('{')
                    || text.split_whitespace().all(|t| t.parse::<f64>().is_ok())
                {
                    continue;
                }
                return Err(err(
                    line,
                    format!("[{sec}] row `{text}` is not a row of numbers"),
                ));
            }
            let (key, value) = text.split_once('=').ok_or_else(|| {
                err(
                    line,
                    format!("expected `KEY = value` in [{sec}], found `{text}`"),
                )
            })?;
            let key = key.trim().to_ascii_uppercase();
            if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(err(line, format!("`{}` is not a valid key name", key)));
            }
            let value = value.trim();
            let value = if let Some(q) = value.strip_prefix('\'') {
                let s = q
                    .strip_suffix('\'')
                    .ok_or_else(|| err(line, format!("{key}: unterminated string {value}")))?;
                TirValue::Text(s.to_string())
            } else {
                let x = value.parse::<f64>().map_err(|_| {
                    err(
                        line,
                        format!(
                            "{key} = `{}` is neither a number nor a quoted string",
                            clip(value, 40)
                        ),
                    )
                })?;
                if !x.is_finite() {
                    return Err(err(
                        line,
                        format!("{key} = {value}: must be a finite number"),
                    ));
                }
                TirValue::Number(x)
            };
            file.sections
                .get_mut(sec)
                .expect("section exists")
                .insert(key, (value, line));
        }
        file.apply_units()?;
        Ok(file)
    }

    /// Converts dimensioned numbers to SI using `[UNITS]` (default: SI).
    fn apply_units(&mut self) -> Result<(), TirError> {
        let mut factors = [1.0; 5];
        if let Some(units) = self.sections.get("UNITS") {
            for (factor, kind) in factors
                .iter_mut()
                .zip(["LENGTH", "FORCE", "ANGLE", "MASS", "TIME"].iter())
            {
                if let Some((v, line)) = units.get(*kind) {
                    let TirValue::Text(name) = v else {
                        return Err(err(
                            *line,
                            format!("[UNITS] {kind} must be a quoted unit name"),
                        ));
                    };
                    *factor = unit_factor(kind, name).ok_or_else(|| {
                        err(
                            *line,
                            format!(
                                "[UNITS] {kind} = '{}' is not a unit this reader knows",
                                clip(name, 40)
                            ),
                        )
                    })?;
                }
            }
        }
        for (name, keys) in self.sections.iter_mut() {
            if name == "UNITS" {
                continue;
            }
            for (key, (value, _)) in keys.iter_mut() {
                if let TirValue::Number(x) = value {
                    let d = dimension(key);
                    *x *= factors
                        .iter()
                        .zip(d)
                        .map(|(f, p)| f.powi(p))
                        .product::<f64>();
                }
            }
        }
        Ok(())
    }

    /// Line of `key` in the file.
    pub fn line(&self, key: &str) -> Option<usize> {
        self.sections.values().find_map(|s| s.get(key).map(|v| v.1))
    }

    /// A number anywhere in the file (keys are unique across the sections MF uses).
    pub fn number(&self, key: &str) -> Option<f64> {
        self.sections.values().find_map(|s| match s.get(key) {
            Some((TirValue::Number(x), _)) => Some(*x),
            _ => None,
        })
    }

    /// A string anywhere in the file.
    pub fn text(&self, key: &str) -> Option<&str> {
        self.sections.values().find_map(|s| match s.get(key) {
            Some((TirValue::Text(x), _)) => Some(x.as_str()),
            _ => None,
        })
    }
}

/// Drops a trailing `$` or `!` comment outside quotes.
fn strip_comment(line: &str) -> &str {
    let mut quoted = false;
    for (i, c) in line.char_indices() {
        match c {
            '\'' => quoted = !quoted,
            '$' | '!' if !quoted => return &line[..i],
            _ => {}
        }
    }
    line
}

#[cfg(test)]
#[allow(clippy::indexing_slicing)]
mod tests {
    use super::*;

    #[test]
    fn reads_keys_tables_and_comments() {
        let f = TirFile::parse(
            "!header\n[MODEL]\nPROPERTY_FILE_FORMAT = 'MF_05' $c\n[SHAPE]\n 1.0 0.2\n[VERTICAL]\nFNOMIN = 4.5 $kN\n",
        )
        .unwrap();
        assert_eq!(f.text("PROPERTY_FILE_FORMAT"), Some("MF_05"));
        assert_eq!(f.number("FNOMIN"), Some(4.5));
    }

    #[test]
    fn units_convert_dimensioned_keys_only() {
        let f = TirFile::parse(
            "[UNITS]\nLENGTH = 'mm'\nFORCE = 'kN'\n[VERTICAL]\nFNOMIN = 30\nVERTICAL_STIFFNESS = 0.85\n[DIMENSION]\nUNLOADED_RADIUS = 499\n[LATERAL_COEFFICIENTS]\nPKY1 = -9.5\n",
        )
        .unwrap();
        assert_eq!(f.number("FNOMIN"), Some(30_000.0));
        assert!((f.number("UNLOADED_RADIUS").unwrap() - 0.499).abs() < 1e-15);
        assert!((f.number("VERTICAL_STIFFNESS").unwrap() - 850_000.0).abs() < 1e-6);
        assert_eq!(f.number("PKY1"), Some(-9.5));
    }

    #[test]
    fn malformed_lines_name_their_line() {
        let e = TirFile::parse("[MODEL]\nFITTYP = 5\nPKY1 -9.5\n").unwrap_err();
        assert_eq!(e.line, Some(3));
        assert!(
            e.to_string().starts_with("line 3: expected `KEY = value`"),
            "{e}"
        );
        let e = TirFile::parse("[MODEL]\nFITTYP = five\n").unwrap_err();
        assert_eq!(e.line, Some(2));
        let e = TirFile::parse("[UNITS]\nLENGTH = 'furlong'\n").unwrap_err();
        assert!(e.to_string().contains("furlong"), "{e}");
        // A file that is not a .tir file (a password file a tampered vehicle text names): its
        // first line is not echoed.
        let e = TirFile::parse("root:$6$secret:19000:0:99999:7:::\n").unwrap_err();
        assert!(
            !e.to_string().contains("secret") && e.to_string().contains("not a tyre property"),
            "{e}"
        );
    }
}
