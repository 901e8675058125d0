//! Graph algorithms on the support of T: which states have a proper policy (Storm's Prob1E),
//! a backward-from-goal state order, and the zero-cost end components that would stall value
//! iteration from below.

use crate::model::SparseSsp;

/// Marks "no layer / no class".
pub(crate) const NONE: u32 = u32::MAX;

/// The outcome of the qualitative precomputation.
pub(crate) struct Qualitative {
    /// Per state: a non-goal state in scope from which some policy reaches the goal with
    /// probability 1.
    pub proper: Vec<bool>,
    /// Per row: the row of a proper state whose successors are all proper or goal. Other rows
    /// risk leaving the proper set, so their Q is +∞.
    pub allowed: Vec<bool>,
    /// Proper states in breadth-first discovery order backward from the goals over allowed
    /// rows (so sorted by layer).
    pub order: Vec<u32>,
    /// Per state: 0 for goals, the BFS layer for proper states, [`NONE`] otherwise.
    pub layer: Vec<u32>,
    /// The owner state of each row.
    pub owner: Vec<u32>,
}

/// Reverse adjacency: for each state t, the rows having t as a successor,
/// `rows[start[t]..start[t + 1]]`.
pub(crate) struct Reverse {
    pub start: Vec<usize>,
    pub rows: Vec<u32>,
}

