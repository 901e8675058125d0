//! [`DomainBundle`]: a domain directory loaded into every part of a whole CAS.
//!
//! A domain directory holds six RON files (docs/domain-files.md), each parsed by its owner
//! crate's loader, so every error keeps that loader's `file:line:col`. This module only reads
//! the files, decides which domain `domain.ron` describes, collects *all* problems before
//! failing, and hands the domain's own takeover τ to the feedback loader where the domain has
//! one (`human_transition: DomainTakeover`; for the AV, `cas_av::AvPassing::takeover`).

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use cas_autonomy::{AutonomyProfile, KappaRules, Levels, LevelsConfig};
use cas_av::AvPassing;
use cas_campus::Campus;
use cas_compose::CasConfig;
use cas_domain::{DomainModel, FileError, SourceFile, StateId};
use cas_feedback::{FeedbackConfig, FeedbackEstimator, HumanTruth};
use serde::Deserialize;
use serde::de::{Deserializer, IgnoredAny};

/// The κ₀ file a domain directory is loaded with unless another is named.
pub const DEFAULT_KAPPA: &str = "kappa.ron";

/// The domain directories compiled into the crate ([`DomainBundle::bundled`]).
pub const BUNDLED_DOMAINS: [&str; 2] = ["campus", "av-passing"];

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

/// Which world a domain directory describes.
#[derive(Clone, Debug)]
pub enum Domain {
    /// The campus delivery robot (`cas-campus`; its `domain.ron` has a `map`).
    Campus(Campus),
    /// AV obstacle passing (`cas-av`; its `domain.ron` has `locations`).
    Av(AvPassing),
}

impl Domain {
    /// `campus` or `av-passing`.
    pub fn kind(&self) -> &'static str {
        match self {
            Domain::Campus(_) => "campus",
            Domain::Av(_) => "av-passing",
        }
    }

    /// The domain model of the file's default task (campus: its `task`; AV: the first
    /// location's start). Every task model has the same states, ids and rows.
    pub fn base_model(&self) -> &DomainModel {
        match self {
            Domain::Campus(c) => c.model(),
            Domain::Av(av) => av.domain_model(),
        }
    }

    /// The grid cell `(row, col)` of state `s` (campus); `None` for the AV.
    pub fn cell_of(&self, s: StateId) -> Option<(u32, u32)> {
        match self {
            Domain::Campus(c) => c
                .cell_of(s)
                .map(|(r, col)| (u32::try_from(r).unwrap_or(u32::MAX), col as u32)),
            Domain::Av(_) => None,
        }
    }
}

/// Every part of a whole CAS, loaded from one domain directory.
///
/// The agent-side parts ([`DomainBundle::kappa`], [`DomainBundle::feedback`]) and the simulated
/// human's truth ([`DomainBundle::truth`]) are kept apart, as in the files.
#[derive(Clone, Debug)]
pub struct DomainBundle {
    /// Where the files came from (a directory, or the label of bundled sources).
    pub dir: PathBuf,
    /// The world and its domain model.
    pub domain: Domain,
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

/// Only the fields that tell the two domain formats apart; the rest is ignored.
#[derive(Deserialize)]
struct KindProbe {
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

    /// The bundled domain directory `domain` (one of [`BUNDLED_DOMAINS`]), with κ₀ from its
    /// bundled file `kappa`.
    ///
    /// # Errors
    /// A domain or a κ₀ file that is not bundled (the message lists what is).
    pub fn bundled(domain: &str, kappa: &str) -> Result<DomainBundle, BundleError> {
        let (dir, files): (&str, &[(&str, &str)]) = match domain {
            "campus" => ("domains/campus", &cas_campus::bundled::FILES),
            "av-passing" => ("domains/av-passing", &cas_av::bundled::FILES),
            other => {
                let mean = crate::suggest::closest(other, BUNDLED_DOMAINS);
                return Err(BundleError {
                    problems: vec![Problem::Io {
                        path: PathBuf::from(other),
                        message: format!(
                            "not a bundled domain (bundled: {}){}",
                            BUNDLED_DOMAINS.join(", "),
                            crate::suggest::did_you_mean(mean)
                        ),
                    }],
                });
            }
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
        let feedback = load_feedback(feedback_src, &domain, lv)
            .map_err(|es| problems.extend(located(es)))
            .ok();
        let truth = HumanTruth::load(human_src, dm, lv)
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

fn load_domain(src: &SourceFile) -> Result<Domain, Vec<Problem>> {
    let probe: KindProbe = src
        .parse_all()
        .map_err(|e| e.into_iter().map(Problem::File).collect::<Vec<_>>())?;
    match (probe.map.0, probe.locations.0) {
        (true, false) => Campus::from_sources(src).map(Domain::Campus).map_err(|e| {
            let located = e.file_errors();
            if located.is_empty() {
                vec![Problem::File(src.error(e.to_string()))]
            } else {
                located.iter().cloned().map(Problem::File).collect()
            }
        }),
        (false, true) => AvPassing::from_sources(src).map(Domain::Av).map_err(|e| {
            let located = e.problems();
            if located.is_empty() {
                vec![Problem::File(src.error(e.to_string()))]
            } else {
                located.iter().cloned().map(Problem::File).collect()
            }
        }),
        (has_map, has_locations) => Err(vec![Problem::File(src.error_at_start(format!(
            "cannot tell which domain this is: a campus file has a `map` field, an AV file a \
             `locations` field; this one has {}",
            match (has_map, has_locations) {
                (true, true) => "both",
                _ => "neither",
            }
        )))]),
    }
}

/// `feedback.ron` through its owner's loader, offering the domain's own takeover τ where the
/// domain has one (the AV's `takeover`, as its `domain.ron` configures it), so `human_transition: DomainTakeover` resolves there
/// and is a located error elsewhere.
fn load_feedback(
    src: &SourceFile,
    domain: &Domain,
    levels: &Levels,
) -> Result<FeedbackConfig, Vec<FileError>> {
    match domain {
        Domain::Av(av) => {
            let takeover = |s: StateId, a| av.takeover(s, a);
            FeedbackConfig::load_with_takeover(src, domain.base_model(), levels, Some(&takeover))
        }
        Domain::Campus(_) => FeedbackConfig::load(src, domain.base_model(), levels),
    }
}
