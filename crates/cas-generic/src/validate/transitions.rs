//! The transitions: known names, one row per (state, action), costs and distributions; and
//! every state that is not a goal has one.

use std::collections::{BTreeMap, BTreeSet};

use cas_domain::cost_too_large;

use super::report::{Report, known, start};
use crate::SUM_TOLERANCE;
use crate::file::DomainFile;
use crate::outline::Node;

/// Checks every transition; returns the successors of each state and whether a transition
/// names an unknown `from` state.
pub(super) fn transitions(
    file: &DomainFile,
    top: &Node,
    r: &mut Report<'_>,
    state_index: &BTreeMap<&str, usize>,
    action_index: &BTreeMap<&str, usize>,
) -> (Vec<Vec<usize>>, bool) {
    let transitions_node = top.field("transitions");
    let mut rows: BTreeMap<(usize, usize), usize> = BTreeMap::new();
    let mut successors: Vec<Vec<usize>> = vec![Vec::new(); file.states.len()];
    // A transition from an unknown state may be the one a state without transitions lacks
    // (a misspelt `from`): that state is then not reported as well.
    let mut unknown_from = false;
    for (k, t) in file.transitions.iter().enumerate() {
        let entry = transitions_node.and_then(|n| n.element(k));
        let here = start(entry, top.field_start("transitions"));
        let field = |name: &str| entry.map_or(here, |e| e.field_start(name));
        let label = format!("transitions[{k}] (`{}`, `{}`)", t.from, t.action);
        let from = state_index.get(t.from.as_str()).copied();
        if from.is_none() {
            unknown_from = true;
            r.at(
                field("from"),
                format!(
                    "{label}.from: unknown state `{}` (states: {})",
                    t.from,
                    known(file.states.iter().map(|s| s.name.as_str()))
                ),
            );
        }
        let action = action_index.get(t.action.as_str()).copied();
        // An empty action list is reported once, at `actions`.
        if action.is_none() && !file.actions.is_empty() {
            r.at(
                field("action"),
                format!(
                    "{label}.action: unknown action `{}` (actions: {})",
                    t.action,
                    known(file.actions.iter().map(String::as_str))
                ),
            );
        }
        if let (Some(s), Some(a)) = (from, action)
            && let Some(first) = rows.insert((s, a), k)
        {
            r.at(
                here,
                format!(
                    "{label}: state `{}` has action `{}` twice (first in transitions[{first}])",
                    t.from, t.action
                ),
            );
        }
        if !(t.cost.is_finite() && t.cost >= 0.0) {
            r.at(
                field("cost"),
                format!(
                    "{label}.cost: {} is not a cost: costs must be finite and ≥ 0",
                    t.cost
                ),
            );
        } else if let Some(message) = cost_too_large(&format!("{label}.cost"), t.cost) {
            r.at(field("cost"), message);
        }
        let to = entry.and_then(|e| e.field("to"));
        if t.to.0.is_empty() {
            r.at(field("to"), format!("{label}.to: lists no successor"));
        }
        let mut sum = 0.0;
        let mut well_formed = true;
        for (j, (name, p)) in t.to.0.iter().enumerate() {
            let entry_at = to.and_then(|m| m.entry(j));
            let key_at = entry_at.map_or(field("to"), |(key, _)| key.start);
            let value_at = entry_at.map_or(key_at, |(_, v)| v.start);
            match state_index.get(name.as_str()) {
                None => {
                    well_formed = false;
                    r.at(
                        key_at,
                        format!(
                            "{label}.to: unknown state `{name}` (states: {})",
                            known(file.states.iter().map(|s| s.name.as_str()))
                        ),
                    );
                }
                Some(&id) => {
                    if let Some(s) = from {
                        successors[s].push(id);
                    }
                }
            }
            if p.is_finite() && *p > 0.0 && *p <= 1.0 {
                sum += p;
            } else {
                well_formed = false;
                r.at(
                    value_at,
                    format!("{label}.to: the probability {p} of `{name}` is not in (0, 1]"),
                );
            }
        }
        if well_formed && !t.to.0.is_empty() && (sum - 1.0).abs() > SUM_TOLERANCE {
            r.at(
                field("to"),
                format!("{label}.to: the probabilities sum to {sum}, not 1"),
            );
        }
    }
    (successors, unknown_from)
}

/// Reports every state that is neither a goal nor has a transition, unless a misspelt `from`
/// (`unknown_from`) or goal may be the one it lacks.
pub(super) fn states_without_transitions(
    file: &DomainFile,
    top: &Node,
    r: &mut Report<'_>,
    state_index: &BTreeMap<&str, usize>,
    goals: &BTreeSet<usize>,
    unknown_from: bool,
) {
    let states_node = top.field("states");
    // Likewise a misspelt (or missing) goal may be the state that has no transitions.
    let unknown_goal = file.goal.is_empty()
        || file
            .goal
            .iter()
            .any(|g| !state_index.contains_key(g.as_str()));
    for (k, s) in file.states.iter().enumerate() {
        let Some(&id) = state_index.get(s.name.as_str()) else {
            continue;
        };
        if id == k
            && !unknown_from
            && !unknown_goal
            && !goals.contains(&id)
            && !file.transitions.iter().any(|t| t.from == s.name)
        {
            r.at(
                start(states_node.and_then(|n| n.element(k)), top.field_start("states")),
                format!(
                    "states[{k}]: state `{}` is not a goal and has no transition (give it one in `transitions`, or list it in `goal`)",
                    s.name
                ),
            );
        }
    }
}
