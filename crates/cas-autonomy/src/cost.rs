//! The cost of autonomy μ: S × ℒ × A × ℒ → ℝ.

use cas_domain::{ActionId, StateId};

use crate::Level;

/// The cost of autonomy μ(s, l, a, l′): the cost of doing `a` at level l′ in `s` right after
/// operating at level l.
///
/// The composer adds w_μ·μ to the cost C̄ of a CAS, which must stay finite and non-negative, so
/// implementations return finite values ≥ 0.
pub trait AutonomyCost {
    /// μ(s, `previous`, a, `next`).
    fn cost(&self, s: StateId, previous: Level, a: ActionId, next: Level) -> f64;

    /// A text two μ share exactly when they charge the same everywhere, if this μ can give
    /// one cheaply; `None` (the default) if it cannot.
    ///
    /// A caller that keeps a model composed under one μ (the agent's planner, between
    /// episodes) re-reads only the rows whose κ or λ changed while the fingerprint is `Some`
    /// and the same, and every row otherwise; so `None` is always correct, only slower. An
    /// implementation must include its type and every parameter in the text.
    fn fingerprint(&self) -> Option<String> {
        None
    }
}

/// μ(s, l, a, l′) = `switch_cost` · [l ≠ l′]: a flat cost for changing level (levels.ron's
/// `switch_cost`; 0 in the authors' working code, 0.25 in their AAMAS port).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwitchCost {
    /// The cost charged whenever the level changes; finite and ≥ 0.
    pub switch_cost: f64,
}

impl AutonomyCost for SwitchCost {
    fn cost(&self, _s: StateId, previous: Level, _a: ActionId, next: Level) -> f64 {
        if previous == next {
            0.0
        } else {
            self.switch_cost
        }
    }

    fn fingerprint(&self) -> Option<String> {
        // The bits, so that two costs that print alike but differ are told apart.
        Some(format!("SwitchCost({:#x})", self.switch_cost.to_bits()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn switching_costs_only_when_the_level_changes() {
        let mu = SwitchCost { switch_cost: 0.25 };
        let (s, a) = (StateId::new(0), ActionId::new(0));
        assert_eq!(mu.cost(s, Level::new(1), a, Level::new(1)), 0.0);
        assert_eq!(mu.cost(s, Level::new(1), a, Level::new(3)), 0.25);
        let dynamic: &dyn AutonomyCost = &mu;
        assert_eq!(dynamic.cost(s, Level::new(3), a, Level::new(0)), 0.25);
    }

    #[test]
    fn a_fingerprint_tells_switch_costs_apart_and_defaults_to_none() {
        let print = |c: f64| SwitchCost { switch_cost: c }.fingerprint();
        assert_eq!(print(0.25), print(0.25));
        assert_ne!(print(0.25), print(0.25 + 1e-15));
        assert_ne!(print(0.0), print(-0.0));
        struct Opaque;
        impl AutonomyCost for Opaque {
            fn cost(&self, _: StateId, _: Level, _: ActionId, _: Level) -> f64 {
                1.0
            }
        }
        assert_eq!(Opaque.fingerprint(), None);
    }
}
