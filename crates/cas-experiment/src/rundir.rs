//! The runner's own files of a run directory: `manifest.json`, `config.ron`, `inputs/`, and the
//! helpers around them (UTC timestamps, git revision, atomic writes, the overwrite guard).

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{SystemTime, UNIX_EPOCH};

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

/// Creates `dir` for a new run. An existing empty directory is used; an existing non-empty one
/// is an error unless `force`, in which case its contents are removed first.
///
/// # Errors
/// [`RunDirError::Exists`], or [`RunDirError::Io`].
pub fn prepare(dir: &Path, force: bool) -> Result<(), RunDirError> {
    if dir.exists() {
        let mut entries = fs::read_dir(dir).map_err(io(dir))?;
        if entries.next().is_some() {
            if !force {
                return Err(RunDirError::Exists(dir.to_path_buf()));
            }
            fs::remove_dir_all(dir).map_err(io(dir))?;
        }
    }
    fs::create_dir_all(dir).map_err(io(dir))
}

/// A UTC instant, from the system clock.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Utc {
    /// Seconds since 1970-01-01T00:00:00Z.
    pub unix_seconds: u64,
}

impl Utc {
    /// Now.
    pub fn now() -> Utc {
        Utc {
            unix_seconds: SystemTime::now()
                .duration_since(UNIX_EPOCH)
                .map_or(0, |d| d.as_secs()),
        }
    }

    fn parts(self) -> (i64, u32, u32, u64, u64, u64) {
        let days = (self.unix_seconds / 86_400) as i64;
        let secs = self.unix_seconds % 86_400;
        // Howard Hinnant's civil_from_days.
        let z = days + 719_468;
        let era = z.div_euclid(146_097);
        let doe = z.rem_euclid(146_097);
        let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
        let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
        let mp = (5 * doy + 2) / 153;
        let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
        let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
        let y = yoe + era * 400 + i64::from(m <= 2);
        (y, m, d, secs / 3600, secs / 60 % 60, secs % 60)
    }

    /// RFC 3339: `2026-12-13T14:05:09Z`.
    pub fn rfc3339(self) -> String {
        let (y, m, d, hh, mm, ss) = self.parts();
        format!("{y:04}-{m:02}-{d:02}T{hh:02}:{mm:02}:{ss:02}Z")
    }

    /// For directory names (no colons): `2026-12-13T14-05-09Z`.
    pub fn dir_name(self) -> String {
        let (y, m, d, hh, mm, ss) = self.parts();
        format!("{y:04}-{m:02}-{d:02}T{hh:02}-{mm:02}-{ss:02}Z")
    }
}

/// The code revision, when git is available.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct GitInfo {
    /// `git rev-parse HEAD`.
    pub revision: String,
    /// Whether `git status --porcelain` listed anything.
    pub dirty: bool,
}

fn run(cmd: &str, args: &[&str], dir: &Path) -> Option<String> {
    let out = Command::new(cmd)
        .args(args)
        .current_dir(dir)
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).into_owned())
}

/// The git revision of the work tree containing `dir`, or `None` without git or a repository.
pub fn git_info(dir: &Path) -> Option<GitInfo> {
    let revision = run("git", &["rev-parse", "HEAD"], dir)?.trim().to_string();
    let status = run("git", &["status", "--porcelain"], dir)?;
    Some(GitInfo {
        revision,
        dirty: !status.trim().is_empty(),
    })
}

/// `rustc -V` (the first line), when rustc is on the path.
pub fn rustc_version() -> Option<String> {
    run("rustc", &["-V"], Path::new("."))
        .and_then(|s| s.lines().next().map(str::to_string))
        .filter(|s| !s.is_empty())
}

/// The target this binary was compiled for, as `arch-os` (e.g. `x86_64-linux`).
pub fn target() -> String {
    format!("{}-{}", std::env::consts::ARCH, std::env::consts::OS)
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
        let t = |s| Utc { unix_seconds: s };
        assert_eq!(t(0).rfc3339(), "1970-01-01T00:00:00Z");
        assert_eq!(t(951_782_400).rfc3339(), "2000-02-29T00:00:00Z");
        assert_eq!(t(1_797_174_309).rfc3339(), "2026-12-13T15:05:09Z");
        assert_eq!(t(1_797_174_309).dir_name(), "2026-12-13T15-05-09Z");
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
        prepare(&dir, true).unwrap();
        assert!(fs::read_dir(&dir).unwrap().next().is_none());
    }
}
