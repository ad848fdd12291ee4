//! Where results go, and how they are written.
//!
//! - [`Sink`]: a destination for a result's files by name — a directory on disk
//!   ([`files::Dir`], written safely as [`files`] describes) or memory ([`Memory`], the web
//!   page's, which offers the files as downloads). The assessment, the stability study and a
//!   drive write through one, so every face gets the same bytes.
//! - The formats every destination shares: a trajectory's numbers as CSV ([`NumberCsv`],
//!   [`trajectory_csv`]) and its events ([`events_csv`]).

use std::io::Write;
use std::sync::Mutex;

use anyhow::Result;
use roadtrain::trajectory::Trajectory;

#[cfg(unix)]
pub mod files;
#[cfg(unix)]
pub use files::*;

/// A destination for a result's files, each given by its name relative to the result (`a/b.svg`
/// for a file in a sub-folder). Shared by the workers of a run, so it is `Sync`.
pub trait Sink: Sync {
    /// Writes the file `name` whole by `write`, or (on an error) not at all.
    fn put(&self, name: &str, write: &mut dyn FnMut(&mut dyn Write) -> Result<()>) -> Result<()>;

    /// Writes the text file `name`.
    fn text(&self, name: &str, text: &str) -> Result<()> {
        self.put(name, &mut |w| Ok(w.write_all(text.as_bytes())?))
    }

    /// Writes `trajectory` as the CSV file `name` ([`trajectory_csv`]).
    fn csv(&self, name: &str, trajectory: &Trajectory) -> Result<()> {
        self.put(name, &mut |w| trajectory_csv(w, trajectory))
    }

    /// Writes the trajectory's events as the CSV file `name` ([`events_csv`]).
    fn events(&self, name: &str, trajectory: &Trajectory) -> Result<()> {
        self.put(name, &mut |w| events_csv(w, trajectory))
    }
}

/// Files kept in memory, in the order written (a name written again replaces its bytes in
/// place): the web page's result, offered as downloads.
#[derive(Default)]
pub struct Memory {
    files: Mutex<Vec<(String, Vec<u8>)>>,
}

impl Memory {
    /// No files yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// The files written, as (name, bytes), in the order first written.
    pub fn into_files(self) -> Vec<(String, Vec<u8>)> {
        self.files.into_inner().unwrap_or_else(|e| e.into_inner())
    }
}

impl Sink for Memory {
    fn put(&self, name: &str, write: &mut dyn FnMut(&mut dyn Write) -> Result<()>) -> Result<()> {
        let mut bytes = Vec::new();
        write(&mut bytes)?;
        let mut files = self.files.lock().unwrap_or_else(|e| e.into_inner());
        match files.iter_mut().find(|(n, _)| n == name) {
            Some((_, old)) => *old = bytes,
            None => files.push((name.to_string(), bytes)),
        }
        Ok(())
    }
}

/// A CSV of numbers: a header line of column names, then one line per row, each number in the
/// shortest form that reads back bit-identical (Ryū: `0.1`, `1.0`, `1e-7`, `NaN`). The header
/// goes through the csv crate, which quotes a name where it must; numbers never need quoting,
/// so each row is built in one reused buffer and written with one call: the bytes the csv
/// crate writes, a fifth faster (docs/performance.md, `output/csv_all_232_columns`).
pub struct NumberCsv<W: Write> {
    out: W,
    line: Vec<u8>,
    ryu: ryu::Buffer,
}

impl<W: Write> NumberCsv<W> {
    /// Writes the header line of `names` to `out`.
    pub fn new<'a>(mut out: W, names: impl IntoIterator<Item = &'a str>) -> Result<Self> {
        let mut header = csv::Writer::from_writer(Vec::new());
        header.write_record(names)?;
        out.write_all(&header.into_inner().map_err(|e| anyhow::anyhow!("{e}"))?)?;
        Ok(NumberCsv {
            out,
            line: Vec::new(),
            ryu: ryu::Buffer::new(),
        })
    }

    /// Writes one row (no allocation once the buffer has grown to a row's length).
    pub fn row(&mut self, values: impl IntoIterator<Item = f64>) -> std::io::Result<()> {
        self.line.clear();
        for (k, v) in values.into_iter().enumerate() {
            if k > 0 {
                self.line.push(b',');
            }
            self.line.extend_from_slice(self.ryu.format(v).as_bytes());
        }
        self.line.push(b'\n');
        self.out.write_all(&self.line)
    }

    /// Flushes the writer underneath.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}

/// The trajectory as CSV into `out`: one header line of column names (units in the names), one
/// row per sample; numbers in the shortest form that reads back bit-identical.
pub fn trajectory_csv(out: impl Write, trajectory: &Trajectory) -> Result<()> {
    let mut w = NumberCsv::new(
        std::io::BufWriter::new(out),
        trajectory.columns.iter().map(|c| c.name.as_str()),
    )?;
    for k in 0..trajectory.len() {
        w.row(trajectory.columns.iter().map(|c| c.values[k]))?;
    }
    w.flush()?;
    Ok(())
}

/// `run.csv` → `run.events.csv`.
pub fn events_path(out: &std::path::Path) -> std::path::PathBuf {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    out.with_file_name(format!("{stem}.events.csv"))
}

/// The run's events as CSV into `out` (time and what happened, the stop reason last).
pub fn events_csv(out: impl Write, trajectory: &Trajectory) -> Result<()> {
    let mut w = csv::Writer::from_writer(std::io::BufWriter::new(out));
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
}

#[cfg(test)]
mod tests {
    use super::{Memory, NumberCsv, Sink};

    #[test]
    fn memory_keeps_each_name_once_in_the_order_first_written_and_drops_a_failed_file() {
        let m = Memory::new();
        m.text("a.txt", "one").unwrap();
        m.text("b/c.txt", "two").unwrap();
        m.text("a.txt", "three").unwrap();
        assert!(m.put("d.txt", &mut |_| anyhow::bail!("refused")).is_err());
        let files = m.into_files();
        assert_eq!(
            files,
            [
                ("a.txt".to_string(), b"three".to_vec()),
                ("b/c.txt".to_string(), b"two".to_vec())
            ]
        );
    }

    #[test]
    fn number_rows_are_the_bytes_the_csv_crate_writes() {
        // Names that need quoting, and numbers at every edge Ryū formats: signed zero,
        // subnormals, the extremes, integers, non-finite values.
        let names = ["t_s", "a,b", "say \"x\"", "plain"];
        let rows = [
            [0.0, -0.0, 0.1, 1.0],
            [f64::MIN_POSITIVE / 3.0, f64::MAX, f64::MIN, 1e-7],
            [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 123456789.0],
            [-2.5e-300, 1e21, 0.30000000000000004, 5e-324],
        ];
        let mut reference = csv::Writer::from_writer(Vec::new());
        reference.write_record(names).unwrap();
        let mut buf = ryu::Buffer::new();
        for row in &rows {
            for v in row {
                reference.write_field(buf.format(*v)).unwrap();
            }
            reference.write_record(None::<&[u8]>).unwrap();
        }
        let reference = reference.into_inner().unwrap();
        let mut ours = NumberCsv::new(Vec::new(), names).unwrap();
        for row in &rows {
            ours.row(row.iter().copied()).unwrap();
        }
        assert_eq!(
            String::from_utf8(ours.out).unwrap(),
            String::from_utf8(reference).unwrap()
        );
    }
}
