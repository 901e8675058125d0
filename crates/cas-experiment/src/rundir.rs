//! The runner's own files of a run directory: `manifest.json`, `config.ron`, `inputs/`, and the
//! helpers around them (UTC timestamps, the binary's provenance, atomic writes, the overwrite
//! guard).

use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};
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

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename. The
/// temporary file's name has the process id, so processes of a split run sharing a directory
/// never write the same temporary file.
///
/// # Errors
/// [`RunDirError::Io`].
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RunDirError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    {
        let mut f = fs::File::create(&tmp).map_err(io(&tmp))?;
        f.write_all(bytes).map_err(io(&tmp))?;
        f.sync_all().map_err(io(&tmp))?;
    }
    fs::rename(&tmp, path).map_err(io(path))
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
