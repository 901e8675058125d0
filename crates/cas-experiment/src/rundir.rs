//! The runner's own files of a run directory: `manifest.json`, `config.ron`, `inputs/`, and the
//! helpers around them (UTC timestamps with jiff, the binary's provenance, atomic writes, the overwrite
//! guard, the directory's lock, the record of an interrupted run).

use std::fs::{self, TryLockError};
use std::io::{Read as _, Seek as _, Write as _};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, PoisonError};

use serde::Serialize;

/// Why a run directory could not be prepared or written.
#[derive(Debug, thiserror::Error)]
pub enum RunDirError {
    /// The directory exists and is not empty, and `--force` was not given.
    #[error(
        "{} already exists and is not empty; pass --force to overwrite it, or choose another --out",
        .0.display()
    )]
    Exists(PathBuf),
    /// `--force` on a directory that is not a run directory: it is never emptied.
    #[error(
        "{} is not a cas run directory (it has no manifest.json, config.ron or sweep.ron), so \
         --force will not empty it; choose an empty or new --out, or remove its contents yourself",
        .0.display()
    )]
    NotARunDir(PathBuf),
    /// `--force` on `/`, the home directory or a directory holding the working directory.
    #[error(
        "{} is {what}; --force never empties it, choose another --out",
        dir.display()
    )]
    Protected {
        /// The directory.
        dir: PathBuf,
        /// Which protected directory it is.
        what: &'static str,
    },
    /// Another process holds the run directory's (or the trial's) lock.
    #[error("{what} {} is in use by {holder}; wait for it to finish, or stop it first", dir.display())]
    InUse {
        /// "run directory", or "trial K of run directory".
        what: String,
        /// The run directory.
        dir: PathBuf,
        /// "PID 1234", "PIDs 12, 34 (--only-trial processes)" or "another process".
        holder: String,
    },
    /// A file system operation failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The path involved.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}

