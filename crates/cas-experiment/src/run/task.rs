//! An episode's task: drawn from the spec's task kind, and its domain model.

use cas_domain::DomainModel;
use rand::RngExt;
use rand::rngs::ChaCha8Rng;

use crate::bundle::{Domain, DomainBundle};
use crate::spec::TaskSpec;

/// One episode's task.
pub(super) struct Task {
    /// The start name for `episodes.csv` (campus: the room; AV: the start state).
    pub(super) start: String,
    /// The goal name for `episodes.csv` (campus: the room; AV: the location's goal state).
    pub(super) goal: String,
    /// The AV location.
    pub(super) location: Option<String>,
    /// The same key, the same model.
    pub(super) key: (usize, usize),
}

/// Draws the next episode's task as the spec says.
pub(super) fn draw_task(bundle: &DomainBundle, task: &TaskSpec, rng: &mut ChaCha8Rng) -> Task {
    let at = |av: &cas_av::AvPassing, k: usize| {
        let loc = &av.locations()[k];
        let dm = av.domain_model();
        Task {
            start: dm.state_name(loc.start()).to_string(),
            goal: dm.state_name(loc.passed()).to_string(),
            location: Some(loc.name().to_string()),
            key: (k, 0),
        }
    };
    match (task, &bundle.domain) {
        (TaskSpec::Fixed { start, goal }, _) => Task {
            start: start.clone(),
            goal: goal.clone(),
            location: None,
            key: (0, 0),
        },
        (TaskSpec::RandomRooms, Domain::Campus(c)) => {
            let n = c.rooms().len();
            let s = rng.random_range(0..n);
            let mut g = rng.random_range(0..n - 1);
            if g >= s {
                g += 1;
            }
            Task {
                start: c.rooms()[s].name.clone(),
                goal: c.rooms()[g].name.clone(),
                location: None,
                key: (s, g),
            }
        }
        (TaskSpec::Location(name), Domain::Av(av)) => {
            let k = av
                .locations()
                .iter()
                .position(|l| l.name() == name)
                .expect("the spec's location was checked against the domain");
            at(av, k)
        }
        (TaskSpec::RandomLocation, Domain::Av(av)) => {
            let k = rng.random_range(0..av.locations().len());
            at(av, k)
        }
        _ => unreachable!("the spec's task was checked against the domain"),
    }
}

/// The task's domain model.
pub(super) fn task_model(bundle: &DomainBundle, task: &Task) -> Result<DomainModel, String> {
    match (&bundle.domain, &task.location) {
        (Domain::Campus(c), _) => c
            .domain_model(&task.start, &task.goal)
            .map_err(|e| e.to_string()),
        (Domain::Av(av), Some(loc)) => av.model_for(loc).map_err(|e| e.to_string()),
        (Domain::Av(_), None) => Err("an AV task needs a location".into()),
    }
}
