#![doc = include_str!("../README.md")]
//!
//! # The loop (paper §4.3, §5)
//! Per episode, [`Agent::run_episode`]: fits λ̂ from every signal so far
//! ([`FeedbackEstimator::profile`](cas_feedback::FeedbackEstimator::profile)); composes the CAS
//! with the current κ and λ̂; refills the previous compiled model when κ and the goals are
//! unchanged (the sparsity pattern is then the same), else compiles; solves warm-started from
//! the previous episode's solution when the goals are the same (cold after a task change);
//! executes from s̄₀ = (s₀, start level) following Eq. 1:
//! - Manual: the human does it, s′ ~ τ(s, a, ·);
//! - Verified: the human is asked; ⊕ → s′ ~ T; ⊖ → the agent stays in s;
//! - Supervised: the human watches; ∅ → s′ ~ T; ⊘ → s′ ~ τ (`HumanTakesOver`, Eq. 1) or the
//!   agent stays in s (`StopInPlace`, the authors' code);
//! - Unsupervised: s′ ~ T.
//!
//! Every signal is recorded at once (`observe`); λ̂ is refitted at the next episode start (as in
//! the authors' code; re-plans within an episode use the episode-start λ̂). The realised cost
//! is the sum of C̄ over executed steps, each with its expected signal cost (ρ(σ), if the
//! human model prices signals) replaced by the cost of the signal received. After ⊖ or ⊘ the agent re-plans from where it is with
//! that (s, a) at that level forbidden for the rest of the episode; if that would empty κ(s, a)
//! it keeps only the manual levels (the human can always do the action), and if ℒ has no
//! manual level it keeps κ(s, a) as it is (the agent may ask again). An episode that reaches
//! `max_steps` steps without reaching a goal is `truncated`.
//!
//! # Gated exploration ([`Exploration::Gated`], the paper's §4.3)
//! At every step, with the plan's (a, l) at s̄, the candidates are l and some of its adjacent
//! levels, chosen by the [`GatedScope`]. Each gets probability softmax(−q(s̄, (a, l′))/T), with q
//! from [`Cas::q_value`](cas_compose::Cas::q_value) on the current values (a level outside
//! κ(s, a) is valued as if it were allowed; a level whose q is undefined or infinite gets 0);
//! one level is drawn. A level in κ(s, a) is used at once. For a level outside it the human is
//! asked ([`Human::permit`](cas_feedback::Human::permit)): granted → κ(s, a) gains the level
//! (on the whole class of (s, a), [`Agent::with_classes`]) and the step is taken at it now, so
//! λ̂ gets data there; refused → the step is taken at l and the refusal is remembered.
//!
//! - [`GatedScope::Stationary`] (the default): every adjacent level not stopped in this
//!   episode and not refused or withdrawn during the agent's life. A disallowed level stays a
//!   candidate until the human has answered for it. An allowed level is a candidate at a step
//!   when it was never tried in a situation like s̄'s and some λ would make it the best
//!   allowed level for (s̄, a), or, once tried, when it is the best under one λ drawn from the
//!   agent's Beta belief (`Agent::informative`): so with the probability the belief gives to
//!   its being the best. That probability vanishes as λ̂ converges away from the level (the
//!   Dirac limit of Proposition 1, where the EVSI of Definition 4.4 is 0) and stays positive
//!   while the belief leaves room for it. Exploration of a pair therefore ends because λ̂
//!   settled there, the reason Theorem 1's proof gives ("since λ is converged, exploration
//!   will terminate"), and no level that may still be the best is starved until then ("the
//!   system has a nonzero chance of exploring all neighboring levels at any given point in
//!   time").
//! - [`GatedScope::OneSignal`]: as `Stationary`, but a tried allowed level only while the
//!   expected value of *one* more signal there is positive. That test stops on beliefs that
//!   are still wide whenever one signal cannot cross the decision but several could.
//! - [`GatedScope::NewLevels`]: only the adjacent levels not in κ(s, a) and never refused;
//!   choosing among allowed levels is left to the planner, so an allowed level the prior makes
//!   look worse is never tried and its λ̂ stays at the prior.
//! - [`GatedScope::AllAdjacent`]: l and every adjacent level, allowed or not, minus the levels
//!   stopped or refused for this (s, a) earlier in the *episode*; one draw every step, forever.
//!
//! # Two-way κ
//! After every stop (⊖ or ⊘) the human is asked whether it also withdraws the level
//! ([`Human::withdraw`](cas_feedback::Human::withdraw)); a withdrawal removes it from κ on the
//! class of (s, a) (a row left empty keeps the manual levels) and is remembered like a refusal.
//! The simulated human withdraws exactly the levels outside κᴴ: the human is the authority
//! (§2), and κᴴ is what it "will allow the system to operate in" (Definition 4.2).
//!
//! Under Theorem 1's conditions (a stationary human, no starved pairs, a κᴴ path from κ₀ to χ
//! through levels adjacent to the plan's level) every level on the path keeps a positive
//! probability of being tried until λ̂ has settled there, so κ reaches χ (test
//! `theorem::under_the_premise_the_loop_becomes_level_optimal_everywhere`). The candidates are
//! adjacent to the *plan's* level only: a level two steps away is explored only once the level
//! between becomes the plan's choice.
//!
//! # The authors' κ update ([`Exploration::Authors`], pycas-campus.md §6)
//! Bottom and top are the first and the last level of ℒ. No exploration while acting. Once per
//! episode after execution, for every (s, a) (non-goal)
//! whose κ₀ had an interior maximum (the actions the authors flag) and, with absorbing ends,
//! whose k = max κ(s, a) is still interior: the candidates are {k} ∪ adjacent(k); q is taken
//! at s̄ = (s, start level) from the episode-start plan (λ̂ and values of this episode), for a
//! level outside κ as if allowed or as the authors' self-loop ([`DisallowedQ`]); the potential
//! gains persistence·softmax(−q) (temperature 1, clipped to [0, 1], reset every episode unless
//! it accumulates); candidates are tried in descending potential, each accepted with a fresh
//! U(0, 1) ≤ potential. Accepting k changes nothing. Accepting another level passes a gate:
//! into the top level, λ̂(proceed | s, a, k) ≥ `enter_top_threshold` and the human permits it;
//! into the bottom level, λ̂(proceed | s, a, k) ≤ `enter_bottom_threshold` and the human permits
//! it (their "the human refuses" rule, translated through κᴴ); any other level not yet in κ,
//! the human permits it. The gate applies to every action (their crossing gate never fired:
//! fixed). A passed gate moves κ to {l′ ∈ κ : l′ < l} ∪ {l} and resets that potential; a failed
//! gate leaves the (s, a) alone for this episode.
//!
//! # Design decisions
//! - Randomness comes only from the `&mut dyn Rng` passed to `run_episode`: one draw per
//!   exploration choice, per human answer (`Human::feedback`'s `draw`), per successor sample,
//!   and per candidate tried by the authors' update. The same seed gives the same log.
//! - The plan in an [`EpisodeLog`] is the episode-start plan (the one the experiments judge);
//!   re-plans only steer the rest of the episode.
//! - χ is computed, never tabulated: [`metrics::Competence`] solves the CAS under λᴴ (and the
//!   agent's κ or κᴴ, [`metrics::CompetenceBasis`]).

mod agent;
mod config;
mod episode;
mod error;
pub mod explain;
pub mod explore;
pub mod feedback_log;
pub mod metrics;
mod observe;
mod plan;
mod replay;

pub use agent::{Agent, after_withdrawal};
pub use config::{
    AgentConfig, AuthorsKappaUpdate, DisallowedQ, Exploration, GatedScope, World, estimator_for,
};
pub use episode::{EpisodeLog, KappaChange, PermissionRequest, Step};
pub use error::AgentError;
pub use feedback_log::{
    FeedbackLog, FeedbackLogWriter, FeedbackRecord, HumanKind, LogError, LoggingHuman, WarmStart,
    warm_start,
};
pub use observe::{EpisodeStart, ObservedHuman, Observer, StepStart, Unobserved};
pub use plan::{Compilation, Plan, SolveTimes};
pub use replay::{Fallback, ReplayHuman};

#[cfg(test)]
mod testutil;
