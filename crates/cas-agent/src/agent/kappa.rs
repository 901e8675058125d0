//! κ changed by the human's answers during an episode: a withdrawal after a stop, and any
//! change applied to the whole class of a row.

use cas_autonomy::{Level, LevelSet, Levels, Mode};

use super::Agent;
use crate::episode::{EpisodeLog, KappaChange};
use crate::{AgentError, World};

/// κ(s, a) after the human withdraws `level` from `set`: the rest, or, where nothing would be
/// left, the manual levels of `levels` (the human can always do the action); without a manual
/// level in ℒ, `set` unchanged. What the agent applies, and what the operator shows before.
pub fn after_withdrawal(levels: &Levels, set: LevelSet, level: Level) -> LevelSet {
    let left = set.without(level);
    let manual = levels.with_mode(Mode::Manual);
    if !left.is_empty() {
        left
    } else if !manual.is_empty() {
        manual
    } else {
        set
    }
}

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
        self.refused.insert((self.classes.class(r), level));
        self.update_class(r, log, |set| after_withdrawal(world.levels, set, level))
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
