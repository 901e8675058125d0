//! What the agent works in ([`World`]) and how it learns ([`AgentConfig`], [`Exploration`]).

use cas_autonomy::Levels;
use cas_domain::DomainModel;
use cas_solver::SolverConfig;

use crate::AgentError;

/// Everything about one episode that the agent does not learn: the task's domain model, ℒ, μ,
/// ρ, τ and `cas.ron` (cas-compose's [`cas_compose::World`], the same bag a [`cas_compose::Cas`]
/// is composed in).
///
/// The agent's own knowledge (κ, λ̂) lives in the [`crate::Agent`]; the human's truth lives in
/// the [`cas_feedback::Human`] passed to [`crate::Agent::run_episode`].
pub use cas_compose::World;

/// How the agent explores levels of autonomy.
#[derive(Clone, Debug, PartialEq)]
pub enum Exploration {
    /// The paper's gated exploration (§4.3): with the greedy (a, l) at s̄, a level is drawn
    /// among l and the adjacent levels in `scope` with probability
    /// softmax(−q(s̄, (a, l′))/temperature); a level outside κ(s, a) is used only if the human
    /// permits it, and is then granted for good.
    Gated {
        /// The softmax temperature, > 0, in cost units: smaller explores less. 1 is the
        /// paper's plain softmax of −q.
        temperature: f64,
        /// Which adjacent levels are candidates.
        scope: GatedScope,
    },
    /// The authors' code (pycas-campus.md §6): no exploration while acting; once per episode,
    /// after execution, a potential-based update of κ over every eligible (s, a).
    Authors(AuthorsKappaUpdate),
    /// No exploration: κ never changes; the agent only learns λ̂.
    Off,
}

/// Which levels adjacent to the plan's level gated exploration may draw
/// ([`Exploration::Gated`]); see the crate documentation for the reading of the paper.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GatedScope {
    /// The paper's rule (§4.3, §5): every adjacent level is a candidate, allowed levels are
    /// tried without asking and disallowed ones through the human's gate, until the pair is
    /// λ-stationary (Definition 4.4). An allowed level is a candidate at a step with the
    /// probability the agent's belief about λ gives to its being the best level for (s̄, a)
    /// (one draw of λ from the Beta belief); a disallowed level until the human has answered
    /// for it. So exploration terminates because λ̂ converged, as Theorem 1's proof has it, and
    /// no level that may still be the best is starved.
    #[default]
    Stationary,
    /// As [`GatedScope::Stationary`], but an allowed level stays a candidate only while *one*
    /// more signal there could change the best level for (s̄, a) (the myopic, one-signal
    /// EVSI is positive). It stops earlier, on beliefs that are still wide when one signal
    /// cannot cross the decision but several could, and then starves the level.
    OneSignal,
    /// Only new levels: the adjacent levels outside κ(s, a) that the human has not refused for
    /// this (s, a) in the agent's lifetime (the trial). Choosing among allowed levels is left
    /// to the planner, so exploration stops once every adjacent level of every planned (s, a)
    /// has been granted or refused, whether or not λ̂ has converged.
    NewLevels,
    /// Every adjacent level, allowed or not, at every step (refusals remembered for the
    /// episode only, so a real human, whose answer may change, is asked again in later
    /// episodes). Never stops exploring allowed-but-worse levels.
    AllAdjacent,
}

/// How the q-value of a level outside κ(s, a) is computed by [`Exploration::Authors`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DisallowedQ {
    /// As if the level were allowed: C̄ + Σ T̄·V with the level's own Eq. 1 row (the paper).
    AsIfAllowed,
    /// The authors' code: a disallowed level is a self-loop in their T̄, so its q is
    /// C̄(s̄, (a, l)) + V(s̄).
    SelfLoop,
}

