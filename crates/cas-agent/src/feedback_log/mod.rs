//! The feedback log: one JSON line per signal, permission answer, withdrawal answer and
//! takeover, from any human.
//!
//! The log is the agent's training data: [`warm_start`] feeds a log into a fresh κ and λ̂
//! estimator, and [`crate::ReplayHuman`] answers from it. [`LoggingHuman`] writes it around
//! any [`Human`](cas_feedback::Human) (simulated, operator or replay). The format (every field)
//! is documented in `docs/operator.md`.
//!
//! # Design decisions
//! - States, actions and levels are recorded by *name* (with the state id as a check), so a
//!   log stays readable and is refused, line by line, by a domain it does not fit.
//! - The writer writes each record with one `write` call of the whole line and flushes it, so a
//!   crash loses at most the line being written; the reader reports such a torn last line by
//!   its line number like any other bad line.
//! - A write error cannot be returned from
//!   [`Human::feedback`](cas_feedback::Human::feedback), so [`LoggingHuman`] halts the episode
//!   instead ([`Observer::halt`](crate::Observer::halt)): an unrecorded answer must not be
//!   learned from.

mod error;
mod logging;
mod read;
mod record;
mod warm;
mod write;

pub use error::LogError;
pub use logging::LoggingHuman;
pub use read::{FeedbackLog, LoggedRecord};
pub use record::{
    Answer, AnswerKind, FeedbackRecord, HumanKind, LOG_VERSION, LoggedSignal, LoggedTakeover,
    OLDEST_LOG_VERSION, RecordContext, ResolvedRecord, record_of,
};
pub use warm::{WarmStart, warm_start};
pub use write::FeedbackLogWriter;
