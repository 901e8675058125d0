//! [`TaskDomain`]: what the runner, `cas inspect`/`solve`/`operate` and the report need of a
//! task domain, as a trait object; and the registry of the kinds a `domain.ron` may name
//! ([`DomainKind`]; [`kinds`] lists them, [`register`] adds a downstream crate's own).
//!
//! The runner asks a domain for its base model (every task model has the same states, ids and
//! rows), the model of each episode's task, its own takeover τ (if it has one), the simulated
//! human's truth, and, for plots and the operator, a state's grid cell and a picture of the
//! world. The campus ([`cas_campus::Campus`]), the AV ([`cas_av::AvPassing`]) and the generic
//! domain written out in RON ([`cas_generic::Generic`]) implement it; a downstream crate
//! implements it for its own domain and registers a [`DomainKind`] for it (docs/own-kind.md).

mod av;
mod campus;
mod generic;
mod registry;

pub use registry::{MAX_NAME_LEN, RegisterError, is_built_in, kind, kinds, register};

pub use cas_av::AvPassing;
pub use cas_campus::Campus;
pub use cas_generic::Generic;

use std::any::Any;
use std::fmt;
use std::sync::Arc;

use cas_autonomy::Levels;
use cas_domain::{ActionId, DomainModel, FileError, SourceFile, StateId};
use cas_feedback::HumanTruth;
use rand::rngs::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// How an episode's task is chosen (an experiment spec's `task`); which ones a domain takes is
/// its [`TaskDomain::tasks`].
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum TaskSpec {
    /// Campus: always from room `start` to room `goal`.
    Fixed {
        /// The start room.
        start: String,
        /// The goal room.
        goal: String,
    },
    /// Campus: start ≠ goal drawn uniformly over the rooms, every episode.
    RandomRooms,
    /// AV: always at this location.
    Location(String),
    /// AV: a location drawn uniformly, every episode.
    RandomLocation,
    /// Generic: the domain's own task, a start drawn uniformly from `domain.ron`'s `start`
    /// set (the one start, if it lists one) to its `goal` set, every episode. A registered
    /// kind may take it for its own task too.
    DomainTask,
}

impl TaskSpec {
    /// Every variant's [`TaskSpec::name`], in declaration order: the tasks a
    /// [`DomainKind`] may list.
    pub const NAMES: [&'static str; 5] = [
        "Fixed",
        "RandomRooms",
        "Location",
        "RandomLocation",
        "DomainTask",
    ];

    /// The variant's name as a spec file spells it (`Fixed`, `RandomRooms`, …).
    pub fn name(&self) -> &'static str {
        match self {
            TaskSpec::Fixed { .. } => "Fixed",
            TaskSpec::RandomRooms => "RandomRooms",
            TaskSpec::Location(_) => "Location",
            TaskSpec::RandomLocation => "RandomLocation",
            TaskSpec::DomainTask => "DomainTask",
        }
    }
}

/// One episode's task, drawn by [`TaskDomain::draw_task`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Task {
    /// The start's name for `episodes.csv` (campus: the room; AV: the start state).
    pub start: String,
    /// The goal's name for `episodes.csv` (campus: the room; AV: the location's goal state).
    pub goal: String,
    /// The domain's own name of the task, if it has one (AV: the location).
    pub name: Option<String>,
    /// Tasks with the same key have the same model (the runner builds it once).
    pub key: (usize, usize),
}

/// The task a person asks `cas operate` for: `--start`, `--goal`, `--location`.
#[derive(Clone, Copy, Debug, Default)]
pub struct TaskChoice<'a> {
    /// `--start` (campus: a room; generic: one of the start states).
    pub start: Option<&'a str>,
    /// `--goal` (campus).
    pub goal: Option<&'a str>,
    /// `--location` (AV).
    pub location: Option<&'a str>,
}

/// How the operator draws a domain's world in its left pane.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Picture {
    /// A grid map: one character per cell (`#` not a state, `.` free, and the domain's own
    /// symbols); the agent, its trail and the goal are drawn over it at
    /// [`TaskDomain::cell_of`].
    Map(Vec<Vec<char>>),
    /// A text scene per state ([`TaskDomain::scene`]), `width` columns wide, under `title`.
    Scene {
        /// The pane's title.
        title: &'static str,
        /// The scene's width in columns.
        width: u16,
    },
    /// No picture of its own: the operator lists the states of the task model, each with its
    /// name and feature values, the agent's, the goals and the visited ones marked.
    Text,
}

