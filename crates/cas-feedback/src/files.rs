//! `feedback.ron`: what the agent knows or assumes about the human (ρ, λ̂'s estimator, τ).

use std::fmt;

use cas_autonomy::Levels;
use cas_autonomy::rules::quoted;
use cas_domain::{ActionId, DomainModel, FileError, SourceFile, StateId};
use serde::Deserialize;
use serde::de::{Deserializer, MapAccess, Visitor};

use crate::{
    CountsEstimator, FeedbackError, FeedbackEstimator, HumanCost, HumanTransition,
    LogisticEstimator, Signal,
};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FeedbackFile {
    human_cost: CostMap,
    #[serde(default)]
    signal_cost: CostMap,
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

/// A RON map kept as a list, so a level given twice is noticed.
#[derive(Default)]
struct CostMap(Vec<(String, f64)>);

impl<'de> Deserialize<'de> for CostMap {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<CostMap, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = CostMap;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a map from name to cost")
            }
            fn visit_map<M: MapAccess<'de>>(self, mut m: M) -> Result<CostMap, M::Error> {
                let mut out = Vec::new();
                while let Some(entry) = m.next_entry::<String, f64>()? {
                    out.push(entry);
                }
                Ok(CostMap(out))
            }
        }
        d.deserialize_map(V)
    }
}

/// `signal_cost: {"override": 3.0, …}`: names checked, each signal at most once, every cost
/// finite and ≥ 0. ∅ and ⊕ may be priced too (the human's effort of watching or approving).
fn signal_costs(
    src: &SourceFile,
    rho: HumanCost,
    entries: &[(String, f64)],
) -> Result<HumanCost, FileError> {
    let mut costs: Vec<(Signal, f64)> = Vec::new();
    for (name, value) in entries {
        let at = |occurrence: usize, message: String| {
            src.error_at(&quoted(name), occurrence, format!("signal_cost: {message}"))
        };
        let Some(signal) = Signal::from_name(name) else {
            return Err(at(
                0,
                format!(
                    "unknown signal `{name}` (known: {})",
                    Signal::ALL.map(Signal::name).join(", ")
                ),
            ));
        };
        if costs.iter().any(|(s, _)| *s == signal) {
            return Err(at(1, format!("signal `{name}` is given twice")));
        }
        costs.push((signal, *value));
    }
    rho.with_signal_costs(&costs).map_err(|e| {
        let name = match &e {
            FeedbackError::SignalCost { signal, .. } => quoted(signal),
            _ => "signal_cost".to_string(),
        };
        src.error_at(&name, 0, format!("signal_cost: {e}"))
    })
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
    ) -> Result<Box<dyn FeedbackEstimator>, FeedbackError> {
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
    /// A [`FileError`] naming the file and line: RON syntax or schema errors, an unknown level
    /// in `human_cost`, a level given twice or missing, a negative or non-finite cost, an
    /// unknown, hidden or repeated estimator feature, a non-positive prior or l2.
    pub fn load(
        src: &SourceFile,
        dm: &DomainModel,
        levels: &Levels,
    ) -> Result<FeedbackConfig, FileError> {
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
    ) -> Result<FeedbackConfig, FileError> {
        let file: FeedbackFile = src.parse()?;
        let mut costs: Vec<Option<f64>> = vec![None; levels.len()];
        for (name, value) in &file.human_cost.0 {
            let l = levels
                .set_of(&[name])
                .map_err(|e| src.error_at(&quoted(name), 0, format!("human_cost: {e}")))?;
            let l = l.min().expect("one level");
            if costs[l.index()].replace(*value).is_some() {
                return Err(src.error_at(
                    &quoted(name),
                    1,
                    format!("human_cost: level `{name}` is given twice"),
                ));
            }
            if !(value.is_finite() && *value >= 0.0) {
                return Err(src.error_at(
                    &quoted(name),
                    0,
                    FeedbackError::HumanCost {
                        level: name.clone(),
                        value: *value,
                    }
                    .to_string(),
                ));
            }
        }
        let mut rho = Vec::with_capacity(levels.len());
        for (l, c) in levels.iter().zip(&costs) {
            match c {
                Some(c) => rho.push(*c),
                None => {
                    return Err(src.error_at(
                        "human_cost",
                        0,
                        format!(
                            "human_cost gives no cost for level `{}` (every level needs one)",
                            levels.name(l)
                        ),
                    ));
                }
            }
        }
        let mut human_cost = HumanCost::new(levels, rho).map_err(|e| src.error(e.to_string()))?;
        if !file.signal_cost.0.is_empty() {
            human_cost = signal_costs(src, human_cost, &file.signal_cost.0)?;
        }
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
        if let Err(e) = estimator.build(dm, levels, file.copy_verified_to_supervised) {
            let needle = match &e {
                FeedbackError::UnknownFeature { feature, .. }
                | FeedbackError::HiddenFeature { feature } => quoted(feature),
                FeedbackError::DuplicateFeature { feature } => {
                    return Err(src.error_at(&quoted(feature), 1, format!("estimator: {e}")));
                }
                _ => match estimator {
                    EstimatorSpec::Counts { .. } => "prior".to_string(),
                    EstimatorSpec::Logistic { .. } => "l2".to_string(),
                },
            };
            return Err(src.error_at(&needle, 0, format!("estimator: {e}")));
        }
        let human_transition = match file.human_transition {
            TransitionFile::MostLikely => HumanTransition::MostLikely,
            TransitionFile::SameAsDomain => HumanTransition::SameAsDomain,
            TransitionFile::DomainTakeover => match takeover {
                Some(f) => HumanTransition::explicit(dm, f).map_err(|e| {
                    src.error_at("DomainTakeover", 0, format!("human_transition: {e}"))
                })?,
                None => {
                    return Err(src.error_at(
                        "DomainTakeover",
                        0,
                        "human_transition: this domain defines no takeover of its own; \
                         use `MostLikely` or `SameAsDomain`",
                    ));
                }
            },
        };
        Ok(FeedbackConfig {
            human_cost,
            estimator,
            human_transition,
            copy_verified_to_supervised: file.copy_verified_to_supervised,
        })
    }

    /// A fresh estimator as configured.
    ///
    /// # Errors
    /// As [`EstimatorSpec::build`] (only if `dm` is not the domain the file was loaded for).
    pub fn estimator(
        &self,
        dm: &DomainModel,
        levels: &Levels,
    ) -> Result<Box<dyn FeedbackEstimator>, FeedbackError> {
        self.estimator
            .build(dm, levels, self.copy_verified_to_supervised)
    }
}

#[cfg(test)]
mod tests;
