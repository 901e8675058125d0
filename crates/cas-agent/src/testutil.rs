//! Small worlds and a scripted human for the unit tests.

use std::collections::VecDeque;

use cas_autonomy::{AutonomyProfile, Level, LevelSet, Levels, SwitchCost};
use cas_compose::{CasConfig, CostWeights, OverrideEffect};
use cas_domain::{ActionId, DomainBuilder, DomainModel, FeatureSchema, StateId};
use cas_feedback::{
    CountsEstimator, FeedbackEstimator, Human, HumanCost, HumanTransition, Signal, Takeover,
};
use cas_solver::{Method, SolverConfig};

use crate::{AgentConfig, Exploration, World};

/// The parts of a world, owned.
pub struct Fixture {
    pub dm: DomainModel,
    pub levels: Levels,
    pub mu: SwitchCost,
    pub rho: HumanCost,
    pub tau: HumanTransition,
    pub cas_config: CasConfig,
}

impl Fixture {
    pub fn world(&self) -> World<'_> {
        World {
            domain: &self.dm,
            levels: &self.levels,
            autonomy_cost: &self.mu,
            human_cost: &self.rho,
            human_transition: &self.tau,
            cas_config: &self.cas_config,
        }
    }

    pub fn state(&self, name: &str) -> StateId {
        self.dm.state_id(name).unwrap()
    }

    pub fn action(&self, name: &str) -> ActionId {
        self.dm.action_id(name).unwrap()
    }

    pub fn set(&self, names: &[&str]) -> LevelSet {
        self.levels.set_of(names).unwrap()
    }

    pub fn level(&self, name: &str) -> Level {
        self.levels.level(name).unwrap()
    }

    /// κ₀ = `at_doors` for `open` at door states, {unsupervised} elsewhere.
    pub fn kappa0(&self, at_doors: &[&str]) -> AutonomyProfile {
        let doors = self.set(at_doors);
        let top = self.set(&["unsupervised"]);
        let open = self.action("open");
        AutonomyProfile::from_fn(&self.dm, &self.levels, |s, a| {
            if a == open && self.dm.feature(s, "kind") == Some("door") {
                doors
            } else {
                top
            }
        })
        .unwrap()
    }

    pub fn estimator(&self) -> Box<dyn FeedbackEstimator + Send> {
        Box::new(
            CountsEstimator::new(&self.dm, &self.levels, &["kind", "color"], 1.0, false).unwrap(),
        )
    }
}

fn parts(dm: DomainModel, tau: HumanTransition, override_effect: OverrideEffect) -> Fixture {
    let levels = Levels::paper();
    Fixture {
        rho: HumanCost::new(&levels, vec![10.0, 2.0, 1.0, 0.0]).unwrap(),
        cas_config: CasConfig {
            weights: CostWeights {
                domain: 1.0,
                autonomy: 1.0,
                human: 1.0,
            },
            override_effect,
            start_level: Level::new(3),
        },
        levels,
        mu: SwitchCost { switch_cost: 0.0 },
        tau,
        dm,
    }
}

fn schema() -> FeatureSchema {
    FeatureSchema::new([
        ("kind", vec!["floor", "door"]),
        ("color", vec!["none", "blue", "red"]),
    ])
    .unwrap()
}

/// s0 → blue door → s2 → red door → g, every transition deterministic, cost 1. `go` moves on
/// floors, `open` passes a door; τ = T.
pub fn two_doors() -> Fixture {
    let mut b = DomainBuilder::new("two-doors", ["go", "open"], schema());
    let floor = [("kind", "floor"), ("color", "none")];
    let s0 = b.add_state("s0", floor).unwrap();
    let blue = b
        .add_state("blue", [("kind", "door"), ("color", "blue")])
        .unwrap();
    let s2 = b.add_state("s2", floor).unwrap();
    let red = b
        .add_state("red", [("kind", "door"), ("color", "red")])
        .unwrap();
    let g = b.add_state("g", floor).unwrap();
    b.add_action(s0, "go", 1.0, [(blue, 1.0)]).unwrap();
    b.add_action(blue, "open", 1.0, [(s2, 1.0)]).unwrap();
    b.add_action(s2, "go", 1.0, [(red, 1.0)]).unwrap();
    b.add_action(red, "open", 1.0, [(g, 1.0)]).unwrap();
    let dm = b.build(s0, [g]).unwrap();
    parts(
        dm,
        HumanTransition::MostLikely,
        OverrideEffect::HumanTakesOver,
    )
}

/// One door: `open` leads to `room` under T, to `side` when the human does it (τ); both are
/// goals. `hall` → door by `go`, so a stop at the door is visible as a repeated door step.
pub fn door_with_tau(override_effect: OverrideEffect) -> Fixture {
    let mut b = DomainBuilder::new("door", ["go", "open"], schema());
    let floor = [("kind", "floor"), ("color", "none")];
    let hall = b.add_state("hall", floor).unwrap();
    let door = b
        .add_state("door", [("kind", "door"), ("color", "blue")])
        .unwrap();
    let room = b.add_state("room", floor).unwrap();
    let side = b.add_state("side", floor).unwrap();
    b.add_action(hall, "go", 1.0, [(door, 1.0)]).unwrap();
    b.add_action(door, "open", 1.0, [(room, 1.0)]).unwrap();
    let dm = b.build(hall, [room, side]).unwrap();
    let tau = HumanTransition::explicit(&dm, |s, a| {
        let r = dm.row_of(s, a).unwrap();
        if s == door {
            vec![(side, 1.0)]
        } else {
            dm.row_successors(r)
                .iter()
                .map(|x| (x.state, x.prob))
                .collect()
        }
    })
    .unwrap();
    parts(dm, tau, override_effect)
}

