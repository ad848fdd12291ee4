//! Writing results: to a temporary file beside the target, renamed into place only when
//! complete, so a failed run never leaves a half-written file.

use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};
use roadtrain::trajectory::Trajectory;

/// Writes the trajectory as CSV: one header line of column names (units in the names), one
/// row per sample; numbers in the shortest form that reads back bit-identical.
pub fn write_csv(path: &Path, trajectory: &Trajectory) -> Result<()> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::NamedTempFile::new_in(dir)
        .with_context(|| format!("cannot create a file in `{}`", dir.display()))?;
    {
        let mut w = csv::Writer::from_writer(std::io::BufWriter::new(tmp.as_file_mut()));
        w.write_record(trajectory.columns.iter().map(|c| c.name.as_str()))?;
        let mut row = Vec::with_capacity(trajectory.columns.len());
        for k in 0..trajectory.len() {
            row.clear();
            row.extend(trajectory.columns.iter().map(|c| c.values[k].to_string()));
            w.write_record(&row)?;
        }
        w.flush()?;
    }
    tmp.as_file_mut().flush()?;
    tmp.persist(path)
        .with_context(|| format!("cannot write `{}`", path.display()))?;
    Ok(())
}