pub(crate) fn io(path: &Path) -> impl FnOnce(std::io::Error) -> RunDirError + '_ {
    move |source| RunDirError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `bytes` to `path` atomically ([`cas_report::write_atomic`]: a temporary file
/// `.NAME.PID-K.tmp` beside it, synced and renamed; removed again if anything fails).
///
/// # Errors
/// [`RunDirError::Io`].
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RunDirError> {
    cas_report::write_atomic(path, bytes).map_err(|(path, source)| RunDirError::Io { path, source })
}

/// The files that make a directory a `cas` run directory (or a sweep directory), which
/// `--force` may empty.
pub const RUN_DIR_MARKERS: [&str; 3] = ["manifest.json", "config.ron", "sweep.ron"];

/// The name of a run directory's lock file.
pub const LOCK_FILE: &str = ".lock";

/// Whether `name` is one of a run directory's lock files (its own, or a trial's).
pub fn is_lock_file(name: &str) -> bool {
    name == LOCK_FILE || (name.starts_with(".trial-") && name.ends_with(".lock"))
}

/// The entries of `dir` other than its lock file.
fn contents(dir: &Path) -> Result<Vec<fs::DirEntry>, RunDirError> {
    let mut out = Vec::new();
    for entry in fs::read_dir(dir).map_err(io(dir))? {
        let entry = entry.map_err(io(dir))?;
        if !is_lock_file(&entry.file_name().to_string_lossy()) {
            out.push(entry);
        }
    }
    Ok(out)
}

/// Refuses to empty `dir` unless it is a run directory and not `/`, the home directory or the
/// working directory (or a directory holding it).
fn check_force(dir: &Path) -> Result<(), RunDirError> {
    let canonical = dir.canonicalize().map_err(io(dir))?;
    let protected = |what| RunDirError::Protected {
        dir: dir.to_path_buf(),
        what,
    };
    if canonical.parent().is_none() {
        return Err(protected("the root directory"));
    }
    let home = std::env::var_os("HOME").and_then(|h| PathBuf::from(h).canonicalize().ok());
    if home.as_deref() == Some(canonical.as_path()) {
        return Err(protected("the home directory"));
    }
    if let Ok(cwd) = std::env::current_dir().and_then(|d| d.canonicalize()) {
        if cwd == canonical {
            return Err(protected("the working directory"));
        }
        if cwd.starts_with(&canonical) {
            return Err(protected("a directory holding the working directory"));
        }
    }
    if !RUN_DIR_MARKERS.iter().any(|m| dir.join(m).is_file()) {
        return Err(RunDirError::NotARunDir(dir.to_path_buf()));
    }
    Ok(())
}

/// Creates `dir` for a new run and locks it ([`RunLock`]). An existing empty directory is
/// used; an existing non-empty one is an error unless `force` and it is a run directory (not
/// `/`, the home or the working directory), whose contents are then removed (its lock file
/// excepted). Nothing is created or removed before every check has passed, and a directory
/// in use by another run is left alone.
///
/// # Errors
/// [`RunDirError::Exists`], [`RunDirError::NotARunDir`], [`RunDirError::Protected`],
/// [`RunDirError::InUse`], or [`RunDirError::Io`].
pub fn prepare(dir: &Path, force: bool) -> Result<RunLock, RunDirError> {
    let check = || -> Result<Vec<fs::DirEntry>, RunDirError> {
        if !dir.exists() {
            return Ok(Vec::new());
        }
        let entries = contents(dir)?;
        if !entries.is_empty() {
            if !force {
                return Err(RunDirError::Exists(dir.to_path_buf()));
            }
            check_force(dir)?;
        }
        Ok(entries)
    };
    check()?;
    fs::create_dir_all(dir).map_err(io(dir))?;
    let lock = RunLock::exclusive(dir)?;
    // Checked again under the lock: another run may have written here in between.
    for entry in check()? {
        let path = entry.path();
        let is_dir = entry.file_type().map_err(io(&path))?.is_dir();
        if is_dir {
            fs::remove_dir_all(&path).map_err(io(&path))?
        } else {
            fs::remove_file(&path).map_err(io(&path))?
        }
    }
    Ok(lock)
}

/// An advisory lock on a run directory, held until dropped (or the process ends, however it
/// ends: the operating system releases it, so a killed run never leaves a stale lock).
///
/// A full run, a resume and `cas plan` hold `DIR/.lock` exclusively; a split run's
/// `--only-trial K` holds it shared (so several trials run at once, but no resume or new run
/// starts beside them) and `DIR/.trial-K.lock` exclusively. The holder of an exclusive
/// lock writes its PID into the file (and clears it when done), so a refused process can say
/// who holds it.
#[derive(Debug)]
pub struct RunLock {
    file: fs::File,
    /// The trial lock of an `--only-trial` process, released first.
    trial: Option<Box<RunLock>>,
    exclusive: bool,
}

impl RunLock {
    fn open(path: &Path) -> Result<fs::File, RunDirError> {
        fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(path)
            .map_err(io(path))
    }

    fn record_pid(file: &mut fs::File, path: &Path) -> Result<(), RunDirError> {
        file.set_len(0).map_err(io(path))?;
        file.rewind().map_err(io(path))?;
        writeln!(file, "{}", std::process::id()).map_err(io(path))?;
        file.flush().map_err(io(path))
    }

    /// The PID recorded in the lock file at `path`, if any.
    fn recorded_pid(path: &Path) -> Option<u32> {
        let mut text = String::new();
        fs::File::open(path).ok()?.read_to_string(&mut text).ok()?;
        text.trim().parse().ok()
    }

    /// Locks run directory `dir` exclusively (a full run, a resume, a plan).
    ///
    /// # Errors
    /// [`RunDirError::InUse`] if another process holds its lock; [`RunDirError::Io`].
    pub fn exclusive(dir: &Path) -> Result<RunLock, RunDirError> {
        let path = dir.join(LOCK_FILE);
        let mut file = RunLock::open(&path)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                let holder = match RunLock::recorded_pid(&path) {
                    Some(pid) => format!("PID {pid}"),
                    None => trial_holders(dir),
                };
                return Err(RunDirError::InUse {
                    what: "run directory".into(),
                    dir: dir.to_path_buf(),
                    holder,
                });
            }
            Err(TryLockError::Error(e)) => return Err(io(&path)(e)),
        }
        RunLock::record_pid(&mut file, &path)?;
        Ok(RunLock {
            file,
            trial: None,
            exclusive: true,
        })
    }

    /// Locks trial `trial` of run directory `dir` for an `--only-trial` process: `dir` shared,
    /// the trial exclusively.
    ///
    /// # Errors
    /// [`RunDirError::InUse`] if a full run or resume holds `dir`, or another process runs
    /// the same trial; [`RunDirError::Io`].
    pub fn trial(dir: &Path, trial: u32) -> Result<RunLock, RunDirError> {
        let path = dir.join(LOCK_FILE);
        let file = RunLock::open(&path)?;
        match file.try_lock_shared() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                return Err(RunDirError::InUse {
                    what: "run directory".into(),
                    dir: dir.to_path_buf(),
                    holder: RunLock::recorded_pid(&path)
                        .map_or_else(|| "another process".into(), |pid| format!("PID {pid}")),
                });
            }
            Err(TryLockError::Error(e)) => return Err(io(&path)(e)),
        }
        let trial_path = dir.join(trial_lock_name(trial));
        let mut trial_file = RunLock::open(&trial_path)?;
        match trial_file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                return Err(RunDirError::InUse {
                    what: format!("trial {trial} of run directory"),
                    dir: dir.to_path_buf(),
                    holder: RunLock::recorded_pid(&trial_path)
                        .map_or_else(|| "another process".into(), |pid| format!("PID {pid}")),
                });
            }
            Err(TryLockError::Error(e)) => return Err(io(&trial_path)(e)),
        }
        RunLock::record_pid(&mut trial_file, &trial_path)?;
        Ok(RunLock {
            file,
            trial: Some(Box::new(RunLock {
                file: trial_file,
                trial: None,
                exclusive: true,
            })),
            exclusive: false,
        })
    }
}

