//! An example downstream crate: a domain kind of its own, `lift` (a freight lift in a
//! warehouse), written against the public API of `cas` only and registered at run time, so the
//! whole `cas` command line (run directories, plots, summary, `operate`, `inspect`, `list`,
//! `new`) works on it without a change to the `cas` workspace. See `docs/own-kind.md`.
//!
//! - [`Lift`]: the domain, loaded from its own `domain.ron` ([`Lift::from_source`]; every
//!   problem located at `file:line:col` and its field, never a panic) and built with
//!   [`cas_domain::DomainBuilder`].
//! - `impl TaskDomain for Lift`: what the runner, the report and the operator ask of it.
//! - [`KIND`]: the [`DomainKind`] to register: its name, loader and bundled files (this
//!   crate's `domain/` directory, for `cas-lift new DIR --from lift`).
//! - The binary `cas-lift` (`src/main.rs`): `cas_cli::main_with(&[KIND])`.
//!
//! # The domain
//! Floors, bottom up; on each a bay, a landing before the lift door, and the lift car. The
//! robot drives a pallet from a start floor's bay to the goal floor's bay: through the lift
//! (`drive` to the landing, `open` the door into the car, which jams with some chance,
//! `up`/`down` a floor, `exit` to the bay) or up the long `ramp` from a bay to the bay one
//! floor up. Features: `place` (bay, landing, car), `door` (the floor's: plain or fire),
//! `floor` (its name) and the hidden `busy` (people on the floor), which only the human sees.

use std::any::Any;
use std::sync::Arc;

use cas_domain::{
    ActionId, DomainBuilder, DomainModel, FeatureSchema, FileError, Problems, SourceFile, Ssp,
    StateId,
};
use cas_experiment::domain::Takeover;
use cas_experiment::{DomainKind, Picture, Task, TaskChoice, TaskDomain, TaskSpec};
use rand::RngExt;
use rand::rngs::ChaCha8Rng;
use serde::Deserialize;

/// The kind's name, as `domain.ron`'s `kind` gives it.
pub const NAME: &str = "lift";

/// The kind's domain directory, compiled in: `cas-lift new DIR --from lift` writes it, and
/// `DomainBundle::bundled("lift", …)` loads it.
pub const FILES: [(&str, &str); 7] = [
    ("domain.ron", include_str!("../domain/domain.ron")),
    ("levels.ron", include_str!("../domain/levels.ron")),
    ("kappa.ron", include_str!("../domain/kappa.ron")),
    ("feedback.ron", include_str!("../domain/feedback.ron")),
    ("cas.ron", include_str!("../domain/cas.ron")),
    ("human.ron", include_str!("../domain/human.ron")),
    ("experiment.ron", include_str!("../domain/experiment.ron")),
];

/// The `lift` kind, to register ([`cas_experiment::domain::register`], or
/// `cas_cli::main_with(&[KIND])`).
pub const KIND: DomainKind = DomainKind {
    name: NAME,
    description: "a freight lift in a warehouse: floors with bays, landings and doors, a lift and ramps (example downstream kind)",
    tasks: &["DomainTask", "Fixed"],
    load,
    bundled: Some(("examples/downstream-kind/domain", &FILES)),
};

/// The loader of [`KIND`].
fn load(src: &SourceFile) -> Result<Arc<dyn TaskDomain>, Vec<FileError>> {
    Lift::from_source(src).map(|lift| Arc::new(lift) as Arc<dyn TaskDomain>)
}

/// The actions, in the model's order.
const ACTIONS: [&str; 6] = ["drive", "open", "up", "down", "exit", "ramp"];
/// The places on a floor, in state order.
const PLACES: [&str; 3] = ["bay", "landing", "car"];

/// A floor's lift door.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
pub enum Door {
    /// A light door.
    Plain,
    /// A heavy fire door: it jams more often.
    Fire,
}

impl Door {
    /// The `door` feature's value.
    fn value(self) -> &'static str {
        match self {
            Door::Plain => "plain",
            Door::Fire => "fire",
        }
    }
}

