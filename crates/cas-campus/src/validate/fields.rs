//! The fields beside the map: crosswalks, regions, dynamics, the state count, costs, the task.

use cas_domain::{Problems, cost_too_large};

use super::map::Grid;
use super::messages::{and_more, sorted_names};
use super::world::Cell;
use crate::locate::Locator;
use crate::schema::DomainFile;

/// The largest |Σ p − 1| accepted for a distribution written in the file.
const SUM_TOLERANCE: f64 = 1e-9;

/// Checks the crosswalk entries against the map; returns the entry of each crosswalk cell.
pub(super) fn crosswalks(
    raw: &DomainFile,
    loc: &Locator<'_>,
    grid: &Grid<'_>,
    errs: &mut Problems,
) -> Vec<Option<usize>> {
    let (n_rows, n_cols) = (grid.n_rows, grid.n_cols);
    let (cells, crosswalk_cells) = (&grid.cells, &grid.crosswalk_cells);
    let cell_pos = |r: usize, c: usize| grid.cell_pos(loc, r, c);
    let cell_error = |r: usize, c: usize, message: String| grid.cell_error(loc, r, c, message);
    let crosswalks_at = || loc.field(None, "crosswalks");
    let mut crosswalk_spec: Vec<Option<usize>> = vec![None; crosswalk_cells.len()];
    let mut crosswalk_names: Vec<&str> = Vec::new();
    for (k, spec) in raw.crosswalks.iter().enumerate() {
        let at = || loc.nth_field(crosswalks_at(), "at", k);
        let (r, c) = spec.at;
        if r >= n_rows || c >= n_cols {
            errs.push(loc.error(
                at(),
                format!(
                    "crosswalk entry at row {r}, column {c} is outside the {n_rows} × {n_cols} map"
                ),
            ));
        } else {
            match cells[r * n_cols + c] {
                Cell::Crosswalk(x) => {
                    if crosswalk_spec[x as usize].replace(k).is_some() {
                        errs.push(loc.error(
                            at(),
                            format!("crosswalk at row {r}, column {c} has two entries"),
                        ));
                    }
                }
                _ => {
                    let sym = raw.map[r].split_whitespace().nth(c).unwrap_or("?");
                    errs.push(loc.error(
                        at(),
                        format!(
                            "crosswalk entry at row {r}, column {c} is on `{sym}`, which is not a crosswalk symbol"
                        ),
                    ));
                }
            }
        }
        let name_at = || loc.nth_field(crosswalks_at(), "name", k);
        if spec.name.is_empty() || spec.name == "none" {
            errs.push(loc.error(
                name_at(),
                format!(
                    "`{}` cannot be a crosswalk name (\"none\" means \"no crosswalk\")",
                    spec.name
                ),
            ));
        } else if crosswalk_names.contains(&spec.name.as_str()) {
            errs.push(loc.error(
                name_at(),
                format!("crosswalk name `{}` is used twice", spec.name),
            ));
        }
        crosswalk_names.push(&spec.name);
    }
    for (x, &(r, c)) in crosswalk_cells.iter().enumerate() {
        if crosswalk_spec[x].is_none() && cell_pos(r, c).is_some_and(|pos| errs.beyond_cap(pos)) {
            errs.count(1);
        } else if crosswalk_spec[x].is_none() {
            errs.push(cell_error(
                r,
                c,
                format!(
                    "crosswalk at row {r}, column {c} has no entry in `crosswalks`: its name and visibility are required"
                ),
            ));
        }
    }
    crosswalk_spec
}

