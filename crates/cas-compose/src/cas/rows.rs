//! One row of the CAS: T̄ by Eq. 1 (successors coalesced) and C̄ = g(C, μ, ρ), with the
//! expected signal cost under λ or, for an executed step, the cost of the signal received.

use cas_autonomy::{Level, Mode};
use cas_domain::{ActionId, StateId, Successor};
use cas_feedback::{Signal, SignalDist};

use super::Cas;
use crate::OverrideEffect;

impl<'a> Cas<'a> {
    /// Appends T̄((s, ·), (a, l), ·) for domain row `r` = (s, a).
    pub(super) fn outcomes(&self, s: StateId, r: usize, l: Level, acc: &mut Vec<Successor>) {
        self.outcomes_with(s, r, l, self.feedback.get_row(r, l), acc);
    }

    /// [`Cas::outcomes`] with λ(· | s, a, l) = `lambda`.
    pub(super) fn outcomes_with(
        &self,
        s: StateId,
        r: usize,
        l: Level,
        lambda: SignalDist,
        acc: &mut Vec<Successor>,
    ) {
        let dm = self.world.domain;
        let start = acc.len();
        let scaled = |acc: &mut Vec<Successor>, w: f64, from: &[Successor]| {
            acc.extend(from.iter().map(|x| Successor::new(x.state, w * x.prob)));
        };
        let tau = |acc: &mut Vec<Successor>, w: f64| {
            let k = acc.len();
            self.world.human_transition.successors(dm, r, acc);
            for x in &mut acc[k..] {
                x.prob *= w;
            }
        };
        let t = dm.row_successors(r);
        match self.world.levels.mode(l) {
            Mode::Manual => tau(acc, 1.0),
            Mode::Verified => {
                let (yes, no) = (lambda.proceed(), 1.0 - lambda.proceed());
                if yes > 0.0 {
                    scaled(acc, yes, t);
                }
                if no > 0.0 {
                    acc.push(Successor::new(s, no));
                }
            }
            Mode::Supervised => {
                let (run, stop) = (lambda.proceed(), 1.0 - lambda.proceed());
                if run > 0.0 {
                    scaled(acc, run, t);
                }
                if stop > 0.0 {
                    match self.world.cas_config.override_effect {
                        OverrideEffect::HumanTakesOver => tau(acc, stop),
                        OverrideEffect::StopInPlace => acc.push(Successor::new(s, stop)),
                    }
                }
            }
            Mode::Unsupervised => scaled(acc, 1.0, t),
        }
        cas_domain::coalesce(acc, start);
        for x in &mut acc[start..] {
            x.state = self.index.state(x.state, l);
        }
    }

    pub(super) fn cost_of(
        &self,
        s: StateId,
        previous: Level,
        r: usize,
        a: ActionId,
        l: Level,
    ) -> f64 {
        let rho = self.world.human_cost;
        // The λ lookup is skipped on the common path where no signal has a cost.
        let signals = if rho.has_signal_costs() {
            rho.expected_signal_cost(&self.feedback.get_row(r, l))
        } else {
            0.0
        };
        self.cost_with_signal_part(s, previous, r, a, l, signals)
    }

    /// g(C, μ, ρ) with `signals` as the signal part of ρ: C̄ takes its expectation under λ, an
    /// executed step the cost of the signal it got.
    pub(super) fn cost_with_signal_part(
        &self,
        s: StateId,
        previous: Level,
        r: usize,
        a: ActionId,
        l: Level,
        signals: f64,
    ) -> f64 {
        let w = self.world.cas_config.weights;
        w.domain * self.world.domain.row_cost(r)
            + w.autonomy * self.world.autonomy_cost.cost(s, previous, a, l)
            + w.human * (self.world.human_cost.cost(l) + signals)
    }

    /// The cost of one executed step of (a, l) at s̄ when the human answered `signal`:
    /// C̄(s̄, (a, l)) with the expected signal cost Σ_σ λ(σ)·ρ(σ) replaced by ρ(signal) (the
    /// same as C̄ when no signal has a cost). `None` if `a` is not applicable in s or `l` is
    /// not a level.
    ///
    /// # Panics
    /// If `s_bar` is out of range.
    pub fn step_cost(
        &self,
        s_bar: StateId,
        a: ActionId,
        l: Level,
        signal: Option<Signal>,
    ) -> Option<f64> {
        let (s, previous) = self.index.split_state(s_bar);
        if l.index() >= self.index.n_levels {
            return None;
        }
        let r = self.world.domain.row_of(s, a)?;
        let signals = signal.map_or(0.0, |x| self.world.human_cost.signal_cost(x));
        Some(self.cost_with_signal_part(s, previous, r, a, l, signals))
    }
}
