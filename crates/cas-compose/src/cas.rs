//! The competence-aware system ⟨S̄, Ā, T̄, C̄, s̄₀, s̄_g⟩ as an [`Ssp`].

use std::fmt;

use cas_autonomy::{AutonomyCost, AutonomyProfile, Level, Levels, Mode};
use cas_domain::{ActionId, DomainModel, Ssp, StateId, Successor};
use cas_feedback::{FeedbackProfile, HumanCost, HumanTransition, Signal, SignalDist};

use crate::{CasConfig, OverrideEffect};

/// The encoding of S̄ = S × ℒ and Ā = A × ℒ into dense ids: s̄ = s·|ℒ| + l and
/// ā = a·|ℒ| + l.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CasIndex {
    n_levels: usize,
}

impl CasIndex {
    /// The encoding for |ℒ| = `n_levels`.
    ///
    /// # Panics
    /// If `n_levels` is 0.
    pub fn new(n_levels: usize) -> CasIndex {
        assert!(n_levels > 0, "a CAS needs at least one level");
        CasIndex { n_levels }
    }

    /// |ℒ|.
    pub fn n_levels(self) -> usize {
        self.n_levels
    }

    /// s̄ = (s, l).
    pub fn state(self, s: StateId, l: Level) -> StateId {
        StateId::new(s.index() * self.n_levels + l.index())
    }

    /// (s, l) of s̄.
    pub fn split_state(self, s: StateId) -> (StateId, Level) {
        (
            StateId::new(s.index() / self.n_levels),
            Level::new(s.index() % self.n_levels),
        )
    }

    /// ā = (a, l).
    pub fn action(self, a: ActionId, l: Level) -> ActionId {
        ActionId::new(a.index() * self.n_levels + l.index())
    }

    /// (a, l) of ā.
    pub fn split_action(self, a: ActionId) -> (ActionId, Level) {
        (
            ActionId::new(a.index() / self.n_levels),
            Level::new(a.index() % self.n_levels),
        )
    }
}

/// Why the parts of a CAS do not fit together.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ComposeError {
    /// κ was made for another domain layout or number of levels.
    #[error("the autonomy profile κ was made for another domain or level set")]
    KappaMismatch,
    /// λ was made for another domain layout or level set.
    #[error("the feedback profile λ was made for another domain or level set")]
    FeedbackMismatch,
    /// ρ has the wrong number of levels.
    #[error("the human cost ρ gives {got} costs for {expected} levels")]
    HumanCostMismatch {
        /// |ℒ|.
        expected: usize,
        /// The number of costs.
        got: usize,
    },
    /// An explicit τ was made for another domain layout.
    #[error("the human transition function τ was made for another domain")]
    TransitionMismatch,
    /// The start level is not a level.
    #[error("start level {level} is not one of the {n_levels} levels")]
    StartLevel {
        /// The level.
        level: Level,
        /// |ℒ|.
        n_levels: usize,
    },
    /// A cost weight that is negative or not finite.
    #[error("weight `{name}` must be finite and non-negative, got {value}")]
    Weight {
        /// `domain`, `autonomy` or `human`.
        name: &'static str,
        /// The value.
        value: f64,
    },
    /// |S̄| or |Ā| does not fit the 32-bit ids.
    #[error("the CAS would have {0} states or actions, more than ids can hold")]
    TooLarge(usize),
}

/// Everything a CAS is composed from (the paper's DM, AM and HM, plus `cas.ron`).
#[derive(Clone, Copy)]
pub struct CasParts<'a> {
    /// DM ⟨S, A, T, C, s₀, G⟩.
    pub domain: &'a DomainModel,
    /// ℒ.
    pub levels: &'a Levels,
    /// κ.
    pub kappa: &'a AutonomyProfile,
    /// μ.
    pub autonomy_cost: &'a dyn AutonomyCost,
    /// λ.
    pub feedback: &'a FeedbackProfile,
    /// ρ.
    pub human_cost: &'a HumanCost,
    /// τ.
    pub human_transition: &'a HumanTransition,
    /// g's weights, the override semantics, the start level.
    pub config: &'a CasConfig,
}

