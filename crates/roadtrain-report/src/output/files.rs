//! Writing results to disk safely (Unix).
//!
//! - A file is written to a hidden temporary file beside the target and renamed into place only
//!   when complete, so a failed run never leaves a half-written file. Only a regular file with
//!   no other hard link is replaced: a directory, device, FIFO, socket or symbolic link at the
//!   path is refused (`docs/output-columns.md`, "Where output goes").
//! - New files get mode 0666 less the umask (0644 under the usual 022), as any program's.
//! - A directory of results (`assess`, `stability`, `sweep`, `compare`) is built in a hidden
//!   sibling and swapped in whole ([`OutDir`]): a reader sees the old directory or the new one,
//!   never a mix. An existing directory is replaced only if roadtrain wrote it (it holds
//!   [`MARKER`]) or it is empty.
//! - SIGINT, SIGTERM and SIGHUP stop new output, wait for the writes in progress to finish,
//!   remove the temporary files and directories, then end the program with status 130
//!   ([`on_signal_clean_up`]). Workers make directories with [`create_dir`], which a signal
//!   stops too.

use std::io::Write;
use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{bail, Context, Result};
use roadtrain::trajectory::Trajectory;

use super::{events_csv, trajectory_csv, Sink};

/// The file roadtrain leaves in every results directory it writes.
pub const MARKER: &str = ".roadtrain";

/// Temporary files and directories being written, removed if a signal ends the program.
static IN_PROGRESS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn track(path: &Path) {
    if let Ok(mut v) = IN_PROGRESS.lock() {
        v.push(path.to_path_buf());
    }
}

fn untrack(path: &Path) {
    if let Ok(mut v) = IN_PROGRESS.lock() {
        v.retain(|p| p != path);
    }
}

/// Set once a signal is being handled: no new output is started.
static STOPPING: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// How many threads are creating, writing or renaming output right now ([`Writing`]).
static WRITING: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

fn stopping() -> bool {
    STOPPING.load(std::sync::atomic::Ordering::SeqCst)
}

/// One thread's piece of output work (a directory made, a file written, a rename) in
/// progress. The signal handler waits until there is none before it removes what is in
/// progress, so no worker recreates a directory or leaves a file behind it after removal.
struct Writing;

impl Writing {
    /// Starts a piece of output work, unless a signal is being handled. The count goes up
    /// before the flag is read: either the handler sees this work, or this work sees the flag.
    fn begin(what: impl FnOnce() -> String) -> Result<Writing> {
        WRITING.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        let work = Writing;
        if stopping() {
            bail!("interrupted: {}", what());
        }
        Ok(work)
    }
}

impl Drop for Writing {
    fn drop(&mut self) {
        WRITING.fetch_sub(1, std::sync::atomic::Ordering::SeqCst);
    }
}

/// How long the signal handler waits for output work in progress to finish (a write of a
/// large table takes well under this).
const STOP_WAIT: std::time::Duration = std::time::Duration::from_secs(10);

/// Installs the handler that, on SIGINT, SIGTERM or SIGHUP, refuses new output work, waits
/// for the work in progress to finish, removes the temporary output, and exits with status
/// 130.
pub fn on_signal_clean_up() {
    let installed = ctrlc::set_handler(|| {
        STOPPING.store(true, std::sync::atomic::Ordering::SeqCst);
        let start = std::time::Instant::now();
        while WRITING.load(std::sync::atomic::Ordering::SeqCst) > 0 && start.elapsed() < STOP_WAIT {
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        if let Ok(v) = IN_PROGRESS.lock() {
            for p in v.iter() {
                // The main thread may be removing the same directory as it unwinds from a
                // refused write: try again until it is gone.
                for _ in 0..50 {
                    let _ = if p.is_dir() {
                        std::fs::remove_dir_all(p)
                    } else {
                        std::fs::remove_file(p)
                    };
                    if std::fs::symlink_metadata(p).is_err() {
                        break;
                    }
                    std::thread::sleep(std::time::Duration::from_millis(2));
                }
            }
        }
        eprintln!("roadtrain: interrupted; temporary output removed");
        std::process::exit(130);
    });
    if let Err(e) = installed {
        eprintln!(
            "warning: no signal handler ({e}): an interrupted run may leave hidden temporary files"
        );
    }
}

/// Once a signal is being handled, waits for the handler to finish its clean-up and end the
/// program (status 130); otherwise returns at once. The main thread calls it before it exits,
/// so that neither a refused write's error (status 1) nor a finished run (0) ends the
/// program while the handler is still removing the temporary output.
pub fn let_an_interrupt_finish() {
    if stopping() {
        loop {
            std::thread::park_timeout(std::time::Duration::from_millis(100));
        }
    }
}

/// Creates the directory `dir` (and its parents) as output work: refused once a signal is
/// being handled, so a worker never recreates a results directory the handler removed.
pub fn create_dir(dir: &Path) -> Result<()> {
    let _work = Writing::begin(|| format!("`{}` not created", dir.display()))?;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create `{}`", dir.display()))
}

/// What kind of thing is at `path`, in words, if it is not a regular file.
fn not_regular(meta: &std::fs::Metadata) -> Option<&'static str> {
    let t = meta.file_type();
    if t.is_file() {
        None
    } else if t.is_symlink() {
        Some("a symbolic link")
    } else if t.is_dir() {
        Some("a directory")
    } else {
        Some("a device, FIFO or socket")
    }
}

