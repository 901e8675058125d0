//! [`DomainBundle`]: a domain directory loaded into every part of a whole CAS.
//!
//! A domain directory holds six RON files (docs/domain-files.md), each parsed by its owner
//! crate's loader, so every error keeps that loader's `file:line:col`. This module only reads
//! the files, loads `domain.ron` with the loader of the kind it names ([`crate::domain`]),
//! collects *all* problems before failing, and hands the domain's own takeover τ to the
//! feedback loader where the domain has one (`human_transition: DomainTakeover`; for the AV,
//! `cas_av::AvPassing::takeover`).

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use std::sync::Arc;

use cas_autonomy::{AutonomyProfile, KappaRules, Levels, LevelsConfig};
use cas_compose::{CasConfig, World};
use cas_domain::{DomainModel, FileError, SourceFile};
use cas_feedback::{FeedbackConfig, FeedbackEstimator, HumanTruth};
use serde::Deserialize;
use serde::de::{Deserializer, IgnoredAny};

use crate::domain::TaskDomain;

/// The κ₀ file a domain directory is loaded with unless another is named.
pub const DEFAULT_KAPPA: &str = "kappa.ron";

/// The kinds whose domain directory is compiled in ([`DomainBundle::bundled`]), in
/// [`crate::domain::kinds`] order: `campus` (`domains/campus/`), `av-passing`
/// (`domains/av-passing/`), `generic` (the toy `domains/examples/five-state/`), then every
/// registered kind with bundled files.
pub fn bundled_domains() -> Vec<&'static str> {
    crate::domain::kinds()
        .into_iter()
        .filter(|k| k.bundled.is_some())
        .map(|k| k.name)
        .collect()
}

/// The six files of a domain directory, in load order, with `kappa` as the κ₀ file.
fn file_names(kappa: &str) -> [&str; 6] {
    let mut names = DOMAIN_FILES;
    names[2] = kappa;
    names
}

/// The six files of a domain directory, in load order (the κ₀ file may be another; see
/// [`DomainBundle::load_dir_with`]).
pub const DOMAIN_FILES: [&str; 6] = [
    "domain.ron",
    "levels.ron",
    "kappa.ron",
    "feedback.ron",
    "cas.ron",
    "human.ron",
];

/// One problem found while loading a domain directory.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Problem {
    /// A located problem in one file (`file:line:col: message`).
    File(FileError),
    /// A file that could not be read.
    Io {
        /// The path tried.
        path: PathBuf,
        /// The operating system's message.
        message: String,
    },
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Problem::File(e) => write!(f, "{e}"),
            Problem::Io { path, message } => write!(f, "cannot read {}: {message}", path.display()),
        }
    }
}

/// Why a domain directory could not be loaded: every problem found, in file order.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}", render(.problems))]
pub struct BundleError {
    /// The problems, at least one.
    pub problems: Vec<Problem>,
}

