//! Estimators of the feedback profile λ̂ from observed signals.

use std::collections::BTreeMap;

use cas_autonomy::{Level, Levels, Mode};
use cas_domain::{ActionId, DomainModel, StateId};

use crate::logistic;
use crate::{FeedbackError, FeedbackProfile, Signal, SignalDist};

/// The smallest and (one minus) the largest probability an estimator predicts: keeps λ̂
/// strictly inside (0, 1) so that the composed model's sparsity pattern never changes between
/// re-estimations (see [`FeedbackProfile`]).
pub const PROBABILITY_FLOOR: f64 = 1e-9;

/// Learns λ̂(· | s, a, l) from the signals the agent received.
///
/// An estimator sees a state only through the visible features it was configured with, so λ̂
/// generalises across every state that agrees on them. All fits are deterministic.
pub trait FeedbackEstimator {
    /// The levels ℒ the estimator was made for.
    fn levels(&self) -> &Levels;

    /// Records that doing `a` in `s` at `level` drew `signal`. `dm` must be the domain the
    /// estimator was made for (or a retargeted copy).
    ///
    /// # Errors
    /// `level` not a level, or a signal its mode cannot produce (e.g. ⊕ at a supervised level,
    /// anything at a manual or unsupervised level); nothing is recorded on error.
    fn observe(
        &mut self,
        dm: &DomainModel,
        s: StateId,
        a: ActionId,
        level: Level,
        signal: Signal,
    ) -> Result<(), FeedbackError>;

    /// Refits the model to all observations so far (count models need not do anything).
    fn fit(&mut self);

    /// λ̂(· | s, a, level) as of the last [`FeedbackEstimator::fit`]; probabilities lie in
    /// [`PROBABILITY_FLOOR`], 1 − `PROBABILITY_FLOOR`].
    ///
    /// # Panics
    /// If `level` is not a level.
    fn predict(&self, dm: &DomainModel, s: StateId, a: ActionId, level: Level) -> SignalDist;

    /// The number of signals observed (copies made by the verified-to-supervised option are
    /// not counted).
    fn n_observations(&self) -> usize;

    /// The weight of the evidence behind λ̂(· | s, a, level), prior included: the n of a
    /// Beta(n·p̂, n·(1 − p̂)) belief with mean p̂ = λ̂(proceed), so that one more signal moves
    /// λ̂(proceed) to (n·p̂ + 1)/(n + 1) or to n·p̂/(n + 1). Gated exploration uses it for the
    /// expected value of one more signal (the λ-stationarity of Definition 4.4).
    ///
    /// # Panics
    /// If `level` is not a level.
    fn evidence(&self, dm: &DomainModel, s: StateId, a: ActionId, level: Level) -> f64;

    /// The signals observed behind λ̂(· | s, a, level) (the part of
    /// [`FeedbackEstimator::evidence`] that is data, not prior): 0 for a level never tried in
    /// a situation like s.
    ///
    /// # Panics
    /// If `level` is not a level.
    fn observations(&self, dm: &DomainModel, s: StateId, a: ActionId, level: Level) -> f64;

    /// Fits, then returns λ̂ for every row of `dm` and every level.
    fn profile(&mut self, dm: &DomainModel) -> FeedbackProfile {
        self.fit();
        let levels = self.levels().clone();
        FeedbackProfile::from_fn(dm, &levels, |s, a, l| self.predict(dm, s, a, l).proceed())
            .expect("estimators predict probabilities")
    }
}

/// The (level, proceeded) labels one observation contributes: the level itself, plus, with
/// `copy`, every supervised level when the observation is at a verified level (the authors'
/// "level-1 rows are also level-2 data").
fn labels(
    levels: &Levels,
    copy: bool,
    level: Level,
    signal: Signal,
) -> Result<Vec<(Level, bool)>, FeedbackError> {
    if level.index() >= levels.len() {
        return Err(FeedbackError::LevelOutOfRange {
            level,
            n_levels: levels.len(),
        });
    }
    let mode = levels.mode(level);
    if !signal.possible_at(mode) {
        let possible: Vec<&str> = Signal::of_mode(mode).iter().map(|s| s.symbol()).collect();
        return Err(FeedbackError::ImpossibleSignal {
            signal,
            level,
            mode,
            possible: if possible.is_empty() {
                "no signal".to_string()
            } else {
                possible.join(" and ")
            },
        });
    }
    let mut out = vec![(level, signal.proceeds())];
    if copy && mode == Mode::Verified {
        out.extend(
            levels
                .with_mode(Mode::Supervised)
                .iter()
                .map(|l| (l, signal.proceeds())),
        );
    }
    Ok(out)
}

