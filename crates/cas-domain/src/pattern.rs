//! Patterns over state features and actions: the shared condition language of κ₀ rules,
//! simulated humans and feedback estimators.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::{ActionId, DomainModel, StateId};

/// Which actions a pattern covers.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ActionFilter {
    /// Every action.
    Any,
    /// Only the named actions.
    Only(Vec<String>),
}

/// A condition on (s, a): each listed feature of s takes one of the listed values, and a passes
/// the action filter. An empty `when` matches every state.
///
/// In RON: `(when: {"obstacle": ["crosswalk"], "traffic": ["light", "heavy"]}, actions: Only(["cross"]))`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pattern {
    /// Feature name → accepted values.
    pub when: BTreeMap<String, Vec<String>>,
    /// The actions covered.
    pub actions: ActionFilter,
}

/// A name in a [`Pattern`] that the domain does not know.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum PatternError {
    /// The feature does not exist.
    #[error("unknown feature `{feature}` (known: {known})")]
    UnknownFeature {
        /// The name used.
        feature: String,
        /// The domain's features, comma separated.
        known: String,
    },
    /// The feature exists but has no such value.
    #[error("feature `{feature}` has no value `{value}` (known: {known})")]
    UnknownValue {
        /// The feature.
        feature: String,
        /// The value used.
        value: String,
        /// The feature's values, comma separated.
        known: String,
    },
    /// A feature is listed with no accepted value, so the pattern could never match.
    #[error("feature `{feature}` lists no value, so the pattern never matches")]
    NoValues {
        /// The feature.
        feature: String,
    },
    /// The action does not exist.
    #[error("unknown action `{action}` (known: {known})")]
    UnknownAction {
        /// The name used.
        action: String,
        /// The domain's actions, comma separated.
        known: String,
    },
    /// An agent-side pattern names a feature the agent cannot observe.
    #[error("feature `{feature}` is hidden from the agent (only the human sees it)")]
    HiddenFeature {
        /// The feature.
        feature: String,
    },
    /// `Only([])` covers no action, so the pattern could never match.
    #[error("`Only([])` lists no action, so the pattern never matches")]
    NoActions,
}

/// A [`Pattern`] resolved against one domain's schema and action alphabet.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CompiledPattern {
    /// (feature index, accepted value codes as a mask).
    conditions: Vec<(usize, Vec<bool>)>,
    /// Accepted actions as a mask; `None` accepts all.
    actions: Option<Vec<bool>>,
}

impl Pattern {
    /// Resolves names against `model`.
    ///
    /// # Errors
    /// The first unknown feature, value or action, or an empty value or action list.
    pub fn compile(&self, model: &DomainModel) -> Result<CompiledPattern, PatternError> {
        self.compile_with(model, true).map_err(first)
    }

    /// Resolves names against `model` for use by the *agent*: hidden features are rejected.
    ///
    /// # Errors
    /// As [`Pattern::compile`], plus [`PatternError::HiddenFeature`].
    pub fn compile_for_agent(&self, model: &DomainModel) -> Result<CompiledPattern, PatternError> {
        self.compile_with(model, false).map_err(first)
    }

    /// As [`Pattern::compile`], reporting every problem instead of the first.
    ///
    /// # Errors
    /// Every unknown feature, value and action, and every empty value or action list (at least
    /// one), features in name order, then actions in the order listed.
    pub fn compile_all(&self, model: &DomainModel) -> Result<CompiledPattern, Vec<PatternError>> {
        self.compile_with(model, true)
    }

    /// As [`Pattern::compile_for_agent`], reporting every problem instead of the first.
    ///
    /// # Errors
    /// As [`Pattern::compile_all`], plus every hidden feature.
    pub fn compile_for_agent_all(
        &self,
        model: &DomainModel,
    ) -> Result<CompiledPattern, Vec<PatternError>> {
        self.compile_with(model, false)
    }

    fn compile_with(
        &self,
        model: &DomainModel,
        may_see_hidden: bool,
    ) -> Result<CompiledPattern, Vec<PatternError>> {
        let schema = model.schema();
        let mut errors = Vec::new();
        let mut conditions = Vec::with_capacity(self.when.len());
        for (feature, values) in &self.when {
            let Some(f) = schema.index(feature) else {
                errors.push(PatternError::UnknownFeature {
                    feature: feature.clone(),
                    known: schema.names().join(", "),
                });
                continue;
            };
            if !may_see_hidden && schema.is_hidden(f) {
                errors.push(PatternError::HiddenFeature {
                    feature: feature.clone(),
                });
                continue;
            }
            if values.is_empty() {
                errors.push(PatternError::NoValues {
                    feature: feature.clone(),
                });
                continue;
            }
            let mut mask = vec![false; schema.values(f).len()];
            for value in values {
                match schema.code(f, value) {
                    Some(code) => mask[code as usize] = true,
                    None => errors.push(PatternError::UnknownValue {
                        feature: feature.clone(),
                        value: value.clone(),
                        known: schema.values(f).join(", "),
                    }),
                }
            }
            conditions.push((f, mask));
        }
        let actions = match &self.actions {
            ActionFilter::Any => None,
            ActionFilter::Only(names) if names.is_empty() => {
                errors.push(PatternError::NoActions);
                None
            }
            ActionFilter::Only(names) => {
                let mut mask = vec![false; model.n_actions()];
                for name in names {
                    match model.action_id(name) {
                        Some(a) => mask[a.index()] = true,
                        None => errors.push(PatternError::UnknownAction {
                            action: name.clone(),
                            known: model.action_names().join(", "),
                        }),
                    }
                }
                Some(mask)
            }
        };
        if !errors.is_empty() {
            return Err(errors);
        }
        Ok(CompiledPattern {
            conditions,
            actions,
        })
    }
}

/// The first of a non-empty list of problems (what the single-error constructors report).
fn first(errors: Vec<PatternError>) -> PatternError {
    errors
        .into_iter()
        .next()
        .expect("compile_with returns Err only after pushing a problem")
}

impl CompiledPattern {
    /// Whether (s, a) of `model` matches. `model` must be the one the pattern was compiled for.
    pub fn matches(&self, model: &DomainModel, s: StateId, a: ActionId) -> bool {
        self.matches_state(model, s) && self.matches_action(a)
    }

    /// Whether the state part matches.
    pub fn matches_state(&self, model: &DomainModel, s: StateId) -> bool {
        let codes = model.feature_codes(s);
        self.conditions
            .iter()
            .all(|(f, mask)| mask[codes[*f] as usize])
    }

    /// Whether the action part matches.
    pub fn matches_action(&self, a: ActionId) -> bool {
        self.actions
            .as_ref()
            .is_none_or(|mask| mask.get(a.index()).copied().unwrap_or(false))
    }
}
