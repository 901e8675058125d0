//! [`DomainError`]: why a domain model could not be built or retargeted.

use cas_ssp::StateId;

/// Why a domain model could not be built or retargeted.
#[derive(Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum DomainError {
    /// The feature schema itself is malformed.
    #[error("invalid feature schema: {0}")]
    Schema(String),
    /// A state was given a feature or value the schema does not have, or left one out.
    #[error("state `{state}`: {message}")]
    StateFeatures {
        /// The state's name.
        state: String,
        /// What is wrong.
        message: String,
    },
    /// Two states share a name.
    #[error("state name `{0}` is used twice")]
    DuplicateState(String),
    /// An action name that the model does not declare.
    #[error("state `{state}`: unknown action `{action}` (known: {known})")]
    UnknownAction {
        /// The state's name.
        state: String,
        /// The unknown action.
        action: String,
        /// The declared actions, comma separated.
        known: String,
    },
    /// The same action was added twice to one state.
    #[error("state `{state}`: action `{action}` is added twice")]
    DuplicateAction {
        /// The state's name.
        state: String,
        /// The action.
        action: String,
    },
    /// A state id that the builder never handed out.
    #[error("state id {0} does not exist")]
    UnknownState(StateId),
    /// The model violates the SSP contract; every defect is listed, one per line.
    #[error("domain model `{model}` has {} defect(s):\n{}", defects.len(), defects.join("\n"))]
    Invalid {
        /// The model's name.
        model: String,
        /// Each defect, rendered with state and action names.
        defects: Vec<String>,
    },
}
