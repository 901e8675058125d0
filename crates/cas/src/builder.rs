//! [`CasBuilder`]: the parts of a CAS with documented defaults, owned by a [`BuiltCas`].

use std::collections::BTreeMap;
use std::fmt;

use cas_autonomy::{AutonomyCost, AutonomyProfile, Level, LevelSet, Levels, Mode, SwitchCost};
use cas_compose::{Cas, CasConfig, CostWeights, OverrideEffect};
use cas_domain::{ActionId, DomainModel, StateId};
use cas_feedback::{FeedbackProfile, HumanCost, HumanTransition, Signal};

use crate::Error;
use crate::built::BuiltCas;

/// ρ(l) by the mode of l when no cost is set for it: the bundled campus's
/// `human_cost: {"none": 10.0, "verified": 2.0, "supervised": 1.0, "unsupervised": 0.0}`
/// (`domains/campus/feedback.ron`), whose four levels are the paper's, one per mode.
pub const DEFAULT_HUMAN_COST: [(Mode, f64); 4] = [
    (Mode::Manual, 10.0),
    (Mode::Verified, 2.0),
    (Mode::Supervised, 1.0),
    (Mode::Unsupervised, 0.0),
];

/// The μ every builder starts with: no cost for switching levels (the bundled levels.ron's
/// `switch_cost: 0.0`, the authors' working code).
pub const DEFAULT_SWITCH_COST: f64 = 0.0;

/// The weights every builder starts with: C̄ = C + μ + ρ, the unweighted sum of the bundled
/// campus's `cas.ron`.
pub const DEFAULT_WEIGHTS: CostWeights = CostWeights {
    domain: 1.0,
    autonomy: 1.0,
    human: 1.0,
};

/// The probability λ(proceed | s, a, l) every builder starts with: ½ everywhere, the uninformed
/// baseline ([`FeedbackProfile::uniform`]; also the mean of the estimators' Beta(1, 1) prior).
pub const DEFAULT_PROCEED: f64 = 0.5;

/// Where κ₀ comes from.
enum KappaSource {
    /// Every level for every (s, a).
    All,
    /// A profile made by the caller.
    Profile(AutonomyProfile),
    /// Level names per (s, a), resolved against ℒ by [`CasBuilder::build`].
    Names(BTreeMap<(StateId, ActionId), Vec<String>>),
}

/// Where λ comes from.
enum FeedbackSource {
    /// The same probability of proceeding everywhere.
    Constant(f64),
    /// A profile made by the caller.
    Profile(FeedbackProfile),
}

/// Builds a CAS over a domain model: owns ℒ, κ₀, μ, λ, ρ, τ and `cas.ron`'s settings, each
/// with a default, so that only what differs has to be said.
///
/// | part | default | setter |
/// |---|---|---|
/// | ℒ | [`Levels::paper`]: `none`, `verified`, `supervised`, `unsupervised` | [`levels`](Self::levels) |
/// | κ₀ | every level for every (s, a) | [`allow`](Self::allow), [`kappa`](Self::kappa) |
/// | μ | [`SwitchCost`] 0 ([`DEFAULT_SWITCH_COST`]) | [`switch_cost`](Self::switch_cost), [`autonomy_cost`](Self::autonomy_cost) |
/// | λ | ½ everywhere ([`DEFAULT_PROCEED`]) | [`feedback_constant`](Self::feedback_constant), [`feedback`](Self::feedback) |
/// | ρ | by mode: manual 10, verified 2, supervised 1, unsupervised 0, as the bundled campus ([`DEFAULT_HUMAN_COST`]); no signal costs | [`human_cost_at`](Self::human_cost_at), [`signal_cost`](Self::signal_cost) |
/// | τ | [`HumanTransition::MostLikely`] (the human always succeeds) | [`human_transition`](Self::human_transition) |
/// | weights of C̄ | 1, 1, 1 ([`DEFAULT_WEIGHTS`]) | [`weights`](Self::weights) |
/// | override effect | [`OverrideEffect::HumanTakesOver`] (Eq. 1; the bundled campus's `cas.ron`) | [`override_effect`](Self::override_effect) |
/// | start level | the last level of ℒ: `unsupervised` for the paper's (the bundled campus's `cas.ron`; with μ = 0 it changes no cost) | [`start_level`](Self::start_level) |
///
/// Setters only record; every name is resolved and every part checked by
/// [`build`](Self::build), so they may come in any order.
///
/// ```
/// use cas::prelude::*;
///
/// // A hall, a door, a room.
/// let schema = FeatureSchema::new([("kind", ["floor", "door"])]).unwrap();
/// let mut b = DomainBuilder::new("door", ["go", "open"], schema);
/// let hall = b.add_state("hall", [("kind", "floor")]).unwrap();
/// let door = b.add_state("door", [("kind", "door")]).unwrap();
/// let room = b.add_state("room", [("kind", "floor")]).unwrap();
/// b.add_action(hall, "go", 1.0, [(door, 1.0)]).unwrap();
/// b.add_action(door, "open", 1.0, [(room, 1.0)]).unwrap();
/// let dm = b.build(hall, [room]).unwrap();
///
/// // At the door the robot must ask (or hand over); elsewhere it acts alone.
/// let built = CasBuilder::new(&dm)
///     .allow(|s, _| if s == door { vec!["none", "verified"] } else { vec!["unsupervised"] })
///     .build()
///     .unwrap();
/// let policy = built.solve(&SolverConfig::default()).unwrap();
/// // Asking costs C + ρ(verified) = 3 and is granted half the time (λ = ½): 6 expected at
/// // the door, against C + ρ(none) = 11 by hand; 7 from the hall.
/// assert_eq!(policy.decision("door", "unsupervised").unwrap().to_string(), "open@verified");
/// assert!((policy.expected_cost() - 7.0).abs() < 1e-5);
/// ```
pub struct CasBuilder<'d> {
    domain: &'d DomainModel,
    levels: Levels,
    kappa: KappaSource,
    autonomy_cost: Box<dyn AutonomyCost + Send + Sync + 'd>,
    switch_cost: Option<f64>,
    feedback: FeedbackSource,
    human_costs: Vec<(String, f64)>,
    signal_costs: Vec<(Signal, f64)>,
    human_transition: HumanTransition,
    weights: CostWeights,
    override_effect: OverrideEffect,
    start_level: Option<String>,
}

