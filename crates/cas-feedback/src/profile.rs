//! The feedback profile λ: for every domain (s, a) row and level, a distribution over the
//! level's signals.

use cas_autonomy::{Level, Levels, Mode, RowIndex};
use cas_domain::{ActionId, DomainModel, StateId};

use crate::{FeedbackError, Signal, SignalDist};

/// The feedback profile λ: S × A × ℒ → Δ(Σ_l).
///
/// The paper's λ also takes the previous level; like the authors' code, this profile ignores it:
/// λ(· | (s, l), (a, l′)) = λ(· | s, a, l′).
///
/// Stored as one probability per (row, level), the chance the human lets the agent's action
/// proceed (⊕ at verified, ∅ at supervised levels). Levels whose mode has no signal store
/// nothing meaningful and report [`SignalDist::EMPTY`].
///
/// # Sparsity and warm starts
/// The composer omits successors whose probability is exactly 0, so the composed model's
/// sparsity pattern only stays fixed across re-estimations while every probability stays
/// strictly inside (0, 1) ([`FeedbackProfile::is_interior`]). The estimators of this crate
/// guarantee that (priors, regularisation and clamping); λᴴ does too when ε > 0.
#[derive(Clone, Debug, PartialEq)]
pub struct FeedbackProfile {
    index: RowIndex,
    modes: Vec<Mode>,
    /// `n_rows × n_levels`, row-major.
    proceed: Vec<f64>,
}

impl FeedbackProfile {
    /// λ(proceed) = ½ everywhere: the uninformed baseline.
    pub fn uniform(dm: &DomainModel, levels: &Levels) -> FeedbackProfile {
        FeedbackProfile::from_fn(dm, levels, |_, _, _| 0.5).expect("½ is a probability")
    }

    /// λ(proceed | s, a, l) = `f(s, a, l)`, called for every row of `dm` and every level whose
    /// mode has signals.
    ///
    /// # Errors
    /// A value outside [0, 1].
    pub fn from_fn(
        dm: &DomainModel,
        levels: &Levels,
        mut f: impl FnMut(StateId, ActionId, Level) -> f64,
    ) -> Result<FeedbackProfile, FeedbackError> {
        let index = RowIndex::of(dm);
        let modes: Vec<Mode> = levels.iter().map(|l| levels.mode(l)).collect();
        let n_levels = modes.len();
        let mut proceed = vec![1.0; index.n_rows() * n_levels];
        for r in 0..index.n_rows() {
            let (s, a) = (index.row_state(r), index.row_action(r));
            for l in levels.iter() {
                if Signal::of_mode(modes[l.index()]).is_empty() {
                    continue;
                }
                let value = f(s, a, l);
                if !(0.0..=1.0).contains(&value) {
                    return Err(FeedbackError::Probability {
                        state: s,
                        action: a,
                        level: l,
                        value,
                    });
                }
                proceed[r * n_levels + l.index()] = value;
            }
        }
        Ok(FeedbackProfile {
            index,
            modes,
            proceed,
        })
    }

    /// The rows whose λ differs from `other`'s at some level, compared bit for bit,
    /// ascending; `None` if `other` was made for another row layout or level set.
    ///
    /// A caller that keeps a model composed under `other` re-reads only these rows
    /// (the agent's planner between episodes).
    pub fn changed_rows(&self, other: &FeedbackProfile) -> Option<Vec<usize>> {
        if self.index != other.index || self.modes != other.modes {
            return None;
        }
        let n_levels = self.modes.len().max(1);
        let rows = self
            .proceed
            .chunks(n_levels)
            .zip(other.proceed.chunks(n_levels))
            .enumerate()
            .filter(|(_, (a, b))| a.iter().zip(*b).any(|(x, y)| x.to_bits() != y.to_bits()))
            .map(|(r, _)| r)
            .collect();
        Some(rows)
    }

    /// The row layout this profile was made for.
    pub fn row_index(&self) -> &RowIndex {
        &self.index
    }

    /// The mode of every level, in level order.
    pub fn modes(&self) -> &[Mode] {
        &self.modes
    }

    /// |ℒ|.
    pub fn n_levels(&self) -> usize {
        self.modes.len()
    }

    /// λ(· | s, a, l).
    ///
    /// # Panics
    /// If `a` is not applicable in `s` or `l` is not a level.
    pub fn get(&self, s: StateId, a: ActionId, l: Level) -> SignalDist {
        let r = self
            .index
            .row_of(s, a)
            .unwrap_or_else(|| panic!("action {a} is not applicable in state {s}"));
        self.get_row(r, l)
    }

    /// λ(· | row `r`, l).
    ///
    /// # Panics
    /// If `r` or `l` is out of range.
    pub fn get_row(&self, r: usize, l: Level) -> SignalDist {
        let mode = self.modes[l.index()];
        SignalDist::of_mode(mode, self.proceed[r * self.modes.len() + l.index()])
    }

    /// λ(σ | s, a, l).
    ///
    /// # Panics
    /// As [`FeedbackProfile::get`].
    pub fn prob(&self, s: StateId, a: ActionId, l: Level, signal: Signal) -> f64 {
        self.get(s, a, l).prob(signal)
    }

