//! The competence-aware system ⟨S̄, Ā, T̄, C̄, s̄₀, s̄_g⟩ as an [`Ssp`].

use std::fmt;

use cas_autonomy::{AutonomyCost, AutonomyProfile, Levels};
use cas_domain::{ActionId, DomainModel, Ssp, StateId, Successor};
use cas_feedback::{FeedbackProfile, HumanCost, HumanTransition};

use crate::CasConfig;

mod error;
mod index;
mod q;
mod render;
mod rows;

pub use error::ComposeError;
pub use index::CasIndex;
pub use render::CasSizes;

/// Everything about a CAS that the agent does not learn: the task's domain model, ℒ, μ, ρ, τ
/// and `cas.ron`. A [`Cas`] is composed from a world and the two parts the agent learns,
/// κ and λ ([`Cas::new`]); the agent keeps those itself and works in the world
/// (`cas_agent::World` is this type).
#[derive(Clone, Copy)]
pub struct World<'a> {
    /// DM ⟨S, A, T, C, s₀, G⟩: this episode's task, the domain model with its start and goal
    /// ([`DomainModel::with_task`] for random tasks). Its (s, a) layout must be the one κ and
    /// λ were made for.
    pub domain: &'a DomainModel,
    /// ℒ.
    pub levels: &'a Levels,
    /// μ.
    pub autonomy_cost: &'a dyn AutonomyCost,
    /// ρ.
    pub human_cost: &'a HumanCost,
    /// τ.
    pub human_transition: &'a HumanTransition,
    /// g's weights, the override semantics (Eq. 1 or the authors' stop-in-place) and the start
    /// level of s̄₀.
    pub cas_config: &'a CasConfig,
}

/// A competence-aware system: an SSP over S̄ = S × ℒ with actions Ā = A × ℒ.
///
/// # Transitions (Eq. 1)
/// For s̄ = (s, l_prev) and ā = (a, l), with λ = λ(· | s, a, l), the successor is
/// s̄′ = (s′, l) (the level just used), and by the mode of l:
/// - Manual: τ(s, a, s′);
/// - Verified: λ(⊕)·T(s, a, s′) + λ(⊖)·[s′ = s];
/// - Supervised: λ(∅)·T(s, a, s′) + λ(⊘)·τ(s, a, s′)
///   ([`OverrideEffect::HumanTakesOver`](crate::OverrideEffect::HumanTakesOver)), or
///   λ(⊘)·[s′ = s] ([`OverrideEffect::StopInPlace`](crate::OverrideEffect::StopInPlace), the
///   authors' code);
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
    world: World<'a>,
    kappa: &'a AutonomyProfile,
    feedback: &'a FeedbackProfile,
    index: CasIndex,
}

impl fmt::Debug for Cas<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Cas")
            .field("domain", &self.world.domain.name())
            .field("levels", &self.world.levels.names())
            .field("config", self.world.cas_config)
            .finish_non_exhaustive()
    }
}

fn check_feedback(
    world: &World<'_>,
    kappa: &AutonomyProfile,
    feedback: &FeedbackProfile,
) -> Result<(), ComposeError> {
    let levels = world.levels;
    let same_modes = feedback.n_levels() == levels.len()
        && levels
            .iter()
            .all(|l| feedback.modes()[l.index()] == levels.mode(l));
    if same_modes && feedback.row_index() == kappa.row_index() {
        Ok(())
    } else {
        Err(ComposeError::FeedbackMismatch)
    }
}

fn check_kappa(world: &World<'_>, kappa: &AutonomyProfile) -> Result<(), ComposeError> {
    if kappa.n_levels() == world.levels.len() && kappa.row_index().matches(world.domain) {
        Ok(())
    } else {
        Err(ComposeError::KappaMismatch)
    }
}