impl fmt::Debug for CasBuilder<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("CasBuilder")
            .field("domain", &self.domain.name())
            .field("levels", &self.levels.names())
            .field("weights", &self.weights)
            .field("override_effect", &self.override_effect)
            .field("start_level", &self.start_level)
            .finish_non_exhaustive()
    }
}

impl<'d> CasBuilder<'d> {
    /// A builder over `domain` with every default (see [`CasBuilder`]).
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// let built = CasBuilder::new(&dm).build().unwrap();
    /// assert_eq!(built.levels().names(), ["none", "verified", "supervised", "unsupervised"]);
    /// assert_eq!(built.human_cost().costs(), [10.0, 2.0, 1.0, 0.0]);
    /// assert_eq!(built.config().start_level, built.levels().level("unsupervised").unwrap());
    /// ```
    pub fn new(domain: &'d DomainModel) -> CasBuilder<'d> {
        CasBuilder {
            domain,
            levels: Levels::paper(),
            kappa: KappaSource::All,
            autonomy_cost: Box::new(SwitchCost {
                switch_cost: DEFAULT_SWITCH_COST,
            }),
            switch_cost: None,
            feedback: FeedbackSource::Constant(DEFAULT_PROCEED),
            human_costs: Vec::new(),
            signal_costs: Vec::new(),
            human_transition: HumanTransition::MostLikely,
            weights: DEFAULT_WEIGHTS,
            override_effect: OverrideEffect::HumanTakesOver,
            start_level: None,
        }
    }

    /// ℒ (default [`Levels::paper`]). Names given to the other setters are looked up in it.
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// let two = Levels::new([("human", Mode::Manual), ("robot", Mode::Unsupervised)], Adjacency::Ordered)
    ///     .unwrap();
    /// let built = CasBuilder::new(&dm).levels(two).build().unwrap();
    /// // ρ by mode, the start level the last one.
    /// assert_eq!(built.human_cost().costs(), [10.0, 0.0]);
    /// assert_eq!(built.levels().name(built.config().start_level), "robot");
    /// ```
    pub fn levels(mut self, levels: Levels) -> CasBuilder<'d> {
        self.levels = levels;
        self
    }

