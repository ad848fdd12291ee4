//! Writing results: to a temporary file beside the target, renamed into place only when
//! complete, so a failed run never leaves a half-written file.

use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};
use roadtrain::trajectory::Trajectory;

/// Writes `write` into a temporary file beside `path`, then renames it into place.
pub fn write_with(path: &Path, write: impl FnOnce(&mut std::fs::File) -> Result<()>) -> Result<()> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::NamedTempFile::new_in(dir)
        .with_context(|| format!("cannot create a file in `{}`", dir.display()))?;
    write(tmp.as_file_mut())?;
    tmp.as_file_mut().flush()?;
    tmp.persist(path)
        .with_context(|| format!("cannot write `{}`", path.display()))?;
    Ok(())
}

/// Writes the trajectory as CSV: one header line of column names (units in the names), one
/// row per sample; numbers in the shortest form that reads back bit-identical.
pub fn write_csv(path: &Path, trajectory: &Trajectory) -> Result<()> {
    write_with(path, |file| {
        let mut w = csv::Writer::from_writer(std::io::BufWriter::new(file));
        w.write_record(trajectory.columns.iter().map(|c| c.name.as_str()))?;
        let mut row = Vec::with_capacity(trajectory.columns.len());
        for k in 0..trajectory.len() {
            row.clear();
            row.extend(trajectory.columns.iter().map(|c| c.values[k].to_string()));
            w.write_record(&row)?;
        }
        w.flush()?;
        Ok(())
    })
}

/// Writes a text file atomically.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    write_with(path, |file| {
        file.write_all(text.as_bytes())?;
        Ok(())
    })
}

/// `run.csv` → `run.events.csv`.
pub fn events_path(out: &Path) -> std::path::PathBuf {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    out.with_file_name(format!("{stem}.events.csv"))
}

/// Writes the run's events (time and what happened, the stop reason last) as CSV.
pub fn write_events(path: &Path, trajectory: &Trajectory) -> Result<()> {
    write_with(path, |file| {
        let mut w = csv::Writer::from_writer(std::io::BufWriter::new(file));
        w.write_record(["t_s", "event"])?;
        for e in &trajectory.events {
            w.write_record([e.time.to_string(), e.what.clone()])?;
        }
        if trajectory
            .events
            .iter()
            .all(|e| e.time != trajectory.stop_time)
        {
            w.write_record([
                trajectory.stop_time.to_string(),
                trajectory.stop.to_string(),
            ])?;
        }
        w.flush()?;
        Ok(())
    })
}
