//! κ changed by the human's answers during an episode: a withdrawal after a stop, and any
//! change applied to the whole class of a row.

use cas_autonomy::{Level, LevelSet, Mode};

use super::Agent;
use crate::episode::{EpisodeLog, KappaChange};
use crate::{AgentError, World};

impl Agent {
    /// The human withdrew `level` after stopping the agent at row `r`: remove it from κ on the
    /// whole class of `r`, remember it as refused, and log the change. A row left without any
    /// level keeps the manual levels (the human can always do the action); without a manual
    /// level in ℒ it keeps the level.
    pub(super) fn withdraw(
        &mut self,
        world: &World,
        r: usize,
        level: Level,
        log: &mut EpisodeLog,
    ) -> Result<(), AgentError> {
        let manual = world.levels.with_mode(Mode::Manual);
        self.refused.insert((self.classes.class(r), level));
        self.update_class(r, log, |set| {
            let left = set.without(level);
            if !left.is_empty() {
                left
            } else if !manual.is_empty() {
                manual
            } else {
                set
            }
        })
    }

    /// Applies `change` to κ on every row of the class of `r`, logging each row that changed
    /// (the row `r` first).
    pub(super) fn update_class(
        &mut self,
        r: usize,
        log: &mut EpisodeLog,
        change: impl Fn(LevelSet) -> LevelSet,
    ) -> Result<(), AgentError> {
        let rows = std::iter::once(r).chain(
            self.classes
                .rows_like(r)
                .iter()
                .copied()
                .filter(|&x| x != r),
        );
        let rows: Vec<usize> = rows.collect();
        for x in rows {
            let (s, a) = {
                let index = self.kappa.row_index();
                (index.row_state(x), index.row_action(x))
            };
            let before = self.kappa.allowed_row(x);
            let after = change(before);
            if after != before {
                self.kappa.set(s, a, after)?;
                log.kappa_changes.push(KappaChange {
                    state: s,
                    action: a,
                    before,
                    after,
                });
            }
        }
        Ok(())
    }
}
