//! Composing the CAS of a world, and re-planning after a stop with the levels stopped in this
//! episode forbidden.

use std::collections::BTreeSet;

use cas_autonomy::{AutonomyProfile, Level, LevelSet, Mode};
use cas_compose::Cas;
use cas_domain::StateId;
use cas_feedback::FeedbackProfile;

use super::{Agent, Execution};
use crate::episode::EpisodeLog;
use crate::{AgentError, World};

impl Agent {
    /// Re-plans from `s_bar` with every (s, a, l) stopped in this episode forbidden.
    pub(super) fn replan(
        &mut self,
        world: &World,
        lambda: &FeedbackProfile,
        exec: &mut Execution,
        s_bar: StateId,
        s: StateId,
        log: &mut EpisodeLog,
    ) -> Result<(), AgentError> {
        let kappa = episode_kappa(&self.kappa, &exec.forbidden, world)?;
        let context = || format!("re-plan after a stop at state {s}");
        let cas = compose(world, &kappa, lambda, &context())?;
        let (solution, seconds) = self.planner.replan(
            &cas,
            s_bar,
            &self.config.solver,
            &exec.values,
            &exec.policy,
            context,
        )?;
        self.planner.times.replan.push(seconds);
        exec.values = solution.values;
        exec.policy = solution.policy;
        log.solves += 1;
        Ok(())
    }
}

/// κ for the rest of an episode: the agent's κ without the levels stopped in this episode. A
/// row whose every level was stopped keeps only the manual levels (the human can always do
/// it), even if they were not in κ; without a manual level in ℒ it keeps its last level.
fn episode_kappa(
    kappa: &AutonomyProfile,
    forbidden: &BTreeSet<(usize, Level)>,
    world: &World,
) -> Result<AutonomyProfile, AgentError> {
    let mut out = kappa.clone();
    let manual = world.levels.with_mode(Mode::Manual);
    let index = kappa.row_index();
    let mut rows: Vec<usize> = forbidden.iter().map(|&(r, _)| r).collect();
    rows.dedup();
    for r in rows {
        let stopped: LevelSet = forbidden
            .range((r, Level::new(0))..=(r, Level::new(LevelSet::CAPACITY - 1)))
            .map(|&(_, l)| l)
            .collect();
        let left = kappa.allowed_row(r).difference(stopped);
        let set = if !left.is_empty() {
            left
        } else if !manual.is_empty() {
            manual
        } else {
            kappa.allowed_row(r)
        };
        out.set(index.row_state(r), index.row_action(r), set)?;
    }
    Ok(out)
}

/// Composes the CAS of `world` with κ = `kappa` and λ = `lambda`.
pub(crate) fn compose<'a>(
    world: &World<'a>,
    kappa: &'a AutonomyProfile,
    lambda: &'a FeedbackProfile,
    context: &str,
) -> Result<Cas<'a>, AgentError> {
    Cas::new(*world, kappa, lambda).map_err(|source| AgentError::Compose {
        context: context.to_string(),
        source,
    })
}
