//! [`DomainModel`]: an explicit SSP with named states, actions and features.

use std::fmt;

use cas_ssp::{ActionId, Defect, Ssp, StateId, Successor, Tolerance, check};

use super::error::DomainError;
use super::schema::FeatureSchema;

/// An explicit SSP with named states and actions and categorical state features.
///
/// Implements [`Ssp`]; build one with [`DomainBuilder`](crate::DomainBuilder).
#[derive(Clone, Debug, PartialEq)]
pub struct DomainModel {
    name: String,
    action_names: Vec<String>,
    state_names: Vec<String>,
    schema: FeatureSchema,
    /// `n_states × schema.len()` value codes, row-major.
    state_features: Vec<u16>,
    row_start: Vec<usize>,
    row_action: Vec<ActionId>,
    row_cost: Vec<f64>,
    succ_start: Vec<usize>,
    succ: Vec<Successor>,
    initial: StateId,
    goal: Vec<bool>,
    /// Rows as added, before goals were made absorbing (kept so a task can be retargeted).
    original: Option<Box<Rows>>,
}

/// What a model is about, apart from its rows and task: its name, the names of its actions and
/// states, the feature schema and each state's values. A change of task keeps all of it.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Vocabulary {
    pub(super) name: String,
    pub(super) action_names: Vec<String>,
    pub(super) state_names: Vec<String>,
    pub(super) schema: FeatureSchema,
    /// `n_states × schema.len()` value codes, row-major.
    pub(super) state_features: Vec<u16>,
}

#[derive(Clone, Debug, PartialEq)]
pub(super) struct Rows {
    pub(super) row_start: Vec<usize>,
    pub(super) row_action: Vec<ActionId>,
    pub(super) row_cost: Vec<f64>,
    pub(super) succ_start: Vec<usize>,
    pub(super) succ: Vec<Successor>,
}

impl Rows {
    /// No row yet.
    pub(super) fn empty() -> Rows {
        Rows {
            row_start: vec![0],
            row_action: Vec::new(),
            row_cost: Vec::new(),
            succ_start: vec![0],
            succ: Vec::new(),
        }
    }
}

impl DomainModel {
    /// The model's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The number of states |S|.
    pub fn n_states(&self) -> usize {
        self.state_names.len()
    }

    /// The number of declared actions |A|.
    pub fn n_actions(&self) -> usize {
        self.action_names.len()
    }

    /// The number of (state, action) rows, over all states.
    pub fn n_rows(&self) -> usize {
        self.row_action.len()
    }

    /// The number of stored transitions (non-zeros of T).
    pub fn n_transitions(&self) -> usize {
        self.succ.len()
    }

    /// The name of state `s`.
    ///
    /// # Panics
    /// If `s` is out of range.
    pub fn state_name(&self, s: StateId) -> &str {
        &self.state_names[s.index()]
    }

    /// The state called `name`.
    pub fn state_id(&self, name: &str) -> Option<StateId> {
        self.state_names
            .iter()
            .position(|n| n == name)
            .map(StateId::new)
    }

    /// The declared action names, in id order.
    pub fn action_names(&self) -> &[String] {
        &self.action_names
    }

    /// The name of action `a`.
    ///
    /// # Panics
    /// If `a` is out of range.
    pub fn action_name(&self, a: ActionId) -> &str {
        &self.action_names[a.index()]
    }

    /// The action called `name`.
    pub fn action_id(&self, name: &str) -> Option<ActionId> {
        self.action_names
            .iter()
            .position(|n| n == name)
            .map(ActionId::new)
    }

    /// The feature schema.
    pub fn schema(&self) -> &FeatureSchema {
        &self.schema
    }

    /// The value codes of all features of `s`, in schema order.
    pub fn feature_codes(&self, s: StateId) -> &[u16] {
        let k = self.schema.len();
        &self.state_features[s.index() * k..(s.index() + 1) * k]
    }

    /// The value of feature `name` at `s`.
    pub fn feature(&self, s: StateId, name: &str) -> Option<&str> {
        let f = self.schema.index(name)?;
        Some(self.schema.values(f)[self.feature_codes(s)[f] as usize].as_str())
    }

    /// The goal states, ascending.
    pub fn goals(&self) -> Vec<StateId> {
        (0..self.n_states())
            .filter(|&i| self.goal[i])
            .map(StateId::new)
            .collect()
    }

    /// The rows (indices into the model's row arrays) of state `s`.
    pub fn rows(&self, s: StateId) -> std::ops::Range<usize> {
        self.row_start[s.index()]..self.row_start[s.index() + 1]
    }

    /// The action of row `r`.
    pub fn row_action(&self, r: usize) -> ActionId {
        self.row_action[r]
    }

    /// The cost of row `r`.
    pub fn row_cost(&self, r: usize) -> f64 {
        self.row_cost[r]
    }

    /// The successors of row `r`.
    pub fn row_successors(&self, r: usize) -> &[Successor] {
        &self.succ[self.succ_start[r]..self.succ_start[r + 1]]
    }

    /// The row of (`s`, `a`), if `a` is applicable in `s`.
    pub fn row_of(&self, s: StateId, a: ActionId) -> Option<usize> {
        let rows = self.rows(s);
        self.row_action[rows.clone()]
            .binary_search(&a)
            .ok()
            .map(|k| rows.start + k)
    }