/// The reverse adjacency of the rows `in_scope` keeps.
pub(crate) fn reverse(m: &SparseSsp, in_scope: impl Fn(usize) -> bool) -> Reverse {
    let n = m.n_states();
    let mut start = vec![0usize; n + 1];
    for r in 0..m.n_choices() {
        if in_scope(r) {
            for &t in &m.csr.col[m.nz(r)] {
                start[t as usize + 1] += 1;
            }
        }
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut rows = vec![0u32; start[n]];
    for r in 0..m.n_choices() {
        if in_scope(r) {
            for &t in &m.csr.col[m.nz(r)] {
                rows[fill[t as usize]] = r as u32;
                fill[t as usize] += 1;
            }
        }
    }
    Reverse { start, rows }
}

/// The greatest fixpoint of "can reach the goal using only rows that stay in the set"
/// (de Alfaro's Prob1E), with the BFS layering of its last round. States outside `scope` are
/// ignored; `scope` must be closed under successors.
pub(crate) fn qualitative(m: &SparseSsp, scope: Option<&[bool]>) -> Qualitative {
    let n = m.n_states();
    let owner = m.row_states();
    let rev = reverse(m, |r| scope.is_none_or(|sc| sc[owner[r] as usize]));
    let goal = &m.goal;
    let mut cand: Vec<bool> = (0..n)
        .map(|s| !goal[s] && scope.is_none_or(|sc| sc[s]))
        .collect();
    let mut allowed = vec![false; m.n_choices()];
    let mut layer = vec![NONE; n];
    let mut order: Vec<u32> = Vec::new();
    let mut queue: Vec<u32> = Vec::new();
    loop {
        for (r, a) in allowed.iter_mut().enumerate() {
            *a = cand[owner[r] as usize]
                && m.csr.col[m.nz(r)]
                    .iter()
                    .all(|&t| cand[t as usize] || goal[t as usize]);
        }
        layer.fill(NONE);
        order.clear();
        queue.clear();
        for s in 0..n {
            if goal[s] {
                layer[s] = 0;
                queue.push(s as u32);
            }
        }
        let mut head = 0;
        while head < queue.len() {
            let t = queue[head] as usize;
            head += 1;
            for &r in &rev.rows[rev.start[t]..rev.start[t + 1]] {
                let s = owner[r as usize] as usize;
                if allowed[r as usize] && layer[s] == NONE {
                    layer[s] = layer[t] + 1;
                    queue.push(s as u32);
                    order.push(s as u32);
                }
            }
        }
        let mut changed = false;
        for s in 0..n {
            if cand[s] && layer[s] == NONE {
                cand[s] = false;
                changed = true;
            }
        }
        // Each round removes at least one state, so this terminates within n rounds.
        if !changed {
            break;
        }
    }
    Qualitative {
        proper: cand,
        allowed,
        order,
        layer,
        owner,
    }
}

/// Zero-cost end components among the proper states: per state its component id (or
/// [`NONE`]), and per row whether it is internal to one (cost 0, all successors inside).
pub(crate) struct Mecs {
    pub comp: Vec<u32>,
    pub internal: Vec<bool>,
    pub count: usize,
}

/// Maximal end components of the sub-MDP of allowed zero-cost rows. Interval iteration from
/// below cannot converge inside them (any value is a fixed point of a zero-cost cycle), so the
/// reduced model collapses each to one state. `None` if there are none (the common case, found
/// in one pass).
pub(crate) fn zero_cost_mecs(m: &SparseSsp, q: &Qualitative) -> Option<Mecs> {
    let n = m.n_states();
    let mut active: Vec<bool> = (0..m.n_choices())
        .map(|r| {
            q.allowed[r]
                && m.csr.cost[r] == 0.0
                && m.csr.col[m.nz(r)].iter().all(|&t| !m.goal[t as usize])
        })
        .collect();
    if !active.iter().any(|&a| a) {
        return None;
    }
    let mut comp;
    loop {
        // Successor graph of the active rows.
        let mut start = vec![0usize; n + 1];
        for r in 0..m.n_choices() {
            if active[r] {
                start[q.owner[r] as usize + 1] += m.nz(r).len();
            }
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut adj = vec![0u32; start[n]];
        for (r, _) in active.iter().enumerate().filter(|(_, a)| **a) {
            let s = q.owner[r] as usize;
            for &t in &m.csr.col[m.nz(r)] {
                adj[fill[s]] = t;
                fill[s] += 1;
            }
        }
        comp = tarjan(n, &start, &adj);
        let mut changed = false;
        for r in 0..m.n_choices() {
            if active[r] {
                let c = comp[q.owner[r] as usize];
                if m.csr.col[m.nz(r)].iter().any(|&t| comp[t as usize] != c) {
                    active[r] = false;
                    changed = true;
                }
            }
        }
        // Every round deactivates a row, so this terminates.
        if !changed {
            break;
        }
    }
    // Keep components that still have an active row, numbered by their smallest state.
    let mut has_row = vec![false; n];
    for r in 0..m.n_choices() {
        if active[r] {
            has_row[q.owner[r] as usize] = true;
        }
    }
    let mut id_of = vec![NONE; n];
    let mut count = 0usize;
    let mut out = vec![NONE; n];
    for s in 0..n {
        if has_row[s] {
            let c = comp[s] as usize;
            if id_of[c] == NONE {
                id_of[c] = count as u32;
                count += 1;
            }
            out[s] = id_of[c];
        }
    }
    if count == 0 {
        return None;
    }
    Some(Mecs {
        comp: out,
        internal: active,
        count,
    })
}

/// Strongly connected components (iterative Tarjan); nodes without edges get their own id.
pub(crate) fn tarjan(n: usize, start: &[usize], adj: &[u32]) -> Vec<u32> {
    let mut index = vec![NONE; n];
    let mut low = vec![0u32; n];
    let mut on_stack = vec![false; n];
    let mut comp = vec![NONE; n];
    let mut stack: Vec<u32> = Vec::new();
    let mut frames: Vec<(u32, usize)> = Vec::new();
    let mut counter = 0u32;
    let mut n_comp = 0u32;
    for root in 0..n {
        if index[root] != NONE {
            continue;
        }
        if start[root] == start[root + 1] {
            index[root] = counter;
            counter += 1;
            comp[root] = n_comp;
            n_comp += 1;
            continue;
        }
        index[root] = counter;
        low[root] = counter;
        counter += 1;
        stack.push(root as u32);
        on_stack[root] = true;
        frames.push((root as u32, start[root]));
        while let Some(&mut (v, ref mut pos)) = frames.last_mut() {
            let v = v as usize;
            if *pos < start[v + 1] {
                let w = adj[*pos] as usize;
                *pos += 1;
                if index[w] == NONE {
                    index[w] = counter;
                    low[w] = counter;
                    counter += 1;
                    stack.push(w as u32);
                    on_stack[w] = true;
                    frames.push((w as u32, start[w]));
                } else if on_stack[w] {
                    low[v] = low[v].min(index[w]);
                }
            } else {
                frames.pop();
                if let Some(&(u, _)) = frames.last() {
                    let u = u as usize;
                    low[u] = low[u].min(low[v]);
                }
                if low[v] == index[v] {
                    while let Some(x) = stack.pop() {
                        on_stack[x as usize] = false;
                        comp[x as usize] = n_comp;
                        if x as usize == v {
                            break;
                        }
                    }
                    n_comp += 1;
                }
            }
        }
    }
    comp
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tarjan_finds_cycles_and_singletons() {
        // 0 → 1 → 2 → 0, 2 → 3, 3 has no edges, 4 → 4.
        let start = [0, 1, 2, 4, 4, 5];
        let adj = [1, 2, 0, 3, 4];
        let c = tarjan(5, &start, &adj);
        assert_eq!(c[0], c[1]);
        assert_eq!(c[1], c[2]);
        assert_ne!(c[2], c[3]);
        assert_ne!(c[3], c[4]);
        assert_ne!(c[0], c[4]);
    }
}