/// Refuses to replace anything at `path` but a regular file with a single link.
fn check_replaceable(path: &Path) -> Result<()> {
    match std::fs::symlink_metadata(path) {
        Err(_) => Ok(()),
        Ok(meta) => {
            if let Some(kind) = not_regular(&meta) {
                bail!(
                    "`{}` is {kind}: roadtrain writes only regular files and does not replace anything else",
                    path.display()
                );
            }
            if meta.nlink() > 1 {
                bail!(
                    "`{}` has {} hard links: replacing it would break them; remove it or write elsewhere",
                    path.display(),
                    meta.nlink()
                );
            }
            Ok(())
        }
    }
}

/// Checks, before anything is written, every file a command is about to write as one result:
/// each may be replaced (a regular file with one link, or nothing yet), and no two name the
/// same file (`x.csv` and `./x.csv` are one).
pub fn check_outputs(paths: &[&Path]) -> Result<()> {
    let mut seen: Vec<(PathBuf, &Path)> = Vec::new();
    for &p in paths {
        check_replaceable(p)?;
        let dir = std::fs::canonicalize(parent_of(p)).with_context(|| {
            format!(
                "cannot write `{}`: no directory `{}`",
                p.display(),
                parent_of(p).display()
            )
        })?;
        let name = p
            .file_name()
            .with_context(|| format!("`{}` names no file", p.display()))?;
        let full = dir.join(name);
        if let Some((_, other)) = seen.iter().find(|(q, _)| *q == full) {
            bail!(
                "`{}` and `{}` name the same file: give each output its own",
                other.display(),
                p.display()
            );
        }
        seen.push((full, p));
    }
    Ok(())
}

fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

fn hidden_prefix(path: &Path) -> String {
    let name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    format!(".{name}.")
}

/// Writes `write` into a temporary file beside `path`, then renames it into place.
pub fn write_with(path: &Path, write: impl FnOnce(&mut std::fs::File) -> Result<()>) -> Result<()> {
    let mut staged = Staged::new();
    staged.write(path, write)?;
    staged.commit()
}

/// Files that make one result (a run's CSV, its events, its animation): each is written into
/// a hidden temporary file beside its target ([`Staged::write`]), and [`Staged::commit`]
/// renames them all into place only once every one is written; dropped without a commit (an
/// error, a refusal), none is, and the temporaries are removed.
pub struct Staged {
    files: Vec<(PathBuf, tempfile::NamedTempFile)>,
}

impl Default for Staged {
    fn default() -> Self {
        Self::new()
    }
}

impl Staged {
    /// Nothing written yet.
    pub fn new() -> Self {
        Staged { files: Vec::new() }
    }

    /// Writes `write` into a temporary file for `path` (only a regular file, or nothing, may
    /// be there to replace).
    pub fn write(
        &mut self,
        path: &Path,
        write: impl FnOnce(&mut std::fs::File) -> Result<()>,
    ) -> Result<()> {
        let _work = Writing::begin(|| format!("`{}` not written", path.display()))?;
        check_replaceable(path)?;
        let dir = parent_of(path);
        let mut tmp = tempfile::Builder::new()
            .prefix(&hidden_prefix(path))
            .suffix(".tmp")
            .permissions(std::fs::Permissions::from_mode(0o666))
            .tempfile_in(dir)
            .with_context(|| format!("cannot create a file in `{}`", dir.display()))?;
        track(tmp.path());
        let result = write(tmp.as_file_mut())
            .and_then(|()| Ok(tmp.as_file_mut().flush()?))
            .with_context(|| format!("cannot write `{}`", path.display()));
        if result.is_err() {
            untrack(tmp.path());
            return result;
        }
        self.files.push((path.to_path_buf(), tmp));
        Ok(())
    }

