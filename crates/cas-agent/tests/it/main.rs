//! Integration tests of `cas-agent`: the bundled campus domain, and convergence to
//! level-optimality in Theorem 1's setting.

mod av;
mod campus;
mod convergence;
mod deferred;
mod feedback_log;
mod theorem;
