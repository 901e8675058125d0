#![doc = include_str!("../README.md")]
//!
//! # The model
//! One [`DomainModel`] holds every location of `domain.ron` (disconnected copies of the same
//! road, differing in their traffic numbers and obstacle), so a CAS built on it sees all
//! locations at once and a feedback estimator whose key leaves out `location` visibly
//! generalises across them. Its initial state is the first location's start; [`AvPassing::model_for`]
//! retargets it to another location's start (the experiment draws one per episode).
//!
//! Features, in schema order ([`FEATURES`]): `location`, `obstacle` (a property of the
//! location), `position` (behind, edged, the lane positions, passed, crashed), `oncoming`
//! (unseen, clear, the vehicle distances), `priority` (`yes`: the oncoming vehicle has stopped
//! and waits for the AV) and `trailing` (`yes`: a rear vehicle has filled the space behind the
//! AV, which can no longer reverse). No feature is hidden.
//!
//! States, per location in file order: behind (oncoming unseen) without and with a rear
//! vehicle; then for edged and each lane position, every in-view situation (clear, each
//! distance, the waiting variant right after `waits_at`) without and with a rear vehicle;
//! then the goal `passed` and the dead end `crashed`, one each (their other features are fixed:
//! clear/no/no and `hits_at`/no/no).
//!
//! Dynamics and every number: `docs/domains.md`, "AV obstacle passing".
//!
//! # Design decisions
//! - All numbers (costs, value lists, traffic, obstacle speeds, rear-fill rates) are data in
//!   `domain.ron`; the code fixes only the structure (which position is the start, which the
//!   lane, what each action does).
//! - The crash is a dead end that costs `costs.crash` once and then ends the episode at the
//!   goal, as in the authors' code, so every state can reach the goal and the SSP is proper.
//!   Validation also demands that each location's goal be reachable *without* crashing.
//! - Errors in `domain.ron` are all collected and each names `file:line:col`.

mod locate;
mod road;
mod scene;
mod spec;

use std::collections::HashMap;
use std::path::Path;

use cas_domain::{DomainBuilder, DomainError, DomainModel, FeatureSchema, FileError, SourceFile};
use cas_ssp::{ActionId, StateId};

pub use road::{ACTIONS, Action, FEATURES, NO_YES, Oncoming, Position, RoadState};
pub use spec::{
    LocationSpec, MAX_DISTANCES, MAX_LANE_POSITIONS, MAX_LOCATIONS, MAX_OBSTACLES, Obstacle, Spec,
    Takeover,
};

/// The domain files shipped in `domains/av-passing/`, compiled in.
pub mod bundled {
    use cas_domain::SourceFile;

    /// `domain.ron`: the road, traffic and locations (parsed by this crate).
    pub const DOMAIN: &str = include_str!("../../../domains/av-passing/domain.ron");
    /// `levels.ron`: the four levels (parsed by `cas-autonomy`).
    pub const LEVELS: &str = include_str!("../../../domains/av-passing/levels.ron");
    /// `kappa.ron`: κ₀ (parsed by `cas-autonomy`).
    pub const KAPPA: &str = include_str!("../../../domains/av-passing/kappa.ron");
    /// `feedback.ron`: Σ's estimator, ρ, τ (parsed by `cas-feedback`).
    pub const FEEDBACK: &str = include_str!("../../../domains/av-passing/feedback.ron");
    /// `cas.ron`: cost weights, override semantics, start level (parsed by `cas-compose`).
    pub const CAS: &str = include_str!("../../../domains/av-passing/cas.ron");
    /// `human.ron`: the simulated human authority (parsed by `cas-feedback`).
    pub const HUMAN: &str = include_str!("../../../domains/av-passing/human.ron");

    /// Every bundled file as (file name, text).
    pub const FILES: [(&str, &str); 6] = [
        ("domain.ron", DOMAIN),
        ("levels.ron", LEVELS),
        ("kappa.ron", KAPPA),
        ("feedback.ron", FEEDBACK),
        ("cas.ron", CAS),
        ("human.ron", HUMAN),
    ];

    /// The bundled file `name` (e.g. `"human.ron"`), reported as `domains/av-passing/NAME`.
    pub fn source(name: &str) -> Option<SourceFile> {
        FILES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(n, text)| SourceFile::new(format!("domains/av-passing/{n}"), *text))
    }
}

