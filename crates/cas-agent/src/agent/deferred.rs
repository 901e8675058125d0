//! Permissions answered after the episode that asked for them (a batched review): the agent
//! acted at its planned level when it asked, and the answer arrives later.

use cas_autonomy::Level;
use cas_domain::{ActionId, StateId};

use super::Agent;
use crate::AgentError;
use crate::episode::KappaChange;

impl Agent {
    /// Applies a permission the human answered after the episode in which the agent asked for
    /// it (the question was deferred, so the agent took its answer as a refusal then).
    ///
    /// Granted: κ gains `level` on the whole class of (s, a), as a grant during an episode
    /// does, and the remembered refusal of (class, `level`) is forgotten, so the level can be
    /// explored again. Refused: the refusal stays remembered (the agent does not ask again),
    /// and nothing changes. Returns the rows whose κ changed, (s, a) first.
    ///
    /// # Errors
    /// [`AgentError::InvalidConfig`] if (s, a) is not a row of κ, [`AgentError::Kappa`] if
    /// `level` is not one of its levels.
    pub fn answer_deferred_permission(
        &mut self,
        s: StateId,
        a: ActionId,
        level: Level,
        granted: bool,
    ) -> Result<Vec<KappaChange>, AgentError> {
        let index = self.kappa.row_index();
        let Some(r) = index.row_of(s, a) else {
            return Err(AgentError::InvalidConfig {
                reason: format!("no κ row for state {s} and action {a}"),
            });
        };
        if !granted {
            return Ok(Vec::new());
        }
        self.refused.remove(&(self.classes.class(r), level));
        let rows: Vec<usize> = std::iter::once(r)
            .chain(
                self.classes
                    .rows_like(r)
                    .iter()
                    .copied()
                    .filter(|&x| x != r),
            )
            .collect();
        let mut changes = Vec::new();
        for x in rows {
            let (s, a) = {
                let index = self.kappa.row_index();
                (index.row_state(x), index.row_action(x))
            };
            let before = self.kappa.allowed_row(x);
            if self.kappa.grant(s, a, level)? {
                changes.push(KappaChange {
                    state: s,
                    action: a,
                    before,
                    after: self.kappa.allowed_row(x),
                });
            }
        }
        Ok(changes)
    }
}