impl<'a> Cas<'a> {
    /// Composes a CAS from the `world` and the learned parts, κ (`kappa`) and λ (`feedback`).
    ///
    /// # Errors
    /// κ, λ, ρ or an explicit τ made for another domain or level set, a start level outside
    /// ℒ, a negative or non-finite weight, or a model too large for 32-bit ids.
    pub fn new(
        world: World<'a>,
        kappa: &'a AutonomyProfile,
        feedback: &'a FeedbackProfile,
    ) -> Result<Cas<'a>, ComposeError> {
        let n_levels = world.levels.len();
        check_kappa(&world, kappa)?;
        check_feedback(&world, kappa, feedback)?;
        if world.human_cost.costs().len() != n_levels {
            return Err(ComposeError::HumanCostMismatch {
                expected: n_levels,
                got: world.human_cost.costs().len(),
            });
        }
        if !world.human_transition.fits(world.domain) {
            return Err(ComposeError::TransitionMismatch);
        }
        let cfg = world.cas_config;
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
        let largest = world
            .domain
            .n_states()
            .max(world.domain.n_actions())
            .saturating_mul(n_levels);
        if largest > u32::MAX as usize {
            return Err(ComposeError::TooLarge(largest));
        }
        Ok(Cas {
            world,
            kappa,
            feedback,
            index: CasIndex::new(n_levels),
        })
    }

    /// The same CAS with feedback profile `feedback`: cheap (a layout comparison).
    ///
    /// # Errors
    /// [`ComposeError::FeedbackMismatch`] if `feedback` was made for another domain or level
    /// set.
    pub fn with_feedback(&self, feedback: &'a FeedbackProfile) -> Result<Cas<'a>, ComposeError> {
        check_feedback(&self.world, self.kappa, feedback)?;
        let mut next = *self;
        next.feedback = feedback;
        Ok(next)
    }

    /// The same CAS with autonomy profile `kappa` (the action sets change: recompile).
    ///
    /// # Errors
    /// [`ComposeError::KappaMismatch`] if `kappa` was made for another domain or level set.
    pub fn with_kappa(&self, kappa: &'a AutonomyProfile) -> Result<Cas<'a>, ComposeError> {
        check_kappa(&self.world, kappa)?;
        let mut next = *self;
        next.kappa = kappa;
        Ok(next)
    }

    /// The world this CAS was composed in (everything but κ and λ).
    pub fn world(&self) -> &World<'a> {
        &self.world
    }

    /// κ, the autonomy profile this CAS was composed with.
    pub fn kappa(&self) -> &'a AutonomyProfile {
        self.kappa
    }

    /// λ, the feedback profile this CAS was composed with.
    pub fn feedback(&self) -> &'a FeedbackProfile {
        self.feedback
    }

    /// The S̄ and Ā encoding.
    pub fn index(&self) -> CasIndex {
        self.index
    }

    /// Whether ā is an allowed action at s̄: a applicable in s and l ∈ κ(s, a).
    pub fn allows(&self, s: StateId, a: ActionId) -> bool {
        let (s, _) = self.index.split_state(s);
        let (a, l) = self.index.split_action(a);
        self.kappa.get(s, a).is_some_and(|set| set.contains(l))
    }
}

impl Ssp for Cas<'_> {
    fn n_states(&self) -> usize {
        self.world.domain.n_states() * self.index.n_levels
    }

    fn initial_state(&self) -> StateId {
        self.index.state(
            self.world.domain.initial_state(),
            self.world.cas_config.start_level,
        )
    }

    fn is_goal(&self, s: StateId) -> bool {
        self.world.domain.is_goal(self.index.split_state(s).0)
    }

    fn actions(&self, s: StateId, acc: &mut Vec<ActionId>) {
        let (ds, _) = self.index.split_state(s);
        let dm = self.world.domain;
        if dm.is_goal(ds) {
            return;
        }
        for r in dm.rows(ds) {
            let a = dm.row_action(r);
            for l in self.kappa.allowed_row(r).iter() {
                acc.push(self.index.action(a, l));
            }
        }
    }

    fn successors(&self, s: StateId, a: ActionId, acc: &mut Vec<Successor>) {
        let (ds, _) = self.index.split_state(s);
        let (da, l) = self.index.split_action(a);
        if let Some(r) = self.world.domain.row_of(ds, da) {
            if self.world.domain.is_goal(ds) {
                acc.push(Successor::new(s, 1.0));
            } else {
                self.outcomes(ds, r, l, acc);
            }
        }
    }

    fn cost(&self, s: StateId, a: ActionId) -> f64 {
        let (ds, previous) = self.index.split_state(s);
        let (da, l) = self.index.split_action(a);
        match self.world.domain.row_of(ds, da) {
            Some(_) if self.world.domain.is_goal(ds) => 0.0,
            Some(r) => self.cost_of(ds, previous, r, da, l),
            None => f64::NAN,
        }
    }
}

#[cfg(test)]
mod tests;