/// Checks the regions; returns their names and the region of every cell (row-major).
pub(super) fn regions(
    raw: &DomainFile,
    loc: &Locator<'_>,
    grid: &Grid<'_>,
    errs: &mut Problems,
) -> (Vec<String>, Vec<u16>) {
    let (n_rows, n_cols) = (grid.n_rows, grid.n_cols);
    let cells = &grid.cells;
    let regions_at = || loc.field(None, "regions");
    let mut region_names: Vec<String> = Vec::new();
    let mut region = vec![u16::MAX; n_rows * n_cols];
    for (k, rule) in raw.regions.iter().enumerate() {
        let at = || loc.nth_field(regions_at(), "name", k);
        if rule.name.is_empty() {
            errs.push(loc.error(at(), "a region needs a non-empty name"));
            continue;
        }
        let (r0, r1) = rule.rows;
        let (c0, c1) = rule.cols;
        if r0 > r1 || c0 > c1 || r1 >= n_rows || c1 >= n_cols {
            errs.push(loc.error(
                at(),
                format!(
                    "region `{}` covers rows {r0}..={r1} and columns {c0}..={c1}, which is empty or leaves the {n_rows} × {n_cols} map",
                    rule.name
                ),
            ));
            continue;
        }
        let id = match region_names.iter().position(|n| *n == rule.name) {
            Some(id) => id,
            None => {
                region_names.push(rule.name.clone());
                region_names.len() - 1
            }
        };
        for r in r0..=r1 {
            for c in c0..=c1 {
                let slot = &mut region[r * n_cols + c];
                if *slot == u16::MAX {
                    *slot = id as u16;
                }
            }
        }
    }
    if region_names.len() > 1000 {
        errs.push(loc.error(regions_at(), "more than 1000 regions"));
    }
    let uncovered: Vec<(usize, usize)> = (0..n_rows * n_cols)
        .filter(|&k| cells[k] != Cell::Blocked && region[k] == u16::MAX)
        .map(|k| (k / n_cols, k % n_cols))
        .collect();
    if let Some(&(r, c)) = uncovered.first() {
        let more = and_more(uncovered.len());
        errs.push(loc.error(
            regions_at(),
            format!(
                "the cell at row {r}, column {c} is in no region{more}: every walkable cell needs one"
            ),
        ));
    }
    (region_names, region)
}

/// Checks the dynamics; returns the traffic levels and the probability that `open` succeeds.
pub(super) fn dynamics(
    raw: &DomainFile,
    loc: &Locator<'_>,
    errs: &mut Problems,
) -> (Vec<String>, f64) {
    let dynamics_at = || loc.field(None, "dynamics");
    let traffic_at = || loc.field(dynamics_at(), "traffic");
    let mut traffic: Vec<String> = Vec::new();
    for (k, level) in raw.dynamics.traffic.iter().enumerate() {
        let at = || loc.nth_str(traffic_at(), k);
        if level.is_empty() || level == "na" {
            errs.push(loc.error(
                at(),
                format!("`{level}` cannot be a traffic level (\"na\" means \"not a crosswalk\")"),
            ));
        } else if traffic.contains(level) {
            errs.push(loc.error(at(), format!("traffic level `{level}` is listed twice")));
        }
        traffic.push(level.clone());
    }
    let n_traffic = traffic.len();
    if n_traffic == 0 {
        errs.push(loc.error(traffic_at(), "a crosswalk needs at least one traffic level"));
    }
    let entry_at = || loc.field(dynamics_at(), "entry_traffic");
    if let Some(problem) = distribution_problem(&raw.dynamics.entry_traffic, n_traffic) {
        errs.push(loc.error(
            entry_at(),
            format!("`entry_traffic` {problem} (one probability per traffic level)"),
        ));
    }
    let wait_at = || loc.field(dynamics_at(), "wait_traffic");
    if raw.dynamics.wait_traffic.len() != n_traffic {
        errs.push(loc.error(
            wait_at(),
            format!(
                "`wait_traffic` has {} rows, expected one per traffic level ({n_traffic})",
                raw.dynamics.wait_traffic.len()
            ),
        ));
    }
    for (k, row) in raw.dynamics.wait_traffic.iter().enumerate() {
        if let Some(problem) = distribution_problem(row, n_traffic) {
            let from = traffic
                .get(k)
                .map_or(String::new(), |t| format!(" (from `{t}`)"));
            errs.push(loc.error(
                loc.nth_bracket(wait_at(), k + 1),
                format!("`wait_traffic` row {k}{from} {problem}"),
            ));
        }
    }
    let p_open = raw.dynamics.open_success;
    if !(p_open > 0.0 && p_open <= 1.0) {
        errs.push(loc.error(
            loc.field(dynamics_at(), "open_success"),
            format!("`open_success` is {p_open}, expected a probability in (0, 1]"),
        ));
    }
    (traffic, p_open)
}

