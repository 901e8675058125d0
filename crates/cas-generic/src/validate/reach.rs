//! Reachability: from every state a start leads to, some goal must stay reachable.

use std::collections::{BTreeMap, BTreeSet, VecDeque};

use super::report::{Report, start};
use crate::file::DomainFile;
use crate::outline::Node;

/// Reports every start from which no goal can be reached, or from which the agent can get to a
/// state no goal can be reached from.
pub(super) fn check(
    file: &DomainFile,
    top: &Node,
    r: &mut Report<'_>,
    state_index: &BTreeMap<&str, usize>,
    goals: &BTreeSet<usize>,
    successors: &[Vec<usize>],
) {
    let n = file.states.len();
    let mut predecessors: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (s, succ) in successors.iter().enumerate() {
        for &t in succ {
            predecessors[t].push(s);
        }
    }
    let can_reach_goal = search(n, goals.iter().copied(), &predecessors);
    for (k, name) in file.start.iter().enumerate() {
        let s = state_index[name.as_str()];
        let here = start(
            top.field("start").and_then(|n| n.element(k)),
            top.field_start("start"),
        );
        if !can_reach_goal[s] {
            r.at(
                here,
                format!("start[{k}]: no goal can be reached from start `{name}`"),
            );
            continue;
        }
        let reached = search(n, [s], successors);
        if let Some(dead) = (0..n).find(|&t| reached[t] && !can_reach_goal[t]) {
            r.at(
                here,
                format!(
                    "start[{k}]: goal not reachable: from start `{name}` the agent can get to `{}`, from which no goal can be reached",
                    file.states[dead].name
                ),
            );
        }
    }
}

/// Every state reachable from `from` along `edges`.
pub(super) fn search(
    n: usize,
    from: impl IntoIterator<Item = usize>,
    edges: &[Vec<usize>],
) -> Vec<bool> {
    let mut seen = vec![false; n];
    let mut queue: VecDeque<usize> = VecDeque::new();
    for s in from {
        if !seen[s] {
            seen[s] = true;
            queue.push_back(s);
        }
    }
    while let Some(s) = queue.pop_front() {
        for &t in &edges[s] {
            if !seen[t] {
                seen[t] = true;
                queue.push_back(t);
            }
        }
    }
    seen
}