    /// The same domain with another task: start `initial`, goals `goals`.
    ///
    /// The new goals become absorbing and free; the old goals get their original actions back.
    ///
    /// # Errors
    /// [`DomainError::UnknownState`] for an id out of range, [`DomainError::Invalid`] if the new
    /// task is malformed (for instance its goal is unreachable from its start).
    pub fn with_task(
        &self,
        initial: StateId,
        goals: impl IntoIterator<Item = StateId>,
    ) -> Result<DomainModel, DomainError> {
        let mut goal = vec![false; self.n_states()];
        for g in goals {
            *goal
                .get_mut(g.index())
                .ok_or(DomainError::UnknownState(g))? = true;
        }
        if initial.index() >= self.n_states() {
            return Err(DomainError::UnknownState(initial));
        }
        let rows = match &self.original {
            Some(rows) => (**rows).clone(),
            None => self.current_rows(),
        };
        let vocabulary = Vocabulary {
            name: self.name.clone(),
            action_names: self.action_names.clone(),
            state_names: self.state_names.clone(),
            schema: self.schema.clone(),
            state_features: self.state_features.clone(),
        };
        finish(vocabulary, rows, initial, goal)
    }

    fn current_rows(&self) -> Rows {
        Rows {
            row_start: self.row_start.clone(),
            row_action: self.row_action.clone(),
            row_cost: self.row_cost.clone(),
            succ_start: self.succ_start.clone(),
            succ: self.succ.clone(),
        }
    }

    /// Renders a [`Defect`] with this model's state and action names.
    pub fn describe(&self, defect: &Defect) -> String {
        let st = |s: &StateId| match self.state_names.get(s.index()) {
            Some(name) => format!("state `{name}`"),
            None => format!("state {s}"),
        };
        let act = |a: &ActionId| match self.action_names.get(a.index()) {
            Some(name) => format!("action `{name}`"),
            None => format!("action {a}"),
        };
        match defect {
            Defect::RowSum { state, action, sum } => {
                format!(
                    "{}, {}: probabilities sum to {sum}, expected 1",
                    st(state),
                    act(action)
                )
            }
            Defect::BadProbability {
                state,
                action,
                successor,
                prob,
            } => format!(
                "{}, {}: probability {prob} of reaching {} is not in (0, 1]",
                st(state),
                act(action),
                st(successor)
            ),
            Defect::SuccessorOutOfRange {
                state,
                action,
                successor,
            } => {
                format!(
                    "{}, {}: successor {successor} does not exist",
                    st(state),
                    act(action)
                )
            }
            Defect::BadCost {
                state,
                action,
                cost,
            } => {
                format!(
                    "{}, {}: cost {cost} is not finite and non-negative",
                    st(state),
                    act(action)
                )
            }
            Defect::NoActions { state } => format!("{} is not a goal and has no action", st(state)),
            Defect::GoalUnreachable { state } => {
                format!("no goal can be reached from the start, {}", st(state))
            }
            other => other.to_string(),
        }
    }
}

impl Ssp for DomainModel {
    fn n_states(&self) -> usize {
        self.state_names.len()
    }
    fn initial_state(&self) -> StateId {
        self.initial
    }
    fn is_goal(&self, s: StateId) -> bool {
        self.goal[s.index()]
    }
    fn actions(&self, s: StateId, acc: &mut Vec<ActionId>) {
        acc.extend_from_slice(&self.row_action[self.rows(s)]);
    }
    fn successors(&self, s: StateId, a: ActionId, acc: &mut Vec<Successor>) {
        if let Some(r) = self.row_of(s, a) {
            acc.extend_from_slice(self.row_successors(r));
        }
    }
    fn cost(&self, s: StateId, a: ActionId) -> f64 {
        self.row_of(s, a).map_or(f64::NAN, |r| self.row_cost[r])
    }
}

/// Makes goals absorbing and free, then validates.
pub(super) fn finish(
    vocabulary: Vocabulary,
    original: Rows,
    initial: StateId,
    goal: Vec<bool>,
) -> Result<DomainModel, DomainError> {
    let Vocabulary {
        name,
        action_names,
        state_names,
        schema,
        state_features,
    } = vocabulary;
    let mut rows = Rows::empty();
    for (s, &is_goal) in goal.iter().enumerate() {
        for r in original.row_start[s]..original.row_start[s + 1] {
            rows.row_action.push(original.row_action[r]);
            if is_goal {
                rows.row_cost.push(0.0);
                rows.succ.push(Successor::new(StateId::new(s), 1.0));
            } else {
                rows.row_cost.push(original.row_cost[r]);
                rows.succ.extend_from_slice(
                    &original.succ[original.succ_start[r]..original.succ_start[r + 1]],
                );
            }
            rows.succ_start.push(rows.succ.len());
        }
        rows.row_start.push(rows.row_action.len());
    }
    let model = DomainModel {
        name,
        action_names,
        state_names,
        schema,
        state_features,
        row_start: rows.row_start,
        row_action: rows.row_action,
        row_cost: rows.row_cost,
        succ_start: rows.succ_start,
        succ: rows.succ,
        initial,
        goal,
        original: Some(Box::new(original)),
    };
    let defects = check(&model, Tolerance { row_sum: 1e-9 });
    if defects.is_empty() {
        Ok(model)
    } else {
        Err(DomainError::Invalid {
            model: model.name.clone(),
            defects: defects.iter().map(|d| model.describe(d)).collect(),
        })
    }
}

impl fmt::Display for DomainModel {
    /// A one-line size summary.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {} states, {} actions, {} rows, {} transitions",
            self.name,
            self.n_states(),
            self.n_actions(),
            self.n_rows(),
            self.n_transitions()
        )
    }
}