/// A domain's own takeover τ: the successors of `(s, a)` when a human takes over
/// ([`cas_feedback::DomainTakeover`] borrows one).
pub type Takeover<'a> = Box<dyn Fn(StateId, ActionId) -> Vec<(StateId, f64)> + 'a>;

/// A kind's loader: `domain.ron` into the domain, or every problem of the file, located.
pub type Loader = fn(&SourceFile) -> Result<Arc<dyn TaskDomain>, Vec<FileError>>;

/// A task domain: the world a CAS acts in, loaded from a domain directory's `domain.ron`.
pub trait TaskDomain: fmt::Debug + Send + Sync + Any {
    /// The kind, as `domain.ron`'s `kind` names it (`campus`, `av-passing`, `generic`).
    fn kind(&self) -> &'static str;

    /// The domain model of the file's default task. Every task model of the domain has the
    /// same states, ids and rows, so κ₀, λ̂, ρ and the human's truth are built on this one.
    fn base_model(&self) -> &DomainModel;

    /// The spec tasks ([`TaskSpec::name`]) this domain takes.
    fn tasks(&self) -> &'static [&'static str];

    /// Whether `task` (one of [`TaskDomain::tasks`]) fits this domain's rooms, locations, ….
    ///
    /// # Errors
    /// What does not fit, for a message located at the spec's `task`.
    fn check_task(&self, task: &TaskSpec) -> Result<(), String>;

    /// Draws an episode's task as `task` says (the draws come from `rng`, the trial's task
    /// stream).
    ///
    /// # Errors
    /// A task this domain does not take, or a name it does not have (a spec checked by
    /// [`TaskDomain::check_task`] has neither).
    fn draw_task(&self, task: &TaskSpec, rng: &mut ChaCha8Rng) -> Result<Task, String>;

    /// The domain model of `task`.
    ///
    /// # Errors
    /// A task whose start, goal or name the domain does not have.
    fn task_model(&self, task: &Task) -> Result<DomainModel, String>;

    /// The model and a label (`start → goal`, the location) of the task `cas operate` runs:
    /// the person's `choice`, else the spec's `spec_task`, else the file's default.
    ///
    /// # Errors
    /// A choice this domain does not take, or names it does not have.
    fn session_task(
        &self,
        spec_task: Option<&TaskSpec>,
        choice: &TaskChoice<'_>,
    ) -> Result<(DomainModel, String), String>;

    /// The domain's own takeover τ (what a human who takes over does), which `feedback.ron`
    /// may select with `human_transition: DomainTakeover`; `None` if it has none.
    fn takeover(&self) -> Option<Takeover<'_>> {
        None
    }

    /// The simulated human's truth from `human.ron`, on the base model.
    ///
    /// # Errors
    /// Every problem of the file, located.
    fn load_truth(&self, src: &SourceFile, levels: &Levels) -> Result<HumanTruth, Vec<FileError>> {
        HumanTruth::load(src, self.base_model(), levels)
    }

    /// The grid cell `(row, col)` of state `s`, for `policy.csv` and the plots; `None` where
    /// the domain has no grid.
    fn cell_of(&self, _s: StateId) -> Option<(u32, u32)> {
        None
    }

    /// How the operator draws the world.
    fn picture(&self) -> Picture;

    /// The text scene of state `s` ([`Picture::Scene`]); `None` for a map.
    fn scene(&self, _s: StateId) -> Option<String> {
        None
    }

    /// What the domain's own characters in its [`Picture`] mean, as (glyph, meaning) pairs,
    /// for the operator's legend (the operator adds the marks it draws over a map itself).
    /// The default: none.
    fn legend(&self) -> Vec<(&'static str, &'static str)> {
        Vec::new()
    }

    /// Files the domain was loaded from besides the six of its directory (a generic domain's
    /// Storm/PRISM model files), each as its path relative to the directory and its bytes as
    /// read, so that a run directory's `inputs/domain/` holds every file needed to run it
    /// again. The default: none.
    fn input_files(&self) -> Vec<(std::path::PathBuf, Vec<u8>)> {
        Vec::new()
    }

    /// The domain as [`Any`], for callers that know its concrete type
    /// ([`crate::DomainBundle::domain_as`]).
    fn as_any(&self) -> &dyn Any;
}

