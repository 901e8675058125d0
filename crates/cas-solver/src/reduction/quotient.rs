//! The quotient model every method iterates: only finite non-goal states (zero-cost end
//! components collapsed to one state each), only rows that stay finite, goal successors
//! dropped (V(goal) = 0), states renumbered in backward-from-goal BFS order so that one
//! Gauss–Seidel sweep carries information from the goal outward.

use std::sync::OnceLock;

use crate::kernel::{Blocks, Csr, NONE};
use crate::model::SparseSsp;
use crate::reduction::end_components::Mecs;
use crate::reduction::qualitative::Qualitative;

#[derive(Clone)]
struct Gather {
    src: Vec<u32>,
    goal_start: Vec<u32>,
    goal_src: Vec<u32>,
}

/// The quotient of a compiled model by its zero-cost end components, restricted to the
/// states and rows that keep the goal reachable (a "class" is a quotient state).
#[derive(Clone)]
pub(crate) struct Quotient {
    /// Classes (reduced states) in BFS order.
    pub csr: Csr,
    /// Quotient row → compiled row.
    pub row_orig: Vec<u32>,
    /// Probability of reaching a goal directly, per quotient row.
    pub goal_mass: Vec<f64>,
    /// Per compiled state: its class, or [`NONE`] for goals, infinite and out-of-scope states.
    pub class_of: Vec<u32>,
    /// Members of class c: `members[member_start[c]..member_start[c+1]]` (compiled state ids,
    /// in BFS order).
    pub member_start: Vec<usize>,
    pub members: Vec<u32>,
    /// A proper policy: per class, a row with positive probability of reaching a lower layer.
    /// Computed on first use after a build or refill (a warm re-solve rarely needs it).
    attractor: OnceLock<Vec<u32>>,
    /// Without collapsed components: per quotient entry, its compiled entry, and per quotient row the
    /// compiled entries whose mass goes to the goal (`goal_src[goal_start[k]..goal_start[k +
    /// 1]]`), so a refill is a gather.
    gather: Option<Gather>,
    /// The Gauss–Seidel partition.
    pub blocks: Blocks,
    /// Per compiled row: internal to a collapsed zero-cost end component.
    pub internal: Option<Vec<bool>>,
    /// States merged away by collapsing.
    pub collapsed: usize,
    /// Per class: the BFS layer of its first member.
    pub layer: Vec<u32>,
}

/// A proper policy: per class the row with the largest probability of reaching a lower layer
/// or the goal directly (ties: the cheaper, then the first). Non-goal successors of allowed rows
/// are proper, hence have classes: goal mass is exactly the mass on goal states.
fn attractor(csr: &Csr, goal_mass: &[f64], layer: &[u32]) -> Vec<u32> {
    (0..csr.n_states())
        .map(|c| {
            let mut best = (f64::NEG_INFINITY, f64::INFINITY, NONE);
            for r in csr.rows(c) {
                let mut lower = goal_mass[r];
                for (&k, &p) in csr.col[csr.nz(r)].iter().zip(&csr.prob[csr.nz(r)]) {
                    if layer[k as usize] < layer[c] {
                        lower += p;
                    }
                }
                if lower > 0.0 && (lower > best.0 || (lower == best.0 && csr.cost[r] < best.1)) {
                    best = (lower, csr.cost[r], r as u32);
                }
            }
            debug_assert!(best.2 != NONE, "class {c} has no attractor row");
            best.2
        })
        .collect()
}

impl Quotient {
    pub fn n(&self) -> usize {
        self.csr.n_states()
    }

