//! Gated exploration at a step (§4.3): the candidate levels, their softmax, which allowed
//! levels are still worth a signal, and the human's gate for the others.

use cas_autonomy::{Level, LevelSet, Mode};
use cas_compose::Cas;
use cas_domain::{ActionId, StateId};
use rand::{Rng, RngExt};
use rand_distr::Distribution;

use super::{Agent, Execution, halted};
use crate::episode::{EpisodeLog, PermissionRequest};
use crate::explore::{neighbourhood, sample_index, softmax_neg};
use crate::observe::ObservedHuman;
use crate::{AgentError, Exploration, GatedScope};

/// Where a step is taken: the CAS state, the κ row of its (s, a) and the level the plan chose.
#[derive(Clone, Copy, Debug)]
pub(super) struct StepSite {
    /// s̄ = (s, previous level).
    pub(super) s_bar: StateId,
    /// The κ row of (s, a).
    pub(super) row: usize,
    /// The level the plan chose for a.
    pub(super) planned: Level,
}

/// An allowed level `l` of action `a` at `s_bar`, among the `allowed` ones.
#[derive(Clone, Copy, Debug)]
pub(super) struct LevelAt {
    pub(super) s_bar: StateId,
    pub(super) a: ActionId,
    pub(super) l: Level,
    pub(super) allowed: LevelSet,
}

impl Agent {
    /// Gated exploration at one step: returns the level to act at and the permission asked.
    pub(super) fn explore(
        &mut self,
        cas: &Cas<'_>,
        exec: &mut Execution,
        human: &mut dyn ObservedHuman,
        rng: &mut dyn Rng,
        site: StepSite,
        log: &mut EpisodeLog,
    ) -> Result<(Level, Option<(Level, bool)>), AgentError> {
        let StepSite {
            s_bar,
            row: r,
            planned,
        } = site;
        let Exploration::Gated { temperature, scope } = self.config.exploration else {
            return Ok((planned, None));
        };
        let index = self.kappa.row_index();
        let (s, a) = (index.row_state(r), index.row_action(r));
        let allowed = self.kappa.allowed_row(r);
        let refused = self.refused_row(r);
        let stopped = |l: Level| exec.forbidden.contains(&(r, l));
        let excluded: LevelSet = (0..self.kappa.n_levels())
            .map(Level::new)
            .filter(|&l| match scope {
                // Allowed levels only while a signal there is still worth having; disallowed
                // ones until the human has answered.
                GatedScope::Stationary | GatedScope::OneSignal => {
                    stopped(l)
                        || refused.contains(l)
                        || (allowed.contains(l)
                            && !self.informative(
                                cas,
                                exec,
                                &mut *rng,
                                scope,
                                LevelAt {
                                    s_bar,
                                    a,
                                    l,
                                    allowed,
                                },
                            ))
                }
                // Only levels not yet allowed and never refused in the trial; choosing among
                // allowed levels is the planner's job.
                GatedScope::NewLevels => allowed.contains(l) || refused.contains(l) || stopped(l),
                GatedScope::AllAdjacent => stopped(l) || exec.refused.contains(&(r, l)),
            })
            .collect();
        let (candidates, probs) =
            gated_distribution(cas, exec, s_bar, a, planned, temperature, excluded);
        // Nothing is left to explore once the plan's level is the only candidate: no draw
        // (exploration has terminated for this pair, for now).
        if scope != GatedScope::AllAdjacent && candidates.len() == 1 {
            return Ok((planned, None));
        }
        let u = rng.random::<f64>();
        let Some(choice) = sample_index(&probs, u).map(|i| candidates[i]) else {
            return Ok((planned, None));
        };
        // The plan's own level is allowed for the episode (it may be a manual fallback of
        // `episode_kappa` outside κ); other levels must be in κ or be granted.
        if choice == planned || allowed.contains(choice) {
            return Ok((choice, None));
        }
        let granted = human.permit(s, a, choice);
        halted(human)?;
        log.permission_requests.push(PermissionRequest {
            state: s,
            action: a,
            level: choice,
            granted,
        });
        if granted {
            self.update_class(r, log, |set| set.with(choice))?;
            Ok((choice, Some((choice, true))))
        } else {
            match scope {
                GatedScope::Stationary | GatedScope::OneSignal | GatedScope::NewLevels => {
                    self.refused.insert((self.classes.class(r), choice))
                }
                GatedScope::AllAdjacent => exec.refused.insert((r, choice)),
            };
            Ok((planned, Some((choice, false))))
        }
    }

