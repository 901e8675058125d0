//! Generated SSP families for tests and benchmarks: slippery grid worlds and random sparse MDPs.
//!
//! Both are deterministic functions of their parameters (the random family uses its own
//! SplitMix64 stream, so this crate stays dependency-free and the instances never change when a
//! dependency does).

use crate::{ActionId, Ssp, StateId, Successor};

/// A `width × height` grid world: four moves, each reaching the intended neighbour with
/// probability `1 − slip` and each perpendicular neighbour with probability `slip / 2`; a move
/// into the border stays in place. Every move costs 1. The start is the top-left corner (0, 0),
/// the single goal the bottom-right corner.
///
/// State id = `row * width + col`; actions 0..4 are north, east, south, west.
#[derive(Clone, Debug, PartialEq)]
pub struct GridWorld {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Probability mass that slips to the two perpendicular directions.
    pub slip: f64,
}

impl GridWorld {
    /// A square grid with about `n_states` cells (side ⌈√n⌉) and slip 0.1: the benchmark family.
    pub fn square(n_states: usize) -> GridWorld {
        let side = (n_states as f64).sqrt().ceil().max(2.0) as usize;
        GridWorld {
            width: side,
            height: side,
            slip: 0.1,
        }
    }

    fn step(&self, s: usize, dir: usize) -> usize {
        let (r, c) = (s / self.width, s % self.width);
        match dir {
            0 if r > 0 => s - self.width,
            1 if c + 1 < self.width => s + 1,
            2 if r + 1 < self.height => s + self.width,
            3 if c > 0 => s - 1,
            _ => s,
        }
    }
}

impl Ssp for GridWorld {
    fn n_states(&self) -> usize {
        self.width * self.height
    }
    fn initial_state(&self) -> StateId {
        StateId::new(0)
    }
    fn is_goal(&self, s: StateId) -> bool {
        s.index() + 1 == self.n_states()
    }
    fn actions(&self, s: StateId, acc: &mut Vec<ActionId>) {
        if !self.is_goal(s) {
            acc.extend((0..4).map(ActionId::new));
        }
    }
    fn successors(&self, s: StateId, a: ActionId, acc: &mut Vec<Successor>) {
        let s = s.index();
        let dir = a.index();
        let intended = self.step(s, dir);
        let left = self.step(s, (dir + 3) % 4);
        let right = self.step(s, (dir + 1) % 4);
        // Coalesce so each successor appears once (the explicit file formats require it).
        let mut out: [(usize, f64); 3] = [(intended, 1.0 - self.slip), (left, 0.0), (right, 0.0)];
        let mut len = 1;
        for (t, p) in [(left, self.slip / 2.0), (right, self.slip / 2.0)] {
            match out[..len].iter_mut().find(|(u, _)| *u == t) {
                Some(slot) => slot.1 += p,
                None => {
                    out[len] = (t, p);
                    len += 1;
                }
            }
        }
        out[..len].sort_by_key(|&(t, _)| t);
        acc.extend(
            out[..len]
                .iter()
                .filter(|&&(_, p)| p > 0.0)
                .map(|&(t, p)| Successor::new(StateId::new(t), p)),
        );
    }
    fn cost(&self, s: StateId, _a: ActionId) -> f64 {
        if self.is_goal(s) { 0.0 } else { 1.0 }
    }
}

/// A random sparse MDP with a guaranteed proper policy, stored explicitly.
///
/// Each non-goal state has 1..=`max_actions` actions; each action has 1..=`max_successors`
/// distinct successors with random probabilities and a cost uniform in [1, 10). Action 0 of state
/// i always has a successor with a larger id, so the policy "always action 0" reaches the goal
/// (the last state) with probability 1 from everywhere. Other actions may lead into traps
/// (states that loop among themselves), which solvers must avoid.
#[derive(Clone, Debug, PartialEq)]
pub struct RandomMdp {
    initial: StateId,
    row_start: Vec<usize>,
    row_cost: Vec<f64>,
    succ_start: Vec<usize>,
    succ: Vec<Successor>,
}

