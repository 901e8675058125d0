//! What a level would cost at one step, for a person deciding on it: Q̄ of every level for the
//! plan's action, under λ̂ and the plan's values.
//!
//! Exploration weighs levels by these Q̄ values (a level outside κ valued as if it were
//! allowed), so they are what a permission question is about: a person who sees that the new
//! level is expected to cost less (or more) knows what granting it trades.

use cas_autonomy::{AutonomyProfile, Level};
use cas_domain::{ActionId, Ssp, StateId};
use cas_feedback::FeedbackProfile;

use crate::World;
use crate::agent::compose;

/// Q̄((s, `level_before`), (a, l)) for every level l of ℒ, in level order: the expected cost to
/// the goal of doing `a` in `s` at l and following `values` after, with signals predicted by
/// `lambda` and κ = `kappa` (a level outside κ(s, a) is valued as if it were allowed).
///
/// `None` when the model cannot be composed, `values` was made for another model (its length
/// is not |S̄|), or `a` is not applicable in `s`; an entry is `None` (or infinite) where Q̄
/// is undefined.
pub fn level_costs(
    world: &World<'_>,
    kappa: &AutonomyProfile,
    lambda: &FeedbackProfile,
    values: &[f64],
    (s, level_before): (StateId, Level),
    a: ActionId,
) -> Option<Vec<Option<f64>>> {
    let cas = compose(world, kappa, lambda, "level costs").ok()?;
    if values.len() != cas.n_states() || world.domain.row_of(s, a).is_none() {
        return None;
    }
    let s_bar = cas.index().state(s, level_before);
    Some(
        world
            .levels
            .iter()
            .map(|l| cas.q_value(values, s_bar, a, l))
            .collect(),
    )
}

/// Whether an override (⊘) hands the step to the human, who completes it as τ says (Eq. 1,
/// `HumanTakesOver`), rather than stopping the agent where it is (`StopInPlace`): what a
/// person overriding is told will happen.
pub fn override_hands_over(world: &World<'_>) -> bool {
    world.cas_config.override_effect == cas_compose::OverrideEffect::HumanTakesOver
}