fn render(problems: &[Problem]) -> String {
    problems
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every part of a whole CAS, loaded from one domain directory.
///
/// The agent-side parts ([`DomainBundle::kappa`], [`DomainBundle::feedback`]) and the simulated
/// human's truth ([`DomainBundle::truth`]) are kept apart, as in the files.
#[derive(Clone, Debug)]
pub struct DomainBundle {
    /// Where the files came from (a directory, or the label of bundled sources).
    pub dir: PathBuf,
    /// The world and its domain model, as the kind `domain.ron` names loaded it.
    pub domain: Arc<dyn TaskDomain>,
    /// `levels.ron`: ℒ and μ.
    pub levels: LevelsConfig,
    /// `kappa.ron` (or the κ₀ file named instead): the κ₀ rules.
    pub kappa: KappaRules,
    /// `feedback.ron`: ρ, the estimator, τ (τ already resolved for `DomainTakeover`).
    pub feedback: FeedbackConfig,
    /// `cas.ron`: weights, override effect, start level.
    pub cas: CasConfig,
    /// `human.ron`: λᴴ, κᴴ, ε, evaluated on the base model.
    pub truth: HumanTruth,
    /// The six files verbatim, by file name (for `inputs/`).
    pub sources: BTreeMap<String, String>,
}

/// Whether a field is present (whatever its value); absent fields default to `false`.
#[derive(Default)]
struct Present(bool);

impl<'de> Deserialize<'de> for Present {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Present, D::Error> {
        IgnoredAny::deserialize(d).map(|_| Present(true))
    }
}

/// The field that names the kind, and the fields that tell the two older formats apart (a file
/// written before `kind` existed); the rest is ignored.
#[derive(Deserialize)]
struct KindProbe {
    #[serde(default, deserialize_with = "cas_domain::present")]
    kind: Option<String>,
    #[serde(default)]
    map: Present,
    #[serde(default)]
    locations: Present,
}

impl DomainBundle {
    /// Reads the six files of `dir` and loads them (see [`DomainBundle::from_sources`]).
    ///
    /// # Errors
    /// Every file that cannot be read, and every problem the loaders report, all at once.
    pub fn load_dir(dir: impl AsRef<Path>) -> Result<DomainBundle, BundleError> {
        DomainBundle::load_dir_with(dir, DEFAULT_KAPPA)
    }

    /// As [`DomainBundle::load_dir`], with the κ₀ rules read from the file `kappa` of `dir`
    /// instead of `kappa.ron` (campus ships `kappa-authors.ron` beside the paper's).
    ///
    /// # Errors
    /// As [`DomainBundle::load_dir`].
    pub fn load_dir_with(dir: impl AsRef<Path>, kappa: &str) -> Result<DomainBundle, BundleError> {
        let dir = dir.as_ref();
        if !dir.is_dir() {
            let sibling = crate::suggest::closest_sibling(dir, Path::is_dir);
            return Err(BundleError {
                problems: vec![Problem::Io {
                    path: dir.to_path_buf(),
                    message: format!(
                        "no such directory{}",
                        crate::suggest::did_you_mean(sibling.map(|p| p.display().to_string()))
                    ),
                }],
            });
        }
        let mut problems = Vec::new();
        let mut sources = Vec::new();
        for name in file_names(kappa) {
            let path = dir.join(name);
            match std::fs::read_to_string(&path) {
                Ok(text) => sources.push(SourceFile::new(path.display().to_string(), text)),
                Err(e) => problems.push(Problem::Io {
                    path,
                    message: e.to_string(),
                }),
            }
        }
        if !problems.is_empty() {
            return Err(BundleError { problems });
        }
        DomainBundle::from_sources(dir, &sources)
    }

    /// The bundled `domains/campus/` files, compiled into the binary.
    ///
    /// # Errors
    /// Only if a bundled file is broken (tested not to be).
    pub fn bundled_campus() -> Result<DomainBundle, BundleError> {
        DomainBundle::bundled("campus", DEFAULT_KAPPA)
    }

    /// The bundled `domains/av-passing/` files, compiled into the binary.
    ///
    /// # Errors
    /// Only if a bundled file is broken (tested not to be).
    pub fn bundled_av() -> Result<DomainBundle, BundleError> {
        DomainBundle::bundled("av-passing", DEFAULT_KAPPA)
    }

    /// The bundled domain directory `domain` (one of [`bundled_domains`]), with κ₀ from its
    /// bundled file `kappa`.
    ///
    /// # Errors
    /// A domain or a κ₀ file that is not bundled (the message lists what is).
    pub fn bundled(domain: &str, kappa: &str) -> Result<DomainBundle, BundleError> {
        let Some((dir, files)) = crate::domain::kind(domain).and_then(|k| k.bundled) else {
            let bundled = bundled_domains();
            let mean = crate::suggest::closest(domain, bundled.iter().copied());
            return Err(BundleError {
                problems: vec![Problem::Io {
                    path: PathBuf::from(domain),
                    message: format!(
                        "not a bundled domain (bundled: {}){}",
                        bundled.join(", "),
                        crate::suggest::did_you_mean(mean)
                    ),
                }],
            });
        };
        let mut sources = Vec::new();
        let mut problems = Vec::new();
        for name in file_names(kappa) {
            match files.iter().find(|(n, _)| *n == name) {
                Some((_, text)) => sources.push(SourceFile::new(format!("{dir}/{name}"), *text)),
                None => problems.push(Problem::Io {
                    path: Path::new(dir).join(name),
                    message: format!(
                        "not a bundled file (bundled: {})",
                        files.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ")
                    ),
                }),
            }
        }
        if !problems.is_empty() {
            return Err(BundleError { problems });
        }
        DomainBundle::from_sources(Path::new(dir), &sources)
    }

    /// Loads the six files given in [`DOMAIN_FILES`] order (each named as it should be
    /// reported; the κ₀ file may have another name, and `sources` keeps each file's own). `domain.ron` and `levels.ron` are loaded first; the files that need them are
    /// loaded only when they loaded, and every problem found is reported.
    ///
    /// # Errors
    /// Every problem found, each `file:line:col: message`.
    ///
    /// # Panics
    /// If `sources` does not hold exactly six files.
    pub fn from_sources(
        dir: impl AsRef<Path>,
        sources: &[SourceFile],
    ) -> Result<DomainBundle, BundleError> {
        assert_eq!(sources.len(), DOMAIN_FILES.len(), "six domain files");
        let [
            domain_src,
            levels_src,
            kappa_src,
            feedback_src,
            cas_src,
            human_src,
        ] = sources
        else {
            unreachable!("checked above")
        };
        let mut problems: Vec<Problem> = Vec::new();

        let domain = load_domain(domain_src)
            .map_err(|es| problems.extend(es))
            .ok();
        let levels = LevelsConfig::load(levels_src)
            .map_err(|es| problems.extend(located(es)))
            .ok();
        let cas = levels.as_ref().and_then(|lv| {
            CasConfig::load(cas_src, &lv.levels)
                .map_err(|es| problems.extend(located(es)))
                .ok()
        });
        let (Some(domain), Some(levels)) = (domain, levels) else {
            return Err(BundleError { problems });
        };
        let dm = domain.base_model();
        let lv = &levels.levels;
        let kappa = KappaRules::load(kappa_src, dm, lv)
            .map_err(|es| problems.extend(located(es)))
            .ok();
        let takeover = domain.takeover();
        let feedback =
            FeedbackConfig::load_with_takeover(feedback_src, dm, lv, takeover.as_deref())
                .map_err(|es| problems.extend(located(es)))
                .ok();
        drop(takeover);
        let truth = domain
            .load_truth(human_src, lv)
            .map_err(|es| problems.extend(located(es)))
            .ok();
        match (kappa, feedback, cas, truth) {
            (Some(kappa), Some(feedback), Some(cas), Some(truth)) if problems.is_empty() => {
                Ok(DomainBundle {
                    dir: dir.as_ref().to_path_buf(),
                    domain,
                    levels,
                    kappa,
                    feedback,
                    cas,
                    truth,
                    sources: sources
                        .iter()
                        .map(|s| (file_name(s.name()), s.text().to_string()))
                        .collect(),
                })
            }
            _ => Err(BundleError { problems }),
        }
    }

    /// ℒ.
    pub fn levels(&self) -> &Levels {
        &self.levels.levels
    }

    /// The domain model of the file's default task.
    pub fn base_model(&self) -> &DomainModel {
        self.domain.base_model()
    }

    /// The world an agent acts in for the task model `dm` (the base model or a task's): `dm`
    /// with this directory's levels, μ, ρ, τ and CAS weights. With a κ and a λ it composes the
    /// CAS of `dm`: `Cas::new(bundle.world(dm), kappa, lambda)`.
    pub fn world<'a>(&'a self, dm: &'a DomainModel) -> World<'a> {
        World {
            domain: dm,
            levels: self.levels(),
            autonomy_cost: &self.levels.autonomy_cost,
            human_cost: &self.feedback.human_cost,
            human_transition: &self.feedback.human_transition,
            cas_config: &self.cas,
        }
    }

    /// The domain as its concrete type `T` (`cas_campus::Campus`, `cas_av::AvPassing`, or a
    /// downstream kind's), `None` if it is another.
    pub fn domain_as<T: 'static>(&self) -> Option<&T> {
        self.domain.as_any().downcast_ref::<T>()
    }

    /// κ₀ over `dm` (the base model or any task model of this domain).
    pub fn kappa0(&self, dm: &DomainModel) -> AutonomyProfile {
        self.kappa.profile(dm, self.levels())
    }

    /// A fresh λ̂ estimator as `feedback.ron` configures it.
    ///
    /// # Errors
    /// None for a model of this domain (the configuration was validated on load).
    pub fn estimator(
        &self,
        dm: &DomainModel,
    ) -> Result<Box<dyn FeedbackEstimator + Send>, cas_feedback::FeedbackError> {
        self.feedback.estimator(dm, self.levels())
    }
}