/// SplitMix64: a tiny, well-mixed, portable generator.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

impl RandomMdp {
    /// Generates the instance for `seed`; `n_states ≥ 2`, `max_actions ≥ 1`, `max_successors ≥ 1`.
    ///
    /// # Panics
    /// If a parameter is below its minimum.
    pub fn generate(
        n_states: usize,
        max_actions: usize,
        max_successors: usize,
        seed: u64,
    ) -> RandomMdp {
        assert!(
            n_states >= 2 && max_actions >= 1 && max_successors >= 1,
            "RandomMdp parameters too small"
        );
        let mut rng = SplitMix64(seed);
        let goal = n_states - 1;
        let mut row_start = vec![0];
        let mut row_cost = Vec::new();
        let mut succ_start = vec![0];
        let mut succ = Vec::new();
        let mut targets: Vec<usize> = Vec::new();
        for s in 0..n_states {
            let n_actions = if s == goal {
                0
            } else {
                1 + rng.below(max_actions)
            };
            for a in 0..n_actions {
                targets.clear();
                if a == 0 {
                    targets.push(s + 1 + rng.below(goal - s));
                }
                // At most n_states distinct successors exist.
                let k = (1 + rng.below(max_successors)).min(n_states);
                while targets.len() < k {
                    let t = rng.below(n_states);
                    if !targets.contains(&t) {
                        targets.push(t);
                    }
                }
                targets.sort_unstable();
                let weights: Vec<f64> = targets.iter().map(|_| 0.05 + rng.unit()).collect();
                let total: f64 = weights.iter().sum();
                succ.extend(
                    targets
                        .iter()
                        .zip(&weights)
                        .map(|(&t, &w)| Successor::new(StateId::new(t), w / total)),
                );
                succ_start.push(succ.len());
                row_cost.push(1.0 + 9.0 * rng.unit());
            }
            row_start.push(row_cost.len());
        }
        RandomMdp {
            initial: StateId::new(0),
            row_start,
            row_cost,
            succ_start,
            succ,
        }
    }

    fn row(&self, s: StateId, a: ActionId) -> usize {
        self.row_start[s.index()] + a.index()
    }
}

impl Ssp for RandomMdp {
    fn n_states(&self) -> usize {
        self.row_start.len() - 1
    }
    fn initial_state(&self) -> StateId {
        self.initial
    }
    fn is_goal(&self, s: StateId) -> bool {
        s.index() + 1 == self.n_states()
    }
    fn actions(&self, s: StateId, acc: &mut Vec<ActionId>) {
        let n = self.row_start[s.index() + 1] - self.row_start[s.index()];
        acc.extend((0..n).map(ActionId::new));
    }
    fn successors(&self, s: StateId, a: ActionId, acc: &mut Vec<Successor>) {
        let r = self.row(s, a);
        acc.extend_from_slice(&self.succ[self.succ_start[r]..self.succ_start[r + 1]]);
    }
    fn cost(&self, s: StateId, a: ActionId) -> f64 {
        self.row_cost[self.row(s, a)]
    }
}

/// One row of a [`TableSsp`]: (action id, cost, successors as (state index, probability)).
pub type TableRow = (u32, f64, Vec<(usize, f64)>);

/// A small model written out as a table, for tests, examples and bug reports: `rows[s]` lists
/// the rows of state s. It reports exactly what it is given, malformed or not, so it can also
/// express broken models for error tests.
///
/// ```
/// use cas_ssp::generate::TableSsp;
/// use cas_ssp::{check, Tolerance};
/// // s0 --a0 (cost 1)--> {s0: 0.5, s1: 0.5}; s1 is the goal.
/// let m = TableSsp { rows: vec![vec![(0, 1.0, vec![(0, 0.5), (1, 0.5)])], vec![]], goals: vec![1], s0: 0 };
/// assert!(check(&m, Tolerance::default()).is_empty());
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct TableSsp {
    /// `rows[s]`: the rows of state s, in the order `actions` reports them.
    pub rows: Vec<Vec<TableRow>>,
    /// The goal states' indices.
    pub goals: Vec<usize>,
    /// The initial state's index.
    pub s0: usize,
}

