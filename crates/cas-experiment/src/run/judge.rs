//! The level-optimality judge: per episode, whether each CAS state's planned level is one of
//! the optimal levels of χ (Def. 4.3), over the six subsets of `level_optimality.csv`; and χ
//! itself, cached per goal set (shared by the trials) or per trial (under the agent's κ).

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex, OnceLock};

use cas_agent::Plan;
use cas_agent::metrics::{Competence, both, level_optimality, mark_visited, reachable_under};
use cas_agent::{EpisodeLog, World};
use cas_autonomy::AutonomyProfile;
use cas_compose::CasIndex;
use cas_domain::StateId;
use cas_feedback::HumanTruth;
use cas_report::{LevelOptimalityRow, Subset};

/// χ per goal set, shared by the trials (χ does not depend on the start state: the truth CAS is
/// solved over every state).
#[derive(Default)]
pub(super) struct CompetenceCache {
    #[allow(clippy::type_complexity)]
    slots: Mutex<BTreeMap<Vec<StateId>, Arc<OnceLock<Result<Arc<Competence>, String>>>>>,
}

impl CompetenceCache {
    pub(super) fn get(
        &self,
        world: &World,
        truth: &HumanTruth,
        solver: &cas_solver::SolverConfig,
    ) -> Result<Arc<Competence>, String> {
        let goals = world.domain.goals();
        let slot = {
            let mut slots = self.slots.lock().expect("no trial panics holding the lock");
            Arc::clone(slots.entry(goals).or_default())
        };
        slot.get_or_init(|| {
            Competence::compute(world, truth, solver)
                .map(Arc::new)
                .map_err(|e| e.to_string())
        })
        .clone()
    }
}

/// χ of one trial's agent (`CompetenceSpec::AgentKappa`): per goal set, the last κ it was
/// computed for and the result, recomputed when the episode-start κ differs.
#[derive(Default)]
pub(super) struct AgentCompetence {
    #[allow(clippy::type_complexity)]
    slots: BTreeMap<Vec<StateId>, (AutonomyProfile, Arc<Competence>)>,
}

impl AgentCompetence {
    pub(super) fn get(
        &mut self,
        world: &World,
        truth: &HumanTruth,
        kappa: &AutonomyProfile,
        solver: &cas_solver::SolverConfig,
    ) -> Result<Arc<Competence>, String> {
        let goals = world.domain.goals();
        if let Some((k, chi)) = self.slots.get(&goals)
            && k == kappa
        {
            return Ok(Arc::clone(chi));
        }
        let chi = Arc::new(
            Competence::compute_under(world, truth, Some(kappa), solver)
                .map_err(|e| e.to_string())?,
        );
        self.slots.insert(goals, (kappa.clone(), Arc::clone(&chi)));
        Ok(chi)
    }
}

/// Per CAS state of one episode's plan: 0 = no plan action (not counted), 1 = counted, not
/// level-optimal, 2 = level-optimal. Kept so the visited subsets can be judged at the end of
/// the trial, when the set of visited states is known.
pub(super) fn verdicts(plan: &Plan, chi: &Competence) -> Vec<u8> {
    (0..plan.n_states())
        .map(|i| {
            let s_bar = StateId::new(i);
            match plan.action(s_bar) {
                None => 0,
                Some((a, l)) if chi.optimal_levels(s_bar, a).contains(l) => 2,
                Some(_) => 1,
            }
        })
        .collect()
}

/// What `episodes.csv` records of an episode against χ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct EpisodeVerdict {
    /// V̄(s̄₀) under λᴴ: χ's values at the plan's initial state.
    pub(super) competence_cost: f64,
    /// The executed steps whose level is one of χ's optimal levels for their (s̄, a).
    pub(super) steps_at_competence: u64,
}

impl EpisodeVerdict {
    /// The verdict on `log`'s executed steps and start value, against `chi` (computed for the
    /// episode's start κ, as the plan was).
    pub(super) fn of(log: &EpisodeLog, chi: &Competence, n_levels: usize) -> EpisodeVerdict {
        let index = CasIndex::new(n_levels);
        let steps_at_competence = log
            .steps
            .iter()
            .filter(|step| {
                let s_bar = index.state(step.state, step.level_before);
                chi.optimal_levels(s_bar, step.action).contains(step.level)
            })
            .count() as u64;
        EpisodeVerdict {
            competence_cost: chi.values()[log.plan.initial_state.index()],
            steps_at_competence,
        }
    }
}

