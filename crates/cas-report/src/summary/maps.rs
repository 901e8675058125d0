//! The policy-map section: which maps `plots/` holds, or why there are none.

use std::fmt::Write as _;

use super::paper::PaperReference;
use crate::Aggregate;
use crate::settings::RunSettings;

/// The policy maps, or why there are none.
pub(super) fn write_policy_maps(
    s: &mut String,
    aggregate: &Aggregate,
    _paper: &PaperReference,
    _settings: &RunSettings,
) {
    let p = &aggregate.policy;
    let _ = writeln!(s, "\n## Policy maps\n");
    match p.grid {
        Some((rows, cols)) if crate::plot::drawable(rows, cols).is_none() => {
            let _ = writeln!(
                s,
                "Skipped: {}, so no policy map is drawn.",
                crate::plot::too_large(p.trial, rows, cols)
            );
        }
        Some((rows, cols)) => {
            let _ = writeln!(
                s,
                "`plots/policy_first.{{svg,png}}` (episode {}) and `plots/policy_last.{{svg,png}}` \
                 (episode {}) show trial {}'s policy on the {rows} × {cols} grid. A cell of one \
                 state is coloured by its level; a cell of several states (an obstacle, with its \
                 heading, door or traffic variants) is outlined and split into one stripe per \
                 action and level its states chose, lowest level first, each lettered by the \
                 action; beside the map, the number of obstacle states per action and level.",
                p.first_episode, p.last_episode, p.trial
            );
        }
        None => {
            let _ = writeln!(
                s,
                "Skipped: trial {}'s `policy.csv` has no `row`/`col` (not a grid domain), so no \
                 policy map is drawn.",
                p.trial
            );
        }
    }
}
