//! `domain.ron`: the file schema, its validation, and the validated numbers ([`Spec`]).

use std::fmt;
use std::marker::PhantomData;

use cas_domain::{FileError, SourceFile, cost_too_large};
use serde::Deserialize;
use serde::de::{Deserializer, MapAccess, Visitor};

use crate::locate::{Pos, error_at_path, error_at_pos, locate_path, map_keys_from, quoted};

/// At most this many road locations.
pub const MAX_LOCATIONS: usize = 64;
/// At most this many positions inside the oncoming lane.
pub const MAX_LANE_POSITIONS: usize = 16;
/// At most this many oncoming-vehicle distances.
pub const MAX_DISTANCES: usize = 16;
/// At most this many obstacle kinds.
pub const MAX_OBSTACLES: usize = 16;

/// How far a distribution's sum may stray from 1 (the same tolerance as the model check).
const SUM_TOLERANCE: f64 = 1e-9;

/// A RON map read in file order (a key given twice is refused by `SourceFile::parse`).
#[derive(Debug, Clone, Default)]
pub(crate) struct Entries<V>(pub(crate) Vec<(String, V)>);

impl<'de, V: Deserialize<'de>> Deserialize<'de> for Entries<V> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V2<V>(PhantomData<V>);
        impl<'de, V: Deserialize<'de>> Visitor<'de> for V2<V> {
            type Value = Entries<V>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a map from names to values, e.g. {\"none\": 0.8, \"far\": 0.2}")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let mut out = Vec::new();
                while let Some((k, v)) = map.next_entry::<String, V>()? {
                    out.push((k, v));
                }
                Ok(Entries(out))
            }
        }
        d.deserialize_map(V2(PhantomData))
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct DomainFile {
    /// `av-passing`, if given (the runner's bundle picks this loader by it).
    #[serde(default, deserialize_with = "cas_domain::present")]
    kind: Option<String>,
    name: String,
    costs: CostsFile,
    road: RoadFile,
    oncoming: OncomingFile,
    obstacles: Vec<ObstacleFile>,
    locations: Vec<LocationFile>,
    #[serde(default)]
    takeover: Takeover,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CostsFile {
    step: f64,
    crash: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RoadFile {
    behind: String,
    edged: String,
    lane: Vec<String>,
    passed: String,
    crashed: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct OncomingFile {
    unseen: String,
    clear: String,
    vehicles: Vec<String>,
    waits_at: String,
    wait: f64,
    hits_at: String,
    moves: Entries<Entries<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObstacleFile {
    name: String,
    advance: f64,
    creep: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LocationFile {
    name: String,
    obstacle: String,
    reveal: Entries<f64>,
    rear_fill: f64,
    #[serde(default)]
    moves: Entries<Entries<f64>>,
}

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

/// Collects every problem of one file.
struct Problems<'a> {
    src: &'a SourceFile,
    list: Vec<FileError>,
}

impl Problems<'_> {
    fn at(&mut self, path: &[&str], message: impl Into<String>) {
        self.list
            .push(error_at_path(self.src, path, message.into()));
    }

    fn at_pos(&mut self, pos: Option<Pos>, message: impl Into<String>) {
        self.list.push(error_at_pos(self.src, pos, message.into()));
    }

    /// The position at the end of `path`.
    fn pos(&self, path: &[&str]) -> Option<Pos> {
        locate_path(self.src, path)
    }

    /// The key positions of the map starting at `at`.
    fn keys(&self, at: Option<Pos>) -> Vec<Pos> {
        at.map(|p| map_keys_from(self.src, p)).unwrap_or_default()
    }
}

fn valid_name(name: &str) -> bool {
    !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

/// `x` with at most 10 decimals and no trailing zeros (0.9500000000000002 → "0.95").
fn show(x: f64) -> String {
    let s = format!("{x:.10}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

fn is_probability(p: f64) -> bool {
    p.is_finite() && (0.0..=1.0).contains(&p)
}

/// Checks a name's spelling; reports at `path` + the quoted name.
fn check_name(pr: &mut Problems, path: &[&str], what: &str, name: &str) {
    if !valid_name(name) {
        let q = quoted(name);
        let mut p = path.to_vec();
        p.push(&q);
        pr.at(
            &p,
            format!("{what} `{name}` must be non-empty and use only letters, digits, '-' and '_'"),
        );
    }
}

/// Reports names that occur twice in `names` (at the second occurrence, searched after `path`).
fn check_unique(pr: &mut Problems, path: &[&str], what: &str, names: &[&str]) {
    for (i, n) in names.iter().enumerate() {
        if names[..i].contains(n) {
            let q = quoted(n);
            let mut p = path.to_vec();
            p.push(&q);
            p.push(&q);
            pr.at(&p, format!("{what} `{n}` is used twice"));
        }
    }
}

/// Checks a probability field.
fn check_probability(pr: &mut Problems, path: &[&str], what: &str, p: f64) {
    if !is_probability(p) {
        pr.at(
            path,
            format!("{what} is {p}, expected a probability in [0, 1]"),
        );
    }
}

/// Resolves and checks a distribution over `values`, written as a map starting at `at`;
/// returns it normalised, or `None`.
fn distribution(
    pr: &mut Problems,
    at: Option<Pos>,
    what: &str,
    values: &[&str],
    unseen: &str,
    entries: &Entries<f64>,
) -> Option<Vec<f64>> {
    let keys = pr.keys(at);
    let mut out = vec![0.0; values.len()];
    let mut ok = true;
    let mut sum = 0.0;
    for (i, (name, p)) in entries.0.iter().enumerate() {
        let key = keys.get(i).copied().or(at);
        let Some(k) = values.iter().position(|v| v == name) else {
            ok = false;
            if name == unseen {
                pr.at_pos(
                    key,
                    format!("{what}: `{name}` cannot be an outcome here (the lane is in view)"),
                );
            } else {
                pr.at_pos(
                    key,
                    format!(
                        "{what}: unknown oncoming value `{name}` (known: {})",
                        values.join(", ")
                    ),
                );
            }
            continue;
        };
        // A key given twice was refused when the file was parsed.
        if !is_probability(*p) {
            ok = false;
            pr.at_pos(
                key,
                format!("{what}: probability {p} of `{name}` is not in [0, 1]"),
            );
            continue;
        }
        out[k] = *p;
        sum += p;
    }
    if ok && (sum - 1.0).abs() > SUM_TOLERANCE {
        pr.at_pos(at, format!("{what} sums to {}, expected 1", show(sum)));
        ok = false;
    }
    if !ok {
        return None;
    }
    for p in &mut out {
        *p /= sum;
    }
    Some(out)
}

/// Resolves a `moves` table (rows keyed by in-view value) written as a map starting at `at`;
/// `None` entries are rows not given or invalid.
fn moves_table(
    pr: &mut Problems,
    at: Option<Pos>,
    context: &str,
    values: &[&str],
    unseen: &str,
    table: &Entries<Entries<f64>>,
) -> Vec<Option<Vec<f64>>> {
    let keys = pr.keys(at);
    let mut rows: Vec<Option<Vec<f64>>> = vec![None; values.len()];
    for (i, (from, row)) in table.0.iter().enumerate() {
        let key = keys.get(i).copied().or(at);
        let Some(k) = values.iter().position(|v| v == from) else {
            if from == unseen {
                pr.at_pos(
                    key,
                    format!(
                        "{context}: `{from}` has no row (traffic only moves while the lane is in view)"
                    ),
                );
            } else {
                pr.at_pos(
                    key,
                    format!(
                        "{context}: unknown oncoming value `{from}` (known: {})",
                        values.join(", ")
                    ),
                );
            }
            continue;
        };
        // A row given twice was refused when the file was parsed (a map key twice).
        rows[k] = distribution(
            pr,
            key,
            &format!("{context}: the row of `{from}`"),
            values,
            unseen,
            row,
        );
    }
    rows
}

impl Spec {
    /// Parses and validates `domain.ron`, reporting every problem found.
    pub(crate) fn parse(src: &SourceFile) -> Result<Spec, Vec<FileError>> {
        let file: DomainFile = src.parse_all()?;
        let mut pr = Problems {
            src,
            list: Vec::new(),
        };
        let spec = validate(&mut pr, file);
        if pr.list.is_empty() {
            Ok(spec.expect("a spec is produced whenever no problem is reported"))
        } else {
            Err(pr.list)
        }
    }
}

fn validate(pr: &mut Problems, f: DomainFile) -> Option<Spec> {
    if let Some(kind) = &f.kind
        && kind != "av-passing"
    {
        pr.at(
            &["kind"],
            format!("kind `{kind}`: this file is read as an AV domain, whose kind is `av-passing`"),
        );
    }
    check_name(pr, &["name"], "model name", &f.name);
    for (field, cost) in [("step", f.costs.step), ("crash", f.costs.crash)] {
        if !(cost.is_finite() && cost >= 0.0) {
            pr.at(
                &["costs", field],
                format!("`costs.{field}` is {cost}, expected a finite non-negative cost"),
            );
        } else if let Some(message) = cost_too_large(&format!("`costs.{field}`"), cost) {
            pr.at(&["costs", field], message);
        }
    }

    // Road positions.
    let r = &f.road;
    for (field, name) in [
        ("behind", &r.behind),
        ("edged", &r.edged),
        ("passed", &r.passed),
        ("crashed", &r.crashed),
    ] {
        check_name(pr, &["road", field], "position", name);
    }
    for name in &r.lane {
        check_name(pr, &["road", "lane"], "position", name);
    }
    if r.lane.is_empty() {
        pr.at(
            &["road", "lane"],
            "`road.lane` is empty: the oncoming lane needs at least one position beside the obstacle",
        );
    } else if r.lane.len() > MAX_LANE_POSITIONS {
        pr.at(
            &["road", "lane"],
            format!(
                "`road.lane` lists {} positions, at most {MAX_LANE_POSITIONS} are supported",
                r.lane.len()
            ),
        );
    }
    let mut positions = vec![r.behind.as_str(), r.edged.as_str()];
    positions.extend(r.lane.iter().map(String::as_str));
    positions.extend([r.passed.as_str(), r.crashed.as_str()]);
    check_unique(pr, &["road"], "position", &positions);

    // Oncoming values and traffic.
    let o = &f.oncoming;
    let before_values = pr.list.len();
    check_name(pr, &["oncoming", "unseen"], "oncoming value", &o.unseen);
    check_name(pr, &["oncoming", "clear"], "oncoming value", &o.clear);
    for name in &o.vehicles {
        check_name(pr, &["oncoming", "vehicles"], "oncoming value", name);
    }
    if o.vehicles.is_empty() {
        pr.at(
            &["oncoming", "vehicles"],
            "`oncoming.vehicles` is empty: list at least one distance of an oncoming vehicle",
        );
    } else if o.vehicles.len() > MAX_DISTANCES {
        pr.at(
            &["oncoming", "vehicles"],
            format!(
                "`oncoming.vehicles` lists {} distances, at most {MAX_DISTANCES} are supported",
                o.vehicles.len()
            ),
        );
    }
    let mut oncoming = vec![o.unseen.as_str(), o.clear.as_str()];
    oncoming.extend(o.vehicles.iter().map(String::as_str));
    check_unique(pr, &["oncoming"], "oncoming value", &oncoming);
    // Checks that resolve oncoming names only make sense over a sound value list; with a broken
    // one they would repeat the same problem at every use.
    let values_ok = pr.list.len() == before_values;
    let in_view: Vec<&str> = oncoming[1..].to_vec();
    let vehicle_index = |pr: &mut Problems, field: &str, name: &str| {
        let k = o.vehicles.iter().position(|v| v == name);
        if k.is_none() {
            let q = quoted(name);
            pr.at(
                &["oncoming", field, &q],
                format!(
                    "`oncoming.{field}` names `{name}`, which is not a vehicle distance (known: {})",
                    o.vehicles.join(", ")
                ),
            );
        }
        k
    };
    let (waits_at, hits_at) = if values_ok {
        (
            vehicle_index(pr, "waits_at", &o.waits_at),
            vehicle_index(pr, "hits_at", &o.hits_at),
        )
    } else {
        (None, None)
    };
    if waits_at.is_some() && waits_at == hits_at {
        pr.at(
            &["oncoming", "hits_at"],
            format!(
                "`oncoming.waits_at` and `oncoming.hits_at` are both `{}`: a waiting vehicle cannot also be the one that hits",
                o.hits_at
            ),
        );
    }
    check_probability(pr, &["oncoming", "wait"], "`oncoming.wait`", o.wait);
    let at = pr.pos(&["oncoming", "moves"]);
    let global = if !values_ok {
        vec![None; in_view.len()]
    } else {
        moves_table(pr, at, "`oncoming.moves`", &in_view, &o.unseen, &o.moves)
    };
    for (k, row) in global.iter().enumerate() {
        let given = o
            .moves
            .0
            .iter()
            .any(|(from, _)| from.as_str() == in_view[k]);
        if values_ok && row.is_none() && !given {
            pr.at(
                &["oncoming", "moves"],
                format!(
                    "`oncoming.moves` has no row for `{}`: every in-view value needs one",
                    in_view[k]
                ),
            );
        }
    }

    // Obstacles.
    if f.obstacles.is_empty() {
        pr.at(
            &["obstacles"],
            "`obstacles` is empty: declare at least one obstacle kind",
        );
    } else if f.obstacles.len() > MAX_OBSTACLES {
        pr.at(
            &["obstacles"],
            format!(
                "`obstacles` lists {} kinds, at most {MAX_OBSTACLES} are supported",
                f.obstacles.len()
            ),
        );
    }
    let obstacle_names: Vec<&str> = f.obstacles.iter().map(|x| x.name.as_str()).collect();
    check_unique(pr, &["obstacles"], "obstacle", &obstacle_names);
    for ob in &f.obstacles {
        check_name(pr, &["obstacles"], "obstacle", &ob.name);
        let q = quoted(&ob.name);
        for (field, p) in [("advance", ob.advance), ("creep", ob.creep)] {
            check_probability(
                pr,
                &["obstacles", &q, field],
                &format!("obstacle `{}`: `{field}`", ob.name),
                p,
            );
        }
    }

    // Locations.
    if f.locations.is_empty() {
        pr.at(
            &["locations"],
            "`locations` is empty: declare at least one road location",
        );
    } else if f.locations.len() > MAX_LOCATIONS {
        pr.at(
            &["locations"],
            format!(
                "`locations` lists {} locations, at most {MAX_LOCATIONS} are supported",
                f.locations.len()
            ),
        );
    }
    let location_names: Vec<&str> = f.locations.iter().map(|l| l.name.as_str()).collect();
    check_unique(pr, &["locations"], "location", &location_names);
    let mut locations = Vec::new();
    for (l, loc) in f.locations.iter().enumerate() {
        check_name(pr, &["locations"], "location", &loc.name);
        let next_location = f
            .locations
            .get(l + 1)
            .and_then(|n| pr.pos(&["locations", &quoted(&loc.name), &quoted(&n.name)]));
        let q = quoted(&loc.name);
        let ctx = format!("location `{}`", loc.name);
        let obstacle = obstacle_names.iter().position(|n| *n == loc.obstacle);
        if obstacle.is_none() {
            let qo = quoted(&loc.obstacle);
            pr.at(
                &["locations", &q, "obstacle", &qo],
                format!(
                    "{ctx}: unknown obstacle `{}` (known: {})",
                    loc.obstacle,
                    obstacle_names.join(", ")
                ),
            );
        }
        let at = pr.pos(&["locations", &q, "reveal"]);
        let reveal = if !values_ok {
            None
        } else {
            distribution(
                pr,
                at,
                &format!("{ctx}: `reveal`"),
                &in_view,
                &o.unseen,
                &loc.reveal,
            )
        };
        check_probability(
            pr,
            &["locations", &q, "rear_fill"],
            &format!("{ctx}: `rear_fill`"),
            loc.rear_fill,
        );
        // Only this location's own `moves` (not the next location's): search within its entry.
        let at = pr
            .pos(&["locations", &q, "moves"])
            .filter(|p| next_location.is_none_or(|n| *p < n));
        let overrides = if !values_ok {
            vec![None; in_view.len()]
        } else {
            moves_table(
                pr,
                at,
                &format!("{ctx}: `moves`"),
                &in_view,
                &o.unseen,
                &loc.moves,
            )
        };
        let moves: Option<Vec<Vec<f64>>> = global
            .iter()
            .zip(&overrides)
            .map(|(g, l)| l.clone().or_else(|| g.clone()))
            .collect();
        if let (Some(obstacle), Some(reveal), Some(moves)) = (obstacle, reveal, moves) {
            locations.push(LocationSpec {
                name: loc.name.clone(),
                obstacle,
                reveal,
                rear_fill: loc.rear_fill,
                moves,
            });
        }
    }

    if !pr.list.is_empty() {
        return None;
    }
    Some(Spec {
        name: f.name,
        step_cost: f.costs.step,
        crash_cost: f.costs.crash,
        behind: f.road.behind,
        edged: f.road.edged,
        lane: f.road.lane,
        passed: f.road.passed,
        crashed: f.road.crashed,
        unseen: f.oncoming.unseen,
        clear: f.oncoming.clear,
        vehicles: f.oncoming.vehicles,
        waits_at: waits_at?,
        wait: f.oncoming.wait,
        hits_at: hits_at?,
        obstacles: f
            .obstacles
            .into_iter()
            .map(|x| Obstacle {
                name: x.name,
                advance: x.advance,
                creep: x.creep,
            })
            .collect(),
        locations,
        takeover: f.takeover,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entries_keep_file_order_and_duplicates() {
        let e: Entries<f64> = ron::from_str(r#"{"b": 0.5, "a": 0.25, "b": 0.25}"#).unwrap();
        let keys: Vec<&str> = e.0.iter().map(|(k, _)| k.as_str()).collect();
        assert_eq!(keys, ["b", "a", "b"]);
        let err = ron::from_str::<Entries<f64>>("[1.0]").unwrap_err();
        assert!(err.to_string().contains("Expected opening `{`"), "{err}");
    }

    #[test]
    fn sums_are_shown_without_float_noise() {
        assert_eq!(show(0.1 + 0.2 + 0.65), "0.95");
        assert_eq!(show(1.1), "1.1");
        assert_eq!(show(2.0), "2");
    }

    #[test]
    fn names_are_restricted_to_a_safe_alphabet() {
        assert!(valid_name("county-road_2"));
        assert!(!valid_name(""));
        assert!(!valid_name("a/b"));
        assert!(!valid_name("a b"));
    }
}