/// The level-optimal fraction of `subset` from `verdicts` (as `level_optimality`).
pub(super) fn fraction(verdicts: &[u8], subset: &[bool]) -> (Option<f64>, usize) {
    let (mut n, mut good) = (0usize, 0usize);
    for (&v, &on) in verdicts.iter().zip(subset) {
        if on && v > 0 {
            n += 1;
            good += usize::from(v == 2);
        }
    }
    ((n > 0).then(|| good as f64 / n as f64), n)
}
fn lo_row(
    trial: u32,
    episode: u32,
    subset: Subset,
    (f, n): (Option<f64>, usize),
) -> LevelOptimalityRow {
    LevelOptimalityRow {
        trial,
        episode,
        subset,
        fraction: f,
        n_states: n as u64,
    }
}

/// One trial's judge: the subsets known during the episode (all, reachable, obstacles and
/// obstacles reachable) are judged at once; the visited subsets at the end of the trial, when
/// the set of states visited in the whole trial is known (the paper's "during the entire
/// experiment"), from each episode's kept verdicts.
pub(super) struct Judge {
    trial: u32,
    n_levels: usize,
    all: Vec<bool>,
    /// Obstacle states, lifted to CAS states.
    obstacles: Vec<bool>,
    visited: Vec<bool>,
    rows: Vec<[LevelOptimalityRow; 4]>,
    verdicts: Vec<Vec<u8>>,
}

impl Judge {
    /// The judge of trial `trial` over `n_cas` CAS states of `n_levels` levels, with the
    /// obstacle states `obstacles` (CAS states).
    pub(super) fn new(trial: u32, n_levels: usize, obstacles: Vec<bool>) -> Judge {
        let n_cas = obstacles.len();
        Judge {
            trial,
            n_levels,
            all: vec![true; n_cas],
            obstacles,
            visited: vec![false; n_cas],
            rows: Vec::new(),
            verdicts: Vec::new(),
        }
    }

    /// Judges episode `episode`'s plan in `log` against χ.
    pub(super) fn episode(
        &mut self,
        episode: u32,
        world: &World,
        log: &EpisodeLog,
        chi: &Competence,
    ) {
        let trial = self.trial;
        mark_visited(log, self.n_levels, &mut self.visited);
        let reachable = reachable_under(&log.plan, world);
        let obstacle_reachable = both(&reachable, &self.obstacles);
        let judge = |subset, states: &[bool]| {
            lo_row(
                trial,
                episode,
                subset,
                level_optimality(&log.plan, chi, states),
            )
        };
        self.rows.push([
            judge(Subset::All, &self.all),
            judge(Subset::Reachable, &reachable),
            judge(Subset::ObstacleAll, &self.obstacles),
            judge(Subset::ObstacleReachable, &obstacle_reachable),
        ]);
        self.verdicts.push(verdicts(&log.plan, chi));
    }

    /// Every episode's six rows, in `level_optimality.csv`'s order (per episode: all, visited,
    /// reachable, obstacles, obstacles visited, obstacles reachable).
    pub(super) fn finish(self) -> Vec<LevelOptimalityRow> {
        let obstacle_visited = both(&self.visited, &self.obstacles);
        let mut out = Vec::with_capacity(6 * self.rows.len());
        for (episode, (rows, v)) in self.rows.into_iter().zip(&self.verdicts).enumerate() {
            let episode = episode as u32;
            let [all_row, reach_row, obs_all_row, obs_reach_row] = rows;
            out.push(all_row);
            out.push(lo_row(
                self.trial,
                episode,
                Subset::Visited,
                fraction(v, &self.visited),
            ));
            out.push(reach_row);
            out.push(obs_all_row);
            out.push(lo_row(
                self.trial,
                episode,
                Subset::ObstacleVisited,
                fraction(v, &obstacle_visited),
            ));
            out.push(obs_reach_row);
        }
        out
    }
}
