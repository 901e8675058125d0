//! `domain.ron`: the file schema, its validation, and the validated numbers ([`Spec`]).

mod check;
mod file;
mod validate;

use serde::Deserialize;

/// At most this many road locations.
pub const MAX_LOCATIONS: usize = 64;
/// At most this many positions inside the oncoming lane.
pub const MAX_LANE_POSITIONS: usize = 16;
/// At most this many oncoming-vehicle distances.
pub const MAX_DISTANCES: usize = 16;
/// At most this many obstacle kinds.
pub const MAX_OBSTACLES: usize = 16;
/// What a human who takes over does: the τ(s, a, ·) of the paper's Eq. 1 (`domain.ron`'s
/// `takeover` field; see [`crate::AvPassing::takeover`] and docs/domains.md).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize)]
#[non_exhaustive]
pub enum Takeover {
    /// The paper's reading (Eq. 1: "the probability of the human taking the agent to state s′
    /// when the agent attempted to perform action a in state s"): the human performs the one
    /// attempted action safely, i.e. T(s, a, ·) without its crash outcomes (the crash state and
    /// the doomed states), renormalised. A row whose every outcome crashes keeps the car where
    /// it is (s′ = s), except in a doomed state, where the crash is already certain and τ = T.
    #[default]
    SafeStep,
    /// The authors' later code (CAS-jl): the human completes the whole pass in one step, to
    /// the location's goal, whatever the action (a doomed state still crashes).
    CompletesPass,
}

/// One kind of obstacle and how it slows the pass.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct Obstacle {
    /// Its name (a value of the `obstacle` feature).
    pub name: String,
    /// P(`go` advances one position) while the AV is beside the obstacle in the oncoming lane.
    pub advance: f64,
    /// P(`edge` advances one position) from the edged position or inside the lane.
    pub creep: f64,
}

/// One road location: which obstacle blocks it and how its traffic behaves.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct LocationSpec {
    /// Its name (a value of the `location` feature).
    pub name: String,
    /// Index into [`Spec::obstacles`].
    pub obstacle: usize,
    /// What the AV sees when the oncoming lane first comes into view, over the in-view values
    /// (index 0 = clear, 1 + k = vehicle distance k), normalised to sum to 1.
    pub reveal: Vec<f64>,
    /// P(a rear vehicle fills the space behind the AV) per step.
    pub rear_fill: f64,
    /// One step of oncoming traffic, `moves[from][to]` over the in-view values (the file's
    /// global table with this location's overrides applied), rows normalised.
    pub moves: Vec<Vec<f64>>,
}

/// The validated contents of `domain.ron`.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct Spec {
    /// The model's name.
    pub name: String,
    /// Cost of every action outside the crash state.
    pub step_cost: f64,
    /// Cost of the one action of the crash state (paid once, then the episode ends).
    pub crash_cost: f64,
    /// `position` value: stopped in the own lane behind the obstacle.
    pub behind: String,
    /// `position` value: nose across the centre line, the oncoming lane in view.
    pub edged: String,
    /// `position` values inside the oncoming lane beside the obstacle, in driving order.
    pub lane: Vec<String>,
    /// `position` value: back in the own lane past the obstacle (the goal).
    pub passed: String,
    /// `position` value: hit by an oncoming vehicle (the dead end).
    pub crashed: String,
    /// `oncoming` value: the oncoming lane is out of sight.
    pub unseen: String,
    /// `oncoming` value: in sight and empty.
    pub clear: String,
    /// `oncoming` values: a vehicle in sight, farthest first.
    pub vehicles: Vec<String>,
    /// Index into `vehicles`: a vehicle this far may stop and wait for the AV (priority).
    pub waits_at: usize,
    /// P(a vehicle at `waits_at` that is not yet waiting stops and waits) per step.
    pub wait: f64,
    /// Index into `vehicles`: a vehicle this close hits an AV that is in the oncoming lane.
    pub hits_at: usize,
    /// The obstacle kinds.
    pub obstacles: Vec<Obstacle>,
    /// The locations, in file order.
    pub locations: Vec<LocationSpec>,
    /// What a human who takes over does (τ).
    pub takeover: Takeover,
}

impl Spec {
    /// The `oncoming` feature's values: unseen, clear, then the vehicle distances.
    pub fn oncoming_values(&self) -> Vec<&str> {
        let mut v = vec![self.unseen.as_str(), self.clear.as_str()];
        v.extend(self.vehicles.iter().map(String::as_str));
        v
    }

    /// The `position` feature's values: behind, edged, the lane, passed, crashed.
    pub fn position_values(&self) -> Vec<&str> {
        let mut v = vec![self.behind.as_str(), self.edged.as_str()];
        v.extend(self.lane.iter().map(String::as_str));
        v.push(self.passed.as_str());
        v.push(self.crashed.as_str());
        v
    }
}