impl TableSsp {
    fn row(&self, s: StateId, a: ActionId) -> Option<&TableRow> {
        self.rows[s.index()].iter().find(|r| r.0 == a.raw())
    }
}

impl Ssp for TableSsp {
    fn n_states(&self) -> usize {
        self.rows.len()
    }
    fn initial_state(&self) -> StateId {
        StateId::new(self.s0)
    }
    fn is_goal(&self, s: StateId) -> bool {
        self.goals.contains(&s.index())
    }
    fn actions(&self, s: StateId, acc: &mut Vec<ActionId>) {
        acc.extend(
            self.rows[s.index()]
                .iter()
                .map(|r| ActionId::new(r.0 as usize)),
        );
    }
    fn successors(&self, s: StateId, a: ActionId, acc: &mut Vec<Successor>) {
        if let Some(row) = self.row(s, a) {
            acc.extend(
                row.2
                    .iter()
                    .map(|&(j, p)| Successor::new(StateId::new(j), p)),
            );
        }
    }
    /// The row's cost; NaN for an action the state does not list (never asked by a caller that
    /// follows `actions`).
    fn cost(&self, s: StateId, a: ActionId) -> f64 {
        self.row(s, a).map_or(f64::NAN, |r| r.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Tolerance, check};

    #[test]
    fn generated_models_are_well_formed() {
        assert!(check(&GridWorld::square(100), Tolerance::default()).is_empty());
        assert!(
            check(
                &GridWorld {
                    width: 1,
                    height: 3,
                    slip: 0.2
                },
                Tolerance::default()
            )
            .is_empty()
        );
        for seed in 0..20 {
            assert!(check(&RandomMdp::generate(50, 3, 4, seed), Tolerance::default()).is_empty());
        }
    }

    #[test]
    fn grid_slip_mass_lands_on_perpendicular_neighbours() {
        let g = GridWorld {
            width: 3,
            height: 3,
            slip: 0.1,
        };
        let mut acc = Vec::new();
        // Centre cell 4, east: 0.9 to 5, 0.05 to 1 (north) and 0.05 to 7 (south).
        g.successors(StateId::new(4), ActionId::new(1), &mut acc);
        assert_eq!(
            acc.iter()
                .map(|t| (t.state.index(), t.prob))
                .collect::<Vec<_>>(),
            vec![(1, 0.05), (5, 0.9), (7, 0.05)]
        );
        // Corner 0, north: blocked (stays, 0.9) and west blocked (stays, +0.05), east 0.05.
        acc.clear();
        g.successors(StateId::new(0), ActionId::new(0), &mut acc);
        assert_eq!(
            acc.iter()
                .map(|t| (t.state.index(), t.prob))
                .collect::<Vec<_>>(),
            vec![(0, 0.9500000000000001), (1, 0.05)]
        );
    }

    #[test]
    fn more_successors_than_states_is_clamped() {
        let m = RandomMdp::generate(2, 2, 9, 3);
        assert!(check(&m, Tolerance::default()).is_empty());
    }

    #[test]
    fn random_mdp_is_a_pure_function_of_its_seed() {
        assert_eq!(
            RandomMdp::generate(30, 3, 3, 7),
            RandomMdp::generate(30, 3, 3, 7)
        );
        assert_ne!(
            RandomMdp::generate(30, 3, 3, 7),
            RandomMdp::generate(30, 3, 3, 8)
        );
    }
}

/// `model` with another initial state: for instances whose start is not the generator's (a
/// grid started next to its goal, to measure envelope solves).
///
/// ```
/// use cas_ssp::generate::{GridWorld, StartAt};
/// use cas_ssp::{Ssp, StateId};
/// let grid = GridWorld { width: 10, height: 10, slip: 0.1 };
/// let near = StartAt { model: grid, initial: StateId::new(88) };
/// assert_eq!(near.initial_state(), StateId::new(88));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct StartAt<M> {
    /// The model.
    pub model: M,
    /// Its initial state in place of `model.initial_state()`.
    pub initial: StateId,
}

