//! The encoding of S̄ = S × ℒ and Ā = A × ℒ into dense ids ([`CasIndex`]).

use cas_autonomy::Level;
use cas_domain::{ActionId, StateId};

/// The encoding of S̄ = S × ℒ and Ā = A × ℒ into dense ids: s̄ = s·|ℒ| + l and
/// ā = a·|ℒ| + l.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CasIndex {
    pub(super) n_levels: usize,
}

impl CasIndex {
    /// The encoding for |ℒ| = `n_levels`.
    ///
    /// # Panics
    /// If `n_levels` is 0.
    pub fn new(n_levels: usize) -> CasIndex {
        assert!(n_levels > 0, "a CAS needs at least one level");
        CasIndex { n_levels }
    }

    /// |ℒ|.
    pub fn n_levels(self) -> usize {
        self.n_levels
    }

    /// s̄ = (s, l).
    pub fn state(self, s: StateId, l: Level) -> StateId {
        StateId::new(s.index() * self.n_levels + l.index())
    }

    /// (s, l) of s̄.
    pub fn split_state(self, s: StateId) -> (StateId, Level) {
        (
            StateId::new(s.index() / self.n_levels),
            Level::new(s.index() % self.n_levels),
        )
    }

    /// ā = (a, l).
    pub fn action(self, a: ActionId, l: Level) -> ActionId {
        ActionId::new(a.index() * self.n_levels + l.index())
    }

    /// (a, l) of ā.
    pub fn split_action(self, a: ActionId) -> (ActionId, Level) {
        (
            ActionId::new(a.index() / self.n_levels),
            Level::new(a.index() % self.n_levels),
        )
    }
}