    /// κ₀(s, a) = the levels `f(s, a)` names, for every (s, a) of the domain (`f` is called
    /// here, once per (s, a); the names are looked up by [`build`](Self::build)).
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// let built = CasBuilder::new(&dm).allow(|_, _| ["none", "verified"]).build().unwrap();
    /// let go = dm.action_id("go").unwrap();
    /// assert_eq!(built.levels().display_set(built.kappa().allowed(a, go)), "{none, verified}");
    ///
    /// let err = CasBuilder::new(&dm).allow(|_, _| ["autopilot"]).build().unwrap_err();
    /// assert_eq!(
    ///     err.to_string(),
    ///     "κ₀(a, go): unknown level `autopilot` (known: none, verified, supervised, unsupervised)"
    /// );
    /// ```
    pub fn allow<F, I>(mut self, mut f: F) -> CasBuilder<'d>
    where
        F: FnMut(StateId, ActionId) -> I,
        I: IntoIterator,
        I::Item: AsRef<str>,
    {
        let dm = self.domain;
        let mut names = BTreeMap::new();
        for s in (0..dm.n_states()).map(StateId::new) {
            for r in dm.rows(s) {
                let a = dm.row_action(r);
                let set = f(s, a).into_iter().map(|n| n.as_ref().to_string());
                names.insert((s, a), set.collect());
            }
        }
        self.kappa = KappaSource::Names(names);
        self
    }

