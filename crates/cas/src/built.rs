//! [`BuiltCas`]: a CAS whose parts fit, owned; composed, solved to names, run by an agent.

use std::fmt;

use cas_agent::{Agent, AgentConfig, Plan, World};
use cas_autonomy::{AutonomyCost, AutonomyProfile, Levels};
use cas_compose::{Cas, CasConfig};
use cas_domain::{ActionId, DomainModel};
use cas_feedback::{
    CountsEstimator, FeedbackEstimator, FeedbackProfile, HumanCost, HumanTransition,
};
use cas_solver::{SolveError, SolverConfig, SparseSsp};

use crate::Error;
use crate::policy::NamedPolicy;

/// A CAS whose parts are checked to fit: owns ℒ, κ, μ, λ, ρ, τ and `cas.ron`'s settings, and
/// borrows the domain model. Made by [`CasBuilder::build`](crate::CasBuilder::build).
///
/// It gives the composed [`Cas`] ([`cas`](Self::cas)), the agent's [`World`]
/// ([`world`](Self::world)), and solves to a [`NamedPolicy`] ([`solve`](Self::solve)).
/// κ and λ can be swapped for learned ones ([`set_kappa`](Self::set_kappa),
/// [`set_feedback`](Self::set_feedback)).
///
/// ```
/// use cas::prelude::*;
///
/// let schema = FeatureSchema::new([("kind", ["floor", "door"])]).unwrap();
/// let mut b = DomainBuilder::new("door", ["go", "open"], schema);
/// let hall = b.add_state("hall", [("kind", "floor")]).unwrap();
/// let door = b.add_state("door", [("kind", "door")]).unwrap();
/// let room = b.add_state("room", [("kind", "floor")]).unwrap();
/// b.add_action(hall, "go", 1.0, [(door, 1.0)]).unwrap();
/// b.add_action(door, "open", 1.0, [(room, 1.0)]).unwrap();
/// let dm = b.build(hall, [room]).unwrap();
/// let built = CasBuilder::new(&dm).build().unwrap();
/// // S̄ = S × ℒ.
/// assert_eq!(built.cas().n_states(), 3 * 4);
/// ```
pub struct BuiltCas<'d> {
    pub(crate) domain: &'d DomainModel,
    pub(crate) levels: Levels,
    pub(crate) kappa: AutonomyProfile,
    pub(crate) autonomy_cost: Box<dyn AutonomyCost + Send + Sync + 'd>,
    pub(crate) feedback: FeedbackProfile,
    pub(crate) human_cost: HumanCost,
    pub(crate) human_transition: HumanTransition,
    pub(crate) config: CasConfig,
}

impl fmt::Debug for BuiltCas<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("BuiltCas")
            .field("domain", &self.domain.name())
            .field("levels", &self.levels.names())
            .field("config", &self.config)
            .finish_non_exhaustive()
    }
}