    /// Renames every file written into place, in the order written.
    pub fn commit(mut self) -> Result<()> {
        let _work = Writing::begin(|| "nothing replaced".into())?;
        for (path, tmp) in std::mem::take(&mut self.files) {
            let tmp_path = tmp.path().to_path_buf();
            let persisted = tmp
                .persist(&path)
                .map(|_| ())
                .with_context(|| format!("cannot write `{}`", path.display()));
            untrack(&tmp_path);
            persisted?;
        }
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        for (_, tmp) in &self.files {
            untrack(tmp.path());
        }
    }
}

/// A results directory being built: files go into [`OutDir::path`], a hidden sibling of the
/// target, which [`OutDir::commit`] swaps in for the target. Dropped without a commit, it is
/// removed.
pub struct OutDir {
    target: PathBuf,
    tmp: Option<tempfile::TempDir>,
}

/// Refuses `target` as a results directory if it is something other than a directory, or a
/// directory roadtrain did not write that is not empty.
fn refuse_foreign(target: &Path) -> Result<()> {
    if let Ok(meta) = std::fs::symlink_metadata(target) {
        if !meta.file_type().is_dir() {
            bail!(
                "`{}` exists and is not a directory: choose another --out",
                target.display()
            );
        }
        let ours = target.join(MARKER).is_file();
        let empty = std::fs::read_dir(target)
            .with_context(|| format!("cannot read `{}`", target.display()))?
            .next()
            .is_none();
        if !ours && !empty {
            bail!(
                "`{}` is a directory roadtrain did not write (it has no {MARKER} file) and is not empty: choose another --out, or empty it",
                target.display()
            );
        }
    }
    Ok(())
}

impl OutDir {
    /// Starts a results directory at `target`: refused if `target` is something other than a
    /// directory, or a directory roadtrain did not write that is not empty.
    pub fn create(target: &Path) -> Result<Self> {
        // `sub/.` and `sub/` are `sub` (the swap renames onto the name, which `.` is not).
        let target: PathBuf = target.components().collect();
        if target.file_name().is_none() {
            bail!(
                "`{}` names no directory of its own: give --out a name (e.g. `results`)",
                target.display()
            );
        }
        let target = target.as_path();
        let _work = Writing::begin(|| format!("`{}` not written", target.display()))?;
        refuse_foreign(target)?;
        let parent = parent_of(target);
        std::fs::create_dir_all(parent)
            .with_context(|| format!("cannot create `{}`", parent.display()))?;
        let tmp = tempfile::Builder::new()
            .prefix(&hidden_prefix(target))
            .suffix(".tmp")
            .permissions(std::fs::Permissions::from_mode(0o777))
            .tempdir_in(parent)
            .with_context(|| format!("cannot create a directory in `{}`", parent.display()))?;
        track(tmp.path());
        Ok(OutDir {
            target: target.to_path_buf(),
            tmp: Some(tmp),
        })
    }

    /// Where to write the directory's files.
    pub fn path(&self) -> &Path {
        self.tmp.as_ref().map_or(&self.target, |t| t.path())
    }

    /// Swaps the finished directory in for the target (the old one, if any, is removed).
    pub fn commit(mut self) -> Result<()> {
        let _work = Writing::begin(|| format!("`{}` not replaced", self.target.display()))?;
        // Checked again: a file saved meanwhile into the empty directory given is not ours to
        // delete (the result is dropped instead, with the reason).
        refuse_foreign(&self.target).context("the results were not written")?;
        let tmp = self.tmp.take().expect("not yet committed");
        write_text(&tmp.path().join(MARKER), "written by roadtrain\n")?;
        let built = tmp.keep();
        let old = if self.target.exists() {
            let old = parent_of(&self.target).join(format!(
                "{}old-{}",
                hidden_prefix(&self.target),
                std::process::id()
            ));
            std::fs::rename(&self.target, &old)
                .with_context(|| format!("cannot replace `{}`", self.target.display()))?;
            Some(old)
        } else {
            None
        };
        let swapped = std::fs::rename(&built, &self.target)
            .with_context(|| format!("cannot write `{}`", self.target.display()));
        untrack(&built);
        if swapped.is_err() {
            // Put the old directory back: a failed swap leaves what was there.
            let _ = std::fs::remove_dir_all(&built);
            if let Some(old) = &old {
                let _ = std::fs::rename(old, &self.target);
            }
        }
        swapped?;
        if let Some(old) = old {
            std::fs::remove_dir_all(&old)
                .with_context(|| format!("cannot remove the old `{}`", old.display()))?;
        }
        Ok(())
    }
}