/// Resolves visible feature names to schema indices.
///
/// # Errors
/// An unknown, hidden or repeated feature (the first, in list order).
pub fn visible_features<S: AsRef<str>>(
    dm: &DomainModel,
    names: &[S],
) -> Result<Vec<usize>, FeedbackError> {
    let (out, problems) = resolve_features(dm, names);
    match problems.into_iter().next() {
        Some((_, e)) => Err(e),
        None => Ok(out),
    }
}

/// The schema indices of the valid names among `names`, and every problem with the index in
/// `names` of the name it is about (an unknown or hidden feature, or a repeat of an earlier
/// one), in list order.
pub(crate) fn resolve_features<S: AsRef<str>>(
    dm: &DomainModel,
    names: &[S],
) -> (Vec<usize>, Vec<(usize, FeedbackError)>) {
    let schema = dm.schema();
    let mut out = Vec::with_capacity(names.len());
    let mut problems = Vec::new();
    for (k, name) in names.iter().enumerate() {
        let name = name.as_ref();
        let problem = match schema.index(name) {
            None => FeedbackError::UnknownFeature {
                feature: name.to_string(),
                known: schema.names().join(", "),
            },
            Some(f) if schema.is_hidden(f) => FeedbackError::HiddenFeature {
                feature: name.to_string(),
            },
            Some(f) if out.contains(&f) => FeedbackError::DuplicateFeature {
                feature: name.to_string(),
            },
            Some(f) => {
                out.push(f);
                continue;
            }
        };
        problems.push((k, problem));
    }
    (out, problems)
}

/// What is wrong with a Beta prior, if anything.
pub(crate) fn prior_problem(prior: f64) -> Option<FeedbackError> {
    (!(prior.is_finite() && prior > 0.0)).then(|| {
        FeedbackError::Estimator(format!(
            "prior must be finite and positive (it keeps λ̂ strictly inside (0, 1)), got {prior}"
        ))
    })
}

/// What is wrong with an L2 penalty, if anything.
pub(crate) fn l2_problem(l2: f64) -> Option<FeedbackError> {
    (!(l2.is_finite() && l2 > 0.0)).then(|| {
        FeedbackError::Estimator(format!(
            "l2 must be finite and positive (it keeps the fit unique and λ̂ inside (0, 1)), got {l2}"
        ))
    })
}

fn clamp(p: f64) -> f64 {
    p.clamp(PROBABILITY_FLOOR, 1.0 - PROBABILITY_FLOOR)
}

/// Beta counts per (action, level, values of the key features) with a symmetric prior:
/// λ̂(proceed) = (n_proceed + prior) / (n + 2·prior).
///
/// With `prior` = 1 this is the authors' initial data of one "yes" and one "no" row per
/// combination.
#[derive(Clone, Debug)]
pub struct CountsEstimator {
    levels: Levels,
    key: Vec<usize>,
    prior: f64,
    copy_verified_to_supervised: bool,
    /// (action, level, key codes) → [proceeded, stopped].
    counts: BTreeMap<(ActionId, Level, Vec<u16>), [f64; 2]>,
    n_observations: usize,
    /// The last profile built, with the key codes of every state it was built over.
    last: Option<(FeedbackProfile, Vec<u16>)>,
    /// The counts changed since `last` was built: (action, level) → key codes.
    dirty: BTreeMap<(ActionId, Level), Vec<Vec<u16>>>,
}

/// Two count models are equal when their settings and counts are: what they predict.
impl PartialEq for CountsEstimator {
    fn eq(&self, other: &CountsEstimator) -> bool {
        self.levels == other.levels
            && self.key == other.key
            && self.prior.to_bits() == other.prior.to_bits()
            && self.copy_verified_to_supervised == other.copy_verified_to_supervised
            && self.counts == other.counts
            && self.n_observations == other.n_observations
    }
}

impl CountsEstimator {
    /// A count model keyed on the visible features `key` of `dm`, with a Beta(`prior`,
    /// `prior`) prior; with `copy_verified_to_supervised`, every verified observation also
    /// counts for every supervised level.
    ///
    /// # Errors
    /// An unknown, hidden or repeated key feature, or a prior that is not finite and > 0.
    pub fn new<S: AsRef<str>>(
        dm: &DomainModel,
        levels: &Levels,
        key: &[S],
        prior: f64,
        copy_verified_to_supervised: bool,
    ) -> Result<CountsEstimator, FeedbackError> {
        let key = visible_features(dm, key)?;
        if let Some(e) = prior_problem(prior) {
            return Err(e);
        }
        Ok(CountsEstimator {
            levels: levels.clone(),
            key,
            prior,
            copy_verified_to_supervised,
            counts: BTreeMap::new(),
            n_observations: 0,
            last: None,
            dirty: BTreeMap::new(),
        })
    }

