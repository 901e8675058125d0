//! The simulated human authority's ground truth (human.ron): λᴴ, κᴴ and ε.

use std::collections::BTreeMap;

use cas_autonomy::rules::{FirstMatch, compile_rules, level_set};
use cas_autonomy::{AutonomyProfile, Level, LevelList, LevelSet, Levels, Mode, RowIndex};
use cas_domain::{ActionFilter, ActionId, DomainModel, FileError, Problems, SourceFile, StateId};
use serde::Deserialize;

use crate::{FeedbackError, FeedbackProfile, Signal, SignalDist};

/// A human the agent can ask: for feedback while acting, and for permission to use a level.
///
/// Randomness is passed in, so implementations need no random number generator: the agent draws
/// `draw` uniformly from [0, 1) with its own seeded generator.
pub trait Human {
    /// The signal the human gives when the agent does `a` in `s` at `level`, decided by the
    /// uniform draw `draw` ∈ [0, 1).
    fn feedback(&mut self, s: StateId, a: ActionId, level: Level, draw: f64) -> Signal;
    /// Whether the human allows the agent to operate at `level` for (s, a) (the gate of gated
    /// exploration).
    fn permit(&mut self, s: StateId, a: ActionId, level: Level) -> bool;
    /// Asked right after the human stopped the agent (`signal` is ⊖ or ⊘) doing `a` in `s` at
    /// `level`: whether the human also withdraws `level` from κ(s, a), so that the agent may
    /// no longer plan `a` there at that level. The human is the authority over κ in both
    /// directions (AAMAS 2020 §2: "the human is always the authority").
    fn withdraw(&mut self, s: StateId, a: ActionId, level: Level, signal: Signal) -> bool;
    /// Asked when the human acts instead of the agent, which had planned `a` in `s` at
    /// `level`: at a manual level (`signal` is `None`) and after an override (`signal` is
    /// `Some(⊘)`) whose effect is that the human takes over. The human either handles it
    /// themselves, so that the world moves by τ(s, a, ·) as the paper's takeover does, or
    /// does one of the domain's actions applicable in `s`, so that the world moves by
    /// T(s, b, ·). A takeover is data about τ (AAMAS 2020 §3: τ is estimated from what the
    /// agent gathers), so a person must be able to say what they did.
    ///
    /// The default handles it (τ), as a simulated human always does: its runs do not change.
    fn take_over(
        &mut self,
        s: StateId,
        a: ActionId,
        level: Level,
        signal: Option<Signal>,
    ) -> Takeover {
        let _ = (s, a, level, signal);
        Takeover::HandleIt
    }
}

/// What the human did when they acted instead of the agent ([`Human::take_over`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Takeover {
    /// The human handled it their own way: the world moves by the takeover transition τ.
    HandleIt,
    /// The human did this domain action (applicable in the state): the world moves by
    /// T(s, b, ·).
    Act(ActionId),
}

/// What the human thinks of one (s, a): whether they approve of the agent doing it itself, and
/// which levels they would grant (κᴴ).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Judgement {
    /// Whether the human wants the agent to do (s, a) itself.
    pub approve: bool,
    /// κᴴ(s, a): the levels the human grants when asked; never empty.
    pub allow: LevelSet,
}

