//! `cas new DIR --from KIND`: a starting domain directory, written from a bundled one, with an
//! experiment spec that runs from there.

use std::path::{Path, PathBuf};

use crate::domain::KINDS;
use crate::spec::builtin;

/// The spec a new directory of each kind starts from: (kind, the spec's `name`, its `domain`
/// line as written in the spec, where it lives in the repository).
const STARTERS: [(&str, &str, &str, &str); 3] = [
    (
        "campus",
        "campus-single",
        "domain: \"../campus\",",
        "domains/experiments/campus-single.ron",
    ),
    (
        "av-passing",
        "av-passing",
        "domain: \"../av-passing\",",
        "domains/experiments/av-passing.ron",
    ),
    (
        "generic",
        "five-state",
        "domain: \".\",",
        "domains/examples/five-state/experiment.ron",
    ),
];

/// The toy generic domain's spec (`domains/examples/five-state/experiment.ron`).
const FIVE_STATE_SPEC: &str = include_str!("../../../domains/examples/five-state/experiment.ron");

/// The name of the spec file `cas new` writes beside the domain files.
pub const SPEC_FILE: &str = "experiment.ron";

/// Why `cas new` wrote nothing (or stopped part way, for an I/O error).
#[derive(Debug, thiserror::Error)]
pub enum ScaffoldError {
    /// `--from` names no kind.
    #[error("unknown domain kind `{0}` (known: campus, av (or av-passing), generic){1}")]
    UnknownKind(String, String),
    /// The directory exists and holds something.
    #[error(
        "{} already exists and is not empty: `cas new` writes a fresh directory and never \
         overwrites; give a new or empty one",
        .0.display()
    )]
    NotEmpty(PathBuf),
    /// A file could not be written.
    #[error("cannot write {path}: {message}", path = .0.display(), message = .1)]
    Io(PathBuf, String),
}

/// The kind `from` names: a kind's name, or `av` for `av-passing`.
fn kind_name(from: &str) -> Result<&'static str, ScaffoldError> {
    let from = if from == "av" { "av-passing" } else { from };
    KINDS
        .iter()
        .find(|k| k.name == from)
        .map(|k| k.name)
        .ok_or_else(|| {
            let names = KINDS.iter().map(|k| k.name).chain(["av"]);
            ScaffoldError::UnknownKind(
                from.to_string(),
                crate::suggest::did_you_mean(crate::suggest::closest(from, names)),
            )
        })
}

/// The starting spec of kind `kind` for directory `dir`: the bundled spec with its domain
/// set to the directory itself and its name to the directory's (when that is a valid name).
fn starter_spec(kind: &str, dir: &Path) -> String {
    let (_, spec, domain_line, origin) = STARTERS
        .iter()
        .find(|s| s.0 == kind)
        .expect("a starter per built-in kind (tested)");
    let text = match kind {
        "generic" => FIVE_STATE_SPEC,
        _ => builtin(spec).expect("the starters name bundled specs (tested)"),
    };
    let mut text = text.replacen(domain_line, "domain: \".\",", 1);
    let dir_name = dir.file_name().and_then(|n| n.to_str()).unwrap_or("");
    if !dir_name.is_empty()
        && dir_name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
    {
        text = text.replacen(
            &format!("name: \"{spec}\","),
            &format!("name: \"{dir_name}\","),
            1,
        );
    }
    format!(
        "// Written by `cas new {} --from {kind}`: a copy of {origin} whose domain is this\n\
         // directory (the comments below are the original's). Run: `cas experiment {}`\n\
         // (format: docs/spec-format.md).\n{text}",
        dir.display(),
        dir.join(SPEC_FILE).display()
    )
}

/// Writes a domain directory of kind `from` (`campus`, `av`/`av-passing`, `generic`) into
/// `dir`: the bundled domain files of that kind and [`SPEC_FILE`], an experiment spec that runs
/// from there. Returns the files written, in order.
///
/// # Errors
/// An unknown kind, a `dir` that exists and is not empty (nothing is written), or a file that
/// cannot be written.
pub fn scaffold(dir: &Path, from: &str) -> Result<Vec<PathBuf>, ScaffoldError> {
    let kind = kind_name(from)?;
    let io = |path: &Path, e: std::io::Error| ScaffoldError::Io(path.to_path_buf(), e.to_string());
    if dir.exists() {
        let mut entries = std::fs::read_dir(dir).map_err(|e| io(dir, e))?;
        if entries.next().is_some() {
            return Err(ScaffoldError::NotEmpty(dir.to_path_buf()));
        }
    }
    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    let (_, files) = crate::domain::kind(kind)
        .and_then(|k| k.bundled)
        .expect("every built-in kind is bundled (tested)");
    let mut written = Vec::new();
    for (name, text) in files.iter() {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|e| io(&path, e))?;
        written.push(path);
    }
    let path = dir.join(SPEC_FILE);
    std::fs::write(&path, starter_spec(kind, dir)).map_err(|e| io(&path, e))?;
    written.push(path);
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::LoadedSpec;

    #[test]
    fn every_kind_scaffolds_a_directory_whose_spec_loads_its_domain() {
        let tmp = tempfile::tempdir().unwrap();
        for (from, kind, origin) in [
            ("campus", "campus", "domains/experiments/campus-single.ron"),
            ("av", "av-passing", "domains/experiments/av-passing.ron"),
            (
                "generic",
                "generic",
                "domains/examples/five-state/experiment.ron",
            ),
        ] {
            let dir = tmp.path().join(format!("my-{from}"));
            let written = scaffold(&dir, from).unwrap();
            assert!(written.contains(&dir.join("domain.ron")));
            let spec_path = dir.join(SPEC_FILE);
            let text = std::fs::read_to_string(&spec_path).unwrap();
            assert!(
                text.contains(&format!("a copy of {origin} whose domain")),
                "{text}"
            );
            let loaded = LoadedSpec::resolve(spec_path.to_str().unwrap()).unwrap();
            assert_eq!(loaded.spec.name, format!("my-{from}"));
            assert_eq!(loaded.spec.domain, ".");
            let bundle = loaded.load_domain().unwrap();
            assert_eq!(bundle.domain.kind(), kind);
        }
    }

    #[test]
    fn a_non_empty_directory_or_an_unknown_kind_is_refused_and_nothing_is_written() {
        let tmp = tempfile::tempdir().unwrap();
        std::fs::write(tmp.path().join("notes.txt"), "mine").unwrap();
        let e = scaffold(tmp.path(), "generic").unwrap_err().to_string();
        assert!(e.contains("already exists and is not empty"), "{e}");
        assert!(!tmp.path().join("domain.ron").exists());
        let e = scaffold(&tmp.path().join("new"), "genric")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("unknown domain kind `genric`") && e.contains("did you mean `generic`"),
            "{e}"
        );
        assert!(!tmp.path().join("new").exists());
        // An empty directory is fine.
        let empty = tmp.path().join("empty");
        std::fs::create_dir(&empty).unwrap();
        assert!(scaffold(&empty, "av").is_ok());
    }
}