impl<'d> BuiltCas<'d> {
    /// The composed CAS, an [`Ssp`](cas_domain::Ssp) over S̄ = S × ℒ.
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
    /// let model = SparseSsp::compile(&built.cas()).unwrap();
    /// assert_eq!(model.n_states(), 8);
    /// ```
    pub fn cas(&self) -> Cas<'_> {
        Cas::new(self.world(), &self.kappa, &self.feedback)
            .expect("the parts were checked by build, set_kappa, set_feedback")
    }

    /// What the agent works in, and what a [`Cas`] is composed in with κ and λ: the domain,
    /// ℒ, μ, ρ, τ and `cas.ron`'s settings (the agent keeps κ and λ̂ itself).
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
    /// let world = built.world();
    /// assert_eq!(world.levels.len(), 4);
    /// // The CAS of this world under the built κ and λ.
    /// let cas = Cas::new(world, built.kappa(), built.feedback()).unwrap();
    /// assert_eq!(cas.describe_state(cas.initial_state()), "(a,unsupervised)");
    /// ```
    pub fn world(&self) -> World<'_> {
        World {
            domain: self.domain,
            levels: &self.levels,
            autonomy_cost: &*self.autonomy_cost,
            human_cost: &self.human_cost,
            human_transition: &self.human_transition,
            cas_config: &self.config,
        }
    }

    /// Compiles and solves the CAS; the policy and values by name.
    ///
    /// # Errors
    /// [`Error::GoalUnreachable`] naming the CAS states that cannot reach a goal under κ (with
    /// `Unreachable::Error`, the default), or the solver's other errors ([`Error::Solve`],
    /// [`Error::Compile`]).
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
    /// let policy = built.solve(&SolverConfig::default()).unwrap();
    /// let entry = policy.get("a", "unsupervised").unwrap();
    /// assert_eq!(entry.decision.as_ref().unwrap().to_string(), "go@unsupervised");
    /// assert!((entry.value - 1.0).abs() < 1e-5);
    /// ```
    pub fn solve(&self, solver: &SolverConfig) -> Result<NamedPolicy, Error> {
        let cas = self.cas();
        let model = SparseSsp::compile(&cas)?;
        match cas_solver::solve(&model, solver) {
            Ok(solution) => Ok(NamedPolicy::from_values(
                &cas,
                &solution.policy,
                &solution.values,
                solution.precision_bound,
            )),
            Err(SolveError::GoalUnreachable { states }) => Err(Error::GoalUnreachable {
                states: states.iter().map(|&s| cas.describe_state(s)).collect(),
            }),
            Err(e) => Err(e.into()),
        }
    }

    /// An agent's plan ([`cas_agent::EpisodeLog::plan`]) by name, as [`solve`](Self::solve)
    /// names its own.
    ///
    /// # Errors
    /// [`Error::PlanMismatch`] if the plan was made for a CAS of another size.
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
    /// let mut agent = built.agent(built.counts_estimator(&["kind"]).unwrap(), AgentConfig {
    ///     exploration: Exploration::Off,
    ///     max_steps: 10,
    ///     solver: SolverConfig::default(),
    /// });
    /// let mut human = HumanTruth::from_fn(&dm, built.levels(), 0.0, |_, _| Judgement {
    ///     approve: true,
    ///     allow: built.levels().all(),
    /// })
    /// .unwrap();
    /// let log = agent
    ///     .run_episode(&built.world(), &mut human, &mut ChaCha8Rng::seed_from_u64(1))
    ///     .unwrap();
    /// let plan = built.name_plan(&log.plan).unwrap();
    /// assert_eq!(plan.initial().decision.as_ref().unwrap().to_string(), "go@unsupervised");
    /// ```
    pub fn name_plan(&self, plan: &Plan) -> Result<NamedPolicy, Error> {
        let cas = self.cas();
        let expected = cas_domain::Ssp::n_states(&cas);
        if plan.n_states() != expected || plan.values.len() != expected {
            return Err(Error::PlanMismatch {
                expected,
                got: plan.n_states(),
            });
        }
        let index = cas.index();
        let policy: Vec<Option<ActionId>> = plan
            .policy
            .iter()
            .map(|x| x.map(|(a, l)| index.action(a, l)))
            .collect();
        Ok(NamedPolicy::from_values(
            &cas,
            &policy,
            &plan.values,
            plan.precision_bound,
        ))
    }

    /// A fresh agent with κ₀ = this CAS's κ, the estimator `lambda_hat` and `config`
    /// ([`Agent::new`]); it runs in [`world`](Self::world).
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
    /// let config = AgentConfig { exploration: Exploration::Off, max_steps: 10, solver: SolverConfig::default() };
    /// let agent = built.agent(built.counts_estimator(&["kind"]).unwrap(), config);
    /// assert_eq!(agent.kappa(), built.kappa());
    /// ```
    pub fn agent(
        &self,
        lambda_hat: impl FeedbackEstimator + Send + 'static,
        config: AgentConfig,
    ) -> Agent {
        Agent::new(self.kappa.clone(), Box::new(lambda_hat), config)
    }

    /// A λ̂ estimator as the bundled campus's: a Beta–Bernoulli count per (action, level,
    /// values of the visible features `key`), prior Beta(1, 1) ([`CountsEstimator`]).
    ///
    /// # Errors
    /// An unknown, hidden or repeated feature ([`Error::Feedback`]).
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
    /// assert!(built.counts_estimator(&["kind"]).is_ok());
    /// assert!(built.counts_estimator(&["colour"]).is_err());
    /// ```
    pub fn counts_estimator<S: AsRef<str>>(&self, key: &[S]) -> Result<CountsEstimator, Error> {
        Ok(CountsEstimator::new(
            self.domain,
            &self.levels,
            key,
            1.0,
            false,
        )?)
    }

    /// Replaces κ, e.g. by what an agent learned ([`Agent::kappa`]).
    ///
    /// # Errors
    /// [`Error::Compose`] if `kappa` was made for another domain or ℒ; the CAS is unchanged.
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// let mut built = CasBuilder::new(&dm).build().unwrap();
    /// let manual = built.levels().set_of(&["none"]).unwrap();
    /// built.set_kappa(AutonomyProfile::uniform(&dm, built.levels(), manual).unwrap()).unwrap();
    /// let policy = built.solve(&SolverConfig::default()).unwrap();
    /// assert_eq!(policy.initial().decision.as_ref().unwrap().level, "none");
    /// ```
    pub fn set_kappa(&mut self, kappa: AutonomyProfile) -> Result<(), Error> {
        self.cas().with_kappa(&kappa)?;
        self.kappa = kappa;
        Ok(())
    }

    /// Replaces λ, e.g. by an agent's λ̂ (`agent.estimator().profile(domain)`) or the human's
    /// λᴴ.
    ///
    /// # Errors
    /// [`Error::Compose`] if `lambda` was made for another domain or ℒ; the CAS is unchanged.
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// let mut built = CasBuilder::new(&dm).build().unwrap();
    /// let two = Levels::new([("human", Mode::Manual), ("robot", Mode::Unsupervised)], Adjacency::Ordered)
    ///     .unwrap();
    /// let other = FeedbackProfile::uniform(&dm, &two);
    /// assert!(built.set_feedback(other).is_err());
    /// ```
    pub fn set_feedback(&mut self, lambda: FeedbackProfile) -> Result<(), Error> {
        self.cas().with_feedback(&lambda)?;
        self.feedback = lambda;
        Ok(())
    }

    /// The domain model.
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// assert_eq!(CasBuilder::new(&dm).build().unwrap().domain().name(), "line");
    /// ```
    pub fn domain(&self) -> &'d DomainModel {
        self.domain
    }

    /// ℒ.
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// assert_eq!(CasBuilder::new(&dm).build().unwrap().levels(), &Levels::paper());
    /// ```
    pub fn levels(&self) -> &Levels {
        &self.levels
    }

    /// κ (κ₀ until [`set_kappa`](Self::set_kappa)).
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
    /// assert_eq!(built.kappa().allowed(a, dm.action_id("go").unwrap()), built.levels().all());
    /// ```
    pub fn kappa(&self) -> &AutonomyProfile {
        &self.kappa
    }

    /// μ.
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
    /// assert_eq!(built.autonomy_cost().fingerprint(), SwitchCost { switch_cost: 0.0 }.fingerprint());
    /// ```
    pub fn autonomy_cost(&self) -> &(dyn AutonomyCost + Send + Sync + 'd) {
        &*self.autonomy_cost
    }

    /// λ.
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
    /// assert_eq!(built.feedback(), &FeedbackProfile::uniform(&dm, &Levels::paper()));
    /// ```
    pub fn feedback(&self) -> &FeedbackProfile {
        &self.feedback
    }

    /// ρ.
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
    /// assert!(!built.human_cost().has_signal_costs());
    /// ```
    pub fn human_cost(&self) -> &HumanCost {
        &self.human_cost
    }

    /// τ.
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
    /// assert_eq!(built.human_transition(), &HumanTransition::MostLikely);
    /// ```
    pub fn human_transition(&self) -> &HumanTransition {
        &self.human_transition
    }

    /// The weights, override effect and start level (`cas.ron`'s settings).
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
    /// assert_eq!(built.config().override_effect, OverrideEffect::HumanTakesOver);
    /// ```
    pub fn config(&self) -> &CasConfig {
        &self.config
    }
}
