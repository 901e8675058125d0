//! The freight-lift domain ([`Lift`]): its floors, start and goal floors, the domain model
//! built with [`cas_domain::DomainBuilder`], its tasks and its own takeover τ.

use cas_bundle::Task;
use cas_domain::{ActionId, DomainBuilder, DomainModel, FeatureSchema, Ssp, StateId};
use serde::Deserialize;

/// The actions, in the model's order.
const ACTIONS: [&str; 6] = ["drive", "open", "up", "down", "exit", "ramp"];
/// The places on a floor, in state order.
pub(crate) const PLACES: [&str; 3] = ["bay", "landing", "car"];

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
    pub(crate) fn value(self) -> &'static str {
        match self {
            Door::Plain => "plain",
            Door::Fire => "fire",
        }
    }
}

/// The step costs of `domain.ron`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Costs {
    pub(crate) drive: f64,
    pub(crate) open: f64,
    pub(crate) ride: f64,
    pub(crate) ramp: f64,
}

/// The jam probabilities of `domain.ron`, by door.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Jam {
    pub(crate) plain: f64,
    pub(crate) fire: f64,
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
    pub(crate) floors: Vec<Floor>,
    pub(crate) starts: Vec<usize>,
    pub(crate) goal: usize,
    pub(crate) model: DomainModel,
    pub(crate) width: u16,
}

impl Lift {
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
    pub(crate) fn floor_index(&self, name: &str) -> Result<usize, String> {
        self.floors
            .iter()
            .position(|f| f.name == name)
            .ok_or_else(|| {
                let names: Vec<&str> = self.floors.iter().map(|f| f.name.as_str()).collect();
                format!("`{name}` is not a floor (floors: {})", names.join(", "))
            })
    }

    /// The task from floor `start`'s bay to floor `goal`'s.
    pub(crate) fn task(&self, start: usize, goal: usize) -> Task {
        Task {
            start: self.floors[start].name.clone(),
            goal: self.floors[goal].name.clone(),
            name: None,
            key: (start, goal),
        }
    }

    /// The floors of a spec's `Fixed` task, checked.
    pub(crate) fn fixed(&self, start: &str, goal: &str) -> Result<(usize, usize), String> {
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
pub(crate) fn build(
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