impl Drop for RunLock {
    fn drop(&mut self) {
        self.trial.take();
        if self.exclusive {
            // No PID left behind: an empty lock file names no holder.
            let _ = self.file.set_len(0);
        }
        let _ = self.file.unlock();
    }
}

/// `DIR/.trial-K.lock`: hidden, beside the directory's own lock (`trials/` holds only the
/// trials' directories).
fn trial_lock_name(trial: u32) -> String {
    format!(".{}.lock", cas_report::trial_dir_name(trial))
}

/// Who holds the trial locks of `dir` (the shared holders of its lock are `--only-trial`
/// processes, which record their PIDs in theirs).
fn trial_holders(dir: &Path) -> String {
    let mut pids: Vec<u32> = fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| {
            let name = e.file_name();
            let name = name.to_string_lossy();
            name.starts_with(".trial-") && name.ends_with(".lock")
        })
        .filter_map(|e| RunLock::recorded_pid(&e.path()))
        .collect();
    pids.sort_unstable();
    match pids.as_slice() {
        [] => "another process".into(),
        [pid] => format!("PID {pid} (an --only-trial process)"),
        _ => format!(
            "PIDs {} (--only-trial processes)",
            pids.iter()
                .map(u32::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The run this process is writing, for [`interrupt`]: its directory, whether it owns the
/// manifest (a full run or a resume; a split trial shares it), and where to resume.
#[derive(Debug, Default)]
struct Active {
    manifest_dir: Option<PathBuf>,
    resume_dir: Option<PathBuf>,
    only_trial: Option<u32>,
}

static ACTIVE: Mutex<Active> = Mutex::new(Active {
    manifest_dir: None,
    resume_dir: None,
    only_trial: None,
});

fn active() -> MutexGuard<'static, Active> {
    ACTIVE.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Records that this process now writes the run directory `dir`: its manifest unless
/// `only_trial` (a split run's shared manifest is left alone). It is the directory to resume,
/// unless [`begin_sweep`] named one first.
pub fn begin_run(dir: &Path, only_trial: Option<u32>) {
    let mut a = active();
    a.manifest_dir = only_trial.is_none().then(|| dir.to_path_buf());
    a.only_trial = only_trial;
    if a.resume_dir.is_none() {
        a.resume_dir = Some(dir.to_path_buf());
    }
}

/// Records that this process runs the sweep in `dir`: the directory to resume.
pub fn begin_sweep(dir: &Path) {
    active().resume_dir = Some(dir.to_path_buf());
}

/// Where a run directory stands, as `manifest.json`'s `status` says.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RunStatus {
    /// Prepared by `cas plan`: inputs and config written, no trial run.
    Planned,
    /// Trials are running (a full run or a resume).
    Running,
    /// A split run's shared manifest: its `--only-trial` processes do not finish it.
    Partial,
    /// At least one trial failed.
    Failed,
    /// Every trial ran and the run was aggregated, plotted and summarised.
    Complete,
    /// Stopped by SIGINT or SIGTERM ([`interrupt`]).
    Interrupted,
}

impl RunStatus {
    /// The status as `manifest.json` spells it (`"running"`, `"partial"`, …).
    pub fn as_str(self) -> &'static str {
        match self {
            RunStatus::Planned => "planned",
            RunStatus::Running => "running",
            RunStatus::Partial => "partial",
            RunStatus::Failed => "failed",
            RunStatus::Complete => "complete",
            RunStatus::Interrupted => "interrupted",
        }
    }
}

/// Writes the manifest `text` of run directory `dir` atomically, never after [`interrupt`].
///
/// # Errors
/// [`RunDirError::Io`].
pub fn write_manifest_text(dir: &Path, text: &str) -> Result<(), RunDirError> {
    let _active = active();
    write_atomic(&dir.join("manifest.json"), text.as_bytes())
}

/// What [`interrupt`] did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Interrupted {
    /// The directory to resume (`None`: no run had started).
    pub resume_dir: Option<PathBuf>,
    /// The trial of a split run that was interrupted.
    pub only_trial: Option<u32>,
    /// The manifest was marked `interrupted`.
    pub marked: bool,
}