/// A kind of domain a `domain.ron` may name with `kind: "…"`, and how it is loaded: one of the
/// built-in kinds, or one a downstream crate adds with [`register`].
#[derive(Clone, Copy)]
pub struct DomainKind {
    /// The name `kind` gives.
    pub name: &'static str,
    /// What the kind is, in one line (`cas list`).
    pub description: &'static str,
    /// The spec tasks it takes (for the message of a task that fits no kind).
    pub tasks: &'static [&'static str],
    /// Its loader: every problem of the file, located.
    pub load: Loader,
    /// The bundled domain directory of this kind: its label and its files (name, text), for
    /// [`crate::DomainBundle::bundled`] and `cas new DIR --from NAME`. A registered kind's
    /// must hold the six [`crate::bundle::DOMAIN_FILES`] and an experiment spec
    /// [`crate::scaffold::SPEC_FILE`] whose `domain` is `"."` ([`register`] checks).
    pub bundled: Option<(&'static str, &'static [(&'static str, &'static str)])>,
}

impl fmt::Debug for DomainKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("DomainKind")
            .field("name", &self.name)
            .field("tasks", &self.tasks)
            .finish_non_exhaustive()
    }
}

/// A loader's error that names no location, placed at the start of `src`'s file.
fn unlocated(src: &SourceFile, located: &[FileError], message: String) -> Vec<FileError> {
    if located.is_empty() {
        vec![src.error(message)]
    } else {
        located.to_vec()
    }
}

#[cfg(test)]
mod tests {
    use cas_domain::Ssp;
    use rand::SeedableRng;

    use super::*;
    use crate::DomainBundle;

    #[test]
    fn every_kind_loads_its_bundled_directory_and_names_itself() {
        for k in kinds().iter().filter(|k| is_built_in(k.name)) {
            assert!(k.bundled.is_some(), "every built-in kind is bundled");
            let bundle = DomainBundle::bundled(k.name, "kappa.ron").unwrap();
            assert_eq!(bundle.domain.kind(), k.name);
            assert_eq!(bundle.domain.tasks(), k.tasks);
            assert!(kind(k.name).is_some_and(|found| found.name == k.name));
        }
        assert!(kind("gridworld").is_none());
    }

    #[test]
    fn the_task_names_are_the_variants_names() {
        let variants = [
            TaskSpec::Fixed {
                start: "a".into(),
                goal: "b".into(),
            },
            TaskSpec::RandomRooms,
            TaskSpec::Location("x".into()),
            TaskSpec::RandomLocation,
            TaskSpec::DomainTask,
        ];
        assert_eq!(variants.map(|t| t.name()), TaskSpec::NAMES);
    }

    #[test]
    fn a_task_of_another_kind_is_an_error_not_a_panic() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let campus = DomainBundle::bundled_campus().unwrap();
        let av = DomainBundle::bundled_av().unwrap();
        let location = TaskSpec::Location("nowhere".into());
        assert!(campus.domain.draw_task(&location, &mut rng).is_err());
        assert!(campus.domain.check_task(&location).is_err());
        let e = av.domain.draw_task(&location, &mut rng).unwrap_err();
        assert!(e.contains("nowhere"), "{e}");
        assert!(
            av.domain
                .draw_task(&TaskSpec::RandomRooms, &mut rng)
                .is_err()
        );
        let task = av
            .domain
            .draw_task(&TaskSpec::RandomLocation, &mut rng)
            .unwrap();
        let dm = av.domain.task_model(&task).unwrap();
        assert_eq!(dm.n_states(), av.base_model().n_states());
        let nameless = Task { name: None, ..task };
        assert!(av.domain.task_model(&nameless).is_err());
    }

    #[test]
    fn the_pictures_are_the_campus_map_and_the_av_road() {
        let campus = DomainBundle::bundled_campus().unwrap();
        let Picture::Map(grid) = campus.domain.picture() else {
            panic!("the campus has a map")
        };
        assert_eq!((grid.len(), grid[0].len()), (34, 26));
        let s = campus.base_model().initial_state();
        let (r, c) = campus.domain.cell_of(s).unwrap();
        assert_ne!(
            grid[r as usize][c as usize], '#',
            "a state is not on a blocked cell"
        );
        assert_eq!(campus.domain.scene(s), None);
        let av = DomainBundle::bundled_av().unwrap();
        assert!(matches!(av.domain.picture(), Picture::Scene { .. }));
        let s = av.base_model().initial_state();
        assert_eq!(av.domain.cell_of(s), None);
        assert!(av.domain.scene(s).is_some_and(|text| !text.is_empty()));
    }
}