/// Why the AV domain could not be loaded or used.
#[derive(Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AvError {
    /// Problems in `domain.ron`, all that were found, each with `file:line:col`.
    #[error("{}", render_problems(.0))]
    File(Vec<FileError>),
    /// The file could not be read.
    #[error("cannot read `{path}`: {message}")]
    Io {
        /// The path tried.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// A location name that `domain.ron` does not declare.
    #[error("unknown location `{name}` (known: {known})")]
    UnknownLocation {
        /// The name asked for.
        name: String,
        /// The declared locations, comma separated.
        known: String,
    },
    /// The model builder rejected the model (a bug in this crate if the file validated).
    #[error(transparent)]
    Domain(#[from] DomainError),
}

fn render_problems(list: &[FileError]) -> String {
    list.iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join("\n")
}

impl AvError {
    /// The located problems of a [`AvError::File`] error (empty for the other variants).
    pub fn problems(&self) -> &[FileError] {
        match self {
            AvError::File(list) => list,
            _ => &[],
        }
    }
}

/// One road location and its special states.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    name: String,
    obstacle: String,
    start: StateId,
    passed: StateId,
    crashed: StateId,
}

impl Location {
    /// The location's name (a value of the `location` feature).
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The kind of obstacle blocking the road here.
    pub fn obstacle(&self) -> &str {
        &self.obstacle
    }
    /// The start: behind the obstacle, oncoming lane unseen, no rear vehicle.
    pub fn start(&self) -> StateId {
        self.start
    }
    /// The goal: past the obstacle.
    pub fn passed(&self) -> StateId {
        self.passed
    }
    /// The dead end: hit by an oncoming vehicle.
    pub fn crashed(&self) -> StateId {
        self.crashed
    }
}

/// The AV obstacle-passing domain: the validated `domain.ron` and its [`DomainModel`].
#[derive(Clone, Debug, PartialEq)]
pub struct AvPassing {
    spec: Spec,
    states: Vec<RoadState>,
    index: HashMap<RoadState, StateId>,
    model: DomainModel,
    locations: Vec<Location>,
}

impl AvPassing {
    /// Parses and validates `domain.ron` and builds the model.
    ///
    /// # Errors
    /// [`AvError::File`] with every problem found, each naming `file:line:col`: RON syntax or
    /// schema errors (unknown field, wrong type), a probability outside [0, 1], a distribution
    /// not summing to 1, an unknown or repeated name, a badly spelled name, a negative cost, an
    /// empty or oversized list, a location whose goal cannot be reached without crashing.
    pub fn from_sources(domain: &SourceFile) -> Result<AvPassing, AvError> {
        let spec = Spec::parse(domain).map_err(AvError::File)?;
        let mut problems = Vec::new();
        for (l, loc) in spec.locations.iter().enumerate() {
            if !road::passes_without_crashing(&spec, l) {
                problems.push(locate::error_at_path(
                    domain,
                    &["locations", &cas_domain::quoted(&loc.name)],
                    format!(
                        "location `{}`: the goal `{}` cannot be reached from the start without crashing \
                         (check obstacle `{}`'s `advance`/`creep` and the oncoming traffic's `reveal`/`moves`)",
                        loc.name, spec.passed, spec.obstacles[loc.obstacle].name
                    ),
                ));
            }
        }
        if !problems.is_empty() {
            return Err(AvError::File(problems));
        }
        build(spec)
    }

    /// [`AvPassing::from_sources`] on `text`, reported as `domain.ron`.
    ///
    /// # Errors
    /// As [`AvPassing::from_sources`].
    pub fn from_ron(text: &str) -> Result<AvPassing, AvError> {
        AvPassing::from_sources(&SourceFile::new("domain.ron", text))
    }