/// Checks the state count, which the limit on cells does not bound (traffic levels multiply
/// it), against `max_states`.
pub(super) fn state_count(
    loc: &Locator<'_>,
    grid: &Grid<'_>,
    n_traffic: usize,
    max_states: usize,
    errs: &mut Problems,
) {
    let (cells, doors, crosswalk_cells) = (&grid.cells, &grid.doors, &grid.crosswalk_cells);
    let traffic_at = || loc.field(loc.field(None, "dynamics"), "traffic");
    let n_plain = cells
        .iter()
        .filter(|c| matches!(c, Cell::Free | Cell::Room(_)))
        .count();
    let n_states = n_plain
        .saturating_add(doors.len().saturating_mul(8))
        .saturating_add(
            crosswalk_cells
                .len()
                .saturating_mul(4)
                .saturating_mul(n_traffic),
        );
    if n_states > max_states {
        errs.push(loc.error(
            traffic_at(),
            format!("the model would have {n_states} states, more than the limit of {max_states}"),
        ));
    }
}

/// Checks the costs.
pub(super) fn costs(raw: &DomainFile, loc: &Locator<'_>, errs: &mut Problems) {
    let costs_at = || loc.field(None, "costs");
    let c = &raw.costs;
    for (name, value) in [
        ("move", c.r#move),
        ("cross", c.cross),
        ("open", c.open),
        ("wait", c.wait),
    ] {
        if !(value.is_finite() && value >= 0.0) {
            errs.push(loc.error(
                loc.field(costs_at(), name),
                format!("cost `{name}` is {value}, expected a finite non-negative number"),
            ));
        } else if let Some(message) = cost_too_large(&format!("cost `{name}`"), value) {
            errs.push(loc.error(loc.field(costs_at(), name), message));
        }
    }
}

/// Checks that the task's start and goal are rooms on the map.
pub(super) fn task(raw: &DomainFile, loc: &Locator<'_>, grid: &Grid<'_>, errs: &mut Problems) {
    let (rooms, room_at) = (&grid.rooms, &grid.room_at);
    let task_at = || loc.field(None, "task");
    for (field, room) in [("start", &raw.task.start), ("goal", &raw.task.goal)] {
        if !room_at.contains_key(room.as_str()) {
            let field_at = loc.field(task_at(), field);
            errs.push(loc.error(
                loc.nth_str(field_at, 0),
                format!(
                    "the task's {field} `{room}` is not a room on the map (rooms: {})",
                    sorted_names(rooms.iter().map(|r| r.name.as_str()))
                ),
            ));
        }
    }
}

/// What is wrong with `p` as a distribution over `n` outcomes, if anything.
fn distribution_problem(p: &[f64], n: usize) -> Option<String> {
    if p.len() != n {
        return Some(format!("has {} entries, expected {n}", p.len()));
    }
    if let Some(x) = p
        .iter()
        .find(|x| !(x.is_finite() && (0.0..=1.0).contains(*x)))
    {
        return Some(format!(
            "contains {x}, which is not a probability in [0, 1]"
        ));
    }
    let sum: f64 = p.iter().sum();
    if (sum - 1.0).abs() > SUM_TOLERANCE {
        return Some(format!("sums to {sum}, expected 1"));
    }
    None
}
