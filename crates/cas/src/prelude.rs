//! What building a domain, composing a CAS, solving it and running an agent take, in one
//! import.
//!
//! ```
//! use cas::prelude::*;
//!
//! let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
//! let mut b = DomainBuilder::new("line", ["go"], schema);
//! let a = b.add_state("a", [("kind", "floor")]).unwrap();
//! let z = b.add_state("z", [("kind", "floor")]).unwrap();
//! b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
//! let dm = b.build(a, [z]).unwrap();
//! let policy = CasBuilder::new(&dm).build().unwrap().solve(&SolverConfig::default()).unwrap();
//! assert_eq!(policy.initial().decision.as_ref().unwrap().to_string(), "go@unsupervised");
//! ```

pub use crate::{BuiltCas, CasBuilder, Decision, Error, NamedPolicy, PolicyEntry, solve_ssp};

pub use cas_agent::{Agent, AgentConfig, EpisodeLog, Exploration, GatedScope, Plan, Step, World};
pub use cas_autonomy::{
    Adjacency, AutonomyCost, AutonomyProfile, Level, LevelSet, Levels, Mode, SwitchCost,
};
pub use cas_compose::{Cas, CasConfig, CostWeights, OverrideEffect};
pub use cas_domain::{
    ActionId, DomainBuilder, DomainModel, FeatureSchema, Ssp, StateId, Successor,
};
pub use cas_feedback::{
    CountsEstimator, FeedbackEstimator, FeedbackProfile, Human, HumanCost, HumanTransition,
    HumanTruth, Judgement, Signal,
};
pub use cas_solver::{Method, Solution, SolverConfig, SparseSsp, Unreachable};
pub use rand::SeedableRng;
pub use rand::rngs::ChaCha8Rng;