/// A competence-aware system: an SSP over S̄ = S × ℒ with actions Ā = A × ℒ.
///
/// # Transitions (Eq. 1)
/// For s̄ = (s, l_prev) and ā = (a, l), with λ = λ(· | s, a, l), the successor is
/// s̄′ = (s′, l) (the level just used), and by the mode of l:
/// - Manual: τ(s, a, s′);
/// - Verified: λ(⊕)·T(s, a, s′) + λ(⊖)·[s′ = s];
/// - Supervised: λ(∅)·T(s, a, s′) + λ(⊘)·τ(s, a, s′) ([`OverrideEffect::HumanTakesOver`]), or
///   λ(⊘)·[s′ = s] ([`OverrideEffect::StopInPlace`], the authors' code);
/// - Unsupervised: T(s, a, s′).
///
/// Successors are emitted ascending by state with duplicates summed; terms with probability
/// exactly 0 are left out.
///
/// # Costs
/// C̄(s̄, ā) = w_C·C(s, a) + w_μ·μ(s, l_prev, a, l) + w_ρ·ρ(l). ρ(l) is the human's cost of
/// being involved at level l (doing the action, answering the query, supervising) and is
/// charged in full on every step taken at l whatever the signal turns out to be, as in the
/// authors' code; the domain cost C is charged too, even when the agent is stopped.
///
/// # Allowed policies
/// [`Ssp::actions`] lists only the pairs (a, l) with l ∈ κ(s, a), so every policy a solver can
/// return is in Π_κ. [`Cas::q_value`] evaluates the other levels too (gated exploration).
/// Goal states (s_g, l), for every l, are goals and list no actions.
///
/// # Re-composition and warm starts
/// Building a `Cas` only checks that the parts fit; [`Cas::with_feedback`] swaps λ. The
/// sparsity pattern (which successors each row lists) depends on κ and on which λ values are
/// exactly 0 or 1; it is the same for every λ strictly inside (0, 1)
/// ([`FeedbackProfile::is_interior`]), which the estimators guarantee, so a compiled model can
/// be refilled with new probabilities rather than recompiled. A change of κ changes the
/// action set and needs a recompile.
#[derive(Clone, Copy)]
pub struct Cas<'a> {
    parts: CasParts<'a>,
    index: CasIndex,
}

impl fmt::Debug for Cas<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Cas")
            .field("domain", &self.parts.domain.name())
            .field("levels", &self.parts.levels.names())
            .field("config", self.parts.config)
            .finish_non_exhaustive()
    }
}

fn check_feedback(parts: &CasParts<'_>, feedback: &FeedbackProfile) -> Result<(), ComposeError> {
    let levels = parts.levels;
    let same_modes = feedback.n_levels() == levels.len()
        && levels
            .iter()
            .all(|l| feedback.modes()[l.index()] == levels.mode(l));
    if same_modes && feedback.row_index() == parts.kappa.row_index() {
        Ok(())
    } else {
        Err(ComposeError::FeedbackMismatch)
    }
}

fn check_kappa(parts: &CasParts<'_>, kappa: &AutonomyProfile) -> Result<(), ComposeError> {
    if kappa.n_levels() == parts.levels.len() && kappa.row_index().matches(parts.domain) {
        Ok(())
    } else {
        Err(ComposeError::KappaMismatch)
    }
}

