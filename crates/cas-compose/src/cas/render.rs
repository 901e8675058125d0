//! The composed model described: its sizes ([`CasSizes`], for `cas inspect`) and its rows as
//! text.

use std::fmt;

use cas_domain::{ActionId, Ssp, StateId};

use super::Cas;

impl<'a> Cas<'a> {
    /// The sizes of the composed model (enumerates every allowed row).
    pub fn sizes(&self) -> CasSizes {
        let mut actions = Vec::new();
        let mut succ = Vec::new();
        let (mut n_rows, mut n_transitions) = (0, 0);
        for i in 0..self.n_states() {
            let s = StateId::new(i);
            actions.clear();
            self.actions(s, &mut actions);
            n_rows += actions.len();
            for &a in &actions {
                succ.clear();
                self.successors(s, a, &mut succ);
                n_transitions += succ.len();
            }
        }
        CasSizes {
            n_domain_states: self.world.domain.n_states(),
            n_domain_actions: self.world.domain.n_actions(),
            n_levels: self.index.n_levels,
            n_states: self.n_states(),
            n_rows,
            n_transitions,
        }
    }

    /// `(state,level)`, with names: `(door,verified)`.
    pub fn describe_state(&self, s: StateId) -> String {
        let (ds, l) = self.index.split_state(s);
        format!(
            "({},{})",
            self.world.domain.state_name(ds),
            self.world.levels.name(l)
        )
    }

    /// `action@level`, with names: `open@verified`.
    pub fn describe_action(&self, a: ActionId) -> String {
        let (da, l) = self.index.split_action(a);
        format!(
            "{}@{}",
            self.world.domain.action_name(da),
            self.world.levels.name(l)
        )
    }

    /// One row as text:
    /// `(door,verified) open@verified -> (door,verified) 0.6, (crosswalk,verified) 0.4 | cost 3`.
    /// Probabilities and costs are rounded to 6 decimals.
    pub fn render_row(&self, s: StateId, a: ActionId) -> String {
        let mut succ = Vec::new();
        self.successors(s, a, &mut succ);
        let outcomes: Vec<String> = succ
            .iter()
            .map(|x| format!("{} {}", self.describe_state(x.state), number(x.prob)))
            .collect();
        format!(
            "{} {} -> {} | cost {}",
            self.describe_state(s),
            self.describe_action(a),
            outcomes.join(", "),
            number(self.cost(s, a))
        )
    }

    /// Every allowed row, one per line, states in id order; goal states as `(room,none) goal`.
    pub fn render(&self) -> String {
        let mut out = String::new();
        let mut actions = Vec::new();
        for i in 0..self.n_states() {
            let s = StateId::new(i);
            if self.is_goal(s) {
                out.push_str(&format!("{} goal\n", self.describe_state(s)));
                continue;
            }
            actions.clear();
            self.actions(s, &mut actions);
            for &a in &actions {
                out.push_str(&self.render_row(s, a));
                out.push('\n');
            }
        }
        out
    }
}

/// A number rounded to 6 decimals, without trailing zeros.
pub(super) fn number(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// The sizes of a composed CAS (for `cas inspect`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CasSizes {
    /// |S|.
    pub n_domain_states: usize,
    /// |A|.
    pub n_domain_actions: usize,
    /// |ℒ|.
    pub n_levels: usize,
    /// |S̄| = |S|·|ℒ|.
    pub n_states: usize,
    /// The number of allowed (s̄, ā) rows.
    pub n_rows: usize,
    /// The number of stored transitions (after coalescing).
    pub n_transitions: usize,
}

impl fmt::Display for CasSizes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "|S| = {}, |A| = {}, |L| = {}, |S̄| = {}, rows = {}, non-zeros = {}",
            self.n_domain_states,
            self.n_domain_actions,
            self.n_levels,
            self.n_states,
            self.n_rows,
            self.n_transitions
        )
    }
}
