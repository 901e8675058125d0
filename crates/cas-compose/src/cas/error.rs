//! Why the parts of a CAS do not fit together ([`ComposeError`]).

use cas_autonomy::Level;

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
