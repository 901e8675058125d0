//! `feedback.ron`: what the agent knows or assumes about the human (ρ, λ̂'s estimator, τ).

use cas_autonomy::{Levels, UnknownLevel};
use cas_domain::{
    ActionId, DomainModel, Entries, FileError, SourceFile, StateId, cost_too_large, in_file_order,
    just_after, quoted,
};
use serde::Deserialize;

use crate::estimate::{l2_problem, prior_problem, resolve_features};
use crate::{
    CountsEstimator, FeedbackError, FeedbackEstimator, HumanCost, HumanTransition,
    LogisticEstimator, Signal,
};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FeedbackFile {
    human_cost: Entries<f64>,
    #[serde(default)]
    signal_cost: Entries<f64>,
    estimator: EstimatorFile,
    human_transition: TransitionFile,
    #[serde(default)]
    copy_verified_to_supervised: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
enum EstimatorFile {
    Counts {
        key: Vec<String>,
        prior: f64,
    },
    Logistic {
        features: Vec<String>,
        interactions: bool,
        l2: f64,
    },
}

#[derive(Deserialize)]
enum TransitionFile {
    MostLikely,
    SameAsDomain,
    DomainTakeover,
}

/// A domain's own takeover τ(s, a, ·), for `human_transition: DomainTakeover` (for instance the
/// AV's "the human completes the pass safely"). It returns the outcomes of one (s, a) row.
pub type DomainTakeover<'a> = &'a dyn Fn(StateId, ActionId) -> Vec<(StateId, f64)>;

/// `signal_cost: {"override": 3.0, …}` applied to ρ, or `None` after pushing every problem
/// onto `errors`: names checked, each signal at most once, every cost finite and ≥ 0. ∅ and ⊕
/// may be priced too (the human's effort of watching or approving).
fn signal_costs(
    src: &SourceFile,
    rho: HumanCost,
    entries: &[(String, f64)],
    errors: &mut Vec<FileError>,
) -> Option<HumanCost> {
    let before = errors.len();
    let mut costs: Vec<(Signal, f64)> = Vec::new();
    for (name, value) in entries {
        let at = |occurrence: usize, message: String| {
            src.error_at(&quoted(name), occurrence, format!("signal_cost: {message}"))
        };
        let Some(signal) = Signal::from_name(name) else {
            errors.push(at(
                0,
                format!(
                    "unknown signal `{name}` (known: {})",
                    Signal::ALL.map(Signal::name).join(", ")
                ),
            ));
            continue;
        };
        // A signal given twice was refused when the file was parsed (a map key twice).
        if !(value.is_finite() && *value >= 0.0) {
            let e = FeedbackError::SignalCost {
                signal: name.clone(),
                value: *value,
            };
            errors.push(at(0, e.to_string()));
            continue;
        }
        if let Some(message) = cost_too_large(&format!("the cost of signal `{name}`"), *value) {
            errors.push(at(0, message));
            continue;
        }
        costs.push((signal, *value));
    }
    if errors.len() > before {
        return None;
    }
    rho.with_signal_costs(&costs)
        .map_err(|e| errors.push(src.error_at("signal_cost", 0, format!("signal_cost: {e}"))))
        .ok()
}

/// Which estimator λ̂ uses, as configured (validated against a domain when loaded).
#[derive(Clone, Debug, PartialEq)]
pub enum EstimatorSpec {
    /// [`CountsEstimator`] keyed on these visible features, with a Beta(prior, prior) prior.
    Counts {
        /// The visible features the key uses (the action and level are always part of it).
        key: Vec<String>,
        /// The symmetric Beta prior, > 0.
        prior: f64,
    },
    /// [`LogisticEstimator`] over these visible features (and the level).
    Logistic {
        /// The visible features.
        features: Vec<String>,
        /// Whether pairwise interaction terms are included.
        interactions: bool,
        /// The L2 penalty, > 0.
        l2: f64,
    },
}

impl EstimatorSpec {
    /// A fresh (untrained) estimator for `dm` and `levels`.
    ///
    /// # Errors
    /// An unknown, hidden or repeated feature, or a prior or penalty that is not positive.
    pub fn build(
        &self,
        dm: &DomainModel,
        levels: &Levels,
        copy_verified_to_supervised: bool,
    ) -> Result<Box<dyn FeedbackEstimator + Send>, FeedbackError> {
        Ok(match self {
            EstimatorSpec::Counts { key, prior } => Box::new(CountsEstimator::new(
                dm,
                levels,
                key,
                *prior,
                copy_verified_to_supervised,
            )?),
            EstimatorSpec::Logistic {
                features,
                interactions,
                l2,
            } => Box::new(LogisticEstimator::new(
                dm,
                levels,
                features,
                *interactions,
                *l2,
                copy_verified_to_supervised,
            )?),
        })
    }
}

/// The contents of `feedback.ron`.
#[derive(Clone, Debug, PartialEq)]
pub struct FeedbackConfig {
    /// ρ: one cost per level (`human_cost`) and, optionally, one per signal (`signal_cost`).
    pub human_cost: HumanCost,
    /// λ̂'s estimator.
    pub estimator: EstimatorSpec,
    /// τ.
    pub human_transition: HumanTransition,
    /// The authors' option: every verified observation also counts as data for every
    /// supervised level (pycas-campus.md §9, row 8). Optional in the file, default `false`.
    pub copy_verified_to_supervised: bool,
}

impl FeedbackConfig {
    /// Parses and validates `feedback.ron` against `dm` (estimator features must be visible)
    /// and `levels` (ρ must give every level).
    ///
    /// # Errors
    /// Every problem found, in file order, each naming the file and line: a RON syntax or
    /// schema error (alone: parsing stops there), an unknown level in `human_cost`, a level
    /// given twice or missing, a negative or non-finite cost, an unknown, hidden or repeated
    /// estimator feature, a non-positive prior or l2.
    pub fn load(
        src: &SourceFile,
        dm: &DomainModel,
        levels: &Levels,
    ) -> Result<FeedbackConfig, Vec<FileError>> {
        FeedbackConfig::load_with_takeover(src, dm, levels, None)
    }

    /// As [`FeedbackConfig::load`], for a domain that defines its own takeover τ: the file may
    /// then say `human_transition: DomainTakeover`.
    ///
    /// # Errors
    /// As [`FeedbackConfig::load`]; also `DomainTakeover` when `takeover` is `None`, or a
    /// takeover row that is not a distribution.
    pub fn load_with_takeover(
        src: &SourceFile,
        dm: &DomainModel,
        levels: &Levels,
        takeover: Option<DomainTakeover<'_>>,
    ) -> Result<FeedbackConfig, Vec<FileError>> {
        let file: FeedbackFile = src.parse_all()?;
        let mut errors = Vec::new();
        let human_cost = human_cost(src, levels, &file.human_cost, &mut errors)
            .and_then(|rho| signal_costs(src, rho, &file.signal_cost.0, &mut errors));
        let estimator = match file.estimator {
            EstimatorFile::Counts { key, prior } => EstimatorSpec::Counts { key, prior },
            EstimatorFile::Logistic {
                features,
                interactions,
                l2,
            } => EstimatorSpec::Logistic {
                features,
                interactions,
                l2,
            },
        };
        let estimator_ok = check_estimator(
            src,
            dm,
            levels,
            &estimator,
            file.copy_verified_to_supervised,
        );
        let estimator_ok = estimator_ok.map_err(|e| errors.extend(e)).is_ok();
        let human_transition = match file.human_transition {
            TransitionFile::MostLikely => Some(HumanTransition::MostLikely),
            TransitionFile::SameAsDomain => Some(HumanTransition::SameAsDomain),
            TransitionFile::DomainTakeover => match takeover {
                Some(f) => HumanTransition::explicit(dm, f)
                    .map_err(|e| {
                        errors.push(src.error_at(
                            "DomainTakeover",
                            0,
                            format!("human_transition: {e}"),
                        ));
                    })
                    .ok(),
                None => {
                    errors.push(src.error_at(
                        "DomainTakeover",
                        0,
                        "human_transition: this domain defines no takeover of its own; \
                         use `MostLikely` or `SameAsDomain`",
                    ));
                    None
                }
            },
        };
        match (human_cost, human_transition) {
            (Some(human_cost), Some(human_transition)) if estimator_ok && errors.is_empty() => {
                Ok(FeedbackConfig {
                    human_cost,
                    estimator,
                    human_transition,
                    copy_verified_to_supervised: file.copy_verified_to_supervised,
                })
            }
            _ => Err(in_file_order(errors)),
        }
    }

    /// A fresh estimator as configured.
    ///
    /// # Errors
    /// As [`EstimatorSpec::build`] (only if `dm` is not the domain the file was loaded for).
    pub fn estimator(
        &self,
        dm: &DomainModel,
        levels: &Levels,
    ) -> Result<Box<dyn FeedbackEstimator + Send>, FeedbackError> {
        self.estimator
            .build(dm, levels, self.copy_verified_to_supervised)
    }
}

/// ρ from the `human_cost` map, or `None` after pushing every problem onto `errors`: each
/// entry's problems at that entry's level name, missing levels at `human_cost`.
fn human_cost(
    src: &SourceFile,
    levels: &Levels,
    entries: &Entries<f64>,
    errors: &mut Vec<FileError>,
) -> Option<HumanCost> {
    let before = errors.len();
    let mut cursor = src.locate("human_cost", 0);
    let mut costs: Vec<Option<f64>> = vec![None; levels.len()];
    for (name, value) in &entries.0 {
        // Each entry's name is the next occurrence of it after the previous entry's.
        let at = cursor.and_then(|pos| src.locate_after(pos, &quoted(name)));
        cursor = at.map(just_after).or(cursor);
        let error = |message: String| FileError {
            file: src.name().to_string(),
            line: at.map_or(0, |p| p.0),
            column: at.map_or(0, |p| p.1),
            message,
        };
        match levels.level(name) {
            None => {
                let e = UnknownLevel {
                    name: name.clone(),
                    known: levels.names().join(", "),
                };
                errors.push(error(format!("human_cost: {e}")));
            }
            // A level given twice was refused when the file was parsed (a map key twice).
            Some(l) => costs[l.index()] = Some(*value),
        }
        if !(value.is_finite() && *value >= 0.0) {
            let e = FeedbackError::HumanCost {
                level: name.clone(),
                value: *value,
            };
            errors.push(error(e.to_string()));
        } else if let Some(message) =
            cost_too_large(&format!("the human cost of level `{name}`"), *value)
        {
            errors.push(error(format!("human_cost: {message}")));
        }
    }
    let missing: Vec<String> = levels
        .iter()
        .filter(|l| costs[l.index()].is_none())
        .map(|l| format!("`{}`", levels.name(l)))
        .collect();
    if !missing.is_empty() {
        let (noun, names) = match missing.len() {
            1 => ("level", missing.join("")),
            _ => ("levels", missing.join(", ")),
        };
        errors.push(src.error_at(
            "human_cost",
            0,
            format!("human_cost gives no cost for {noun} {names} (every level needs one)"),
        ));
    }
    if errors.len() > before {
        return None;
    }
    let rho: Vec<f64> = costs.iter().flatten().copied().collect();
    // Every level has a finite, non-negative cost here; should `HumanCost::new` still refuse
    // them, that is reported too.
    HumanCost::new(levels, rho)
        .map_err(|e| errors.push(src.error_at("human_cost", 0, e.to_string())))
        .ok()
}

/// Every problem of the estimator: unknown, hidden or repeated features at their names (in the
/// order listed, after `estimator`), a bad prior or l2 at its field.
fn check_estimator(
    src: &SourceFile,
    dm: &DomainModel,
    levels: &Levels,
    spec: &EstimatorSpec,
    copy_verified_to_supervised: bool,
) -> Result<(), Vec<FileError>> {
    let from = src.locate("estimator", 0);
    let (names, parameter, parameter_problem) = match spec {
        EstimatorSpec::Counts { key, prior } => (key, "prior", prior_problem(*prior)),
        EstimatorSpec::Logistic { features, l2, .. } => (features, "l2", l2_problem(*l2)),
    };
    let (_, feature_problems) = resolve_features(dm, names);
    let mut errors = Vec::new();
    let mut problems = feature_problems.into_iter().peekable();
    let mut cursor = from;
    for (k, name) in names.iter().enumerate() {
        let at = cursor.and_then(|pos| src.locate_after(pos, &quoted(name)));
        cursor = at.map(just_after).or(cursor);
        while let Some((_, e)) = problems.next_if(|(i, _)| *i == k) {
            errors.push(FileError {
                file: src.name().to_string(),
                line: at.map_or(0, |p| p.0),
                column: at.map_or(0, |p| p.1),
                message: format!("estimator: {e}"),
            });
        }
    }
    if let Some(e) = parameter_problem {
        errors.push(src.error_after(from, parameter, format!("estimator: {e}")));
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    // Every problem the constructors check was checked above; anything else they find is
    // still an error of this file.
    spec.build(dm, levels, copy_verified_to_supervised)
        .map(drop)
        .map_err(|e| vec![src.error_after(from, "estimator", format!("estimator: {e}"))])
}

#[cfg(test)]
mod tests;
