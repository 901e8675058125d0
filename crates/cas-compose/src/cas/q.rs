//! Q̄ of any level, allowed by κ or not: the one-step backup gated exploration and the
//! operator's questions compare across levels.

use cas_autonomy::Level;
use cas_domain::{ActionId, Ssp, StateId};
use cas_feedback::SignalDist;

use super::Cas;

impl<'a> Cas<'a> {
    /// Q(s̄, (a, l)) = C̄(s̄, (a, l)) + Σ_s̄′ T̄(s̄, (a, l), s̄′)·V(s̄′) for *any* level l, allowed
    /// by κ or not (the one-step backup gated exploration compares across levels). 0 at a goal.
    /// `None` if `a` is not applicable in s or `l` is not a level.
    ///
    /// # Panics
    /// If `values` does not have one entry per CAS state, or `s` is out of range.
    pub fn q_value(&self, values: &[f64], s: StateId, a: ActionId, l: Level) -> Option<f64> {
        self.q_under(values, s, a, l, |r| self.feedback.get_row(r, l))
    }

    /// [`Cas::q_value`] with λ(proceed | s, a, l) replaced by `proceed` (the probability of ⊕
    /// at a verified level, of ∅ at a supervised one; ignored at levels without signals): the
    /// q-value the agent would have after learning that λ. Q is affine in `proceed`, which
    /// is what the value of one more signal is computed from.
    ///
    /// # Panics
    /// As [`Cas::q_value`], and if `proceed` is not in [0, 1].
    pub fn q_value_with_proceed(
        &self,
        values: &[f64],
        s: StateId,
        a: ActionId,
        l: Level,
        proceed: f64,
    ) -> Option<f64> {
        assert!(
            (0.0..=1.0).contains(&proceed),
            "a probability lies in [0, 1], got {proceed}"
        );
        // The mode is read only once `q_under` has checked that `l` is a level.
        self.q_under(values, s, a, l, |_| {
            SignalDist::of_mode(self.world.levels.mode(l), proceed)
        })
    }

    /// The one-step backup of (a, l) at s̄ with λ(· | s, a, l) = `lambda(r)` for the domain
    /// row r of (s, a): the transitions and the expected signal cost both use it, as T̄ and C̄
    /// use λ.
    fn q_under(
        &self,
        values: &[f64],
        s: StateId,
        a: ActionId,
        l: Level,
        lambda: impl FnOnce(usize) -> SignalDist,
    ) -> Option<f64> {
        assert_eq!(
            values.len(),
            self.n_states(),
            "values must have one entry per CAS state"
        );
        let (ds, previous) = self.index.split_state(s);
        if l.index() >= self.index.n_levels {
            return None;
        }
        let r = self.world.domain.row_of(ds, a)?;
        if self.world.domain.is_goal(ds) {
            return Some(0.0);
        }
        let lambda = lambda(r);
        let mut acc = Vec::new();
        self.outcomes_with(ds, r, l, lambda, &mut acc);
        let future: f64 = acc.iter().map(|x| x.prob * values[x.state.index()]).sum();
        let rho = self.world.human_cost;
        // The expected signal cost is skipped on the common path where no signal has a cost.
        let signals = if rho.has_signal_costs() {
            rho.expected_signal_cost(&lambda)
        } else {
            0.0
        };
        Some(self.cost_with_signal_part(ds, previous, r, a, l, signals) + future)
    }

    /// Q(s̄, (a, l)) for every level l, in level order; `None` if `a` is not applicable in s.
    ///
    /// # Panics
    /// As [`Cas::q_value`].
    pub fn q_values(&self, values: &[f64], s: StateId, a: ActionId) -> Option<Vec<f64>> {
        self.world
            .levels
            .iter()
            .map(|l| self.q_value(values, s, a, l))
            .collect()
    }
}