    /// The key codes of every state of `dm`, `key.len()` per state.
    fn keys_of(&self, dm: &DomainModel) -> Vec<u16> {
        (0..dm.n_states())
            .flat_map(|i| {
                let codes = dm.feature_codes(StateId::new(i));
                self.key.iter().map(move |&f| codes[f])
            })
            .collect()
    }

    fn key_of(&self, dm: &DomainModel, s: StateId) -> Vec<u16> {
        let codes = dm.feature_codes(s);
        self.key.iter().map(|&f| codes[f]).collect()
    }

    /// The counts [proceeded, stopped] behind λ̂(· | s, a, level), without the prior.
    pub fn counts(&self, dm: &DomainModel, s: StateId, a: ActionId, level: Level) -> [f64; 2] {
        self.counts
            .get(&(a, level, self.key_of(dm, s)))
            .copied()
            .unwrap_or([0.0; 2])
    }
}

impl FeedbackEstimator for CountsEstimator {
    fn levels(&self) -> &Levels {
        &self.levels
    }

    fn observe(
        &mut self,
        dm: &DomainModel,
        s: StateId,
        a: ActionId,
        level: Level,
        signal: Signal,
    ) -> Result<(), FeedbackError> {
        let key = self.key_of(dm, s);
        for (l, proceeded) in labels(
            &self.levels,
            self.copy_verified_to_supervised,
            level,
            signal,
        )? {
            let c = self.counts.entry((a, l, key.clone())).or_default();
            c[usize::from(!proceeded)] += 1.0;
            let dirty = self.dirty.entry((a, l)).or_default();
            if !dirty.contains(&key) {
                dirty.push(key.clone());
            }
        }
        self.n_observations += 1;
        Ok(())
    }

    fn fit(&mut self) {}

    /// The last profile with only the rows whose counts changed since recomputed, when `dm`
    /// has the same rows and key codes as the domain it was built for (a retargeted task
    /// model has); else every row. The values are those of the default method.
    fn profile(&mut self, dm: &DomainModel) -> FeedbackProfile {
        let keys = self.keys_of(dm);
        let dirty = std::mem::take(&mut self.dirty);
        let k = self.key.len();
        let profile = match self.last.take() {
            Some((mut profile, old)) if old == keys && profile.row_index().matches(dm) => {
                let index = profile.row_index().clone();
                for r in 0..index.n_rows() {
                    let (s, a) = (index.row_state(r), index.row_action(r));
                    let key = &keys[s.index() * k..(s.index() + 1) * k];
                    for l in self.levels.iter() {
                        let changed = dirty
                            .get(&(a, l))
                            .is_some_and(|ks| ks.iter().any(|x| x.as_slice() == key));
                        if changed {
                            let p = self.predict(dm, s, a, l).proceed();
                            profile
                                .set(s, a, l, p)
                                .expect("a row and level of the profile");
                        }
                    }
                }
                profile
            }
            _ => FeedbackProfile::from_fn(dm, &self.levels, |s, a, l| {
                self.predict(dm, s, a, l).proceed()
            })
            .expect("estimators predict probabilities"),
        };
        self.last = Some((profile.clone(), keys));
        profile
    }

    fn predict(&self, dm: &DomainModel, s: StateId, a: ActionId, level: Level) -> SignalDist {
        let [yes, no] = self.counts(dm, s, a, level);
        let p = (yes + self.prior) / (yes + no + 2.0 * self.prior);
        SignalDist::of_mode(self.levels.mode(level), clamp(p))
    }

    fn n_observations(&self) -> usize {
        self.n_observations
    }

    /// The observations at the key plus 2·prior (exactly the Beta posterior's n).
    fn evidence(&self, dm: &DomainModel, s: StateId, a: ActionId, level: Level) -> f64 {
        self.observations(dm, s, a, level) + 2.0 * self.prior
    }

    fn observations(&self, dm: &DomainModel, s: StateId, a: ActionId, level: Level) -> f64 {
        let [yes, no] = self.counts(dm, s, a, level);
        yes + no
    }
}

/// L2-regularised logistic regression of "the action proceeded" on one-hot categorical
/// features, one model per action: the level is a factor like the configured visible
/// features, and with `interactions` every pair of factors gets a one-hot product term (the
/// role of the authors' GAM `s(level) + Σ s(i) + Σ te(i, j)`, with factor terms instead of
/// splines over arbitrary codes).
///
/// Fitted by Newton's method with backtracking on the penalised log-likelihood, which is
/// strictly convex for `l2` > 0, from w = 0, over the aggregated (features → counts) data;
/// deterministic. Every weight, the intercept included, is penalised, so an action without data
/// predicts ½ and no prediction reaches 0 or 1.
#[derive(Clone, Debug, PartialEq)]
pub struct LogisticEstimator {
    levels: Levels,
    features: Vec<usize>,
    interactions: bool,
    l2: f64,
    copy_verified_to_supervised: bool,
    /// Factor sizes: the levels, then each feature.
    cards: Vec<usize>,
    /// (action, [level, feature codes…]) → [proceeded, stopped].
    data: BTreeMap<(ActionId, Vec<u16>), [f64; 2]>,
    models: BTreeMap<ActionId, logistic::Model>,
    n_observations: usize,
}