    /// κ₀ as a profile made by the caller, for this domain and ℒ (checked by
    /// [`build`](Self::build)).
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// let levels = Levels::paper();
    /// let manual = levels.set_of(&["none"]).unwrap();
    /// let kappa = AutonomyProfile::uniform(&dm, &levels, manual).unwrap();
    /// let built = CasBuilder::new(&dm).kappa(kappa).build().unwrap();
    /// // By hand: C + ρ(none) = 1 + 10.
    /// assert!((built.solve(&SolverConfig::default()).unwrap().expected_cost() - 11.0).abs() < 1e-5);
    /// ```
    pub fn kappa(mut self, kappa: AutonomyProfile) -> CasBuilder<'d> {
        self.kappa = KappaSource::Profile(kappa);
        self
    }

    /// μ(s, l, a, l′) = `cost`·[l ≠ l′] ([`SwitchCost`]; default 0). Finite and ≥ 0.
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// let built = CasBuilder::new(&dm).switch_cost(0.25).build().unwrap();
    /// assert_eq!(
    ///     built.autonomy_cost().cost(a, Level::new(0), dm.action_id("go").unwrap(), Level::new(3)),
    ///     0.25
    /// );
    /// let err = CasBuilder::new(&dm).switch_cost(-1.0).build().unwrap_err();
    /// assert_eq!(err.to_string(), "invalid switch cost μ: must be finite and non-negative, got -1");
    /// ```
    pub fn switch_cost(mut self, cost: f64) -> CasBuilder<'d> {
        self.switch_cost = Some(cost);
        self.autonomy_cost = Box::new(SwitchCost { switch_cost: cost });
        self
    }

    /// Any μ; its values must be finite and ≥ 0 ([`AutonomyCost`]).
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// /// Raising the level costs 1, lowering it nothing.
    /// struct Upward;
    /// impl AutonomyCost for Upward {
    ///     fn cost(&self, _: StateId, previous: Level, _: ActionId, next: Level) -> f64 {
    ///         if next > previous { 1.0 } else { 0.0 }
    ///     }
    /// }
    /// let built = CasBuilder::new(&dm).autonomy_cost(Upward).build().unwrap();
    /// let go = dm.action_id("go").unwrap();
    /// assert_eq!(built.autonomy_cost().cost(a, Level::new(0), go, Level::new(1)), 1.0);
    /// ```
    pub fn autonomy_cost(mut self, mu: impl AutonomyCost + Send + Sync + 'd) -> CasBuilder<'d> {
        self.switch_cost = None;
        self.autonomy_cost = Box::new(mu);
        self
    }

    /// λ(proceed | s, a, l) = `p` for every (s, a) and every level with signals (default ½):
    /// the probability of ⊕ at a verified level and of ∅ at a supervised one.
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// let built = CasBuilder::new(&dm)
    ///     .allow(|_, _| ["verified"])
    ///     .feedback_constant(0.8)
    ///     .build()
    ///     .unwrap();
    /// // (C + ρ(verified)) / λ(⊕) = 3 / 0.8.
    /// let v = built.solve(&SolverConfig::default()).unwrap().expected_cost();
    /// assert!((v - 3.75).abs() < 1e-5);
    /// assert!(CasBuilder::new(&dm).feedback_constant(1.5).build().is_err());
    /// ```
    pub fn feedback_constant(mut self, p: f64) -> CasBuilder<'d> {
        self.feedback = FeedbackSource::Constant(p);
        self
    }

    /// λ as a profile made by the caller, for this domain and ℒ: a learned λ̂
    /// ([`FeedbackEstimator::profile`](cas_feedback::FeedbackEstimator::profile)) or the simulated human's λᴴ
    /// ([`cas_feedback::HumanTruth::profile`]).
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// let lambda = FeedbackProfile::from_fn(&dm, &Levels::paper(), |_, _, _| 0.9).unwrap();
    /// let built = CasBuilder::new(&dm).feedback(lambda).build().unwrap();
    /// let go = dm.action_id("go").unwrap();
    /// assert_eq!(built.feedback().get(a, go, Level::new(1)).proceed(), 0.9);
    /// ```
    pub fn feedback(mut self, lambda: FeedbackProfile) -> CasBuilder<'d> {
        self.feedback = FeedbackSource::Profile(lambda);
        self
    }

    /// ρ(`level`) = `cost` (finite, ≥ 0); levels without one cost their mode's default
    /// ([`DEFAULT_HUMAN_COST`]). A later call for the same level wins.
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// // The AAMAS-era port's ρ = |ℒ| − l.
    /// let built = CasBuilder::new(&dm)
    ///     .human_cost_at("none", 4.0)
    ///     .human_cost_at("verified", 3.0)
    ///     .human_cost_at("supervised", 2.0)
    ///     .human_cost_at("unsupervised", 1.0)
    ///     .build()
    ///     .unwrap();
    /// assert_eq!(built.human_cost().costs(), [4.0, 3.0, 2.0, 1.0]);
    /// let err = CasBuilder::new(&dm).human_cost_at("none", -1.0).build().unwrap_err();
    /// assert_eq!(
    ///     err.to_string(),
    ///     "cannot build the human model: human cost of level `none` must be finite and \
    ///      non-negative, got -1"
    /// );
    /// ```
    pub fn human_cost_at(mut self, level: &str, cost: f64) -> CasBuilder<'d> {
        self.human_costs.push((level.to_string(), cost));
        self
    }

    /// ρ(`signal`) = `cost` (finite, ≥ 0), charged when the human gives the signal; C̄ takes
    /// its expectation under λ. Signals cost nothing unless set.
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// let built = CasBuilder::new(&dm).signal_cost(Signal::Override, 3.0).build().unwrap();
    /// assert_eq!(built.human_cost().signal_cost(Signal::Override), 3.0);
    /// ```
    pub fn signal_cost(mut self, signal: Signal, cost: f64) -> CasBuilder<'d> {
        self.signal_costs.push((signal, cost));
        self
    }

    /// τ, where the human takes the agent when the human acts (default
    /// [`HumanTransition::MostLikely`]).
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// // The human does what the robot would (τ = T).
    /// let tau = HumanTransition::explicit(&dm, |s, a| {
    ///     let r = dm.row_of(s, a).unwrap();
    ///     dm.row_successors(r).iter().map(|x| (x.state, x.prob)).collect()
    /// })
    /// .unwrap();
    /// let built = CasBuilder::new(&dm).human_transition(tau.clone()).build().unwrap();
    /// assert_eq!(built.human_transition(), &tau);
    /// ```
    pub fn human_transition(mut self, tau: HumanTransition) -> CasBuilder<'d> {
        self.human_transition = tau;
        self
    }

    /// The weights of C̄ = w_C·C + w_μ·μ + w_ρ·ρ (default 1, 1, 1); finite and ≥ 0.
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// let weights = CostWeights { domain: 1.0, autonomy: 0.0, human: 2.0 };
    /// let built = CasBuilder::new(&dm).weights(weights).build().unwrap();
    /// assert_eq!(built.config().weights, weights);
    /// let bad = CostWeights { domain: -1.0, ..weights };
    /// let err = CasBuilder::new(&dm).weights(bad).build().unwrap_err();
    /// assert_eq!(
    ///     err.to_string(),
    ///     "cannot compose the CAS: weight `domain` must be finite and non-negative, got -1"
    /// );
    /// ```
    pub fn weights(mut self, weights: CostWeights) -> CasBuilder<'d> {
        self.weights = weights;
        self
    }

    /// What an override (⊘ at a supervised level) does (default
    /// [`OverrideEffect::HumanTakesOver`], Eq. 1; [`OverrideEffect::StopInPlace`] is the
    /// authors' code).
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// let built = CasBuilder::new(&dm).override_effect(OverrideEffect::StopInPlace).build().unwrap();
    /// assert_eq!(built.config().override_effect, OverrideEffect::StopInPlace);
    /// ```
    pub fn override_effect(mut self, effect: OverrideEffect) -> CasBuilder<'d> {
        self.override_effect = effect;
        self
    }

    /// The level of s̄₀ = (s₀, `level`), the "previous level" of the first step (default the
    /// last level of ℒ).
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// let built = CasBuilder::new(&dm).start_level("none").build().unwrap();
    /// let policy = built.solve(&SolverConfig::default()).unwrap();
    /// assert_eq!((policy.initial().state.as_str(), policy.initial().level.as_str()), ("a", "none"));
    /// let err = CasBuilder::new(&dm).start_level("top").build().unwrap_err();
    /// assert_eq!(
    ///     err.to_string(),
    ///     "start level: unknown level `top` (known: none, verified, supervised, unsupervised)"
    /// );
    /// ```
    pub fn start_level(mut self, level: &str) -> CasBuilder<'d> {
        self.start_level = Some(level.to_string());
        self
    }

    /// Resolves the names, builds every part and checks that they fit (as [`Cas::new`]).
    ///
    /// # Errors
    /// The first problem: an unknown level name ([`Error::UnknownLevel`]), an empty κ₀(s, a)
    /// ([`Error::Kappa`]), a human cost or λ out of range ([`Error::Feedback`]), a negative
    /// or non-finite switch cost ([`Error::Invalid`]), or parts that do not fit the domain and
    /// ℒ or a weight out of range ([`Error::Compose`]).
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// let err = CasBuilder::new(&dm).allow(|_, _| Vec::<&str>::new()).build().unwrap_err();
    /// assert!(matches!(err, cas::Error::Kappa(_)), "{err}");
    /// ```
    pub fn build(self) -> Result<BuiltCas<'d>, Error> {
        let dm = self.domain;
        let levels = self.levels;
        if let Some(cost) = self.switch_cost
            && !(cost.is_finite() && cost >= 0.0)
        {
            return Err(Error::Invalid {
                setting: "switch cost μ",
                reason: format!("must be finite and non-negative, got {cost}"),
            });
        }
        let kappa = match self.kappa {
            KappaSource::All => AutonomyProfile::uniform(dm, &levels, levels.all())?,
            KappaSource::Profile(kappa) => kappa,
            KappaSource::Names(names) => {
                let mut sets: BTreeMap<(StateId, ActionId), LevelSet> = BTreeMap::new();
                for (&(s, a), list) in &names {
                    let set = levels.set_of(list).map_err(|source| Error::UnknownLevel {
                        what: format!("κ₀({}, {})", dm.state_name(s), dm.action_name(a)),
                        source,
                    })?;
                    sets.insert((s, a), set);
                }
                AutonomyProfile::from_fn(dm, &levels, |s, a| {
                    sets.get(&(s, a)).copied().unwrap_or(LevelSet::EMPTY)
                })?
            }
        };
        let mut costs: Vec<f64> = levels
            .iter()
            .map(|l| {
                let mode = levels.mode(l);
                DEFAULT_HUMAN_COST
                    .iter()
                    .find(|(m, _)| *m == mode)
                    .map_or(0.0, |&(_, c)| c)
            })
            .collect();
        for (name, cost) in &self.human_costs {
            let l = level_named(&levels, name, "human cost")?;
            costs[l.index()] = *cost;
        }
        let human_cost = HumanCost::new(&levels, costs)?.with_signal_costs(&self.signal_costs)?;
        let start_level = match &self.start_level {
            Some(name) => level_named(&levels, name, "start level")?,
            None => Level::new(levels.len() - 1),
        };
        let feedback = match self.feedback {
            FeedbackSource::Constant(p) => FeedbackProfile::from_fn(dm, &levels, |_, _, _| p)?,
            FeedbackSource::Profile(lambda) => lambda,
        };
        let built = BuiltCas {
            domain: dm,
            levels,
            kappa,
            autonomy_cost: self.autonomy_cost,
            feedback,
            human_cost,
            human_transition: self.human_transition,
            config: CasConfig {
                weights: self.weights,
                override_effect: self.override_effect,
                start_level,
            },
        };
        Cas::new(built.world(), &built.kappa, &built.feedback)?;
        Ok(built)
    }
}

fn level_named(levels: &Levels, name: &str, what: &str) -> Result<Level, Error> {
    levels.level(name).ok_or_else(|| Error::UnknownLevel {
        what: what.to_string(),
        source: cas_autonomy::UnknownLevel {
            name: name.to_string(),
            known: levels.names().join(", "),
        },
    })
}