impl<'a> Cas<'a> {
    /// Composes a CAS.
    ///
    /// # Errors
    /// κ, λ, ρ or an explicit τ made for another domain or level set, a start level outside
    /// ℒ, a negative or non-finite weight, or a model too large for 32-bit ids.
    pub fn new(parts: CasParts<'a>) -> Result<Cas<'a>, ComposeError> {
        let n_levels = parts.levels.len();
        check_kappa(&parts, parts.kappa)?;
        check_feedback(&parts, parts.feedback)?;
        if parts.human_cost.costs().len() != n_levels {
            return Err(ComposeError::HumanCostMismatch {
                expected: n_levels,
                got: parts.human_cost.costs().len(),
            });
        }
        if !parts.human_transition.fits(parts.domain) {
            return Err(ComposeError::TransitionMismatch);
        }
        let cfg = parts.config;
        if cfg.start_level.index() >= n_levels {
            return Err(ComposeError::StartLevel {
                level: cfg.start_level,
                n_levels,
            });
        }
        for (name, value) in [
            ("domain", cfg.weights.domain),
            ("autonomy", cfg.weights.autonomy),
            ("human", cfg.weights.human),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ComposeError::Weight { name, value });
            }
        }
        let largest = parts
            .domain
            .n_states()
            .max(parts.domain.n_actions())
            .saturating_mul(n_levels);
        if largest > u32::MAX as usize {
            return Err(ComposeError::TooLarge(largest));
        }
        Ok(Cas {
            parts,
            index: CasIndex::new(n_levels),
        })
    }

    /// The same CAS with feedback profile `feedback`: cheap (a layout comparison).
    ///
    /// # Errors
    /// [`ComposeError::FeedbackMismatch`] if `feedback` was made for another domain or level
    /// set.
    pub fn with_feedback(&self, feedback: &'a FeedbackProfile) -> Result<Cas<'a>, ComposeError> {
        check_feedback(&self.parts, feedback)?;
        let mut next = *self;
        next.parts.feedback = feedback;
        Ok(next)
    }

    /// The same CAS with autonomy profile `kappa` (the action sets change: recompile).
    ///
    /// # Errors
    /// [`ComposeError::KappaMismatch`] if `kappa` was made for another domain or level set.
    pub fn with_kappa(&self, kappa: &'a AutonomyProfile) -> Result<Cas<'a>, ComposeError> {
        check_kappa(&self.parts, kappa)?;
        let mut next = *self;
        next.parts.kappa = kappa;
        Ok(next)
    }

    /// The parts this CAS was composed from.
    pub fn parts(&self) -> &CasParts<'a> {
        &self.parts
    }

    /// The S̄ and Ā encoding.
    pub fn index(&self) -> CasIndex {
        self.index
    }

    /// Whether ā is an allowed action at s̄: a applicable in s and l ∈ κ(s, a).
    pub fn allows(&self, s: StateId, a: ActionId) -> bool {
        let (s, _) = self.index.split_state(s);
        let (a, l) = self.index.split_action(a);
        self.parts
            .kappa
            .get(s, a)
            .is_some_and(|set| set.contains(l))
    }

    /// Appends T̄((s, ·), (a, l), ·) for domain row `r` = (s, a).
    fn outcomes(&self, s: StateId, r: usize, l: Level, acc: &mut Vec<Successor>) {
        self.outcomes_with(s, r, l, self.parts.feedback.get_row(r, l), acc);
    }

    /// [`Cas::outcomes`] with λ(· | s, a, l) = `lambda`.
    fn outcomes_with(
        &self,
        s: StateId,
        r: usize,
        l: Level,
        lambda: SignalDist,
        acc: &mut Vec<Successor>,
    ) {
        let dm = self.parts.domain;
        let start = acc.len();
        let scaled = |acc: &mut Vec<Successor>, w: f64, from: &[Successor]| {
            acc.extend(from.iter().map(|x| Successor::new(x.state, w * x.prob)));
        };
        let tau = |acc: &mut Vec<Successor>, w: f64| {
            let k = acc.len();
            self.parts.human_transition.successors(dm, r, acc);
            for x in &mut acc[k..] {
                x.prob *= w;
            }
        };
        let t = dm.row_successors(r);
        match self.parts.levels.mode(l) {
            Mode::Manual => tau(acc, 1.0),
            Mode::Verified => {
                let (yes, no) = (lambda.proceed(), 1.0 - lambda.proceed());
                if yes > 0.0 {
                    scaled(acc, yes, t);
                }
                if no > 0.0 {
                    acc.push(Successor::new(s, no));
                }
            }
            Mode::Supervised => {
                let (run, stop) = (lambda.proceed(), 1.0 - lambda.proceed());
                if run > 0.0 {
                    scaled(acc, run, t);
                }
                if stop > 0.0 {
                    match self.parts.config.override_effect {
                        OverrideEffect::HumanTakesOver => tau(acc, stop),
                        OverrideEffect::StopInPlace => acc.push(Successor::new(s, stop)),
                    }
                }
            }
            Mode::Unsupervised => scaled(acc, 1.0, t),
        }
        coalesce(acc, start);
        for x in &mut acc[start..] {
            x.state = self.index.state(x.state, l);
        }
    }

    fn cost_of(&self, s: StateId, previous: Level, r: usize, a: ActionId, l: Level) -> f64 {
        let rho = self.parts.human_cost;
        // The λ lookup is skipped on the common path where no signal has a cost.
        let signals = if rho.has_signal_costs() {
            rho.expected_signal_cost(&self.parts.feedback.get_row(r, l))
        } else {
            0.0
        };
        self.cost_with_signal_part(s, previous, r, a, l, signals)
    }

    /// g(C, μ, ρ) with `signals` as the signal part of ρ: C̄ takes its expectation under λ, an
    /// executed step the cost of the signal it got.
    fn cost_with_signal_part(
        &self,
        s: StateId,
        previous: Level,
        r: usize,
        a: ActionId,
        l: Level,
        signals: f64,
    ) -> f64 {
        let w = self.parts.config.weights;
        w.domain * self.parts.domain.row_cost(r)
            + w.autonomy * self.parts.autonomy_cost.cost(s, previous, a, l)
            + w.human * (self.parts.human_cost.cost(l) + signals)
    }

    /// The cost of one executed step of (a, l) at s̄ when the human answered `signal`:
    /// C̄(s̄, (a, l)) with the expected signal cost Σ_σ λ(σ)·ρ(σ) replaced by ρ(signal) (the
    /// same as C̄ when no signal has a cost). `None` if `a` is not applicable in s or `l` is
    /// not a level.
    ///
    /// # Panics
    /// If `s_bar` is out of range.
    pub fn step_cost(
        &self,
        s_bar: StateId,
        a: ActionId,
        l: Level,
        signal: Option<Signal>,
    ) -> Option<f64> {
        let (s, previous) = self.index.split_state(s_bar);
        if l.index() >= self.index.n_levels {
            return None;
        }
        let r = self.parts.domain.row_of(s, a)?;
        let signals = signal.map_or(0.0, |x| self.parts.human_cost.signal_cost(x));
        Some(self.cost_with_signal_part(s, previous, r, a, l, signals))
    }

    /// Q(s̄, (a, l)) = C̄(s̄, (a, l)) + Σ_s̄′ T̄(s̄, (a, l), s̄′)·V(s̄′) for *any* level l, allowed
    /// by κ or not (the one-step backup gated exploration compares across levels). 0 at a goal.
    /// `None` if `a` is not applicable in s or `l` is not a level.
    ///
    /// # Panics
    /// If `values` does not have one entry per CAS state, or `s` is out of range.
    pub fn q_value(&self, values: &[f64], s: StateId, a: ActionId, l: Level) -> Option<f64> {
        assert_eq!(
            values.len(),
            self.n_states(),
            "values must have one entry per CAS state"
        );
        let (ds, previous) = self.index.split_state(s);
        if l.index() >= self.index.n_levels {
            return None;
        }
        let r = self.parts.domain.row_of(ds, a)?;
        if self.parts.domain.is_goal(ds) {
            return Some(0.0);
        }
        let mut acc = Vec::new();
        self.outcomes(ds, r, l, &mut acc);
        let future: f64 = acc.iter().map(|x| x.prob * values[x.state.index()]).sum();
        Some(self.cost_of(ds, previous, r, a, l) + future)
    }

    /// [`Cas::q_value`] with λ(proceed | s, a, l) replaced by `proceed` (the probability of ⊕
    /// at a verified level, of ∅ at a supervised one; ignored at levels without signals): the
    /// q-value the agent would have after learning that λ. Q is affine in `proceed`, which
    /// is what the value of one more signal is computed from.
    ///
    /// # Panics
    /// As [`Cas::q_value`], and if `proceed` is not in [0, 1].
    pub fn q_value_with_proceed(
        &self,
        values: &[f64],
        s: StateId,
        a: ActionId,
        l: Level,
        proceed: f64,
    ) -> Option<f64> {
        assert!(
            (0.0..=1.0).contains(&proceed),
            "a probability lies in [0, 1], got {proceed}"
        );
        assert_eq!(
            values.len(),
            self.n_states(),
            "values must have one entry per CAS state"
        );
        let (ds, previous) = self.index.split_state(s);
        if l.index() >= self.index.n_levels {
            return None;
        }
        let r = self.parts.domain.row_of(ds, a)?;
        if self.parts.domain.is_goal(ds) {
            return Some(0.0);
        }
        let lambda = SignalDist::of_mode(self.parts.levels.mode(l), proceed);
        let mut acc = Vec::new();
        self.outcomes_with(ds, r, l, lambda, &mut acc);
        let future: f64 = acc.iter().map(|x| x.prob * values[x.state.index()]).sum();
        let rho = self.parts.human_cost;
        let signals = if rho.has_signal_costs() {
            rho.expected_signal_cost(&lambda)
        } else {
            0.0
        };
        Some(self.cost_with_signal_part(ds, previous, r, a, l, signals) + future)
    }

    /// Q(s̄, (a, l)) for every level l, in level order; `None` if `a` is not applicable in s.
    ///
    /// # Panics
    /// As [`Cas::q_value`].
    pub fn q_values(&self, values: &[f64], s: StateId, a: ActionId) -> Option<Vec<f64>> {
        self.parts
            .levels
            .iter()
            .map(|l| self.q_value(values, s, a, l))
            .collect()
    }

    /// The sizes of the composed model (enumerates every allowed row).
    pub fn sizes(&self) -> CasSizes {
        let mut actions = Vec::new();
        let mut succ = Vec::new();
        let (mut n_rows, mut n_transitions) = (0, 0);
        for i in 0..self.n_states() {
            let s = StateId::new(i);
            actions.clear();
            self.actions(s, &mut actions);
            n_rows += actions.len();
            for &a in &actions {
                succ.clear();
                self.successors(s, a, &mut succ);
                n_transitions += succ.len();
            }
        }
        CasSizes {
            n_domain_states: self.parts.domain.n_states(),
            n_domain_actions: self.parts.domain.n_actions(),
            n_levels: self.index.n_levels,
            n_states: self.n_states(),
            n_rows,
            n_transitions,
        }
    }

    /// `(state,level)`, with names: `(door,verified)`.
    pub fn describe_state(&self, s: StateId) -> String {
        let (ds, l) = self.index.split_state(s);
        format!(
            "({},{})",
            self.parts.domain.state_name(ds),
            self.parts.levels.name(l)
        )
    }

    /// `action@level`, with names: `open@verified`.
    pub fn describe_action(&self, a: ActionId) -> String {
        let (da, l) = self.index.split_action(a);
        format!(
            "{}@{}",
            self.parts.domain.action_name(da),
            self.parts.levels.name(l)
        )
    }

    /// One row as text:
    /// `(door,verified) open@verified -> (door,verified) 0.6, (crosswalk,verified) 0.4 | cost 3`.
    /// Probabilities and costs are rounded to 6 decimals.
    pub fn render_row(&self, s: StateId, a: ActionId) -> String {
        let mut succ = Vec::new();
        self.successors(s, a, &mut succ);
        let outcomes: Vec<String> = succ
            .iter()
            .map(|x| format!("{} {}", self.describe_state(x.state), number(x.prob)))
            .collect();
        format!(
            "{} {} -> {} | cost {}",
            self.describe_state(s),
            self.describe_action(a),
            outcomes.join(", "),
            number(self.cost(s, a))
        )
    }

    /// Every allowed row, one per line, states in id order; goal states as `(room,none) goal`.
    pub fn render(&self) -> String {
        let mut out = String::new();
        let mut actions = Vec::new();
        for i in 0..self.n_states() {
            let s = StateId::new(i);
            if self.is_goal(s) {
                out.push_str(&format!("{} goal\n", self.describe_state(s)));
                continue;
            }
            actions.clear();
            self.actions(s, &mut actions);
            for &a in &actions {
                out.push_str(&self.render_row(s, a));
                out.push('\n');
            }
        }
        out
    }
}