/// For a SIGINT/SIGTERM handler, which must exit right after: marks the manifest of the run
/// in progress `interrupted` (a split trial leaves the shared manifest alone), removes this
/// process's temporary files from the run directory, clears its PID from the lock files (the
/// locks go with the process), and says what to resume. No manifest
/// is written by this process afterwards (the registry's lock is kept until exit).
pub fn interrupt() -> Interrupted {
    let guard = active();
    let mut out = Interrupted {
        resume_dir: guard.resume_dir.clone(),
        only_trial: guard.only_trial,
        marked: false,
    };
    if let Some(dir) = &guard.manifest_dir {
        let path = dir.join("manifest.json");
        if let Ok(text) = fs::read_to_string(&path)
            && let Ok(mut m) = serde_json::from_str::<serde_json::Value>(&text)
            && let Some(status) = m.get_mut("status")
        {
            *status = serde_json::Value::String(RunStatus::Interrupted.as_str().into());
            let text = serde_json::to_string_pretty(&m).expect("a JSON value serialises") + "\n";
            out.marked = write_atomic(&path, text.as_bytes()).is_ok();
        }
    }
    for dir in [&guard.manifest_dir, &guard.resume_dir]
        .into_iter()
        .flatten()
    {
        remove_own_temporaries(dir);
        remove_own_temporaries(&dir.join("trials"));
        clear_own_locks(dir);
    }
    // Held until the process exits.
    std::mem::forget(guard);
    out
}

/// Empties the lock files of `dir` that name this process (the locks themselves go with the
/// process; without this, their files would name it after it is gone).
fn clear_own_locks(dir: &Path) {
    let me = std::process::id();
    for entry in fs::read_dir(dir).into_iter().flatten().flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if is_lock_file(&name) && RunLock::recorded_pid(&entry.path()) == Some(me) {
            let _ = fs::OpenOptions::new()
                .write(true)
                .open(entry.path())
                .and_then(|f| f.set_len(0));
        }
    }
}

/// Removes this process's atomic-write temporaries (`.NAME.PID-K.tmp…`) from `dir`.
fn remove_own_temporaries(dir: &Path) {
    let marker = format!(".{}-", std::process::id());
    for entry in fs::read_dir(dir).into_iter().flatten().flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') && name.contains(&marker) && name.contains(".tmp") {
            let _ = fs::remove_file(entry.path());
        }
    }
}

