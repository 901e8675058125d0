#![doc = include_str!("../README.md")]
//!
//! # The model
//! A state is a plain cell `(row, col)` (a room's state is named by its letter), a door cell ×
//! heading × {closed, open}, or a crosswalk cell × heading × traffic level. The heading is the
//! direction of the move that entered the cell. Actions, in the authors' order (which is the
//! solvers' tie-breaking order): `south, west, north, east, cross, open, wait`. See
//! `docs/domains.md` ("Campus delivery robot") for the dynamics, the features and every
//! deviation from the authors' code.
//!
//! # Design decisions
//! - All numbers (traffic chain, door success, costs), the region assignment and the hidden
//!   visibilities are data in `domain.ron`; the code only knows what a door and a crosswalk *do*.
//! - Parsing takes a [`SourceFile`], so tests `include_str!` files and errors read
//!   `file:line:col: message`. Semantic problems are located by a small lexer over the text and
//!   reported all at once ([`CampusError::Invalid`]). The only file IO is [`load_dir`].
//! - The domain model is built once (for the file's default task); other tasks are
//!   [`DomainModel::with_task`] retargets of it, so state ids never change between tasks.
//! - Visibility is a *hidden* feature ([`FeatureSchema::with_hidden`]): it is in the model for the
//!   simulated human, and agent-side rules cannot name it.
//!
//! [`FeatureSchema::with_hidden`]: cas_domain::FeatureSchema::with_hidden

mod build;
mod error;
mod locate;
mod schema;
mod validate;

use std::path::Path;

use cas_domain::{DomainError, DomainModel, StateId};

pub use cas_domain::{FileError, SourceFile};
pub use error::CampusError;

/// The domain actions, in id order: the authors' `DIRECTIONS + ['cross', 'open', 'wait']`
/// (pycas-campus.md §2.2), which is also the tie-breaking order of the solvers.
pub const ACTIONS: [&str; 7] = ["south", "west", "north", "east", "cross", "open", "wait"];

/// The largest map accepted, in cells.
pub const MAX_CELLS: usize = 10_000_000;

/// The largest domain model accepted, in states (a door cell has 8, a crosswalk cell 4 per
/// traffic level). Loading a domain directory takes about 1.6 KB per state (the model, κ₀, the
/// simulated human's truth; docs/reliability.md), so the limit keeps a load near 3 GB; a run
/// needs more per trial and is estimated before it starts (`cas_experiment::limits`).
pub const MAX_STATES: usize = 2_000_000;

/// A compass heading: the direction of a move, and of the move that entered a door or
/// crosswalk state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Heading {
    /// Down the map (row + 1).
    South,
    /// Left (column − 1).
    West,
    /// Up the map (row − 1).
    North,
    /// Right (column + 1).
    East,
}

/// The four headings, in action (and state) order.
pub const HEADINGS: [Heading; 4] = [Heading::South, Heading::West, Heading::North, Heading::East];

impl Heading {
    /// The action and feature value name: `south`, `west`, `north` or `east`.
    pub fn name(self) -> &'static str {
        match self {
            Heading::South => "south",
            Heading::West => "west",
            Heading::North => "north",
            Heading::East => "east",
        }
    }

    /// (Δrow, Δcol) of one step.
    pub fn delta(self) -> (isize, isize) {
        match self {
            Heading::South => (1, 0),
            Heading::West => (0, -1),
            Heading::North => (-1, 0),
            Heading::East => (0, 1),
        }
    }

    /// The position in [`HEADINGS`].
    pub fn index(self) -> usize {
        match self {
            Heading::South => 0,
            Heading::West => 1,
            Heading::North => 2,
            Heading::East => 3,
        }
    }
}

/// How well a crosswalk can be seen: the hidden feature `visibility`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Visibility {
    /// Poor visibility: the human approves crossing only without traffic.
    Low,
    /// Good visibility: the human also approves crossing in light traffic.
    High,
}

/// What becomes of an action that cannot change the state (walking into a wall, `open` away from
/// a closed door, `wait` away from a crosswalk, the forward move at a closed door or crosswalk).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Inapplicable {
    /// A self-loop at the action's usual cost: every state offers all seven actions, as in the
    /// authors' code.
    SelfLoop,
    /// Left out of the model.
    Omit,
}