/// One floor of `domain.ron`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FloorFile {
    name: String,
    door: Door,
    #[serde(default)]
    busy: bool,
}

/// The step costs of `domain.ron`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Costs {
    drive: f64,
    open: f64,
    ride: f64,
    ramp: f64,
}

/// The jam probabilities of `domain.ron`, by door.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Jam {
    plain: f64,
    fire: f64,
}

/// `domain.ron` as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LiftFile {
    kind: String,
    name: String,
    floors: Vec<FloorFile>,
    start: Vec<String>,
    goal: String,
    costs: Costs,
    jam: Jam,
}

/// A floor of the loaded domain.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Floor {
    /// Its name.
    pub name: String,
    /// Its lift door.
    pub door: Door,
    /// Whether people wait on it (hidden from the agent).
    pub busy: bool,
}

/// The freight-lift domain: its floors, start and goal floors, and the domain model of the
/// file's default task (from the first start floor's bay to the goal floor's bay).
#[derive(Clone, Debug)]
pub struct Lift {
    floors: Vec<Floor>,
    starts: Vec<usize>,
    goal: usize,
    model: DomainModel,
    width: u16,
}

/// Positions in `domain.ron`, for located messages: a top-level field, a floor's fields, an
/// entry of a list.
struct Locator<'a> {
    src: &'a SourceFile,
}

impl Locator<'_> {
    /// The top-level field `field`.
    fn field(&self, field: &str) -> Option<(usize, usize)> {
        self.src.locate(field, 0)
    }

    /// `inner` (a field or a quoted value) after the top-level field `field`.
    fn inside(&self, field: &str, inner: &str) -> Option<(usize, usize)> {
        let at = self.field(field)?;
        self.src.locate_after(at, inner).or(Some(at))
    }

    /// The `k`-th (0-based) floor's `name` field, or `floors` if not found.
    fn floor(&self, k: usize) -> Option<(usize, usize)> {
        let mut at = self.field("floors")?;
        for _ in 0..=k {
            // Past the previous `name` (a floor has exactly one).
            let next = self.src.locate_after((at.0, at.1 + 1), "name")?;
            at = next;
        }
        Some(at)
    }

    /// The `k`-th quoted entry `value` of the list field `field` (the `occurrence`-th such
    /// string after it), or the field.
    fn entry(&self, field: &str, value: &str, occurrence: usize) -> Option<(usize, usize)> {
        let mut at = self.field(field)?;
        let quoted = format!("\"{value}\"");
        for _ in 0..=occurrence {
            match self.src.locate_after((at.0, at.1 + 1), &quoted) {
                Some(next) => at = next,
                None => return self.field(field),
            }
        }
        Some(at)
    }
}

/// Whether `name` may name a floor: 1 or more of a-z, 0-9, `-` and `_` (state names are
/// `floor:place`).
fn floor_name_problem(name: &str) -> Option<&'static str> {
    if name.is_empty() {
        Some("is empty")
    } else if !name
        .chars()
        .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-' || c == '_')
    {
        Some("has a character other than a-z, 0-9, `-` and `_`")
    } else {
        None
    }
}

/// Every field name of `domain.ron`, at any depth.
const FIELDS: [&str; 15] = [
    "kind", "name", "floors", "start", "goal", "costs", "jam", "door", "busy", "drive", "open",
    "ride", "ramp", "plain", "fire",
];

