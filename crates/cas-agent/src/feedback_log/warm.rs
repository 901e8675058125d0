//! A warm start: a log fed into a fresh κ and λ̂ estimator.

use cas_autonomy::{AutonomyProfile, KappaClasses, Levels, Mode};
use cas_domain::{ActionId, DomainModel, StateId};
use cas_feedback::{FeedbackEstimator, Takeover};

use super::error::LogError;
use super::read::FeedbackLog;
use super::record::Answer;

/// What [`warm_start`] fed in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WarmStart {
    /// Signals observed by the estimator.
    pub signals: usize,
    /// Granted permissions that widened κ (a grant of a level already in κ is not counted).
    pub grants: usize,
    /// Granted permissions for a level already in κ.
    pub already_allowed: usize,
    /// Refused permissions (read, but they change nothing: see [`warm_start`]).
    pub refusals: usize,
    /// Withdrawals that narrowed κ.
    pub withdrawals: usize,
    /// Takeovers where the human handled it (τ). Read and counted; they change neither κ nor
    /// λ̂ (the signal of an override is its own record).
    pub handled: usize,
    /// Takeovers where the human did an action. Read and counted, like `handled`.
    pub acted: usize,
}

/// Feeds a log into a fresh agent's knowledge before its first episode: every signal into
/// `estimator` (λ̂ is fitted from them at the first episode start), every granted permission
/// into `kappa` and every withdrawal out of it, each on the whole class of its row in
/// `classes` (as the agent applies them). Records are applied in file order.
///
/// Takeovers are counted and change nothing: τ is not learned from them (yet), and λ̂ learns
/// from the signal records.
///
/// Refusals change nothing: the agent's memory of refusals belongs to one agent's lifetime,
/// so a warm-started agent may ask again. A withdrawal that would leave no level keeps the
/// manual levels, as during an episode.
///
/// The whole log is checked before anything is applied, so on error neither `kappa` nor
/// `estimator` has changed.
///
/// # Errors
/// [`LogError::Invalid`] naming the file and line of the first record the domain does not fit
/// ([`FeedbackLog::resolve`]) or that the estimator refuses, or `classes` made for another
/// number of rows than `kappa`.
pub fn warm_start(
    log: &FeedbackLog,
    dm: &DomainModel,
    levels: &Levels,
    kappa: &mut AutonomyProfile,
    classes: &KappaClasses,
    estimator: &mut dyn FeedbackEstimator,
) -> Result<WarmStart, LogError> {
    let resolved = log.resolve(dm, levels)?;
    if classes.n_rows() != kappa.row_index().n_rows() {
        return Err(LogError::Invalid {
            path: log.path.clone(),
            line: 0,
            message: format!(
                "the κ classes cover {} rows, κ has {}",
                classes.n_rows(),
                kappa.row_index().n_rows()
            ),
        });
    }
    let manual = levels.with_mode(Mode::Manual);
    let mut out = WarmStart::default();
    for r in &resolved {
        let invalid = |message: String| LogError::Invalid {
            path: log.path.clone(),
            line: r.line,
            message,
        };
        let row = dm
            .row_of(r.state, r.action)
            .expect("resolved records are applicable");
        let class: Vec<(StateId, ActionId)> = classes
            .rows_like(row)
            .iter()
            .map(|&x| {
                let index = kappa.row_index();
                (index.row_state(x), index.row_action(x))
            })
            .collect();
        match r.answer {
            Answer::Signal(signal) => {
                estimator
                    .observe(dm, r.state, r.action, r.level, signal)
                    .map_err(|e| invalid(format!("the estimator refuses the signal: {e}")))?;
                out.signals += 1;
            }
            Answer::Permission(true) => {
                let mut added = false;
                for &(s, a) in &class {
                    added |= kappa
                        .grant(s, a, r.level)
                        .map_err(|e| invalid(format!("cannot grant the level: {e}")))?;
                }
                if added {
                    out.grants += 1;
                } else {
                    out.already_allowed += 1;
                }
            }
            Answer::Permission(false) => out.refusals += 1,
            Answer::Withdrawal(false) => {}
            Answer::Takeover(Takeover::HandleIt, _) => out.handled += 1,
            Answer::Takeover(Takeover::Act(_), _) => out.acted += 1,
            Answer::Withdrawal(true) => {
                for &(s, a) in &class {
                    let before = kappa.allowed(s, a);
                    let left = before.without(r.level);
                    let after = if !left.is_empty() {
                        left
                    } else if !manual.is_empty() {
                        manual
                    } else {
                        before
                    };
                    kappa
                        .set(s, a, after)
                        .map_err(|e| invalid(format!("cannot withdraw the level: {e}")))?;
                }
                out.withdrawals += 1;
            }
        }
    }
    Ok(out)
}
