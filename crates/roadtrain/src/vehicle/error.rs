//! What is wrong with a vehicle file: one problem ([`VehicleError`], `file:line: path = value:
//! rule`) and all of them ([`VehicleErrors`]).

use std::fmt;

/// One problem with a vehicle file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct VehicleError {
    /// File name as given by the caller.
    pub file: String,
    /// 1-based line of the offending key, if known.
    pub line: Option<usize>,
    /// 1-based column, given for syntax and type errors.
    pub column: Option<usize>,
    /// Field path, e.g. `units[1].axles[0].x_m` (empty for the whole file).
    pub path: String,
    /// What is wrong, with the value where there is one.
    pub message: String,
}

impl fmt::Display for VehicleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(col) = self.column {
                write!(f, ":{col}")?;
            }
        }
        if self.path.is_empty() {
            write!(f, ": {}", self.message)
        } else {
            write!(f, ": {}{}", self.path, self.message)
        }
    }
}

/// All the problems found in one vehicle file.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct VehicleErrors(pub Vec<VehicleError>);

impl fmt::Display for VehicleErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, e) in self.0.iter().enumerate() {
            if k > 0 {
                writeln!(f)?;
            }
            write!(f, "{e}")?;
        }
        Ok(())
    }
}
