//! `cas new DIR --from KIND`: a starting domain directory, written from a bundled one, with an
//! experiment spec that runs from there. Every kind with bundled files can be written: the
//! built-in ones, and a registered kind, whose bundle carries its own [`SPEC_FILE`]
//! ([`crate::domain::register`]).

use std::path::{Path, PathBuf};

use crate::domain::{DomainKind, kinds};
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
    /// `--from` names no kind with bundled files: the name, the kinds there are (as a list
    /// for the message) and a did-you-mean.
    #[error("unknown domain kind `{0}` (known: {1}){2}")]
    UnknownKind(String, String, String),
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

/// The kind `from` names with bundled files: a kind's name, or `av` for `av-passing`.
fn kind_named(from: &str) -> Result<DomainKind, ScaffoldError> {
    let from = if from == "av" { "av-passing" } else { from };
    let bundled: Vec<DomainKind> = kinds()
        .into_iter()
        .filter(|k| k.bundled.is_some())
        .collect();
    bundled
        .iter()
        .find(|k| k.name == from)
        .copied()
        .ok_or_else(|| {
            let known: Vec<String> = bundled
                .iter()
                .map(|k| match k.name {
                    "av-passing" => "av (or av-passing)".to_string(),
                    name => name.to_string(),
                })
                .collect();
            let names = bundled.iter().map(|k| k.name).chain(["av"]);
            ScaffoldError::UnknownKind(
                from.to_string(),
                known.join(", "),
                crate::suggest::did_you_mean(crate::suggest::closest(from, names)),
            )
        })
}

/// The starting spec of `kind` for directory `dir`: the bundled spec with its domain set to
/// the directory itself and its name to the directory's (when that is a valid name). A
/// built-in kind's is its experiment's ([`STARTERS`]), a registered kind's the [`SPEC_FILE`]
/// of its bundle (whose domain is already `.`).
fn starter_spec(kind: &DomainKind, dir: &Path) -> String {
    let (spec, domain_line, origin, text): (String, &str, String, &str) =
        match STARTERS.iter().find(|s| s.0 == kind.name) {
            Some(&(name, spec, domain_line, origin)) => {
                let text = match name {
                    "generic" => FIVE_STATE_SPEC,
                    _ => builtin(spec).expect("the starters name bundled specs (tested)"),
                };
                (spec.to_string(), domain_line, origin.to_string(), text)
            }
            None => {
                let (label, files) = kind.bundled.expect("kind_named keeps bundled kinds");
                let text = files
                    .iter()
                    .find(|(n, _)| *n == SPEC_FILE)
                    .map(|(_, t)| *t)
                    .expect("register checks a registered bundle has its spec");
                let src = cas_domain::SourceFile::new(format!("{label}/{SPEC_FILE}"), text);
                let name = crate::spec::LoadedSpec::parse(
                    &src,
                    crate::spec::SpecOrigin::File(PathBuf::from(src.name())),
                )
                .map(|l| l.spec.name)
                .expect("register checks a registered bundle's spec parses");
                (name, "domain: \".\",", format!("{label}/{SPEC_FILE}"), text)
            }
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
        "// Written by `cas new {} --from {}`: a copy of {origin} whose domain is this\n\
         // directory (the comments below are the original's). Run: `cas experiment {}`\n\
         // (format: docs/spec-format.md).\n{text}",
        dir.display(),
        kind.name,
        dir.join(SPEC_FILE).display()
    )
}

/// Writes a domain directory of kind `from` (`campus`, `av`/`av-passing`, `generic`, or a
/// registered kind with bundled files) into `dir`: the bundled domain files of that kind and
/// [`SPEC_FILE`], an experiment spec that runs from there. Returns the files written, in order.
///
/// # Errors
/// An unknown kind, a `dir` that exists and is not empty (nothing is written), or a file that
/// cannot be written.
pub fn scaffold(dir: &Path, from: &str) -> Result<Vec<PathBuf>, ScaffoldError> {
    let kind = kind_named(from)?;
    let io = |path: &Path, e: std::io::Error| ScaffoldError::Io(path.to_path_buf(), e.to_string());
    if dir.exists() {
        let mut entries = std::fs::read_dir(dir).map_err(|e| io(dir, e))?;
        if entries.next().is_some() {
            return Err(ScaffoldError::NotEmpty(dir.to_path_buf()));
        }
    }
    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    let (_, files) = kind.bundled.expect("kind_named keeps bundled kinds");
    let mut written = Vec::new();
    // A registered kind's bundle carries its spec; it is written below, pointed here.
    for (name, text) in files.iter().filter(|(n, _)| *n != SPEC_FILE) {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|e| io(&path, e))?;
        written.push(path);
    }
    let path = dir.join(SPEC_FILE);
    std::fs::write(&path, starter_spec(&kind, dir)).map_err(|e| io(&path, e))?;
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
    fn a_registered_kind_with_bundled_files_scaffolds_its_own_spec() {
        let f = cas_generic::bundled::FILES;
        const FILES: [(&str, &str); 7] = {
            let f = cas_generic::bundled::FILES;
            [
                f[0],
                f[1],
                f[2],
                f[3],
                f[4],
                f[5],
                (SPEC_FILE, FIVE_STATE_SPEC),
            ]
        };
        assert_eq!(FILES[..6], f);
        crate::domain::register(DomainKind {
            name: "scaffold-test",
            bundled: Some(("elsewhere/scaffold-test", &FILES)),
            ..crate::domain::kind("generic").unwrap()
        })
        .unwrap();
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("mine");
        let written = scaffold(&dir, "scaffold-test").unwrap();
        assert_eq!(
            written.len(),
            7,
            "six domain files and one spec: {written:?}"
        );
        let text = std::fs::read_to_string(dir.join(SPEC_FILE)).unwrap();
        assert!(
            text.starts_with(&format!(
                "// Written by `cas new {} --from scaffold-test`: a copy of \
                 elsewhere/scaffold-test/experiment.ron whose domain",
                dir.display()
            )),
            "{text}"
        );
        let loaded = LoadedSpec::resolve(dir.join(SPEC_FILE).to_str().unwrap()).unwrap();
        assert_eq!(loaded.spec.name, "mine");
        assert_eq!(loaded.load_domain().unwrap().base_model().n_states(), 5);
        let e = scaffold(&tmp.path().join("other"), "scaffold-tset")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("(known: campus, av (or av-passing), generic, ")
                && e.contains(", scaffold-test")
                && e.contains("did you mean `scaffold-test`"),
            "{e}"
        );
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
