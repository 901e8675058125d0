//! `domain.ron` validated into a [`Spec`], every problem reported.

use cas_domain::{FileError, SourceFile, cost_too_large, quoted};

use super::check::{
    Problems, check_name, check_probability, check_unique, distribution, moves_table,
};
use super::file::DomainFile;
use super::{
    LocationSpec, MAX_DISTANCES, MAX_LANE_POSITIONS, MAX_LOCATIONS, MAX_OBSTACLES, Obstacle, Spec,
};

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
