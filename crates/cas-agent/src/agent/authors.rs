//! The authors' κ update, once per episode after execution (`Exploration::Authors`).

use cas_autonomy::Level;
use cas_compose::Cas;
use cas_domain::Ssp;
use cas_feedback::FeedbackProfile;
use rand::{Rng, RngExt};

use super::{Agent, halted};
use crate::episode::{EpisodeLog, KappaChange, PermissionRequest};
use crate::explore::{add_potential, authors_move, authors_pick, neighbourhood};
use crate::observe::ObservedHuman;
use crate::{AgentError, AuthorsKappaUpdate, DisallowedQ, World};

/// What the authors' update reads of the episode that just ended.
pub(super) struct AfterEpisode<'e, 'a> {
    /// The task's world.
    pub(super) world: &'e World<'a>,
    /// The episode-start CAS.
    pub(super) cas: &'e Cas<'a>,
    /// Its values (the episode-start solve).
    pub(super) values: &'e [f64],
    /// The λ̂ the CAS was composed with.
    pub(super) lambda: &'e FeedbackProfile,
    /// The update's parameters.
    pub(super) update: &'e AuthorsKappaUpdate,
}

impl Agent {
    /// The authors' κ update after execution (pycas-campus.md §6, crossing-gate bug fixed).
    pub(super) fn authors_update(
        &mut self,
        after: AfterEpisode<'_, '_>,
        human: &mut dyn ObservedHuman,
        rng: &mut dyn Rng,
        log: &mut EpisodeLog,
    ) -> Result<(), AgentError> {
        let AfterEpisode {
            world,
            cas,
            values,
            lambda,
            update,
        } = after;
        let dm = world.domain;
        let levels = world.levels;
        let n_levels = levels.len();
        let (bottom, top) = (Level::new(0), Level::new(n_levels - 1));
        let n_rows = self.kappa.row_index().n_rows();
        if self.potential.len() != n_rows * n_levels || !update.accumulate_potential {
            self.potential = vec![0.0; n_rows * n_levels];
        }
        let index = cas.index();
        for r in 0..n_rows {
            let (s, a) = {
                let ix = self.kappa.row_index();
                (ix.row_state(r), ix.row_action(r))
            };
            if dm.is_goal(s) || !self.flagged[r] {
                continue;
            }
            let kappa = self.kappa.allowed_row(r);
            let k = kappa.max().expect("κ is never empty");
            if update.absorbing_ends && (k == bottom || k == top) {
                continue;
            }
            let candidates = neighbourhood(levels, k);
            let s_bar = index.state(s, world.cas_config.start_level);
            let q: Vec<Option<f64>> = candidates
                .iter()
                .map(|&l| match update.disallowed_q {
                    DisallowedQ::SelfLoop if !kappa.contains(l) => {
                        Some(cas.cost(s_bar, index.action(a, l)) + values[s_bar.index()])
                    }
                    _ => cas.q_value(values, s_bar, a, l),
                })
                .collect();
            let pot = &mut self.potential[r * n_levels..(r + 1) * n_levels];
            let mut local: Vec<f64> = candidates.iter().map(|l| pot[l.index()]).collect();
            add_potential(&mut local, &q, update.persistence);
            for (l, p) in candidates.iter().zip(&local) {
                pot[l.index()] = *p;
            }
            let Some(i) = authors_pick(&local, &mut || rng.random::<f64>()) else {
                continue;
            };
            let to = candidates[i];
            if to == k {
                pot[to.index()] = 0.0;
                continue;
            }
            let proceed = lambda.get_row(r, k).proceed();
            let mut ask = |l: Level| {
                let granted = human.permit(s, a, l);
                log.permission_requests.push(PermissionRequest {
                    state: s,
                    action: a,
                    level: l,
                    granted,
                });
                granted
            };
            // The agent's own condition first: the human is only asked when it holds.
            let open = if to == top {
                proceed >= update.enter_top_threshold && ask(to)
            } else if to == bottom {
                proceed <= update.enter_bottom_threshold && ask(to)
            } else {
                kappa.contains(to) || ask(to)
            };
            // A halt discards the answer that came with it: κ is left as it was.
            halted(human)?;
            if !open {
                continue;
            }
            let after = authors_move(kappa, to);
            self.kappa.set(s, a, after)?;
            pot[to.index()] = 0.0;
            log.kappa_changes.push(KappaChange {
                state: s,
                action: a,
                before: kappa,
                after,
            });
        }
        Ok(())
    }
}