    /// Whether the allowed level `l` stays a candidate of this step's draw: it is the best
    /// allowed level for `a` at `s_bar` under a λ drawn from the agent's belief.
    ///
    /// With V fixed at the current values, Q(s̄, (a, l)) is affine in λ̂(proceed | s, a, l) = p̂
    /// and the other levels' Q do not depend on it. The belief behind p̂ is a Beta of weight
    /// n ([`FeedbackEstimator::evidence`]): Beta(n·p̂, n·(1 − p̂)). One p̃ is drawn from it, and
    /// `l` is informative when Q at p̃ is below every other allowed level's Q. So `l` stays a
    /// candidate with exactly the probability the belief gives to "l is the best level here".
    ///
    /// That probability falls to 0 as λ̂ converges to a λ under which `l` is not the best
    /// (the Dirac limit of Proposition 1's proof, where the EVSI of Definition 4.4 vanishes),
    /// and it stays positive for as long as the belief leaves room for `l` being the best:
    /// Theorem 1's proof needs both, "the system has a nonzero chance of exploring all
    /// neighboring levels at any given point in time" and "since λ is converged, exploration
    /// will terminate". A test that stops as soon as one more signal cannot move the decision
    /// (the myopic EVSI of a single signal) would end exploration on beliefs that are still
    /// wide, and starve the pair, which the theorem's premise rules out.
    ///
    /// A level never tried in a situation like s̄'s is informative when it would be the best
    /// allowed level under *some* λ (Q at λ(proceed) = 1 or 0 below the others'): its λ̂ is the
    /// prior alone ("given any initial λ₀"), and §4.3 asks the system to "explore levels of
    /// autonomy that it has reason to believe may be more cost effective". A level that no λ
    /// can make the best, such as supervised beside unsupervised on a plain cell, is never
    /// tried. Levels without signals (manual, unsupervised) teach nothing.
    ///
    /// Under [`GatedScope::OneSignal`] a tried level is informative instead while the
    /// expected value of *one* more signal there is positive: with evidence n, one signal
    /// moves p̂ to p⁺ = (n·p̂ + 1)/(n + 1) with probability p̂ and to p⁻ = n·p̂/(n + 1)
    /// otherwise, so EVSI = min_k Q_k(p̂) − [p̂·min_k Q_k(p⁺) + (1 − p̂)·min_k Q_k(p⁻)] ≥ 0
    /// over the allowed levels k.
    pub(super) fn informative(
        &self,
        cas: &Cas<'_>,
        exec: &Execution,
        rng: &mut dyn Rng,
        scope: GatedScope,
        at: LevelAt,
    ) -> bool {
        let LevelAt {
            s_bar,
            a,
            l,
            allowed,
        } = at;
        let levels = cas.world().levels;
        if !matches!(levels.mode(l), Mode::Verified | Mode::Supervised) {
            return false;
        }
        let dm = cas.world().domain;
        let (s, _) = cas.index().split_state(s_bar);
        let values = &exec.values;
        let others = allowed
            .without(l)
            .iter()
            .filter_map(|k| cas.q_value(values, s_bar, a, k))
            .filter(|q| q.is_finite())
            .fold(f64::INFINITY, f64::min);
        let q_at = |proceed: f64| {
            cas.q_value_with_proceed(values, s_bar, a, l, proceed.clamp(0.0, 1.0))
                .filter(|q| q.is_finite())
                .unwrap_or(f64::INFINITY)
        };
        let tol = 1e-9 * (1.0 + others.abs());
        if self.estimator.observations(dm, s, a, l) == 0.0 {
            return q_at(1.0).min(q_at(0.0)) < others - tol;
        }
        let p = self.estimator.predict(dm, s, a, l).proceed();
        let n = self.estimator.evidence(dm, s, a, l);
        if scope != GatedScope::OneSignal {
            return q_at(draw_belief(p, n, rng)) < others - tol;
        }
        let best = |proceed: f64| others.min(q_at(proceed));
        let now = best(p);
        if !now.is_finite() {
            return false;
        }
        let (up, down) = ((n * p + 1.0) / (n + 1.0), n * p / (n + 1.0));
        let after = p * best(up) + (1.0 - p) * best(down);
        now - after > 1e-9 * (1.0 + now.abs())
    }
}

/// The candidate levels of gated exploration at s̄ for (a, planned level) and their
/// probabilities: {planned} ∪ adjacent(planned) without the `excluded` levels (never the
/// planned one), weighted by softmax(−q/temperature); q of a level outside κ is computed as if
/// it were allowed.
pub(super) fn gated_distribution(
    cas: &Cas<'_>,
    exec: &Execution,
    s_bar: StateId,
    a: ActionId,
    planned: Level,
    temperature: f64,
    excluded: LevelSet,
) -> (Vec<Level>, Vec<f64>) {
    let candidates: Vec<Level> = neighbourhood(cas.world().levels, planned)
        .into_iter()
        .filter(|&l| l == planned || !excluded.contains(l))
        .collect();
    let q: Vec<Option<f64>> = candidates
        .iter()
        .map(|&l| cas.q_value(&exec.values, s_bar, a, l))
        .collect();
    let probs = softmax_neg(&q, temperature);
    (candidates, probs)
}

/// One draw of λ(proceed) from a Beta belief of mean `mean` and weight `weight`:
/// Beta(weight·mean, weight·(1 − mean)). A degenerate belief (mean 0 or 1, or no weight) is
/// its mean.
pub(super) fn draw_belief(mean: f64, weight: f64, rng: &mut dyn Rng) -> f64 {
    let (alpha, beta) = (weight * mean, weight * (1.0 - mean));
    match rand_distr::Beta::new(alpha, beta) {
        Ok(belief) if alpha > 0.0 && beta > 0.0 => belief.sample(rng),
        _ => mean,
    }
}
