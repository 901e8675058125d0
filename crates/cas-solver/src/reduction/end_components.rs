//! The zero-cost end components that would stall value iteration from below, and the strongly
//! connected components (Tarjan) they are found with.

use crate::kernel::NONE;
use crate::model::SparseSsp;
use crate::reduction::qualitative::Qualitative;

/// Zero-cost end components among the proper states: per state its component id (or
/// [`NONE`]), and per row whether it is internal to one (cost 0, all successors inside).
pub(crate) struct Mecs {
    pub comp: Vec<u32>,
    pub internal: Vec<bool>,
    pub count: usize,
}

/// Maximal end components of the sub-MDP of allowed zero-cost rows. Interval iteration from
/// below cannot converge inside them (any value is a fixed point of a zero-cost cycle), so the
/// quotient collapses each to one state. `None` if there are none (the common case, found
/// in one pass).
pub(crate) fn zero_cost_mecs(m: &SparseSsp, q: &Qualitative) -> Option<Mecs> {
    let n = m.n_states();
    let mut active: Vec<bool> = (0..m.n_rows())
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
        for r in 0..m.n_rows() {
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
        for r in 0..m.n_rows() {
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
    for r in 0..m.n_rows() {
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