/// A room: a plain state named by its map symbol, usable as a task's start or goal.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Room {
    /// The room's name (its map symbol), also its state name.
    pub name: String,
    /// (row, col), 0-based, row 0 at the top.
    pub cell: (usize, usize),
    /// The region the room lies in.
    pub region: String,
}

/// A door cell.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Door {
    /// (row, col).
    pub cell: (usize, usize),
    /// Its colour (visible to the robot).
    pub color: String,
    /// The region (building) it lies in.
    pub region: String,
}

/// A crosswalk cell.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Crosswalk {
    /// (row, col).
    pub cell: (usize, usize),
    /// Its name: the visible `crosswalk` feature.
    pub name: String,
    /// Its visibility: the hidden `visibility` feature.
    pub visibility: Visibility,
    /// The region (road) it lies in.
    pub region: String,
}

/// The numbers of T, as checked from `domain.ron`.
#[derive(Clone, Debug, PartialEq)]
pub struct Dynamics {
    /// The traffic levels of a crosswalk, in order.
    pub traffic: Vec<String>,
    /// P(traffic level) on stepping onto a crosswalk.
    pub entry_traffic: Vec<f64>,
    /// `wait` on a crosswalk: `wait_traffic[from][to]`.
    pub wait_traffic: Vec<Vec<f64>>,
    /// P(a closed door opens) under `open`.
    pub open_success: f64,
    /// What becomes of actions that cannot change the state.
    pub inapplicable: Inapplicable,
}

/// C(s, a) per action kind; goals are free.
#[derive(Clone, Debug, PartialEq)]
pub struct Costs {
    /// Each of `south`, `west`, `north`, `east`.
    pub r#move: f64,
    /// `cross`.
    pub cross: f64,
    /// `open`.
    pub open: f64,
    /// `wait`.
    pub wait: f64,
}

/// A checked campus map with its dynamics, and its domain model.
#[derive(Clone, Debug)]
pub struct Campus {
    name: String,
    n_rows: usize,
    n_cols: usize,
    rooms: Vec<Room>,
    doors: Vec<Door>,
    crosswalks: Vec<Crosswalk>,
    dynamics: Dynamics,
    costs: Costs,
    task: (String, String),
    model: DomainModel,
    state_cell: Vec<(u32, u32)>,
    cell_start: Vec<u32>,
}

impl Campus {
    /// Parses and checks a `domain.ron`, and builds the domain model of its default task.
    ///
    /// # Errors
    /// [`CampusError::Invalid`] with every problem found, each located in the file: malformed
    /// RON, an unknown field, an unknown map symbol, ragged rows, a walled-in cell, a duplicate
    /// room, a crosswalk without attributes, a cell in no region, probabilities that are not a
    /// distribution, a negative cost, an unknown task room, an absurd map size, or a goal that
    /// cannot be reached from the start.
    pub fn from_sources(domain: &SourceFile) -> Result<Campus, CampusError> {
        let limits = validate::Limits {
            cells: MAX_CELLS,
            states: MAX_STATES,
        };
        Campus::from_sources_limited(domain, limits)
    }

