//! [`SolveCache`]: what a solve derives from a model's sparsity pattern, kept by the caller
//! between solves and across [`SparseSsp::refill`]s.

use std::fmt;

use crate::model::SparseSsp;
use crate::reduction::end_components::zero_cost_mecs;
use crate::reduction::qualitative::{Qualitative, qualitative};
use crate::reduction::quotient::Quotient;
use crate::{Envelope, SolverConfig};

/// What a solve derives from the sparsity pattern: the envelope, the qualitative sets and
/// order (Prob1E, allowed rows, BFS layers), the quotient's index maps and Gauss–Seidel blocks.
/// The zero-cost end component collapse also depends on which costs are zero, so the structure
/// is rebuilt when that pattern changes. After a refill only the numbers of the quotient are
/// refreshed ([`Quotient::refill`]), in the same order as a fresh build, so results are
/// bit-identical to an uncached solve.
pub(crate) struct Structure {
    restrict: bool,
    initial: usize,
    blocks: usize,
    /// The model's pattern and numbers stamps this was built or last refreshed for.
    pattern: u64,
    numbers: u64,
    pub(crate) scope: Option<Vec<bool>>,
    pub(crate) q: Qualitative,
    /// Per compiled row: its cost is 0 (what the collapse depends on).
    zero: Vec<bool>,
    pub(crate) quotient: Quotient,
    /// Compiled row → quotient row (or [`crate::kernel::NONE`]), for mapping warm policies;
    /// built on first use.
    pub(crate) row_quotient: Option<Vec<u32>>,
    /// The shortest-path lower bound of the quotient and its sweeps; depends on its costs.
    pub(crate) sp_lower: Option<(Vec<f64>, u64)>,
}

impl Structure {
    fn new(m: &SparseSsp, cfg: &SolverConfig) -> Structure {
        let restrict = cfg.envelope == Envelope::Reachable;
        let scope = restrict.then(|| m.reachable());
        let q = qualitative(m, scope.as_deref());
        let mecs = zero_cost_mecs(m, &q);
        let quotient = Quotient::build(m, &q, mecs.as_ref(), cfg.gauss_seidel_blocks);
        Structure {
            restrict,
            initial: m.initial.index(),
            blocks: cfg.gauss_seidel_blocks,
            pattern: m.pattern,
            numbers: m.numbers,
            scope,
            q,
            zero: m.csr.cost.iter().map(|&c| c == 0.0).collect(),
            quotient,
            row_quotient: None,
            sp_lower: None,
        }
    }

    /// Makes this current for `m` and `cfg` if the structure still applies; `false` if it
    /// must be rebuilt (another pattern, other settings, another initial state for a
    /// restricted solve, or a changed zero pattern of the costs).
    fn refresh(&mut self, m: &SparseSsp, cfg: &SolverConfig) -> bool {
        if self.pattern != m.pattern
            || self.restrict != (cfg.envelope == Envelope::Reachable)
            || self.blocks != cfg.gauss_seidel_blocks
            || (self.restrict && self.initial != m.initial.index())
        {
            return false;
        }
        if self.numbers == m.numbers {
            return true;
        }
        if self.zero.len() != m.csr.cost.len()
            || self
                .zero
                .iter()
                .zip(&m.csr.cost)
                .any(|(&z, &c)| z != (c == 0.0))
        {
            return false;
        }
        // Decided before anything is rewritten, so a refill cut short cannot leave it stale.
        let same_costs = (self.quotient.csr.cost.iter().zip(&self.quotient.row_orig))
            .all(|(&c, &r)| c.to_bits() == m.csr.cost[r as usize].to_bits());
        if !same_costs {
            self.sp_lower = None;
        }
        self.quotient.refill(m);
        self.initial = m.initial.index();
        self.numbers = m.numbers;
        true
    }
}

/// The structure a solve derives from a model's sparsity pattern (the qualitative analysis,
/// the quotient by zero-cost end components, Gauss–Seidel blocks, the shortest-path lower
/// bound), kept between solves by [`crate::solve_cached`].
///
/// Hold one per model you re-solve: after [`SparseSsp::refill`] a cached solve only re-reads
/// the numbers into the quotient, instead of rebuilding it. The results are bit-identical to
/// [`crate::solve_warm`]'s, which uses a fresh cache. A cache given another model (or other
/// settings that change the structure) rebuilds; it never returns a stale result. Cloning
/// gives an empty cache. [`crate::Envelope::Greedy`] solves do not use it (they build their
/// envelope anew).
///
/// ```
/// use cas_solver::{solve_cached, SolveCache, SolverConfig, SparseSsp, WarmStart};
/// use cas_ssp::generate::GridWorld;
///
/// let grid = GridWorld { width: 20, height: 20, slip: 0.1 };
/// let mut model = SparseSsp::compile(&grid).unwrap();
/// let mut cache = SolveCache::new();
/// let cfg = SolverConfig::default();
/// let first = solve_cached(&model, &cfg, &WarmStart::default(), &mut cache).unwrap();
/// assert!(!cache.is_empty());
/// model.refill(&GridWorld { slip: 0.12, ..grid }).unwrap();
/// let warm = WarmStart { values: Some(&first.values), policy: Some(&first.policy) };
/// let again = solve_cached(&model, &cfg, &warm, &mut cache).unwrap();
/// assert!(again.value(model.initial_state()) > first.value(model.initial_state()));
/// ```
#[derive(Default)]
pub struct SolveCache {
    entry: Option<Box<Structure>>,
}

impl SolveCache {
    /// An empty cache.
    pub fn new() -> SolveCache {
        SolveCache::default()
    }

    /// Whether nothing is cached yet.
    pub fn is_empty(&self) -> bool {
        self.entry.is_none()
    }

    /// Drops what is cached (it is rebuilt by the next solve).
    pub fn clear(&mut self) {
        self.entry = None;
    }

    /// The structure for `m` and `cfg`: the cached one, refreshed, or a new one.
    pub(crate) fn structure(&mut self, m: &SparseSsp, cfg: &SolverConfig) -> &mut Structure {
        let usable = self.entry.as_deref_mut().is_some_and(|s| s.refresh(m, cfg));
        if !usable {
            self.entry = Some(Box::new(Structure::new(m, cfg)));
        }
        self.entry.as_deref_mut().expect("filled above")
    }
}

impl Clone for SolveCache {
    fn clone(&self) -> SolveCache {
        SolveCache::default()
    }
}

impl fmt::Debug for SolveCache {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SolveCache")
            .field("filled", &self.entry.is_some())
            .finish()
    }
}