/// The parameters of the authors' once-per-episode κ update (pycas-campus.md §6), with the
/// crossing-gate bug fixed.
///
/// Their κ is one integer k per (s, a) meaning "levels 0..=k are allowed"; here κ is a set and
/// k = max κ(s, a). Moving to level l sets κ(s, a) = {l′ ∈ κ(s, a) : l′ < l} ∪ {l}, which is
/// exactly their {0..=l} when κ is a prefix and keeps non-prefix sets (the AV's {l₀, l₂})
/// meaningful. See the crate documentation for the gates.
#[derive(Clone, Debug, PartialEq)]
pub struct AuthorsKappaUpdate {
    /// The factor of the softmax added to the potential each episode (0.75 in `be73f50`).
    pub persistence: f64,
    /// Entering the top level needs λ̂(proceed | s, a, k) ≥ this at the current level k (0.9).
    pub enter_top_threshold: f64,
    /// Entering the bottom level needs λ̂(proceed | s, a, k) ≤ this (0.35).
    pub enter_bottom_threshold: f64,
    /// The bottom and top levels are absorbing: an (s, a) whose k reached them is never
    /// updated again (`be73f50` onward).
    pub absorbing_ends: bool,
    /// Potential accumulates across episodes (`CDB_aij`); otherwise it is reset every episode,
    /// as in `be73f50`, whose CAS was rebuilt every episode.
    pub accumulate_potential: bool,
    /// The q of a level outside κ(s, a).
    pub disallowed_q: DisallowedQ,
}

impl AuthorsKappaUpdate {
    /// The constants of the authors' first complete run `be73f50`: persistence 0.75,
    /// thresholds 0.9 / 0.35, absorbing ends, no accumulation, and their self-loop q.
    pub fn be73f50() -> AuthorsKappaUpdate {
        AuthorsKappaUpdate {
            persistence: 0.75,
            enter_top_threshold: 0.9,
            enter_bottom_threshold: 0.35,
            absorbing_ends: true,
            accumulate_potential: false,
            disallowed_q: DisallowedQ::SelfLoop,
        }
    }
}

/// How the agent learns and plans.
#[derive(Clone, Debug, PartialEq)]
pub struct AgentConfig {
    /// The exploration strategy.
    pub exploration: Exploration,
    /// The most steps per episode; an episode that reaches it without reaching a goal is
    /// reported as truncated. At least 1.
    pub max_steps: u32,
    /// How every plan is solved.
    pub solver: SolverConfig,
}

impl AgentConfig {
    /// Checks the numbers that [`crate::Agent::run_episode`] relies on.
    ///
    /// # Errors
    /// [`AgentError::InvalidConfig`]: a temperature that is not finite and positive, a
    /// persistence or threshold outside [0, 1], or `max_steps` = 0.
    pub fn validate(&self) -> Result<(), AgentError> {
        let bad = |reason: String| Err(AgentError::InvalidConfig { reason });
        if self.max_steps == 0 {
            return bad("max_steps must be at least 1".to_string());
        }
        match &self.exploration {
            Exploration::Gated { temperature, .. } => {
                if !(temperature.is_finite() && *temperature > 0.0) {
                    return bad(format!(
                        "the exploration temperature must be finite and positive, got {temperature}"
                    ));
                }
            }
            Exploration::Authors(u) => {
                for (name, value) in [
                    ("persistence", u.persistence),
                    ("enter_top_threshold", u.enter_top_threshold),
                    ("enter_bottom_threshold", u.enter_bottom_threshold),
                ] {
                    if !(0.0..=1.0).contains(&value) {
                        return bad(format!("{name} must lie in [0, 1], got {value}"));
                    }
                }
            }
            Exploration::Off => {}
        }
        Ok(())
    }
}

/// A fresh λ̂ estimator as `feedback.ron` configures it, ready for [`crate::Agent::new`]
/// (the same as [`cas_feedback::FeedbackConfig::estimator`]).
///
/// # Errors
/// As [`cas_feedback::EstimatorSpec::build`]: an unknown, hidden or repeated feature, or a
/// prior or penalty that is not positive.
pub fn estimator_for(
    feedback: &cas_feedback::FeedbackConfig,
    dm: &DomainModel,
    levels: &Levels,
) -> Result<Box<dyn cas_feedback::FeedbackEstimator + Send>, cas_feedback::FeedbackError> {
    feedback.estimator(dm, levels)
}
