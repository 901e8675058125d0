//! The human cost ρ and the human state transition function τ.

use cas_autonomy::{Level, Levels, RowIndex};
use cas_domain::{ActionId, DomainModel, StateId, Successor};

use crate::{FeedbackError, Signal, SignalDist};

/// The human cost ρ ≥ 0: one cost per level, charged for every action taken at that level,
/// plus an optional cost per signal, charged when the human gives it.
///
/// The paper's ρ: S × ℒ × A × ℒ → ℝ⁺ may depend on everything; the files give ρ(l) per level
/// (the authors' ρ) and a cost per signal (the authors' CAS-jl charged an override penalty
/// μ(⊘), and ⊖ 1 / ⊘ 3 in its four-level version, casjl-obstacle.md §2.2). In C̄ the signal
/// part enters as its expectation under λ: ρ(l) + Σ_σ λ(σ | s, a, l)·ρ(σ).
#[derive(Clone, Debug, PartialEq)]
pub struct HumanCost {
    costs: Vec<f64>,
    /// ρ(σ) in the order of [`Signal::ALL`]; all zero unless set.
    signal_costs: [f64; 4],
}

impl HumanCost {
    /// ρ from one cost per level, in level order.
    ///
    /// # Errors
    /// A length other than |ℒ|, or a negative or non-finite cost.
    pub fn new(levels: &Levels, costs: Vec<f64>) -> Result<HumanCost, FeedbackError> {
        if costs.len() != levels.len() {
            return Err(FeedbackError::WrongLength {
                expected: levels.len(),
                got: costs.len(),
            });
        }
        for (l, &value) in levels.iter().zip(&costs) {
            if !(value.is_finite() && value >= 0.0) {
                return Err(FeedbackError::HumanCost {
                    level: levels.name(l).to_string(),
                    value,
                });
            }
        }
        Ok(HumanCost {
            costs,
            signal_costs: [0.0; 4],
        })
    }

    /// The same ρ with the cost of each listed signal set (signals not listed cost 0).
    ///
    /// # Errors
    /// A negative or non-finite cost ([`FeedbackError::SignalCost`]).
    ///
    /// ```
    /// use cas_autonomy::Levels;
    /// use cas_feedback::{HumanCost, Signal, SignalDist};
    /// use cas_autonomy::Mode;
    /// let rho = HumanCost::new(&Levels::paper(), vec![10.0, 1.0, 1.0, 0.0])
    ///     .unwrap()
    ///     .with_signal_costs(&[(Signal::Override, 3.0)])
    ///     .unwrap();
    /// // At a supervised level the human overrides with probability 0.25.
    /// let lambda = SignalDist::of_mode(Mode::Supervised, 0.75);
    /// assert_eq!(rho.expected_signal_cost(&lambda), 0.75);
    /// ```
    pub fn with_signal_costs(
        mut self,
        costs: &[(Signal, f64)],
    ) -> Result<HumanCost, FeedbackError> {
        for &(signal, value) in costs {
            if !(value.is_finite() && value >= 0.0) {
                return Err(FeedbackError::SignalCost {
                    signal: signal.name().to_string(),
                    value,
                });
            }
            self.signal_costs[signal.slot()] = value;
        }
        Ok(self)
    }

    /// ρ(σ), the cost of the human giving signal σ (0 unless set).
    pub fn signal_cost(&self, signal: Signal) -> f64 {
        self.signal_costs[signal.slot()]
    }

    /// Σ_σ λ(σ)·ρ(σ): the expected signal cost of an action whose signals follow `lambda`
    /// (0 for a level without signals, or when no signal costs anything).
    pub fn expected_signal_cost(&self, lambda: &SignalDist) -> f64 {
        lambda
            .iter()
            .map(|(sig, p)| p * self.signal_cost(sig))
            .sum()
    }

    /// Whether any signal has a cost.
    pub fn has_signal_costs(&self) -> bool {
        self.signal_costs != [0.0; 4]
    }

    /// ρ(l).
    ///
    /// # Panics
    /// If `l` is not a level.
    pub fn cost(&self, l: Level) -> f64 {
        self.costs[l.index()]
    }

    /// ρ for every level, in level order.
    pub fn costs(&self) -> &[f64] {
        &self.costs
    }
}

/// The human state transition function τ: S × A → Δ(S): where the human takes the agent when
/// the human does the action (manual levels, overrides).
#[derive(Clone, Debug, PartialEq)]
pub enum HumanTransition {
    /// The most likely outcome of T(s, a, ·), ties to the lowest state id: the human always
    /// succeeds (the authors' determinisation).
    MostLikely,
    /// τ = T: the human faces the same dynamics as the agent.
    SameAsDomain,
    /// Given explicitly per domain row (see [`HumanTransition::explicit`]).
    Explicit(ExplicitTransition),
}

/// An explicit τ: one distribution per domain (s, a) row, sorted by successor.
#[derive(Clone, Debug, PartialEq)]
pub struct ExplicitTransition {
    index: RowIndex,
    start: Vec<usize>,
    succ: Vec<Successor>,
}