impl LogisticEstimator {
    /// A logistic model over the visible `features` of `dm` (plus the level), with pairwise
    /// interactions if `interactions`, and penalty `l2`; see [`CountsEstimator::new`] for
    /// `copy_verified_to_supervised`.
    ///
    /// # Errors
    /// An unknown, hidden or repeated feature, or an `l2` that is not finite and > 0.
    pub fn new<S: AsRef<str>>(
        dm: &DomainModel,
        levels: &Levels,
        features: &[S],
        interactions: bool,
        l2: f64,
        copy_verified_to_supervised: bool,
    ) -> Result<LogisticEstimator, FeedbackError> {
        let features = visible_features(dm, features)?;
        if let Some(e) = l2_problem(l2) {
            return Err(e);
        }
        let mut cards = vec![levels.len()];
        cards.extend(features.iter().map(|&f| dm.schema().values(f).len()));
        Ok(LogisticEstimator {
            levels: levels.clone(),
            features,
            interactions,
            l2,
            copy_verified_to_supervised,
            cards,
            data: BTreeMap::new(),
            models: BTreeMap::new(),
            n_observations: 0,
        })
    }

    fn codes(&self, dm: &DomainModel, s: StateId, level: Level) -> Vec<u16> {
        let codes = dm.feature_codes(s);
        let mut out = Vec::with_capacity(self.features.len() + 1);
        out.push(level.index() as u16);
        out.extend(self.features.iter().map(|&f| codes[f]));
        out
    }

    /// The number of weights a model of one action would have if every value were observed
    /// (intercept, one-hot columns and, with interactions, pair columns).
    pub fn n_columns(&self) -> usize {
        logistic::Design::new(&self.cards, self.interactions).n_columns()
    }
}

impl FeedbackEstimator for LogisticEstimator {
    fn levels(&self) -> &Levels {
        &self.levels
    }

    fn observe(
        &mut self,
        dm: &DomainModel,
        s: StateId,
        a: ActionId,
        level: Level,
        signal: Signal,
    ) -> Result<(), FeedbackError> {
        for (l, proceeded) in labels(
            &self.levels,
            self.copy_verified_to_supervised,
            level,
            signal,
        )? {
            let c = self.data.entry((a, self.codes(dm, s, l))).or_default();
            c[usize::from(!proceeded)] += 1.0;
        }
        self.n_observations += 1;
        Ok(())
    }

    fn fit(&mut self) {
        let design = logistic::Design::new(&self.cards, self.interactions);
        let mut by_action: BTreeMap<ActionId, Vec<logistic::Row>> = BTreeMap::new();
        for ((a, codes), &[yes, no]) in &self.data {
            by_action.entry(*a).or_default().push(logistic::Row {
                columns: design.columns(codes),
                successes: yes,
                trials: yes + no,
            });
        }
        self.models = by_action
            .into_iter()
            .map(|(a, rows)| (a, logistic::Model::fit(&rows, self.l2)))
            .collect();
    }

    fn predict(&self, dm: &DomainModel, s: StateId, a: ActionId, level: Level) -> SignalDist {
        let mode = self.levels.mode(level);
        let p = match self.models.get(&a) {
            Some(model) => {
                let design = logistic::Design::new(&self.cards, self.interactions);
                model.predict(&design.columns(&self.codes(dm, s, level)))
            }
            None => 0.5,
        };
        SignalDist::of_mode(mode, clamp(p))
    }

    fn n_observations(&self) -> usize {
        self.n_observations
    }

    /// The observations with exactly these features and level, plus 2 (the weight of a
    /// uniform prior): a lower bound, since the fit also pools data from similar states.
    fn evidence(&self, dm: &DomainModel, s: StateId, a: ActionId, level: Level) -> f64 {
        self.observations(dm, s, a, level) + 2.0
    }

    fn observations(&self, dm: &DomainModel, s: StateId, a: ActionId, level: Level) -> f64 {
        let [yes, no] = self
            .data
            .get(&(a, self.codes(dm, s, level)))
            .copied()
            .unwrap_or([0.0; 2]);
        yes + no
    }
}

#[cfg(test)]
mod tests;