/// A number rounded to 6 decimals, without trailing zeros.
fn number(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// Sorts `v[from..]` by state and sums repeated successors.
fn coalesce(v: &mut Vec<Successor>, from: usize) {
    v[from..].sort_by_key(|x| x.state);
    let mut w = from;
    for k in from..v.len() {
        if w > from && v[w - 1].state == v[k].state {
            v[w - 1].prob += v[k].prob;
        } else {
            v[w] = v[k];
            w += 1;
        }
    }
    v.truncate(w);
}

impl Ssp for Cas<'_> {
    fn n_states(&self) -> usize {
        self.parts.domain.n_states() * self.index.n_levels
    }

    fn initial_state(&self) -> StateId {
        self.index.state(
            self.parts.domain.initial_state(),
            self.parts.config.start_level,
        )
    }

    fn is_goal(&self, s: StateId) -> bool {
        self.parts.domain.is_goal(self.index.split_state(s).0)
    }

    fn actions(&self, s: StateId, acc: &mut Vec<ActionId>) {
        let (ds, _) = self.index.split_state(s);
        let dm = self.parts.domain;
        if dm.is_goal(ds) {
            return;
        }
        for r in dm.rows(ds) {
            let a = dm.row_action(r);
            for l in self.parts.kappa.allowed_row(r).iter() {
                acc.push(self.index.action(a, l));
            }
        }
    }

    fn successors(&self, s: StateId, a: ActionId, acc: &mut Vec<Successor>) {
        let (ds, _) = self.index.split_state(s);
        let (da, l) = self.index.split_action(a);
        if let Some(r) = self.parts.domain.row_of(ds, da) {
            if self.parts.domain.is_goal(ds) {
                acc.push(Successor::new(s, 1.0));
            } else {
                self.outcomes(ds, r, l, acc);
            }
        }
    }

    fn cost(&self, s: StateId, a: ActionId) -> f64 {
        let (ds, previous) = self.index.split_state(s);
        let (da, l) = self.index.split_action(a);
        match self.parts.domain.row_of(ds, da) {
            Some(_) if self.parts.domain.is_goal(ds) => 0.0,
            Some(r) => self.cost_of(ds, previous, r, da, l),
            None => f64::NAN,
        }
    }
}

/// The sizes of a composed CAS (for `cas inspect`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CasSizes {
    /// |S|.
    pub n_domain_states: usize,
    /// |A|.
    pub n_domain_actions: usize,
    /// |ℒ|.
    pub n_levels: usize,
    /// |S̄| = |S|·|ℒ|.
    pub n_states: usize,
    /// The number of allowed (s̄, ā) rows.
    pub n_rows: usize,
    /// The number of stored transitions (after coalescing).
    pub n_transitions: usize,
}

impl fmt::Display for CasSizes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "|S| = {}, |A| = {}, |L| = {}, |S̄| = {}, rows = {}, non-zeros = {}",
            self.n_domain_states,
            self.n_domain_actions,
            self.n_levels,
            self.n_states,
            self.n_rows,
            self.n_transitions
        )
    }
}

#[cfg(test)]
mod tests;