/// The last component of a source's name (`domains/campus/kappa.ron` → `kappa.ron`).
fn file_name(name: &str) -> String {
    Path::new(name)
        .file_name()
        .map_or_else(|| name.to_string(), |n| n.to_string_lossy().into_owned())
}

/// A loader's located problems as bundle problems.
fn located(errors: Vec<FileError>) -> impl Iterator<Item = Problem> {
    errors.into_iter().map(Problem::File)
}

/// `domain.ron` through the loader of the kind it names (`kind: "campus"`); a file without
/// `kind`, written before the field existed, is a campus file if it has a `map` and an AV file
/// if it has `locations`.
fn load_domain(src: &SourceFile) -> Result<Arc<dyn TaskDomain>, Vec<Problem>> {
    let probe: KindProbe = src
        .parse_all()
        .map_err(|e| e.into_iter().map(Problem::File).collect::<Vec<_>>())?;
    let kind = match (&probe.kind, probe.map.0, probe.locations.0) {
        (Some(name), _, _) => crate::domain::kind(name).ok_or_else(|| {
            let names: Vec<&str> = crate::domain::kinds().iter().map(|k| k.name).collect();
            vec![Problem::File(src.error_at(
                "kind",
                0,
                format!(
                    "unknown domain kind `{name}` (known: {}){}",
                    names.join(", "),
                    crate::suggest::did_you_mean(crate::suggest::closest(name, names))
                ),
            ))]
        })?,
        (None, true, false) => crate::domain::kind("campus").expect("a built-in kind"),
        (None, false, true) => crate::domain::kind("av-passing").expect("a built-in kind"),
        (None, has_map, has_locations) => {
            return Err(vec![Problem::File(src.error_at_start(format!(
                "cannot tell which domain this is: say `kind: \"campus\"`, `kind: \"av-passing\"` \
                 or `kind: \"generic\"` (a file without `kind` is a campus file if it has a `map` \
                 field, an AV file if it has `locations`; this one has {})",
                match (has_map, has_locations) {
                    (true, true) => "both",
                    _ => "neither",
                }
            )))]);
        }
    };
    (kind.load)(src).map_err(|es| es.into_iter().map(Problem::File).collect())
}