/// A parse error with the field it is in named first (`busy: Expected boolean`), where ron's
/// message does not name it: the last `field:` before the error's column on its line.
fn name_the_field(src: &SourceFile, mut e: FileError) -> FileError {
    let Some(line) = e
        .line
        .checked_sub(1)
        .and_then(|l| src.text().lines().nth(l))
    else {
        return e;
    };
    let before: String = line.chars().take(e.column.saturating_sub(1)).collect();
    let field = before.rsplit_once(':').and_then(|(head, _)| {
        let word = head
            .trim_end()
            .rsplit(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .next()?;
        FIELDS.contains(&word).then_some(word)
    });
    if let Some(field) = field
        && !e.message.contains(&format!("`{field}`"))
    {
        e.message = format!("{field}: {}", e.message);
    }
    e
}

impl Lift {
    /// Loads `domain.ron` of kind `lift`.
    ///
    /// # Errors
    /// Every problem of the file, each at its `file:line:col` and naming its field: a syntax
    /// or schema error (an unknown or missing field, a wrong type), another `kind`, an empty
    /// `name`, fewer than two floors, a malformed or repeated floor name, a start or goal that
    /// is no floor, a start that is the goal, a negative, infinite or too large cost, a jam
    /// probability outside [0, 1).
    pub fn from_source(src: &SourceFile) -> Result<Lift, Vec<FileError>> {
        let file: LiftFile = src.parse_all().map_err(|errors: Vec<FileError>| {
            errors
                .into_iter()
                .map(|e| name_the_field(src, e))
                .collect::<Vec<_>>()
        })?;
        let at = Locator { src };
        let mut problems = Problems::new();
        let mut error = |pos: Option<(usize, usize)>, message: String| {
            problems.push(src.error_at_pos(pos, message));
        };
        if file.kind != NAME {
            error(
                at.field("kind"),
                format!("kind: `{}`, but this loader reads `{NAME}`", file.kind),
            );
        }
        if file.name.trim().is_empty() {
            error(at.field("name"), "name: the domain needs a name".into());
        }
        if file.floors.len() < 2 {
            error(
                at.field("floors"),
                format!(
                    "floors: a lift needs at least two floors (this file has {})",
                    file.floors.len()
                ),
            );
        }
        for (k, floor) in file.floors.iter().enumerate() {
            if let Some(why) = floor_name_problem(&floor.name) {
                error(
                    at.floor(k),
                    format!("floors[{k}].name: `{}` {why}", floor.name),
                );
            } else if let Some(first) = file.floors[..k].iter().position(|f| f.name == floor.name) {
                error(
                    at.floor(k),
                    format!(
                        "floors[{k}].name: floor `{}` is given twice (first as floors[{first}])",
                        floor.name
                    ),
                );
            }
        }
        let names: Vec<&str> = file.floors.iter().map(|f| f.name.as_str()).collect();
        let floor_of = |name: &str| names.iter().position(|n| *n == name);
        let goal = floor_of(&file.goal);
        if goal.is_none() {
            error(
                at.inside("goal", &format!("\"{}\"", file.goal)),
                format!(
                    "goal: `{}` is not a floor (floors: {})",
                    file.goal,
                    names.join(", ")
                ),
            );
        }
        if file.start.is_empty() {
            error(at.field("start"), "start: name at least one floor".into());
        }
        let mut starts = Vec::new();
        for (k, name) in file.start.iter().enumerate() {
            let occurrence = file.start[..k].iter().filter(|n| *n == name).count();
            let pos = at.entry("start", name, occurrence);
            match floor_of(name) {
                None => error(
                    pos,
                    format!(
                        "start[{k}]: `{name}` is not a floor (floors: {})",
                        names.join(", ")
                    ),
                ),
                Some(_) if occurrence > 0 => {
                    error(pos, format!("start[{k}]: floor `{name}` is given twice"));
                }
                Some(f) if Some(f) == goal => error(
                    pos,
                    format!("start[{k}]: `{name}` is the goal floor; a start must be another"),
                ),
                Some(f) => starts.push(f),
            }
        }
        let c = &file.costs;
        for (field, value) in [
            ("drive", c.drive),
            ("open", c.open),
            ("ride", c.ride),
            ("ramp", c.ramp),
        ] {
            let what = format!("costs.{field}");
            let message = if !value.is_finite() || value < 0.0 {
                Some(format!("{what}: {value} is not a finite cost ≥ 0"))
            } else {
                cas_domain::cost_too_large(&what, value)
            };
            if let Some(m) = message {
                error(at.inside("costs", field), m);
            }
        }
        for (field, value) in [("plain", file.jam.plain), ("fire", file.jam.fire)] {
            if !(0.0..1.0).contains(&value) {
                error(
                    at.inside("jam", field),
                    format!(
                        "jam.{field}: {value} is not a probability in [0, 1) (at 1 the door never opens)"
                    ),
                );
            }
        }
        if !problems.is_empty() {
            return Err(problems.into_sorted());
        }
        let goal = goal.expect("checked above");
        let floors: Vec<Floor> = file
            .floors
            .iter()
            .map(|f| Floor {
                name: f.name.clone(),
                door: f.door,
                busy: f.busy,
            })
            .collect();
        let model = build(&file.name, &floors, &file.costs, &file.jam, starts[0], goal)
            .map_err(|e| vec![src.error_at_start(format!("the model does not build: {e}"))])?;
        let widest = floors.iter().map(|f| f.name.len()).max().unwrap_or(0);
        Ok(Lift {
            width: u16::try_from(widest + 32).unwrap_or(u16::MAX),
            floors,
            starts,
            goal,
            model,
        })
    }

    /// The floors, bottom up.
    pub fn floors(&self) -> &[Floor] {
        &self.floors
    }

    /// The start floors (indices into [`Lift::floors`]), in file order.
    pub fn starts(&self) -> &[usize] {
        &self.starts
    }

    /// The goal floor (an index into [`Lift::floors`]).
    pub fn goal(&self) -> usize {
        self.goal
    }

    /// The domain model of the file's default task.
    pub fn model(&self) -> &DomainModel {
        &self.model
    }

    /// The state `place` (`bay`, `landing`, `car`) of floor `f`.
    pub fn state(&self, f: usize, place: &str) -> StateId {
        let p = PLACES
            .iter()
            .position(|q| *q == place)
            .expect("a place of PLACES");
        StateId::new(f * PLACES.len() + p)
    }

    /// The floor called `name`, or a message listing the floors.
    fn floor_index(&self, name: &str) -> Result<usize, String> {
        self.floors
            .iter()
            .position(|f| f.name == name)
            .ok_or_else(|| {
                let names: Vec<&str> = self.floors.iter().map(|f| f.name.as_str()).collect();
                format!("`{name}` is not a floor (floors: {})", names.join(", "))
            })
    }

    /// The task from floor `start`'s bay to floor `goal`'s.
    fn task(&self, start: usize, goal: usize) -> Task {
        Task {
            start: self.floors[start].name.clone(),
            goal: self.floors[goal].name.clone(),
            name: None,
            key: (start, goal),
        }
    }

    /// The floors of a spec's `Fixed` task, checked.
    fn fixed(&self, start: &str, goal: &str) -> Result<(usize, usize), String> {
        let (s, g) = (self.floor_index(start)?, self.floor_index(goal)?);
        if s == g {
            return Err(format!("start and goal are both floor `{start}`"));
        }
        Ok((s, g))
    }

    /// τ: a human who takes over at a landing and opens the door puts the robot in the car
    /// (a door never jams for a person); any other step is the attempted action as the domain
    /// does it.
    pub fn takeover(&self, s: StateId, a: ActionId) -> Vec<(StateId, f64)> {
        let dm = &self.model;
        if dm.is_goal(s) {
            return vec![(s, 1.0)];
        }
        let f = s.index() / PLACES.len();
        if dm.feature(s, "place") == Some("landing") && dm.action_name(a) == "open" {
            return vec![(self.state(f, "car"), 1.0)];
        }
        dm.row_of(s, a).map_or_else(
            || vec![(s, 1.0)],
            |r| {
                dm.row_successors(r)
                    .iter()
                    .map(|x| (x.state, x.prob))
                    .collect()
            },
        )
    }
}

/// The domain model: three states per floor (bay, landing, car), from floor `start`'s bay to
/// floor `goal`'s.
fn build(
    name: &str,
    floors: &[Floor],
    costs: &Costs,
    jam: &Jam,
    start: usize,
    goal: usize,
) -> Result<DomainModel, cas_domain::DomainError> {
    let floor_names: Vec<&str> = floors.iter().map(|f| f.name.as_str()).collect();
    let schema = FeatureSchema::new([
        ("place", PLACES.to_vec()),
        ("door", vec!["plain", "fire"]),
        ("floor", floor_names),
        ("busy", vec!["no", "yes"]),
    ])?
    .with_hidden(["busy"])?;
    let mut b = DomainBuilder::new(name, ACTIONS, schema);
    let mut ids = Vec::new();
    for f in floors {
        for place in PLACES {
            let busy = if f.busy { "yes" } else { "no" };
            ids.push(b.add_state(
                format!("{}:{place}", f.name),
                [
                    ("place", place),
                    ("door", f.door.value()),
                    ("floor", f.name.as_str()),
                    ("busy", busy),
                ],
            )?);
        }
    }
    let id = |f: usize, p: usize| ids[f * PLACES.len() + p];
    let (bay, landing, car) = (0, 1, 2);
    let top = floors.len() - 1;
    for (k, f) in floors.iter().enumerate() {
        let jam = match f.door {
            Door::Plain => jam.plain,
            Door::Fire => jam.fire,
        };
        b.add_action(id(k, bay), "drive", costs.drive, [(id(k, landing), 1.0)])?;
        if k < top {
            b.add_action(id(k, bay), "ramp", costs.ramp, [(id(k + 1, bay), 1.0)])?;
        }
        b.add_action(id(k, landing), "drive", costs.drive, [(id(k, bay), 1.0)])?;
        let opened = [(id(k, car), 1.0 - jam), (id(k, landing), jam)];
        b.add_action(id(k, landing), "open", costs.open, opened)?;
        b.add_action(id(k, car), "exit", costs.drive, [(id(k, bay), 1.0)])?;
        if k < top {
            b.add_action(id(k, car), "up", costs.ride, [(id(k + 1, car), 1.0)])?;
        }
        if k > 0 {
            b.add_action(id(k, car), "down", costs.ride, [(id(k - 1, car), 1.0)])?;
        }
    }
    b.build(id(start, bay), [id(goal, bay)])
}

impl TaskDomain for Lift {
    fn kind(&self) -> &'static str {
        NAME
    }

    fn base_model(&self) -> &DomainModel {
        &self.model
    }

    fn tasks(&self) -> &'static [&'static str] {
        KIND.tasks
    }

    fn check_task(&self, task: &TaskSpec) -> Result<(), String> {
        match task {
            TaskSpec::DomainTask => Ok(()),
            TaskSpec::Fixed { start, goal } => self.fixed(start, goal).map(|_| ()),
            other => Err(format!(
                "the lift takes no {} task (it takes DomainTask: a start floor of domain.ron's \
                 `start` to its `goal`; or Fixed(start: FLOOR, goal: FLOOR))",
                other.name()
            )),
        }
    }

    fn draw_task(&self, task: &TaskSpec, rng: &mut ChaCha8Rng) -> Result<Task, String> {
        self.check_task(task)?;
        match task {
            TaskSpec::Fixed { start, goal } => {
                let (s, g) = self.fixed(start, goal)?;
                Ok(self.task(s, g))
            }
            _ => {
                let n = self.starts.len();
                // One start needs no draw, so the task stream is untouched.
                let k = if n > 1 { rng.random_range(0..n) } else { 0 };
                Ok(self.task(self.starts[k], self.goal))
            }
        }
    }

    fn task_model(&self, task: &Task) -> Result<DomainModel, String> {
        let (s, g) = self.fixed(&task.start, &task.goal)?;
        self.model
            .with_task(self.state(s, "bay"), [self.state(g, "bay")])
            .map_err(|e| e.to_string())
    }

    fn session_task(
        &self,
        spec_task: Option<&TaskSpec>,
        choice: &TaskChoice<'_>,
    ) -> Result<(DomainModel, String), String> {
        if choice.location.is_some() {
            return Err(
                "--location is for the AV; the lift takes --start FLOOR and --goal FLOOR".into(),
            );
        }
        if let Some(task) = spec_task {
            self.check_task(task)?;
        }
        let (spec_start, spec_goal) = match spec_task {
            Some(TaskSpec::Fixed { start, goal }) => (Some(start.as_str()), Some(goal.as_str())),
            _ => (None, None),
        };
        let start = choice
            .start
            .or(spec_start)
            .unwrap_or(&self.floors[self.starts[0]].name);
        let goal = choice
            .goal
            .or(spec_goal)
            .unwrap_or(&self.floors[self.goal].name);
        let (s, g) = self.fixed(start, goal)?;
        let task = self.task(s, g);
        let dm = self.task_model(&task)?;
        Ok((dm, format!("{} → {}", task.start, task.goal)))
    }

    fn takeover(&self) -> Option<Takeover<'_>> {
        Some(Box::new(move |s, a| Lift::takeover(self, s, a)))
    }

    fn picture(&self) -> Picture {
        Picture::Scene {
            title: " freight lift ",
            width: self.width,
        }
    }

    /// The floors top down, each `floor  bay  landing  door  car` with the robot (`R`) in
    /// its place and the goal bay marked `G`.
    fn scene(&self, s: StateId) -> Option<String> {
        if s.index() >= self.model.n_states() {
            return None;
        }
        let w = self.floors.iter().map(|f| f.name.len()).max().unwrap_or(0);
        let mut lines = vec![format!("{:<w$}  bay  landing  door   car", "floor")];
        for (k, f) in self.floors.iter().enumerate().rev() {
            let mark = |p: usize| {
                if self.state(k, PLACES[p]) == s {
                    "[R]"
                } else if p == 0 && k == self.goal {
                    "[G]"
                } else {
                    "[ ]"
                }
            };
            let door = match f.door {
                Door::Plain => "plain",
                Door::Fire => "FIRE ",
            };
            lines.push(format!(
                "{:<w$}  {}  {}      {door}  {}",
                f.name,
                mark(0),
                mark(1),
                mark(2)
            ));
        }
        Some(lines.join("\n"))
    }

    fn legend(&self) -> Vec<(&'static str, &'static str)> {
        vec![
            ("R", "the robot"),
            ("G", "the dispatch bay (domain.ron's goal)"),
            ("FIRE", "a fire door (jams more often)"),
        ]
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bundled() -> Lift {
        Lift::from_source(&SourceFile::new("domain/domain.ron", FILES[0].1)).unwrap()
    }

    /// `domain.ron` with `from` replaced by `to` (once), loaded.
    fn broken(from: &str, to: &str) -> Vec<FileError> {
        let text = FILES[0].1;
        assert!(text.contains(from), "{from}");
        Lift::from_source(&SourceFile::new("domain.ron", text.replacen(from, to, 1))).unwrap_err()
    }

    #[test]
    fn the_bundled_lift_has_three_states_per_floor_and_reaches_its_goal() {
        let lift = bundled();
        let dm = lift.model();
        assert_eq!(dm.n_states(), 9);
        assert_eq!(dm.state_name(dm.initial_state()), "ground:bay");
        assert_eq!(dm.goals(), [lift.state(2, "bay")]);
        assert_eq!(dm.feature(lift.state(1, "landing"), "door"), Some("fire"));
        assert!(dm.schema().is_hidden(dm.schema().index("busy").unwrap()));
        let task = lift
            .draw_task(
                &TaskSpec::Fixed {
                    start: "first".into(),
                    goal: "ground".into(),
                },
                &mut rand::SeedableRng::seed_from_u64(1),
            )
            .unwrap();
        let down = lift.task_model(&task).unwrap();
        assert_eq!(down.state_name(down.initial_state()), "first:bay");
        assert_eq!(down.goals(), [lift.state(0, "bay")]);
        let open = dm.action_id("open").unwrap();
        assert_eq!(
            lift.takeover(lift.state(1, "landing"), open),
            [(lift.state(1, "car"), 1.0)]
        );
        let scene = lift.scene(dm.initial_state()).unwrap();
        assert!(
            scene.lines().last().unwrap().starts_with("ground  [R]"),
            "{scene}"
        );
        assert!(scene.contains("second  [G]"), "{scene}");
        assert!(lift.check_task(&TaskSpec::RandomRooms).is_err());
    }

    #[test]
    fn every_problem_of_domain_ron_is_located_at_its_field() {
        let cases: [(&str, &str, &str); 11] = [
            ("kind: \"lift\"", "kind: \"lifts\"", "kind: `lifts`"),
            (
                "name: \"ground\"",
                "name: \"Ground\"",
                "floors[0].name: `Ground` has",
            ),
            (
                "name: \"second\"",
                "name: \"first\"",
                "floors[2].name: floor `first` is given twice (first as floors[1])",
            ),
            (
                "goal: \"second\"",
                "goal: \"roof\"",
                "goal: `roof` is not a floor",
            ),
            (
                "start: [\"ground\", \"first\"]",
                "start: [\"ground\", \"attic\"]",
                "start[1]: `attic` is not a floor",
            ),
            (
                "start: [\"ground\", \"first\"]",
                "start: [\"second\"]",
                "start[0]: `second` is the goal floor",
            ),
            (
                "ramp: 20.0",
                "ramp: -20.0",
                "costs.ramp: -20 is not a finite cost",
            ),
            ("fire: 0.3", "fire: 1.0", "jam.fire: 1 is not a probability"),
            ("busy: true", "busy: 1", "busy: Expected boolean"),
            ("door: Fire", "door: Wood", "door: "),
            ("jam: (", "jams: (", "jams"),
        ];
        for (from, to, message) in cases {
            let errors = broken(from, to);
            let offset = FILES[0].1.find(from).unwrap();
            let line = FILES[0].1[..offset].matches('\n').count() + 1;
            assert!(
                errors
                    .iter()
                    .any(|e| e.message.contains(message) && e.line == line && e.column > 0),
                "{to}: expected `{message}` at line {line}: {errors:?}"
            );
        }
        // Fewer than two floors, and every problem at once in file order.
        let one = FILES[0].1.replacen(
            "        (name: \"first\", door: Fire, busy: true),\n        (name: \"second\", door: Plain),\n",
            "",
            1,
        );
        let errors = Lift::from_source(&SourceFile::new("d.ron", one)).unwrap_err();
        let messages: Vec<&str> = errors.iter().map(|e| e.message.as_str()).collect();
        assert!(
            messages[0].starts_with("floors: a lift needs at least two floors (this file has 1)"),
            "{messages:?}"
        );
        assert!(errors.iter().all(|e| e.line > 0), "{errors:?}");
        assert_eq!(
            errors.len(),
            3,
            "floors, the goal, the start `first`: {errors:?}"
        );
    }

    #[test]
    fn a_truncated_file_is_a_located_error_not_a_panic() {
        let text = FILES[0].1;
        let end = text.rfind(')').unwrap();
        for at in (0..end).step_by(7).filter(|&i| text.is_char_boundary(i)) {
            match Lift::from_source(&SourceFile::new("d.ron", &text[..at])) {
                Ok(_) => panic!("a cut file loads at {at}"),
                Err(errors) => assert!(
                    errors.iter().all(|e| e.line > 0),
                    "unlocated at {at}: {errors:?}"
                ),
            }
        }
    }

    #[test]
    fn registering_the_kind_twice_is_refused_naming_it() {
        cas_experiment::domain::register(KIND).unwrap();
        assert_eq!(
            cas_experiment::domain::register(KIND),
            Err(cas_experiment::RegisterError::AlreadyRegistered(
                NAME.into()
            ))
        );
        let bundle = cas_experiment::DomainBundle::bundled(NAME, "kappa.ron").unwrap();
        assert_eq!(bundle.domain.kind(), NAME);
        assert!(bundle.domain_as::<Lift>().is_some());
    }
}