impl HumanTransition {
    /// τ(s, a, ·) = `f(s, a)` for every row of `dm`; repeated successors are summed.
    ///
    /// # Errors
    /// A row that is empty, names a state out of range, has a probability outside (0, 1], or
    /// does not sum to 1 (within 1e-9).
    pub fn explicit(
        dm: &DomainModel,
        mut f: impl FnMut(StateId, ActionId) -> Vec<(StateId, f64)>,
    ) -> Result<HumanTransition, FeedbackError> {
        let index = RowIndex::of(dm);
        let mut start = vec![0];
        let mut succ: Vec<Successor> = Vec::new();
        for r in 0..index.n_rows() {
            let (s, a) = (index.row_state(r), index.row_action(r));
            let bad = |problem: String| FeedbackError::HumanTransition {
                state: s,
                action: a,
                problem,
            };
            let first = succ.len();
            for (t, p) in f(s, a) {
                if t.index() >= dm.n_states() {
                    return Err(bad(format!("successor {t} does not exist")));
                }
                if !(p > 0.0 && p <= 1.0) {
                    return Err(bad(format!("probability {p} of {t} is not in (0, 1]")));
                }
                succ.push(Successor::new(t, p));
            }
            cas_domain::coalesce(&mut succ, first);
            let sum: f64 = succ[first..].iter().map(|x| x.prob).sum();
            if succ.len() == first {
                return Err(bad("it has no successor".to_string()));
            }
            if (sum - 1.0).abs() > 1e-9 {
                return Err(bad(format!("it sums to {sum}")));
            }
            start.push(succ.len());
        }
        Ok(HumanTransition::Explicit(ExplicitTransition {
            index,
            start,
            succ,
        }))
    }

    /// Whether this τ can be used with `dm` (explicit rows must match its layout).
    pub fn fits(&self, dm: &DomainModel) -> bool {
        match self {
            HumanTransition::MostLikely | HumanTransition::SameAsDomain => true,
            HumanTransition::Explicit(x) => x.index.matches(dm),
        }
    }

    /// Appends τ(s, a, ·) for domain row `r` of `dm` to `acc`, ascending by state without
    /// repeats. Nothing is appended for a row out of range.
    pub fn successors(&self, dm: &DomainModel, r: usize, acc: &mut Vec<Successor>) {
        if r >= dm.n_rows() {
            return;
        }
        match self {
            HumanTransition::MostLikely => {
                let mut best: Option<Successor> = None;
                for &x in dm.row_successors(r) {
                    // Rows are sorted by state, so `>` keeps the lowest id among ties.
                    if best.is_none_or(|b| x.prob > b.prob) {
                        best = Some(x);
                    }
                }
                if let Some(b) = best {
                    acc.push(Successor::new(b.state, 1.0));
                }
            }
            HumanTransition::SameAsDomain => acc.extend_from_slice(dm.row_successors(r)),
            HumanTransition::Explicit(x) => {
                if let (Some(&a), Some(&b)) = (x.start.get(r), x.start.get(r + 1)) {
                    acc.extend_from_slice(&x.succ[a..b]);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::campus;

    #[test]
    fn human_cost_validates_every_level() {
        let levels = Levels::paper();
        let rho = HumanCost::new(&levels, vec![10.0, 2.0, 1.0, 0.0]).unwrap();
        assert_eq!(rho.cost(Level::new(1)), 2.0);
        assert_eq!(rho.costs().len(), 4);
        assert_eq!(
            HumanCost::new(&levels, vec![1.0]).unwrap_err().to_string(),
            "1 values were given for 4 levels"
        );
        assert_eq!(
            HumanCost::new(&levels, vec![1.0, -2.0, 0.0, 0.0])
                .unwrap_err()
                .to_string(),
            "human cost of level `verified` must be finite and non-negative, got -2"
        );
    }

    #[test]
    fn most_likely_is_the_argmax_with_ties_to_the_lowest_state() {
        let dm = campus();
        let door = dm.state_id("door").unwrap();
        let r = dm.row_of(door, dm.action_id("open").unwrap()).unwrap();
        let mut acc = Vec::new();
        HumanTransition::MostLikely.successors(&dm, r, &mut acc);
        assert_eq!(
            acc,
            vec![Successor::new(dm.state_id("crosswalk").unwrap(), 1.0)]
        );
        acc.clear();
        HumanTransition::SameAsDomain.successors(&dm, r, &mut acc);
        assert_eq!(acc, dm.row_successors(r));
        let tie = crate::testutil::tie();
        acc.clear();
        HumanTransition::MostLikely.successors(&tie, 0, &mut acc);
        assert_eq!(acc, vec![Successor::new(StateId::new(1), 1.0)]);
    }

    #[test]
    fn explicit_rows_are_validated_and_coalesced() {
        let dm = campus();
        let s1 = StateId::new(1);
        let tau =
            HumanTransition::explicit(&dm, |s, _| vec![(s1, 0.25), (s, 0.5), (s1, 0.25)]).unwrap();
        assert!(tau.fits(&dm));
        let mut acc = Vec::new();
        tau.successors(&dm, 0, &mut acc);
        assert_eq!(
            acc,
            vec![
                Successor::new(StateId::new(0), 0.5),
                Successor::new(s1, 0.5)
            ]
        );
        let e = |f: &dyn Fn(StateId) -> Vec<(StateId, f64)>| {
            HumanTransition::explicit(&dm, |s, _| f(s))
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            e(&|_| vec![]),
            "τ(0, 0, ·) is not a distribution: it has no successor"
        );
        assert_eq!(
            e(&|_| vec![(StateId::new(9), 1.0)]),
            "τ(0, 0, ·) is not a distribution: successor 9 does not exist"
        );
        assert_eq!(
            e(&|_| vec![(s1, 0.5)]),
            "τ(0, 0, ·) is not a distribution: it sums to 0.5"
        );
        assert_eq!(
            e(&|_| vec![(s1, 0.0), (s1, 1.0)]),
            "τ(0, 0, ·) is not a distribution: probability 0 of 1 is not in (0, 1]"
        );
    }
}
