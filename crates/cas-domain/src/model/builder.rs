//! [`DomainBuilder`]: states, features and transitions collected, then validated.

use std::collections::BTreeMap;

use cas_ssp::{ActionId, StateId, Successor};

use super::domain::{DomainModel, Rows, Vocabulary, finish};
use super::error::DomainError;
use super::schema::FeatureSchema;

/// Collects states, features and transitions, then validates them into a [`DomainModel`].
#[derive(Clone, Debug)]
pub struct DomainBuilder {
    name: String,
    action_names: Vec<String>,
    schema: FeatureSchema,
    state_names: Vec<String>,
    state_index: BTreeMap<String, StateId>,
    state_features: Vec<u16>,
    /// Per state: (action, cost, successors), in insertion order.
    rows: Vec<Vec<(ActionId, f64, Vec<Successor>)>>,
}

impl DomainBuilder {
    /// A builder for a model called `name` with the given action alphabet and feature schema.
    pub fn new<S: Into<String>>(
        name: impl Into<String>,
        actions: impl IntoIterator<Item = S>,
        schema: FeatureSchema,
    ) -> DomainBuilder {
        DomainBuilder {
            name: name.into(),
            action_names: actions.into_iter().map(Into::into).collect(),
            schema,
            state_names: Vec::new(),
            state_index: BTreeMap::new(),
            state_features: Vec::new(),
            rows: Vec::new(),
        }
    }

    /// Adds a state with a value for *every* feature of the schema; returns its id.
    ///
    /// # Errors
    /// A duplicate name, an unknown feature or value, or a missing feature.
    pub fn add_state<'a>(
        &mut self,
        name: impl Into<String>,
        features: impl IntoIterator<Item = (&'a str, &'a str)>,
    ) -> Result<StateId, DomainError> {
        let name = name.into();
        if self.state_index.contains_key(&name) {
            return Err(DomainError::DuplicateState(name));
        }
        let k = self.schema.len();
        let mut codes: Vec<Option<u16>> = vec![None; k];
        for (feature, value) in features {
            let err = |message: String| DomainError::StateFeatures {
                state: name.clone(),
                message,
            };
            let f = self
                .schema
                .index(feature)
                .ok_or_else(|| err(format!("unknown feature `{feature}`")))?;
            let code = self
                .schema
                .code(f, value)
                .ok_or_else(|| err(format!("feature `{feature}` has no value `{value}`")))?;
            if codes[f].replace(code).is_some() {
                return Err(err(format!("feature `{feature}` is given twice")));
            }
        }
        for (f, code) in codes.iter().enumerate() {
            match code {
                Some(code) => self.state_features.push(*code),
                None => {
                    self.state_features.truncate(self.state_names.len() * k);
                    return Err(DomainError::StateFeatures {
                        state: name,
                        message: format!("feature `{}` is missing", self.schema.names()[f]),
                    });
                }
            }
        }
        let id = StateId::new(self.state_names.len());
        self.state_index.insert(name.clone(), id);
        self.state_names.push(name);
        self.rows.push(Vec::new());
        Ok(id)
    }

    /// The id of the state called `name`, if added.
    pub fn state_id(&self, name: &str) -> Option<StateId> {
        self.state_index.get(name).copied()
    }

    /// The number of states added so far.
    pub fn n_states(&self) -> usize {
        self.state_names.len()
    }

    /// Adds action `action` to state `s` with cost `cost` and successors T(s, a, ·).
    ///
    /// Probabilities are checked by [`DomainBuilder::build`], all at once; repeated successors
    /// are summed.
    ///
    /// # Errors
    /// An unknown state or action, or an action added twice to `s`.
    pub fn add_action(
        &mut self,
        s: StateId,
        action: &str,
        cost: f64,
        successors: impl IntoIterator<Item = (StateId, f64)>,
    ) -> Result<(), DomainError> {
        let state_name = self
            .state_names
            .get(s.index())
            .ok_or(DomainError::UnknownState(s))?
            .clone();
        let a = self
            .action_names
            .iter()
            .position(|n| n == action)
            .ok_or_else(|| DomainError::UnknownAction {
                state: state_name.clone(),
                action: action.to_string(),
                known: self.action_names.join(", "),
            })?;
        let a = ActionId::new(a);
        let rows = &mut self.rows[s.index()];
        if rows.iter().any(|r| r.0 == a) {
            return Err(DomainError::DuplicateAction {
                state: state_name,
                action: action.to_string(),
            });
        }
        let mut succ: Vec<Successor> = Vec::new();
        for (t, p) in successors {
            match succ.iter_mut().find(|x| x.state == t) {
                Some(x) => x.prob += p,
                None => succ.push(Successor::new(t, p)),
            }
        }
        succ.sort_by_key(|x| x.state);
        rows.push((a, cost, succ));
        Ok(())
    }

    /// Validates and freezes the model with start `initial` and goal set `goals`.
    ///
    /// # Errors
    /// [`DomainError::Invalid`] listing every defect by name: a row not summing to 1, a negative
    /// probability, a successor out of range, a bad cost, a non-goal state without actions, no
    /// goal, a goal unreachable from `initial`.
    pub fn build(
        self,
        initial: StateId,
        goals: impl IntoIterator<Item = StateId>,
    ) -> Result<DomainModel, DomainError> {
        let n = self.state_names.len();
        let mut goal = vec![false; n];
        for g in goals {
            *goal
                .get_mut(g.index())
                .ok_or(DomainError::UnknownState(g))? = true;
        }
        if initial.index() >= n {
            return Err(DomainError::UnknownState(initial));
        }
        let mut rows = Rows::empty();
        for mut state_rows in self.rows {
            state_rows.sort_by_key(|r| r.0);
            for (a, c, succ) in state_rows {
                rows.row_action.push(a);
                rows.row_cost.push(c);
                rows.succ.extend(succ);
                rows.succ_start.push(rows.succ.len());
            }
            rows.row_start.push(rows.row_action.len());
        }
        let vocabulary = Vocabulary {
            name: self.name,
            action_names: self.action_names,
            state_names: self.state_names,
            schema: self.schema,
            state_features: self.state_features,
        };
        finish(vocabulary, rows, initial, goal)
    }
}