    /// [`Campus::from_sources`] with other size limits (tests use small ones).
    fn from_sources_limited(
        domain: &SourceFile,
        limits: validate::Limits,
    ) -> Result<Campus, CampusError> {
        let world = validate::validate(domain, limits).map_err(CampusError::Invalid)?;
        let loc = locate::Locator::new(domain);
        let built = build::build(&world).map_err(|e| {
            CampusError::Invalid(vec![
                domain.error(format!("cannot build the domain model: {e}")),
            ])
        })?;
        let room_state = |name: &str| {
            let room = world.rooms.iter().find(|r| r.name == name)?;
            let k = room.cell.0 * world.n_cols + room.cell.1;
            Some(StateId::new(built.cell_start[k] as usize))
        };
        // Validation has checked both rooms; this keeps bad input from ever panicking.
        let (Some(start), Some(goal)) = (room_state(&world.task.0), room_state(&world.task.1))
        else {
            return Err(CampusError::Invalid(vec![
                domain.error("the task's rooms are not on the map"),
            ]));
        };
        let model = built.builder.build(start, [goal]).map_err(|e| {
            let task_at = loc.field(None, "task");
            let goal_at = loc.nth_str(loc.field(task_at, "goal"), 0);
            let message = match &e {
                DomainError::Invalid { defects, .. }
                    if defects
                        .iter()
                        .any(|d| d.starts_with("no goal can be reached")) =>
                {
                    format!(
                        "the goal room `{}` cannot be reached from the start room `{}`",
                        world.task.1, world.task.0
                    )
                }
                other => format!("the task is not a valid SSP: {other}"),
            };
            CampusError::Invalid(vec![loc.error(goal_at, message)])
        })?;
        Ok(Campus {
            name: world.name,
            n_rows: world.n_rows,
            n_cols: world.n_cols,
            rooms: world.rooms,
            doors: world.doors,
            crosswalks: world.crosswalks,
            dynamics: world.dynamics,
            costs: world.costs,
            task: world.task,
            model,
            state_cell: built.state_cell,
            cell_start: built.cell_start,
        })
    }

    /// The campus of the bundled `domains/campus/domain.ron`.
    ///
    /// # Errors
    /// None in practice: the bundled file is tested; the `Result` keeps edits to it honest.
    pub fn bundled() -> Result<Campus, CampusError> {
        Campus::from_sources(&SourceFile::new(
            "domains/campus/domain.ron",
            bundled::DOMAIN,
        ))
    }

    /// The model's name (`name` in the file).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// (rows, columns) of the map.
    pub fn map_size(&self) -> (usize, usize) {
        (self.n_rows, self.n_cols)
    }

    /// The rooms, in map order (row-major).
    pub fn rooms(&self) -> &[Room] {
        &self.rooms
    }

    /// The doors, in map order.
    pub fn doors(&self) -> &[Door] {
        &self.doors
    }

    /// The crosswalks, in map order.
    pub fn crosswalks(&self) -> &[Crosswalk] {
        &self.crosswalks
    }

    /// The checked dynamics numbers.
    pub fn dynamics(&self) -> &Dynamics {
        &self.dynamics
    }

    /// The checked costs.
    pub fn costs(&self) -> &Costs {
        &self.costs
    }

    /// The file's default task: (start room, goal room).
    pub fn task(&self) -> (&str, &str) {
        (&self.task.0, &self.task.1)
    }

    /// The domain model of the default task.
    pub fn model(&self) -> &DomainModel {
        &self.model
    }

    /// The domain model of the task `start_room` → `goal_room` (same states and ids as
    /// [`Campus::model`]).
    ///
    /// # Errors
    /// [`CampusError::UnknownRoom`] for a name that is not a room; [`CampusError::Task`] if the
    /// goal cannot be reached from the start.
    pub fn domain_model(
        &self,
        start_room: &str,
        goal_room: &str,
    ) -> Result<DomainModel, CampusError> {
        let start = self.known_room(start_room)?;
        let goal = self.known_room(goal_room)?;
        self.model
            .with_task(start, [goal])
            .map_err(|source| CampusError::Task {
                start: start_room.to_string(),
                goal: goal_room.to_string(),
                source,
            })
    }

    fn known_room(&self, name: &str) -> Result<StateId, CampusError> {
        self.room_state(name)
            .ok_or_else(|| CampusError::UnknownRoom {
                room: name.to_string(),
                known: validate::sorted_names(self.rooms.iter().map(|r| r.name.as_str())),
            })
    }

    /// The state of room `name`.
    pub fn room_state(&self, name: &str) -> Option<StateId> {
        let room = self.rooms.iter().find(|r| r.name == name)?;
        self.states_at(room.cell.0, room.cell.1).next()
    }

    /// The map cell (row, col) of state `s`, or `None` if `s` is out of range.
    pub fn cell_of(&self, s: StateId) -> Option<(usize, usize)> {
        self.state_cell
            .get(s.index())
            .map(|&(r, c)| (r as usize, c as usize))
    }

