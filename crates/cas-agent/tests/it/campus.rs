//! The bundled campus domain (single task d → s): a smoke run, determinism, χ at doors, the
//! obstacle-state count.

use cas_agent::metrics::{
    Competence, cas_states, level_optimality, mark_visited, obstacle_states, reachable_under,
};
use cas_agent::{
    Agent, AgentConfig, EpisodeLog, Exploration, FeedbackLog, GatedScope, WarmStart, World,
    estimator_for, warm_start,
};
use cas_autonomy::{AutonomyProfile, KappaClasses, KappaRules, LevelsConfig};
use cas_campus::{Campus, bundled};
use cas_compose::CasConfig;
use cas_domain::{DomainModel, SourceFile, StateId};
use cas_feedback::FeedbackEstimator;
use cas_feedback::{FeedbackConfig, HumanTruth};
use cas_solver::{Method, SolverConfig};
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;

/// The bundled campus files, loaded.
pub struct Setup {
    pub campus: Campus,
    pub dm: DomainModel,
    pub levels: LevelsConfig,
    pub rules: KappaRules,
    pub feedback: FeedbackConfig,
    pub cas: CasConfig,
    pub truth: HumanTruth,
}

impl Setup {
    pub fn new() -> Setup {
        let campus = Campus::bundled().unwrap();
        let dm = campus.model().clone();
        let levels = LevelsConfig::load(&SourceFile::new("levels.ron", bundled::LEVELS)).unwrap();
        let l = &levels.levels;
        let rules =
            KappaRules::load(&SourceFile::new("kappa.ron", bundled::KAPPA), &dm, l).unwrap();
        let feedback =
            FeedbackConfig::load(&SourceFile::new("feedback.ron", bundled::FEEDBACK), &dm, l)
                .unwrap();
        let cas = CasConfig::load(&SourceFile::new("cas.ron", bundled::CAS), l).unwrap();
        let truth =
            HumanTruth::load(&SourceFile::new("human.ron", bundled::HUMAN), &dm, l).unwrap();
        Setup {
            campus,
            dm,
            levels,
            rules,
            feedback,
            cas,
            truth,
        }
    }

    pub fn world(&self) -> World<'_> {
        World {
            domain: &self.dm,
            levels: &self.levels.levels,
            autonomy_cost: &self.levels.autonomy_cost,
            human_cost: &self.feedback.human_cost,
            human_transition: &self.feedback.human_transition,
            cas_config: &self.cas,
        }
    }

    pub fn kappa0(&self) -> AutonomyProfile {
        self.rules.profile(&self.dm, &self.levels.levels)
    }

    /// A fresh κ₀ and λ̂ estimator warm-started from `log` (κ updates by row, no
    /// generalisation), with what the warm start read.
    pub fn warm_started(
        &self,
        log: &FeedbackLog,
    ) -> (WarmStart, AutonomyProfile, Box<dyn FeedbackEstimator>) {
        let mut kappa = self.kappa0();
        let mut estimator = estimator_for(&self.feedback, &self.dm, &self.levels.levels).unwrap();
        let classes = KappaClasses::singletons(self.dm.n_rows());
        let warm = warm_start(
            log,
            &self.dm,
            &self.levels.levels,
            &mut kappa,
            &classes,
            estimator.as_mut(),
        )
        .unwrap();
        (warm, kappa, estimator)
    }

    pub fn agent(&self, exploration: Exploration) -> Agent {
        let estimator = estimator_for(&self.feedback, &self.dm, &self.levels.levels).unwrap();
        Agent::new(
            self.kappa0(),
            estimator,
            AgentConfig {
                exploration,
                max_steps: 1000,
                solver: solver(),
            },
        )
    }
}

pub fn solver() -> SolverConfig {
    SolverConfig::new(Method::IntervalIteration, 1e-6)
}

fn run(setup: &Setup, exploration: Exploration, episodes: usize, seed: u64) -> Vec<EpisodeLog> {
    let mut agent = setup.agent(exploration);
    let mut human = setup.truth.clone();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let world = setup.world();
    (0..episodes)
        .map(|_| agent.run_episode(&world, &mut human, &mut rng).unwrap())
        .collect()
}

#[test]
fn a_short_campus_run_completes_with_finite_costs_and_signals() {
    let setup = Setup::new();
    let logs = run(
        &setup,
        Exploration::Gated {
            temperature: 1.0,
            scope: GatedScope::NewLevels,
        },
        5,
        0,
    );
    for log in &logs {
        assert!(!log.truncated);
        assert!(log.expected_cost.is_finite() && log.expected_cost > 0.0);
        assert!(log.realised_cost.is_finite() && log.realised_cost > 0.0);
        let sum: f64 = log.steps.iter().map(|s| s.cost).sum();
        assert!((sum - log.realised_cost).abs() < 1e-9);
        // The run starts at d and ends at s.
        assert_eq!(log.steps[0].state, setup.campus.room_state("d").unwrap());
        assert_eq!(
            log.steps.last().unwrap().next_state,
            setup.campus.room_state("s").unwrap()
        );
    }
    // The first plan asks at every door and crosswalk on its way (κ₀ = {none, verified}).
    assert!(logs[0].signals().count() > 0);
    let n_signals: usize = logs.iter().map(|l| l.signals().count()).sum();
    assert!(n_signals >= 5, "{n_signals} signals in 5 episodes");
}