/// [`door_with_tau`] where the door also has `go`, to `yard` (a goal) at cost 20, so the
/// agent always plans `open` there and a person taking over can choose `go` instead.
pub fn door_with_choice(override_effect: OverrideEffect) -> Fixture {
    let mut b = DomainBuilder::new("door", ["go", "open"], schema());
    let floor = [("kind", "floor"), ("color", "none")];
    let hall = b.add_state("hall", floor).unwrap();
    let door = b
        .add_state("door", [("kind", "door"), ("color", "blue")])
        .unwrap();
    let room = b.add_state("room", floor).unwrap();
    let side = b.add_state("side", floor).unwrap();
    let yard = b.add_state("yard", floor).unwrap();
    b.add_action(hall, "go", 1.0, [(door, 1.0)]).unwrap();
    b.add_action(door, "go", 20.0, [(yard, 1.0)]).unwrap();
    b.add_action(door, "open", 1.0, [(room, 1.0)]).unwrap();
    let dm = b.build(hall, [room, side, yard]).unwrap();
    let open = dm.action_id("open").unwrap();
    let tau = HumanTransition::explicit(&dm, |s, a| {
        let r = dm.row_of(s, a).unwrap();
        if s == door && a == open {
            vec![(side, 1.0)]
        } else {
            dm.row_successors(r)
                .iter()
                .map(|x| (x.state, x.prob))
                .collect()
        }
    })
    .unwrap();
    parts(dm, tau, override_effect)
}

/// A corridor of `n` floor states, `go` moves one step; the last is the goal.
pub fn corridor(n: usize) -> Fixture {
    corridor_with_goals(n, &[n - 1])
}

/// [`corridor`] with the goals at the indices `goals` (the last state must be one of them, so
/// every state reaches a goal).
pub fn corridor_with_goals(n: usize, goals: &[usize]) -> Fixture {
    corridor_costing(n, goals, 1.0)
}

/// [`corridor_with_goals`] where every step costs `cost`.
pub fn corridor_costing(n: usize, goals: &[usize], cost: f64) -> Fixture {
    let mut b = DomainBuilder::new("corridor", ["go", "open"], schema());
    let floor = [("kind", "floor"), ("color", "none")];
    let states: Vec<StateId> = (0..n)
        .map(|i| b.add_state(format!("c{i}"), floor).unwrap())
        .collect();
    for w in states.windows(2) {
        b.add_action(w[0], "go", cost, [(w[1], 1.0)]).unwrap();
    }
    let dm = b
        .build(states[0], goals.iter().map(|&k| states[k]))
        .unwrap();
    parts(
        dm,
        HumanTransition::MostLikely,
        OverrideEffect::HumanTakesOver,
    )
}

pub fn solver() -> SolverConfig {
    SolverConfig::new(Method::IntervalIteration, 1e-9)
}

pub fn config(exploration: Exploration) -> AgentConfig {
    AgentConfig {
        exploration,
        max_steps: 100,
        solver: solver(),
    }
}

/// A human that answers from a script and records every call.
#[derive(Debug, Default)]
pub struct ScriptedHuman {
    /// The signals to give, in order; running out is a test failure.
    pub signals: VecDeque<Signal>,
    /// The answer to every permission request.
    pub permits: bool,
    pub feedback_calls: Vec<(StateId, ActionId, Level, f64)>,
    pub permit_calls: Vec<(StateId, ActionId, Level)>,
    /// The answer to every withdrawal question (asked after each ⊖ or ⊘).
    pub withdraws: bool,
    pub withdraw_calls: Vec<(StateId, ActionId, Level, Signal)>,
    /// The takeovers to give, in order; when they run out the human handles it (τ).
    pub takeovers: VecDeque<Takeover>,
    pub takeover_calls: Vec<(StateId, ActionId, Level, Option<Signal>)>,
}

impl ScriptedHuman {
    pub fn new(signals: impl IntoIterator<Item = Signal>, permits: bool) -> ScriptedHuman {
        ScriptedHuman {
            signals: signals.into_iter().collect(),
            permits,
            ..ScriptedHuman::default()
        }
    }
}

impl Human for ScriptedHuman {
    fn feedback(&mut self, s: StateId, a: ActionId, level: Level, draw: f64) -> Signal {
        self.feedback_calls.push((s, a, level, draw));
        self.signals
            .pop_front()
            .expect("the agent asked for more feedback than scripted")
    }

    fn permit(&mut self, s: StateId, a: ActionId, level: Level) -> bool {
        self.permit_calls.push((s, a, level));
        self.permits
    }

    fn withdraw(&mut self, s: StateId, a: ActionId, level: Level, signal: Signal) -> bool {
        self.withdraw_calls.push((s, a, level, signal));
        self.withdraws
    }

    fn take_over(
        &mut self,
        s: StateId,
        a: ActionId,
        level: Level,
        signal: Option<Signal>,
    ) -> Takeover {
        self.takeover_calls.push((s, a, level, signal));
        self.takeovers.pop_front().unwrap_or(Takeover::HandleIt)
    }
}