/// The ground truth of a simulated human: per domain (s, a) row, a [`Judgement`], plus the
/// noise ε.
///
/// # ε semantics
/// With probability ε the human answers uniformly at random between the level's two signals,
/// otherwise truthfully. So at a verified level λᴴ(⊕) = 1 − ε/2 if the human approves of (s, a)
/// and ε/2 if not, and λᴴ(⊖) is the rest; at a supervised level λᴴ(∅) and λᴴ(⊘) likewise
/// (approval means "let it run"). This is the authors' "resample with probability 0.05", whose
/// effective flip rate is 0.025. Manual and unsupervised levels produce no signal. The
/// permission answer (κᴴ) is never noisy.
#[derive(Clone, Debug, PartialEq)]
pub struct HumanTruth {
    index: RowIndex,
    modes: Vec<Mode>,
    epsilon: f64,
    withdraws: bool,
    judgements: Vec<Judgement>,
    rule: Vec<Option<usize>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct HumanFile {
    epsilon: f64,
    /// Whether the human withdraws a level outside κᴴ after stopping the agent there.
    #[serde(default = "yes")]
    withdraws: bool,
    rules: Vec<HumanRule>,
    default: HumanDefault,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct HumanRule {
    when: BTreeMap<String, Vec<String>>,
    actions: ActionFilter,
    approve: bool,
    allow: LevelList,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct HumanDefault {
    approve: bool,
    allow: LevelList,
}

fn yes() -> bool {
    true
}

impl HumanTruth {
    /// The truth `f(s, a)` for every row of `dm`, with noise `epsilon`; the human withdraws
    /// levels outside κᴴ ([`HumanTruth::with_withdrawals`] to change that).
    ///
    /// # Errors
    /// ε outside [0, 1], or a judgement whose `allow` is empty or names levels outside
    /// `levels`.
    pub fn from_fn(
        dm: &DomainModel,
        levels: &Levels,
        epsilon: f64,
        mut f: impl FnMut(StateId, ActionId) -> Judgement,
    ) -> Result<HumanTruth, FeedbackError> {
        if !(0.0..=1.0).contains(&epsilon) {
            return Err(FeedbackError::Epsilon(epsilon));
        }
        let index = RowIndex::of(dm);
        let mut judgements = Vec::with_capacity(index.n_rows());
        for r in 0..index.n_rows() {
            let (s, a) = (index.row_state(r), index.row_action(r));
            let j = f(s, a);
            if j.allow.is_empty() {
                return Err(FeedbackError::EmptyPermission {
                    state: s,
                    action: a,
                });
            }
            if let Some(level) = j.allow.max().filter(|l| l.index() >= levels.len()) {
                return Err(FeedbackError::LevelOutOfRange {
                    level,
                    n_levels: levels.len(),
                });
            }
            judgements.push(j);
        }
        Ok(HumanTruth {
            rule: vec![None; index.n_rows()],
            index,
            modes: levels.iter().map(|l| levels.mode(l)).collect(),
            epsilon,
            withdraws: true,
            judgements,
        })
    }

    /// Parses `human.ron` and evaluates its first-match rules (which may use hidden features)
    /// for every row of `dm`.
    ///
    /// # Errors
    /// Every problem found, in file order, each naming the file and line: a RON syntax or
    /// schema error (alone: parsing stops there), ε outside [0, 1], an unknown feature, value
    /// or action, an empty value or action list, an unknown level name, an empty `allow` list.
    pub fn load(
        src: &SourceFile,
        dm: &DomainModel,
        levels: &Levels,
    ) -> Result<HumanTruth, Vec<FileError>> {
        let file: HumanFile = src.parse_all()?;
        let mut errors = Problems::new();
        if !(0.0..=1.0).contains(&file.epsilon) {
            errors.push(src.error_at(
                "epsilon",
                0,
                FeedbackError::Epsilon(file.epsilon).to_string(),
            ));
        }
        let rules = compile_rules(
            src,
            levels,
            file.rules
                .into_iter()
                .map(|rule| ((rule.when, rule.actions), rule.allow, rule.approve)),
            |pattern| pattern.compile_all(dm),
            |approve, allow| Judgement { approve, allow },
            &mut errors,
        );
        let default_allow = level_set(
            src,
            || {
                src.locate("default", 0)
                    .and_then(|pos| src.locate_after(pos, "allow"))
            },
            "default: allow",
            levels,
            &file.default.allow,
        )
        .map_err(|e| errors.extend(e))
        .ok();
        let default = match default_allow {
            Some(allow) if errors.is_empty() => Judgement {
                approve: file.default.approve,
                allow,
            },
            _ => return Err(errors.into_sorted()),
        };
        let rules = FirstMatch::new(rules, default);
        let mut which = Vec::with_capacity(dm.n_rows());
        // Every judgement has a non-empty `allow` within ℒ and ε is in [0, 1] (checked above);
        // should `from_fn` still refuse, that is reported as an error of this file.
        let mut truth = HumanTruth::from_fn(dm, levels, file.epsilon, |s, a| {
            let (j, k) = rules.decide(dm, s, a);
            which.push(k);
            *j
        })
        .map_err(|e| vec![src.error(e.to_string())])?;
        truth.rule = which;
        truth.withdraws = file.withdraws;
        Ok(truth)
    }

    fn row(&self, s: StateId, a: ActionId) -> usize {
        self.index
            .row_of(s, a)
            .unwrap_or_else(|| panic!("action {a} is not applicable in state {s}"))
    }

    /// ε.
    pub fn epsilon(&self) -> f64 {
        self.epsilon
    }

    /// The same human with noise `epsilon` instead (a parameter sweep over ε).
    ///
    /// # Errors
    /// [`FeedbackError::Epsilon`] for an ε outside [0, 1].
    pub fn with_epsilon(&self, epsilon: f64) -> Result<HumanTruth, FeedbackError> {
        if !(0.0..=1.0).contains(&epsilon) {
            return Err(FeedbackError::Epsilon(epsilon));
        }
        Ok(HumanTruth {
            epsilon,
            ..self.clone()
        })
    }

    /// Whether the human withdraws a level outside κᴴ after stopping the agent there
    /// ([`Human::withdraw`]).
    pub fn withdraws(&self) -> bool {
        self.withdraws
    }

    /// The same human, withdrawing levels or not (a parameter sweep; the paper's human is the
    /// authority and withdraws).
    pub fn with_withdrawals(&self, withdraws: bool) -> HumanTruth {
        HumanTruth {
            withdraws,
            ..self.clone()
        }
    }

    /// The human's judgement of (s, a).
    ///
    /// # Panics
    /// If `a` is not applicable in `s`.
    pub fn judgement(&self, s: StateId, a: ActionId) -> Judgement {
        self.judgements[self.row(s, a)]
    }

    /// The index of the human.ron rule that decided (s, a) (`None`: the default, or a truth
    /// built with [`HumanTruth::from_fn`]).
    ///
    /// # Panics
    /// If `a` is not applicable in `s`.
    pub fn rule(&self, s: StateId, a: ActionId) -> Option<usize> {
        self.rule[self.row(s, a)]
    }

    /// λᴴ(· | s, a, level): see the ε semantics on [`HumanTruth`].
    ///
    /// # Panics
    /// If `a` is not applicable in `s` or `level` is not a level.
    pub fn lambda_h(&self, s: StateId, a: ActionId, level: Level) -> SignalDist {
        let j = self.judgement(s, a);
        SignalDist::of_mode(self.modes[level.index()], self.proceed(j.approve))
    }

    fn proceed(&self, approve: bool) -> f64 {
        if approve {
            1.0 - self.epsilon / 2.0
        } else {
            self.epsilon / 2.0
        }
    }

    /// κᴴ(s, a): the levels the human grants.
    ///
    /// # Panics
    /// If `a` is not applicable in `s`.
    pub fn kappa_h(&self, s: StateId, a: ActionId) -> LevelSet {
        self.judgement(s, a).allow
    }

    /// λᴴ for every row of `dm` (the model the truth was built for) and level.
    ///
    /// # Errors
    /// [`FeedbackError::Mismatch`] if `dm` or `levels` differ in layout from the truth's.
    pub fn profile(
        &self,
        dm: &DomainModel,
        levels: &Levels,
    ) -> Result<FeedbackProfile, FeedbackError> {
        self.check(dm, levels)?;
        FeedbackProfile::from_fn(dm, levels, |s, a, l| self.lambda_h(s, a, l).proceed())
    }

    /// κᴴ as an autonomy profile over `dm`.
    ///
    /// # Errors
    /// [`FeedbackError::Mismatch`] if `dm` or `levels` differ in layout from the truth's.
    pub fn kappa_profile(
        &self,
        dm: &DomainModel,
        levels: &Levels,
    ) -> Result<AutonomyProfile, FeedbackError> {
        self.check(dm, levels)?;
        AutonomyProfile::from_rows(
            self.index.clone(),
            levels,
            self.judgements.iter().map(|j| j.allow).collect(),
        )
        .map_err(|_| FeedbackError::Mismatch)
    }

    fn check(&self, dm: &DomainModel, levels: &Levels) -> Result<(), FeedbackError> {
        let same_levels = levels.len() == self.modes.len()
            && levels
                .iter()
                .all(|l| levels.mode(l) == self.modes[l.index()]);
        if same_levels && self.index.matches(dm) {
            Ok(())
        } else {
            Err(FeedbackError::Mismatch)
        }
    }
}

impl Human for HumanTruth {
    /// The proceeding signal (⊕ or ∅) if `draw` < λᴴ(proceed), else the stopping one (⊖ or ⊘);
    /// at levels without signals, [`Signal::None`] ("no feedback") whatever the draw.
    ///
    /// # Panics
    /// If `a` is not applicable in `s` or `level` is not a level.
    fn feedback(&mut self, s: StateId, a: ActionId, level: Level, draw: f64) -> Signal {
        let p = self.lambda_h(s, a, level).proceed();
        match Signal::of_mode(self.modes[level.index()]) {
            [yes, no] => {
                if draw < p {
                    *yes
                } else {
                    *no
                }
            }
            _ => Signal::None,
        }
    }

    /// Whether `level` ∈ κᴴ(s, a).
    ///
    /// # Panics
    /// If `a` is not applicable in `s`.
    fn permit(&mut self, s: StateId, a: ActionId, level: Level) -> bool {
        self.kappa_h(s, a).contains(level)
    }

    /// Whether the human withdraws `level` after stopping the agent there: when the human
    /// model `withdraws` (human.ron), `signal` stops the agent (⊖ or ⊘) and `level` is outside
    /// κᴴ(s, a), the levels the human "will allow the system to operate in" (Definition 4.2). The
    /// noise ε enters through the signal: a stop that ε turned into ∅ withdraws nothing, and an
    /// ε-override where the level is in κᴴ withdraws nothing either.
    ///
    /// # Panics
    /// If `a` is not applicable in `s`.
    fn withdraw(&mut self, s: StateId, a: ActionId, level: Level, signal: Signal) -> bool {
        self.withdraws && !signal.proceeds() && !self.kappa_h(s, a).contains(level)
    }
}

#[cfg(test)]
mod tests;
