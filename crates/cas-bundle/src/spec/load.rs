//! A spec with its origin and verbatim text ([`LoadedSpec`]), resolved from a bundled name or a
//! file, and the domain it names.

use std::path::{Path, PathBuf};

use cas_domain::{FileError, SourceFile};

use super::bundled::{BUILTIN, builtin, builtin_names};
use super::experiment::ExperimentSpec;
use crate::bundle::{BundleError, DomainBundle};

/// Where a spec came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SpecOrigin {
    /// A bundled spec; its domain is the bundled domain of the same directory name.
    Builtin(String),
    /// A file on disk; its domain directory is resolved relative to the file.
    File(PathBuf),
}

/// A spec with its origin and verbatim text.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedSpec {
    /// The parsed and validated spec.
    pub spec: ExperimentSpec,
    /// Where it came from.
    pub origin: SpecOrigin,
    /// The verbatim text (copied to `inputs/`).
    pub text: String,
}

/// Why a spec could not be loaded or used.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    /// Not a bundled name and not a readable file: the name, the read error, and the bundled
    /// name or sibling file it is probably a misspelling of.
    #[error(
        "`{0}` is neither a bundled experiment ({known}) nor a readable spec file: {1}{mean}",
        known = builtin_names(),
        mean = crate::suggest::did_you_mean(.2.as_deref())
    )]
    Unknown(String, String, Option<String>),
    /// Syntax, schema or semantic problems in the spec, each located.
    #[error("{}", .0.iter().map(ToString::to_string).collect::<Vec<_>>().join("\n"))]
    Invalid(Vec<FileError>),
    /// The domain directory could not be loaded.
    #[error(transparent)]
    Domain(#[from] BundleError),
    /// A sweep variant that the spec does not have (the message lists those it has).
    #[error("{0}")]
    NoVariant(String),
    /// The domain directory the spec names is not bundled (for a bundled spec).
    #[error("bundled spec `{spec}` names domain `{domain}`, which is not bundled")]
    NotBundled {
        /// The spec's name.
        spec: String,
        /// Its `domain`.
        domain: String,
    },
}

impl LoadedSpec {
    /// A bundled spec by name, or a spec file by path (a name that is also an existing path is
    /// taken as the bundled spec only if it contains no `/` and no `.ron`).
    ///
    /// # Errors
    /// [`SpecError::Unknown`] for neither; [`SpecError::Invalid`] for a malformed spec.
    pub fn resolve(name_or_path: &str) -> Result<LoadedSpec, SpecError> {
        let looks_like_path = name_or_path.contains('/') || name_or_path.ends_with(".ron");
        if !looks_like_path && let Some(text) = builtin(name_or_path) {
            let src = SourceFile::new(
                format!("domains/experiments/{name_or_path}.ron (bundled)"),
                text,
            );
            return LoadedSpec::parse(&src, SpecOrigin::Builtin(name_or_path.to_string()));
        }
        let path = Path::new(name_or_path);
        let text = std::fs::read_to_string(path).map_err(|e| {
            let bundled = |name: &str| match builtin(name) {
                Some(_) => Some(name.to_string()),
                None => crate::suggest::closest(name, BUILTIN.map(|b| b.0)).map(str::to_string),
            };
            // A path: a sibling file, else the bundled spec its stem names (`campus-single.ron`
            // in a directory without it); a name: a bundled one.
            let suggestion = if looks_like_path {
                crate::suggest::closest_sibling(path, |p| p.is_file() || p.is_dir())
                    .map(|p| p.display().to_string())
                    .or_else(|| bundled(path.file_stem()?.to_str()?))
            } else {
                bundled(name_or_path)
            };
            SpecError::Unknown(name_or_path.to_string(), e.to_string(), suggestion)
        })?;
        let src = SourceFile::new(path.display().to_string(), text);
        LoadedSpec::parse(&src, SpecOrigin::File(path.to_path_buf()))
    }

    /// Parses and validates `src`.
    ///
    /// # Errors
    /// [`SpecError::Invalid`], every problem located.
    pub fn parse(src: &SourceFile, origin: SpecOrigin) -> Result<LoadedSpec, SpecError> {
        let spec: ExperimentSpec = src.parse_all().map_err(SpecError::Invalid)?;
        let problems = spec.problems(src);
        if !problems.is_empty() {
            return Err(SpecError::Invalid(problems));
        }
        Ok(LoadedSpec {
            spec,
            origin,
            text: src.text().to_string(),
        })
    }