/// RFC 3339 to the second, as the manifest records instants: `2026-12-13T14:05:09Z`.
pub fn rfc3339(t: jiff::Timestamp) -> String {
    t.strftime("%Y-%m-%dT%H:%M:%SZ").to_string()
}

/// An instant for a directory name (no colons): `2026-12-13T14-05-09Z`.
pub fn dir_stamp(t: jiff::Timestamp) -> String {
    t.strftime("%Y-%m-%dT%H-%M-%SZ").to_string()
}

/// The code revision a binary was built from.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct GitInfo {
    /// `git rev-parse HEAD` of the checkout it was built in.
    pub revision: String,
    /// Whether the sources it was built from differed from `revision` (uncommitted changes).
    pub dirty: bool,
}

/// Where the running binary came from, fixed when it was built (a build script records it;
/// this crate only writes it into `manifest.json`). [`Provenance::default`] is "unknown"
/// throughout, for library callers that have none.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Provenance {
    /// The binary's version (`cas_version`).
    pub version: Option<String>,
    /// The git revision, `None` when built outside a git checkout (e.g. from a tarball).
    pub git: Option<GitInfo>,
    /// The compiler's `rustc -V`.
    pub rustc: Option<String>,
    /// The target triple, e.g. `x86_64-unknown-linux-gnu`.
    pub target: Option<String>,
    /// The cargo profile (`release`, `debug`).
    pub profile: Option<String>,
    /// The binary crate's enabled cargo features.
    pub features: Vec<String>,
    /// The domain kinds the binary registered besides the built-in ones
    /// ([`cas_bundle::domain::register`]; empty for `cas` itself), whose code the revision above
    /// does not cover. `manifest.json` lists them as `registered_kinds` when there are any.
    pub registered_kinds: Vec<String>,
}

/// Copies `text` to `dir/name` (creating `dir`).
///
/// # Errors
/// [`RunDirError::Io`].
pub fn copy_input(dir: &Path, name: &str, text: &str) -> Result<(), RunDirError> {
    fs::create_dir_all(dir).map_err(io(dir))?;
    write_atomic(&dir.join(name), text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_formats_known_instants() {
        let t = |s| jiff::Timestamp::from_second(s).unwrap();
        assert_eq!(rfc3339(t(0)), "1970-01-01T00:00:00Z");
        assert_eq!(rfc3339(t(951_782_400)), "2000-02-29T00:00:00Z");
        assert_eq!(rfc3339(t(1_797_174_309)), "2026-12-13T15:05:09Z");
        assert_eq!(dir_stamp(t(1_797_174_309)), "2026-12-13T15-05-09Z");
        // Sub-second parts are cut, never rounded.
        let late = jiff::Timestamp::new(1_797_174_309, 999_999_999).unwrap();
        assert_eq!(rfc3339(late), "2026-12-13T15:05:09Z");
    }

    #[test]
    fn prepare_refuses_a_non_empty_directory_without_force() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("run");
        prepare(&dir, false).unwrap();
        prepare(&dir, false).unwrap();
        fs::write(dir.join("x"), "1").unwrap();
        let e = prepare(&dir, false).unwrap_err();
        assert!(matches!(e, RunDirError::Exists(_)), "{e}");
        assert!(e.to_string().contains("--force"));
        fs::write(dir.join("manifest.json"), "{}").unwrap();
        drop(prepare(&dir, true).unwrap());
        let left: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(left, [LOCK_FILE], "only the lock file is left");
    }

    #[test]
    fn statuses_are_spelt_as_in_the_manifest() {
        for s in [
            RunStatus::Planned,
            RunStatus::Running,
            RunStatus::Partial,
            RunStatus::Failed,
            RunStatus::Complete,
            RunStatus::Interrupted,
        ] {
            assert_eq!(
                serde_json::to_value(s).unwrap(),
                serde_json::Value::String(s.as_str().into())
            );
        }
    }
}