impl Drop for OutDir {
    fn drop(&mut self) {
        if let Some(t) = &self.tmp {
            untrack(t.path());
        }
    }
}

/// A results directory on disk as a [`Sink`]: each file is written safely ([`write_with`]),
/// a sub-folder made as needed ([`create_dir`]).
pub struct Dir<'a>(pub &'a Path);

impl Sink for Dir<'_> {
    fn put(&self, name: &str, write: &mut dyn FnMut(&mut dyn Write) -> Result<()>) -> Result<()> {
        let path = self.0.join(name);
        if let Some(parent) = Path::new(name)
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
        {
            create_dir(&self.0.join(parent))?;
        }
        write_with(&path, |file| write(file))
    }
}

/// Writes the trajectory as CSV ([`trajectory_csv`]) to `path`, safely.
pub fn write_csv(path: &Path, trajectory: &Trajectory) -> Result<()> {
    write_with(path, |file| trajectory_csv(file, trajectory))
}

/// Writes a text file safely.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    write_with(path, |file| {
        file.write_all(text.as_bytes())?;
        Ok(())
    })
}

/// Writes the run's events ([`events_csv`]) to `path`, safely.
pub fn write_events(path: &Path, trajectory: &Trajectory) -> Result<()> {
    write_with(path, |file| events_csv(file, trajectory))
}

#[cfg(test)]
mod tests {
    use super::{write_text, OutDir, Staged};

    #[test]
    fn a_staged_result_replaces_all_its_files_or_none() {
        let dir = tempfile::tempdir().unwrap();
        let (csv, events) = (
            dir.path().join("run.csv"),
            dir.path().join("run.events.csv"),
        );
        std::fs::write(&csv, "old run").unwrap();
        std::fs::write(&events, "old events").unwrap();
        let listing = || {
            let mut names: Vec<String> = std::fs::read_dir(dir.path())
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            names.sort();
            names
        };
        // The second file fails: neither is replaced, no temporary is left.
        let mut staged = Staged::new();
        staged
            .write(&csv, |f| Ok(std::io::Write::write_all(f, b"new run")?))
            .unwrap();
        let e = staged
            .write(&events, |_| anyhow::bail!("the disk is full"))
            .unwrap_err();
        assert!(format!("{e:#}").contains("the disk is full"), "{e:#}");
        drop(staged);
        assert_eq!(std::fs::read_to_string(&csv).unwrap(), "old run");
        assert_eq!(std::fs::read_to_string(&events).unwrap(), "old events");
        assert_eq!(listing(), ["run.csv", "run.events.csv"]);
        // Both written: both replaced on commit, not before.
        let mut staged = Staged::new();
        for (path, text) in [(&csv, "new run"), (&events, "new events")] {
            staged
                .write(path, |f| Ok(std::io::Write::write_all(f, text.as_bytes())?))
                .unwrap();
        }
        assert_eq!(std::fs::read_to_string(&csv).unwrap(), "old run");
        staged.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&csv).unwrap(), "new run");
        assert_eq!(std::fs::read_to_string(&events).unwrap(), "new events");
        assert_eq!(listing(), ["run.csv", "run.events.csv"]);
    }

    #[test]
    fn a_directory_swap_keeps_what_it_did_not_write_and_takes_dot_names() {
        let dir = tempfile::tempdir().unwrap();
        // An empty directory given as --out, into which a file is saved during the run: the
        // commit refuses rather than delete it.
        let target = dir.path().join("empty");
        std::fs::create_dir(&target).unwrap();
        let out = OutDir::create(&target).unwrap();
        write_text(&out.path().join("result.txt"), "ours").unwrap();
        std::fs::write(target.join("notes.txt"), "theirs").unwrap();
        let e = out.commit().unwrap_err();
        assert!(format!("{e:#}").contains("did not write"), "{e:#}");
        assert_eq!(
            std::fs::read_to_string(target.join("notes.txt")).unwrap(),
            "theirs"
        );
        assert!(!target.join("result.txt").exists());
        let left: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(
            left,
            vec![std::ffi::OsString::from("empty")],
            "no temporary left"
        );
        // `sub/.` is `sub`.
        let out = OutDir::create(&dir.path().join("sub/.")).unwrap();
        write_text(&out.path().join("r.txt"), "x").unwrap();
        out.commit().unwrap();
        assert!(dir.path().join("sub/r.txt").is_file());
    }
}