#[test]
fn campus_runs_are_deterministic_per_seed() {
    let setup = Setup::new();
    for exploration in [
        Exploration::Gated {
            temperature: 1.0,
            scope: GatedScope::NewLevels,
        },
        Exploration::Authors(cas_agent::AuthorsKappaUpdate::be73f50()),
    ] {
        let a = run(&setup, exploration.clone(), 3, 42);
        assert_eq!(a, run(&setup, exploration.clone(), 3, 42));
        assert_ne!(a, run(&setup, exploration, 3, 43));
    }
}

#[test]
fn campus_competence_at_doors_follows_the_human() {
    let setup = Setup::new();
    let world = setup.world();
    let levels = &setup.levels.levels;
    let chi = Competence::compute(&world, &setup.truth, &solver()).unwrap();
    let open = setup.dm.action_id("open").unwrap();
    let index = cas_compose::CasIndex::new(levels.len());
    let closed_states = |cell: (usize, usize)| -> Vec<StateId> {
        setup
            .campus
            .states_at(cell.0, cell.1)
            .filter(|&s| setup.dm.feature(s, "door") == Some("closed"))
            .collect()
    };
    let (mut n_blue, mut n_red_opened, mut n_red_elsewhere) = (0, 0, 0);
    for door in setup.campus.doors() {
        for s in closed_states(door.cell) {
            for prev in levels.iter() {
                let s_bar = index.state(s, prev);
                let chi_open = chi.level(s_bar, open);
                if door.region == "b1" && door.color == "blue" {
                    n_blue += 1;
                    assert_eq!(chi_open, levels.level("unsupervised"), "{door:?}");
                }
                if door.color != "red" {
                    continue;
                }
                // Where an agent that knows the human opens a red door, the human does it.
                let opens = chi.optimal_action(s_bar).is_some_and(|(a, _)| a == open);
                if opens {
                    n_red_opened += 1;
                    assert_eq!(chi_open, levels.level("none"), "{door:?} {s_bar:?}");
                    assert_eq!(
                        chi.optimal_action(s_bar).map(|(_, l)| l),
                        levels.level("none")
                    );
                } else if chi_open != levels.level("none") {
                    // Where opening is not worth it, χ(open) = verified: asking costs 3 and is
                    // refused (the agent stays), cheaper than paying 11 for a door it does not
                    // need. Definition 4.3 judges every action, useful or not.
                    assert_eq!(chi_open, levels.level("verified"), "{door:?} {s_bar:?}");
                    n_red_elsewhere += 1;
                }
            }
        }
    }
    assert!(n_blue > 0 && n_red_opened > 0 && n_red_elsewhere > 0);
    // The optimal cost of the whole human-agent system from s̄₀ is finite.
    assert!(chi.optimal_cost().is_finite());
}

#[test]
fn the_authors_all_states_denominator_is_224_on_the_campus_map() {
    let setup = Setup::new();
    let mask = obstacle_states(&setup.dm, &setup.rules);
    assert_eq!(mask.iter().filter(|&&on| on).count(), 224);
}

#[test]
fn campus_level_optimality_is_defined_on_every_subset() {
    let setup = Setup::new();
    let world = setup.world();
    let n_levels = setup.levels.levels.len();
    let chi = Competence::compute(&world, &setup.truth, &solver()).unwrap();
    let logs = run(
        &setup,
        Exploration::Gated {
            temperature: 1.0,
            scope: GatedScope::NewLevels,
        },
        3,
        7,
    );
    let obstacles = cas_states(&obstacle_states(&setup.dm, &setup.rules), n_levels);
    let all = vec![true; obstacles.len()];
    let mut visited = vec![false; obstacles.len()];
    for log in &logs {
        mark_visited(log, n_levels, &mut visited);
    }
    for log in &logs {
        let reach = reachable_under(&log.plan, &world);
        assert!(reach[log.plan.initial_state.index()]);
        for subset in [&all, &visited, &reach, &obstacles] {
            let (fraction, n) = level_optimality(&log.plan, &chi, subset);
            let fraction = fraction.unwrap();
            assert!(n > 0 && (0.0..=1.0).contains(&fraction));
        }
        // 224 obstacle states × 4 levels, all with a plan action.
        assert_eq!(level_optimality(&log.plan, &chi, &obstacles).1, 896);
    }
    // The first plan asks at κ₀ = {none, verified} where χ = unsupervised: not level-optimal.
    let (first, _) = level_optimality(&logs[0].plan, &chi, &reachable_under(&logs[0].plan, &world));
    assert!(first.unwrap() < 1.0);
}