    /// Reads `DIR/domain.ron` (the other files of a domain directory belong to other crates).
    ///
    /// # Errors
    /// [`AvError::Io`] if the file cannot be read, else as [`AvPassing::from_sources`].
    pub fn load_dir(dir: impl AsRef<Path>) -> Result<AvPassing, AvError> {
        let path = dir.as_ref().join("domain.ron");
        let text = std::fs::read_to_string(&path).map_err(|e| AvError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        AvPassing::from_sources(&SourceFile::new(path.display().to_string(), text))
    }

    /// The domain shipped in `domains/av-passing/domain.ron`.
    ///
    /// # Errors
    /// Only if the bundled file is broken (the crate's tests check it is not).
    pub fn bundled() -> Result<AvPassing, AvError> {
        AvPassing::from_sources(&bundled::source("domain.ron").expect("domain.ron is bundled"))
    }

    /// The model with every location; its initial state is the first location's start, its
    /// goals every location's `passed` state.
    pub fn domain_model(&self) -> &DomainModel {
        &self.model
    }

    /// The model retargeted to start at `location` (same states, ids and goals).
    ///
    /// # Errors
    /// [`AvError::UnknownLocation`].
    pub fn model_for(&self, location: &str) -> Result<DomainModel, AvError> {
        let start = self.location(location)?.start;
        let goals = self.locations.iter().map(|l| l.passed);
        Ok(self.model.with_task(start, goals)?)
    }

    /// The locations, in file order.
    pub fn locations(&self) -> &[Location] {
        &self.locations
    }

    /// The location called `name`.
    ///
    /// # Errors
    /// [`AvError::UnknownLocation`].
    pub fn location(&self, name: &str) -> Result<&Location, AvError> {
        self.locations
            .iter()
            .find(|l| l.name == name)
            .ok_or_else(|| AvError::UnknownLocation {
                name: name.to_string(),
                known: self
                    .locations
                    .iter()
                    .map(|l| l.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// The validated numbers of `domain.ron`.
    pub fn spec(&self) -> &Spec {
        &self.spec
    }

    /// The decoded state `s`, if it exists.
    pub fn road_state(&self, s: StateId) -> Option<RoadState> {
        self.states.get(s.index()).copied()
    }

    /// The id of `state`, if the model has it (only the canonical passed/crashed states exist).
    pub fn state_id(&self, state: &RoadState) -> Option<StateId> {
        self.index.get(state).copied()
    }

    /// A two-line ASCII picture of `s`, for logs and simple UIs: the oncoming lane on top
    /// (labelled with the location), the AV's own lane below (labelled with the obstacle).
    ///
    /// Columns run in the driving direction: the rear slot, the slot behind the obstacle, one
    /// column per lane position beside it, the slot past it, then one column per vehicle
    /// distance of look-ahead. `A` is the AV (`a` when edged), `X` the crash, `r` a rear
    /// vehicle, the obstacle's initial in capitals (`P`, `T`), `<` an oncoming vehicle, `W` one
    /// that waits for the AV, `?` the unseen lane, `.` empty road.
    ///
    /// ```text
    /// county-road |.a.<....|    edged out, a vehicle near, a rear vehicle has moved up
    /// parked      |.rPP....|
    /// ```
    ///
    /// # Panics
    /// If `s` is out of range.
    pub fn scene(&self, s: StateId) -> String {
        scene::render(&self.spec, &self.states[s.index()])
    }

    /// τ(s, a, ·): where a human who takes over when the AV attempts `a` in `s` brings the car,
    /// by the rule `domain.ron`'s `takeover` field chooses ([`Takeover`]):
    ///
    /// - [`Takeover::SafeStep`] (the default, the paper's Eq. 1): T(s, a, ·) without the crash
    ///   outcomes (the `crashed` state and the doomed states, where the crash is certain on
    ///   the next step), renormalised. If every outcome crashes, the human keeps the car where
    ///   it is (`[(s, 1.0)]`), except in a doomed state itself, where the crash can no longer
    ///   be avoided and τ = T (`crashed`). From `crashed`, τ = T (the goal).
    /// - [`Takeover::CompletesPass`] (the authors' CAS-jl code): `[(`[`AvPassing::safe_takeover`]`(s), 1.0)]`,
    ///   whatever `a`.
    ///
    /// Successors are distinct and in the model's order. An action `a` that `s` does not offer
    /// has no takeover (an empty list).
    ///
    /// # Panics
    /// If `s` is out of range.
    pub fn takeover(&self, s: StateId, a: ActionId) -> Vec<(StateId, f64)> {
        let Some(r) = self.model.row_of(s, a) else {
            return Vec::new();
        };
        match self.spec.takeover {
            Takeover::CompletesPass => vec![(self.safe_takeover(s), 1.0)],
            Takeover::SafeStep => {
                let succ = self.model.row_successors(r);
                if self.states[s.index()].is_doomed(&self.spec) {
                    return succ.iter().map(|t| (t.state, t.prob)).collect();
                }
                let safe: Vec<(StateId, f64)> = succ
                    .iter()
                    .filter(|t| !self.crashes(t.state))
                    .map(|t| (t.state, t.prob))
                    .collect();
                let total: f64 = safe.iter().map(|x| x.1).sum();
                if safe.is_empty() || total <= 0.0 {
                    return vec![(s, 1.0)];
                }
                safe.into_iter().map(|(t, p)| (t, p / total)).collect()
            }
        }
    }

    /// Whether `s` is a crash outcome: the `crashed` state or a doomed state (in the oncoming
    /// lane with a vehicle at `hits_at`, not waiting, so every action crashes).
    ///
    /// # Panics
    /// If `s` is out of range.
    pub fn crashes(&self, s: StateId) -> bool {
        let st = &self.states[s.index()];
        st.position == Position::Crashed || st.is_doomed(&self.spec)
    }

    /// Where a human who completes the pass ([`Takeover::CompletesPass`]) brings the car from
    /// `s`: past the obstacle (the location's goal), except from a doomed state (in the lane
    /// with a vehicle at `hits_at`), where the crash can no longer be avoided, and from the
    /// crash itself, which leads to the goal as T does. This is the authors' τ in their later
    /// code ("the human completes the pass safely"); the paper's Eq. 1 τ is the default
    /// [`Takeover::SafeStep`], see [`AvPassing::takeover`] and `docs/domains.md`.
    ///
    /// # Panics
    /// If `s` is out of range.
    pub fn safe_takeover(&self, s: StateId) -> StateId {
        let st = self.states[s.index()];
        let loc = &self.locations[st.location];
        if st.is_doomed(&self.spec) {
            loc.crashed
        } else {
            loc.passed
        }
    }
}

/// The state's name: `LOCATION/POSITION[/ONCOMING][+waiting][+trailing]`.
fn state_name(spec: &Spec, s: &RoadState) -> String {
    let loc = &spec.locations[s.location].name;
    let pos = position_name(spec, s.position);
    let mut name = match s.position {
        Position::Passed | Position::Crashed | Position::Behind => format!("{loc}/{pos}"),
        _ => format!("{loc}/{pos}/{}", oncoming_name(spec, s.oncoming)),
    };
    if s.priority {
        name.push_str("+waiting");
    }
    if s.trailing {
        name.push_str("+trailing");
    }
    name
}

fn position_name(spec: &Spec, p: Position) -> &str {
    match p {
        Position::Behind => &spec.behind,
        Position::Edged => &spec.edged,
        Position::Lane(k) => &spec.lane[k],
        Position::Passed => &spec.passed,
        Position::Crashed => &spec.crashed,
    }
}

fn oncoming_name(spec: &Spec, o: Oncoming) -> &str {
    match o {
        Oncoming::Unseen => &spec.unseen,
        Oncoming::Clear => &spec.clear,
        Oncoming::Vehicle(k) => &spec.vehicles[k],
    }
}

fn build(spec: Spec) -> Result<AvPassing, AvError> {
    let states = road::enumerate(&spec);
    let location_names: Vec<&str> = spec.locations.iter().map(|l| l.name.as_str()).collect();
    let obstacle_names: Vec<&str> = spec.obstacles.iter().map(|o| o.name.as_str()).collect();
    let schema = FeatureSchema::new([
        (FEATURES[0], location_names),
        (FEATURES[1], obstacle_names),
        (FEATURES[2], spec.position_values()),
        (FEATURES[3], spec.oncoming_values()),
        (FEATURES[4], NO_YES.to_vec()),
        (FEATURES[5], NO_YES.to_vec()),
    ])?;
    let mut b = DomainBuilder::new(spec.name.clone(), ACTIONS, schema);
    let mut index = HashMap::with_capacity(states.len());
    for s in &states {
        let loc = &spec.locations[s.location];
        let features = [
            (FEATURES[0], loc.name.as_str()),
            (FEATURES[1], spec.obstacles[loc.obstacle].name.as_str()),
            (FEATURES[2], position_name(&spec, s.position)),
            (FEATURES[3], oncoming_name(&spec, s.oncoming)),
            (FEATURES[4], NO_YES[usize::from(s.priority)]),
            (FEATURES[5], NO_YES[usize::from(s.trailing)]),
        ];
        let id = b.add_state(state_name(&spec, s), features)?;
        index.insert(*s, id);
    }
    for (i, s) in states.iter().enumerate() {
        for a in road::actions(s) {
            let succ: Vec<(StateId, f64)> = road::outcomes(&spec, s, a)
                .into_iter()
                .map(|(t, p)| (index[&t], p))
                .collect();
            b.add_action(StateId::new(i), a.name(), road::cost(&spec, s), succ)?;
        }
    }
    let locations: Vec<Location> = (0..spec.locations.len())
        .map(|l| {
            let start = road::start(l);
            let loc = &spec.locations[l];
            Location {
                name: loc.name.clone(),
                obstacle: spec.obstacles[loc.obstacle].name.clone(),
                start: index[&start],
                passed: index[&road::passed(l)],
                crashed: index[&road::crashed(&spec, l)],
            }
        })
        .collect();
    let model = b.build(locations[0].start, locations.iter().map(|l| l.passed))?;
    Ok(AvPassing {
        spec,
        states,
        index,
        model,
        locations,
    })
}