impl<M: Ssp> Ssp for StartAt<M> {
    fn n_states(&self) -> usize {
        self.model.n_states()
    }
    fn initial_state(&self) -> StateId {
        self.initial
    }
    fn is_goal(&self, s: StateId) -> bool {
        self.model.is_goal(s)
    }
    fn actions(&self, s: StateId, acc: &mut Vec<ActionId>) {
        self.model.actions(s, acc)
    }
    fn successors(&self, s: StateId, a: ActionId, acc: &mut Vec<Successor>) {
        self.model.successors(s, a, acc)
    }
    fn cost(&self, s: StateId, a: ActionId) -> f64 {
        self.model.cost(s, a)
    }
}

/// `inner` with every probability scaled by 1 ± `eps` (a fixed pseudo-random sign per entry,
/// renormalised) and every cost multiplied by `cost`: the same sparsity pattern (for `cost` >
/// 0 and `eps` < 1), new numbers. The instance of warm re-solve tests and benchmarks.
///
/// ```
/// use cas_ssp::generate::{GridWorld, Perturbed};
/// use cas_ssp::{ActionId, Ssp, StateId};
/// let grid = GridWorld { width: 4, height: 4, slip: 0.1 };
/// let p = Perturbed { inner: &grid, eps: 0.01, cost: 1.0 };
/// let (s, a) = (StateId::new(0), ActionId::new(0));
/// let (mut old, mut new) = (Vec::new(), Vec::new());
/// grid.successors(s, a, &mut old);
/// p.successors(s, a, &mut new);
/// assert_eq!(old.len(), new.len());
/// assert!((new.iter().map(|t| t.prob).sum::<f64>() - 1.0).abs() < 1e-12);
/// assert!(old.iter().zip(&new).all(|(o, n)| o.state == n.state && (o.prob - n.prob).abs() < 0.02));
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Perturbed<'a, M> {
    /// The model perturbed.
    pub inner: &'a M,
    /// The relative change of each probability, before renormalising.
    pub eps: f64,
    /// The factor on every cost.
    pub cost: f64,
}

impl<M: Ssp> Ssp for Perturbed<'_, M> {
    fn n_states(&self) -> usize {
        self.inner.n_states()
    }
    fn initial_state(&self) -> StateId {
        self.inner.initial_state()
    }
    fn is_goal(&self, s: StateId) -> bool {
        self.inner.is_goal(s)
    }
    fn actions(&self, s: StateId, acc: &mut Vec<ActionId>) {
        self.inner.actions(s, acc)
    }
    fn successors(&self, s: StateId, a: ActionId, acc: &mut Vec<Successor>) {
        let start = acc.len();
        self.inner.successors(s, a, acc);
        let mut total = 0.0;
        for (k, t) in acc[start..].iter_mut().enumerate() {
            let h = (s.index() * 31 + a.index() * 7 + k * 13 + t.state.index()) % 2;
            t.prob *= if h == 0 {
                1.0 + self.eps
            } else {
                1.0 - self.eps
            };
            total += t.prob;
        }
        for t in &mut acc[start..] {
            t.prob /= total;
        }
    }
    fn cost(&self, s: StateId, a: ActionId) -> f64 {
        self.cost * self.inner.cost(s, a)
    }
}