    pub fn build(m: &SparseSsp, q: &Qualitative, mecs: Option<&Mecs>, blocks: usize) -> Quotient {
        let n_all = m.n_states();
        let mut class_of = vec![NONE; n_all];
        let mut member_start = vec![0usize];
        let mut members: Vec<u32> = Vec::with_capacity(q.order.len());
        let mut layer: Vec<u32> = Vec::with_capacity(q.order.len());
        // Members of each end component in BFS order.
        let mec_members: Vec<Vec<u32>> = match mecs {
            Some(mc) => {
                let mut lists = vec![Vec::new(); mc.count];
                for &s in &q.order {
                    let c = mc.comp[s as usize];
                    if c != NONE {
                        lists[c as usize].push(s);
                    }
                }
                lists
            }
            None => Vec::new(),
        };
        for &s in &q.order {
            if class_of[s as usize] != NONE {
                continue;
            }
            let c = layer.len() as u32;
            let mec = mecs.map_or(NONE, |mc| mc.comp[s as usize]);
            if mec == NONE {
                members.push(s);
                class_of[s as usize] = c;
            } else {
                for &t in &mec_members[mec as usize] {
                    members.push(t);
                    class_of[t as usize] = c;
                }
            }
            member_start.push(members.len());
            // The first member in BFS order has the smallest layer.
            layer.push(q.layer[s as usize]);
        }
        let n = layer.len();
        let internal = mecs.map(|mc| mc.internal.as_slice());
        // The model's sizes bound the quotient's; reserving them spares the copies of growing
        // (a tenth of an agent's CPU went to them).
        let (rows, nnz) = (m.n_rows(), m.n_transitions());
        let mut row_nz = Vec::with_capacity(rows + 1);
        row_nz.push(0);
        let mut csr = Csr {
            state_row: Vec::with_capacity(n + 1),
            row_nz,
            cost: Vec::with_capacity(rows),
            col: Vec::with_capacity(nnz),
            prob: Vec::with_capacity(nnz),
        };
        csr.state_row.push(0);
        let mut row_orig = Vec::with_capacity(rows);
        let mut goal_mass = Vec::with_capacity(rows);
        let mut scratch: Vec<(u32, f64)> = Vec::new();
        let mut gather = mecs.is_none().then(|| {
            let mut goal_start = Vec::with_capacity(rows + 1);
            goal_start.push(0);
            Gather {
                src: Vec::with_capacity(nnz),
                goal_start,
                goal_src: Vec::new(),
            }
        });
        for c in 0..n {
            for &s in &members[member_start[c]..member_start[c + 1]] {
                for r in m.rows(cas_ssp::StateId::new(s as usize)) {
                    if !q.allowed[r] || internal.is_some_and(|int| int[r]) {
                        continue;
                    }
                    let nz = m.nz(r);
                    let mut gm = 0.0;
                    if let Some(g) = gather.as_mut() {
                        // Classes are single states: entries stay sorted, no coalescing.
                        for (i, (&t, &p)) in
                            (nz.clone()).zip(m.csr.col[nz.clone()].iter().zip(&m.csr.prob[nz]))
                        {
                            let k = class_of[t as usize];
                            if k == NONE {
                                gm += p;
                                g.goal_src.push(i as u32);
                            } else {
                                csr.col.push(k);
                                csr.prob.push(p);
                                g.src.push(i as u32);
                            }
                        }
                        g.goal_start.push(g.goal_src.len() as u32);
                    } else {
                        scratch.clear();
                        for (&t, &p) in m.csr.col[nz.clone()].iter().zip(&m.csr.prob[nz]) {
                            let k = class_of[t as usize];
                            if k == NONE {
                                gm += p;
                            } else {
                                scratch.push((k, p));
                            }
                        }
                        scratch.sort_by_key(|e| e.0);
                        let mut i = 0;
                        while i < scratch.len() {
                            let (k, mut p) = scratch[i];
                            i += 1;
                            while i < scratch.len() && scratch[i].0 == k {
                                p += scratch[i].1;
                                i += 1;
                            }
                            csr.col.push(k);
                            csr.prob.push(p);
                        }
                    }
                    csr.row_nz.push(csr.col.len());
                    csr.cost.push(m.csr.cost[r]);
                    row_orig.push(r as u32);
                    goal_mass.push(gm);
                }
            }
            csr.state_row.push(csr.cost.len());
        }
        let k = if blocks == 0 {
            (csr.col.len() / 250_000).clamp(1, 16)
        } else {
            blocks
        };
        let blocks = Blocks::balanced(&csr, k);
        Quotient {
            csr,
            row_orig,
            goal_mass,
            class_of,
            member_start,
            members,
            attractor: OnceLock::new(),
            gather,
            blocks,
            internal: mecs.map(|mc| mc.internal.clone()),
            collapsed: q.order.len() - n,
            layer,
        }
    }