    /// Sets λ(proceed | s, a, l) = `proceed`.
    ///
    /// # Errors
    /// `a` not applicable in `s`, `l` not a level, or `proceed` outside [0, 1]. Setting a
    /// level without signals is accepted and has no effect.
    pub fn set(
        &mut self,
        s: StateId,
        a: ActionId,
        l: Level,
        proceed: f64,
    ) -> Result<(), FeedbackError> {
        let r = self
            .index
            .row_of(s, a)
            .ok_or(FeedbackError::NotApplicable {
                state: s,
                action: a,
            })?;
        if l.index() >= self.modes.len() {
            return Err(FeedbackError::LevelOutOfRange {
                level: l,
                n_levels: self.modes.len(),
            });
        }
        if !(0.0..=1.0).contains(&proceed) {
            return Err(FeedbackError::Probability {
                state: s,
                action: a,
                level: l,
                value: proceed,
            });
        }
        if !Signal::of_mode(self.modes[l.index()]).is_empty() {
            self.proceed[r * self.modes.len() + l.index()] = proceed;
        }
        Ok(())
    }

    /// Whether every probability of a level with signals is strictly inside (0, 1), so that the
    /// composed model has the same sparsity pattern as under any other interior profile.
    pub fn is_interior(&self) -> bool {
        let n = self.modes.len();
        self.proceed
            .iter()
            .enumerate()
            .all(|(k, &p)| Signal::of_mode(self.modes[k % n]).is_empty() || (p > 0.0 && p < 1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::campus;

    #[test]
    fn changed_rows_are_the_rows_whose_lambda_moved_at_some_level() {
        let dm = campus();
        let levels = Levels::paper();
        let base = FeedbackProfile::uniform(&dm, &levels);
        assert_eq!(base.changed_rows(&base), Some(vec![]));
        let door = dm.state_id("door").unwrap();
        let open = dm.action_id("open").unwrap();
        let mut moved = base.clone();
        moved.set(door, open, Level::new(2), 0.75).unwrap();
        let row = base.row_index().row_of(door, open).unwrap();
        assert_eq!(moved.changed_rows(&base), Some(vec![row]));
        assert_eq!(base.changed_rows(&moved), Some(vec![row]));
        // Another level set: no comparison.
        let three = Levels::new(
            [
                ("a", Mode::Manual),
                ("b", Mode::Verified),
                ("c", Mode::Unsupervised),
            ],
            cas_autonomy::Adjacency::Ordered,
        )
        .unwrap();
        let other = FeedbackProfile::uniform(&dm, &three);
        assert_eq!(base.changed_rows(&other), None);
    }

    #[test]
    fn uniform_and_pointwise_profiles() {
        let dm = campus();
        let levels = Levels::paper();
        let door = dm.state_id("door").unwrap();
        let open = dm.action_id("open").unwrap();
        let (verified, supervised) = (Level::new(1), Level::new(2));
        let mut lambda = FeedbackProfile::uniform(&dm, &levels);
        assert!(lambda.is_interior());
        assert_eq!(lambda.prob(door, open, verified, Signal::Approve), 0.5);
        assert!(lambda.get(door, open, Level::new(3)).is_empty());
        lambda.set(door, open, supervised, 0.9).unwrap();
        assert_eq!(
            lambda.prob(door, open, supervised, Signal::Override),
            1.0 - 0.9
        );
        lambda.set(door, open, verified, 1.0).unwrap();
        assert!(!lambda.is_interior());
        let r = dm.row_of(door, open).unwrap();
        assert_eq!(lambda.get_row(r, verified).prob(Signal::Approve), 1.0);
        assert_eq!((lambda.n_levels(), lambda.modes()[0]), (4, Mode::Manual));
        assert!(lambda.row_index().matches(&dm));
    }

    #[test]
    fn probabilities_outside_the_unit_interval_are_refused() {
        let dm = campus();
        let levels = Levels::paper();
        let err = FeedbackProfile::from_fn(&dm, &levels, |_, _, _| 1.5).unwrap_err();
        assert_eq!(
            err.to_string(),
            "λ(0, 0, 1) = 1.5 is not a probability in [0, 1]"
        );
        let mut lambda = FeedbackProfile::uniform(&dm, &levels);
        let (s, a) = (StateId::new(0), ActionId::new(0));
        assert_eq!(
            lambda
                .set(s, a, Level::new(1), f64::NAN)
                .unwrap_err()
                .to_string(),
            "λ(0, 0, 1) = NaN is not a probability in [0, 1]"
        );
        assert_eq!(
            lambda
                .set(s, a, Level::new(7), 0.5)
                .unwrap_err()
                .to_string(),
            "level 7 is not one of the 4 levels"
        );
        assert_eq!(
            lambda
                .set(s, ActionId::new(3), Level::new(1), 0.5)
                .unwrap_err()
                .to_string(),
            "action 3 is not applicable in state 0"
        );
    }
}