    /// The domain directory on disk (`None` for a bundled spec).
    pub fn domain_dir(&self) -> Option<PathBuf> {
        match &self.origin {
            SpecOrigin::Builtin(_) => None,
            SpecOrigin::File(path) => {
                let base = path.parent().unwrap_or(Path::new("."));
                Some(base.join(&self.spec.domain))
            }
        }
    }

    /// Loads the spec's domain: the bundled files for a bundled spec, the directory for a file.
    ///
    /// # Errors
    /// [`SpecError::Domain`] with every problem of the directory, or a task that does not fit
    /// the domain ([`SpecError::Invalid`]).
    pub fn load_domain(&self) -> Result<DomainBundle, SpecError> {
        self.load_domain_for(&self.spec)
    }

    /// Loads the domain as `spec` (this spec resolved: a sweep variant, command-line
    /// overrides) says: its κ₀ file, its human ε, its task checked against the domain.
    ///
    /// # Errors
    /// As [`LoadedSpec::load_domain`].
    pub fn load_domain_for(&self, spec: &ExperimentSpec) -> Result<DomainBundle, SpecError> {
        let mut bundle = match self.domain_dir() {
            Some(dir) => DomainBundle::load_dir_with(dir, &spec.kappa)?,
            None => {
                let last = Path::new(&spec.domain)
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default();
                match last.as_str() {
                    name if crate::bundle::bundled_domains().contains(&name) => {
                        DomainBundle::bundled(name, &spec.kappa)?
                    }
                    _ => {
                        return Err(SpecError::NotBundled {
                            spec: spec.name.clone(),
                            domain: spec.domain.clone(),
                        });
                    }
                }
            }
        };
        let src = SourceFile::new(self.source_name(), self.text.clone());
        if let Some(eps) = spec.human_epsilon {
            bundle.truth = bundle.truth.with_epsilon(eps).map_err(|e| {
                SpecError::Invalid(vec![src.error_at("human_epsilon", 0, e.to_string())])
            })?;
        }
        if let Some(withdraws) = spec.human_withdraws {
            bundle.truth = bundle.truth.with_withdrawals(withdraws);
        }
        spec.check_task(&bundle, &src)
            .map_err(|e| SpecError::Invalid(vec![e]))?;
        Ok(bundle)
    }

    /// The loaded spec of sweep variant `name` (same origin and text, the variant's spec).
    ///
    /// # Errors
    /// [`SpecError::NoVariant`] for a variant the spec does not have.
    pub fn variant(&self, name: &str) -> Result<LoadedSpec, SpecError> {
        let spec = self.spec.variant(name).map_err(SpecError::NoVariant)?;
        Ok(LoadedSpec {
            spec,
            origin: self.origin.clone(),
            text: self.text.clone(),
        })
    }

    /// Where `spec`'s `feedback_log` is on disk: relative to the spec file, or to the working
    /// directory for a bundled spec; `None` without a log.
    pub fn feedback_log_path(&self, spec: &ExperimentSpec) -> Option<PathBuf> {
        let log = Path::new(spec.feedback_log.as_deref()?);
        Some(match &self.origin {
            SpecOrigin::File(path) if log.is_relative() => {
                path.parent().unwrap_or(Path::new(".")).join(log)
            }
            _ => log.to_path_buf(),
        })
    }

    /// The name errors about the spec are reported under.
    pub fn source_name(&self) -> String {
        match &self.origin {
            SpecOrigin::Builtin(n) => format!("domains/experiments/{n}.ron (bundled)"),
            SpecOrigin::File(p) => p.display().to_string(),
        }
    }
}

/// The domain a command names with `source`: a domain directory, or the domain of an
/// experiment, a bundled name or a spec file, loaded as the spec says (its κ₀ file, the human's
/// ε and withdrawals, its task checked), as `cas operate` takes it. A path with a `/` that
/// does not end in `.ron` is taken for a directory even when it does not exist, so the error
/// is about the directory (with the sibling it is probably a misspelling of).
///
/// # Errors
/// As [`LoadedSpec::resolve`] and [`LoadedSpec::load_domain`], or every problem of the
/// directory.
pub fn domain_of(source: &str) -> Result<DomainBundle, SpecError> {
    let directory_like = source.contains('/') && !source.ends_with(".ron");
    if Path::new(source).is_dir() || directory_like {
        return Ok(DomainBundle::load_dir(source)?);
    }
    LoadedSpec::resolve(source)?.load_domain()
}