    /// Replaces the numbers (probabilities, costs, goal masses) with those of `m`, which must
    /// have the sparsity pattern this was built from; the attractor policy is recomputed on use.
    /// The result is bit-identical to [`Quotient::build`] on `m` with the same structure: entries
    /// are visited and coalesced in the same order.
    pub fn refill(&mut self, m: &SparseSsp) {
        self.attractor = OnceLock::new();
        if let Some(g) = &self.gather {
            for (x, &i) in self.csr.prob.iter_mut().zip(&g.src) {
                *x = m.csr.prob[i as usize];
            }
            for (k, &r) in self.row_orig.iter().enumerate() {
                let mut gm = 0.0;
                for &i in &g.goal_src[g.goal_start[k] as usize..g.goal_start[k + 1] as usize] {
                    gm += m.csr.prob[i as usize];
                }
                self.goal_mass[k] = gm;
                self.csr.cost[k] = m.csr.cost[r as usize];
            }
            return;
        }
        let coalesce = self.internal.is_some();
        let mut scratch: Vec<(u32, f64)> = Vec::new();
        let csr = &mut self.csr;
        for (k, &r) in self.row_orig.iter().enumerate() {
            let r = r as usize;
            let nz = m.nz(r);
            let mut at = csr.row_nz[k];
            let mut gm = 0.0;
            if !coalesce {
                for (&t, &p) in m.csr.col[nz.clone()].iter().zip(&m.csr.prob[nz]) {
                    if self.class_of[t as usize] == NONE {
                        gm += p;
                    } else {
                        csr.prob[at] = p;
                        at += 1;
                    }
                }
            } else {
                scratch.clear();
                for (&t, &p) in m.csr.col[nz.clone()].iter().zip(&m.csr.prob[nz]) {
                    let c = self.class_of[t as usize];
                    if c == NONE {
                        gm += p;
                    } else {
                        scratch.push((c, p));
                    }
                }
                scratch.sort_by_key(|e| e.0);
                let mut i = 0;
                while i < scratch.len() {
                    let (c, mut p) = scratch[i];
                    i += 1;
                    while i < scratch.len() && scratch[i].0 == c {
                        p += scratch[i].1;
                        i += 1;
                    }
                    csr.prob[at] = p;
                    at += 1;
                }
            }
            debug_assert_eq!(at, csr.row_nz[k + 1], "refill: the pattern changed");
            csr.cost[k] = m.csr.cost[r];
            self.goal_mass[k] = gm;
        }
    }

    /// The attractor policy (see [`attractor`]) of the current numbers.
    pub fn attractor(&self) -> &[u32] {
        self.attractor
            .get_or_init(|| attractor(&self.csr, &self.goal_mass, &self.layer))
    }

    /// Maps a policy over classes (quotient rows) to compiled rows per compiled state. Members of a
    /// collapsed component other than the one owning the exit row walk to it through internal
    /// zero-cost rows (a backward BFS inside the component).
    pub fn expand_policy(&self, m: &SparseSsp, owner: &[u32], pol: &[u32]) -> Vec<Option<usize>> {
        let mut out = vec![None; m.n_states()];
        for (c, &row) in pol.iter().enumerate() {
            let r = self.row_orig[row as usize] as usize;
            let mem = &self.members[self.member_start[c]..self.member_start[c + 1]];
            out[owner[r] as usize] = Some(r);
            if mem.len() == 1 {
                continue;
            }
            let internal = self.internal.as_deref().unwrap_or(&[]);
            // Internal rows of the members, reversed: successor → rows.
            let mut edges: Vec<(u32, u32)> = Vec::new();
            for &s in mem {
                for r2 in m.rows(cas_ssp::StateId::new(s as usize)) {
                    if internal.get(r2).copied().unwrap_or(false) {
                        for &t in &m.csr.col[m.nz(r2)] {
                            edges.push((t, r2 as u32));
                        }
                    }
                }
            }
            edges.sort_unstable();
            let mut queue = vec![owner[r]];
            let mut head = 0;
            while head < queue.len() {
                let t = queue[head];
                head += 1;
                let lo = edges.partition_point(|e| e.0 < t);
                for &(_, r2) in edges[lo..].iter().take_while(|e| e.0 == t) {
                    let s = owner[r2 as usize];
                    if out[s as usize].is_none() {
                        out[s as usize] = Some(r2 as usize);
                        queue.push(s);
                    }
                }
            }
        }
        out
    }

    /// Compiled-state values from class values.
    pub fn expand_values(&self, v: &[f64], fill: impl Fn(usize) -> f64) -> Vec<f64> {
        self.class_of
            .iter()
            .enumerate()
            .map(|(s, &c)| if c == NONE { fill(s) } else { v[c as usize] })
            .collect()
    }
}