    /// The states located at (row, col), in id order (none for a blocked or off-map cell): one
    /// for a plain cell or room, 8 for a door (heading-major, closed before open), 4 × the number
    /// of traffic levels for a crosswalk (heading-major).
    pub fn states_at(&self, row: usize, col: usize) -> impl Iterator<Item = StateId> + use<> {
        let range = if row < self.n_rows && col < self.n_cols {
            let k = row * self.n_cols + col;
            self.cell_start[k] as usize..self.cell_start[k + 1] as usize
        } else {
            0..0
        };
        range.map(StateId::new)
    }

    /// Every ordered pair of distinct rooms (start, goal) such that no policy reaches the goal
    /// from the start; empty when every task over the rooms is solvable.
    pub fn unreachable_pairs(&self) -> Vec<(String, String)> {
        let mut out = Vec::new();
        for goal in &self.rooms {
            let g = self.room_state(&goal.name).expect("a room has a state");
            // Starting at the goal itself is always a valid task.
            let model = self
                .model
                .with_task(g, [g])
                .expect("a task that starts at its goal is valid");
            let reaches = cas_ssp::can_reach_goal(&model);
            for start in &self.rooms {
                let s = self.room_state(&start.name).expect("a room has a state");
                if s != g && !reaches[s.index()] {
                    out.push((start.name.clone(), goal.name.clone()));
                }
            }
        }
        out
    }
}

/// Reads `dir/domain.ron` (the campus world) and checks it: the crate's only file IO.
///
/// # Errors
/// [`CampusError::Io`] if the file cannot be read, else as [`Campus::from_sources`].
pub fn load_dir(dir: impl AsRef<Path>) -> Result<Campus, CampusError> {
    let path = dir.as_ref().join("domain.ron");
    let text = std::fs::read_to_string(&path).map_err(|source| CampusError::Io {
        path: path.clone(),
        source,
    })?;
    Campus::from_sources(&SourceFile::new(path.display().to_string(), text))
}

/// The bundled `domains/campus/` files, compiled in, so tests and examples need no file IO.
pub mod bundled {
    /// `domain.ron`: the map, the dynamics and the default task (this crate's format).
    pub const DOMAIN: &str = include_str!("../../../domains/campus/domain.ron");
    /// `levels.ron`: ℒ, adjacency and μ (format owned by `cas-autonomy`).
    pub const LEVELS: &str = include_str!("../../../domains/campus/levels.ron");
    /// `kappa.ron`: the paper's κ₀, {none, verified} for every action in an obstacle state
    /// (format owned by `cas-autonomy`).
    pub const KAPPA: &str = include_str!("../../../domains/campus/kappa.ron");
    /// `kappa-authors.ron`: the authors' code's κ₀, {none, verified} only for `cross` on a
    /// crosswalk and `open` at a closed door.
    pub const KAPPA_AUTHORS: &str = include_str!("../../../domains/campus/kappa-authors.ron");
    /// `feedback.ron`: ρ, the λ̂ estimator and τ (format owned by `cas-feedback`).
    pub const FEEDBACK: &str = include_str!("../../../domains/campus/feedback.ron");
    /// `cas.ron`: cost weights, override semantics and start level (format owned by
    /// `cas-compose`).
    pub const CAS: &str = include_str!("../../../domains/campus/cas.ron");
    /// `human.ron`: the simulated human λᴴ, κᴴ, ε (format owned by `cas-feedback`).
    pub const HUMAN: &str = include_str!("../../../domains/campus/human.ron");

    /// Every bundled file as (file name, text): the six of a domain directory plus the
    /// alternative κ₀.
    pub const FILES: [(&str, &str); 7] = [
        ("domain.ron", DOMAIN),
        ("levels.ron", LEVELS),
        ("kappa.ron", KAPPA),
        ("kappa-authors.ron", KAPPA_AUTHORS),
        ("feedback.ron", FEEDBACK),
        ("cas.ron", CAS),
        ("human.ron", HUMAN),
    ];
}

#[cfg(test)]
mod tests;
