//! From the parsed `domain.ron` to a checked world: every problem is collected, located, and
//! reported at once.

use std::collections::BTreeMap;

use cas_domain::{FileError, Problems, SourceFile, cost_too_large};

use crate::locate::Locator;
use crate::schema::{DomainFile, InapplicableSpec, Symbol, VisibilitySpec};
use crate::{Costs, Crosswalk, Door, Dynamics, Inapplicable, Room, Visibility};

/// The largest |Σ p − 1| accepted for a distribution written in the file.
const SUM_TOLERANCE: f64 = 1e-9;

/// What one map cell is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Cell {
    Blocked,
    Free,
    /// Index into `World::rooms`.
    Room(u32),
    /// Index into `World::doors`.
    Door(u32),
    /// Index into `World::crosswalks`.
    Crosswalk(u32),
}

/// A checked campus, before it becomes an SSP.
#[derive(Debug)]
pub(crate) struct World {
    pub(crate) name: String,
    pub(crate) n_rows: usize,
    pub(crate) n_cols: usize,
    /// Row-major.
    pub(crate) cells: Vec<Cell>,
    /// Region index per cell (row-major); meaningful for state cells only.
    pub(crate) region: Vec<u16>,
    pub(crate) region_names: Vec<String>,
    pub(crate) colors: Vec<String>,
    pub(crate) rooms: Vec<Room>,
    pub(crate) doors: Vec<Door>,
    pub(crate) crosswalks: Vec<Crosswalk>,
    pub(crate) dynamics: Dynamics,
    pub(crate) costs: Costs,
    pub(crate) task: (String, String),
}

/// Size limits (the public ones are [`crate::MAX_CELLS`] and [`crate::MAX_STATES`]; tests use
/// small ones).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Limits {
    pub(crate) cells: usize,
    pub(crate) states: usize,
}

/// Parses and checks `file`, rejecting a map of more than `limits.cells` cells before any work
/// per cell, and a model of more than `limits.states` states before it is built.
pub(crate) fn validate(file: &SourceFile, limits: Limits) -> Result<World, Vec<FileError>> {
    let Limits {
        cells: max_cells,
        states: max_states,
    } = limits;
    let raw: DomainFile = file.parse_all()?;
    let loc = Locator::new(file);
    let mut errs = Problems::new();
    let map_at = || loc.field(None, "map");
    if let Some(kind) = &raw.kind
        && kind != "campus"
    {
        errs.push(loc.error(
            loc.field(None, "kind"),
            format!("kind `{kind}`: this file is read as a campus domain, whose kind is `campus`"),
        ));
    }

    // Size first: nothing below should allocate per cell for an absurd map.
    let n_rows = raw.map.len();
    if n_rows == 0 {
        return Err(vec![loc.error(map_at(), "the map has no rows")]);
    }
    let n_cols = raw.map[0].split_whitespace().count();
    if n_rows.saturating_mul(n_cols) > max_cells {
        return Err(vec![loc.error(
            map_at(),
            format!(
                "the map is {n_rows} rows × {n_cols} columns (as row 0), more than the limit of {max_cells} cells"
            ),
        )]);
    }
    let mut widths: Vec<usize> = Vec::with_capacity(n_rows);
    let mut n_tokens = 0usize;
    for row in &raw.map {
        let w = row.split_whitespace().take(max_cells + 1).count();
        n_tokens = n_tokens.saturating_add(w);
        if n_tokens > max_cells {
            return Err(vec![loc.error(
                map_at(),
                format!("the map's rows hold more than the limit of {max_cells} cells"),
            )]);
        }
        widths.push(w);
    }
    if n_cols == 0 {
        return Err(vec![loc.error(
            loc.nth_str(map_at(), 0),
            "map row 0 is empty: write one symbol per cell, separated by spaces",
        )]);
    }
    let ragged: Vec<usize> = (0..n_rows).filter(|&i| widths[i] != n_cols).collect();
    for &i in &ragged {
        let row_at = loc.nth_str(map_at(), i);
        if loc.pos(row_at).is_some_and(|pos| errs.beyond_cap(pos)) {
            errs.count(1);
            continue;
        }
        errs.push(loc.error(
            row_at,
            format!(
                "map row {i} has {} cells, but row 0 has {n_cols}: every row must have the same length",
                widths[i]
            ),
        ));
    }

    // Legend and colours.
    let legend_at = || loc.field(None, "legend");
    let colors_at = || loc.field(None, "colors");
    let mut colors: Vec<String> = Vec::new();
    for (k, color) in raw.colors.iter().enumerate() {
        let at = || loc.nth_str(colors_at(), k);
        if color.is_empty() || color == "none" {
            errs.push(loc.error(
                at(),
                format!("`{color}` cannot be a door colour (\"none\" means \"no door\")"),
            ));
        } else if colors.contains(color) {
            errs.push(loc.error(at(), format!("door colour `{color}` is listed twice")));
        } else {
            colors.push(color.clone());
        }
    }
    let mut symbols: BTreeMap<&str, usize> = BTreeMap::new();
    for (k, (sym, kind)) in raw.legend.0.iter().enumerate() {
        let at = || loc.str_eq(legend_at(), sym);
        if sym.is_empty() || sym.chars().any(char::is_whitespace) {
            errs.push(loc.error(
                at(),
                format!(
                    "legend symbol `{sym}` must be non-empty and contain no whitespace (whitespace separates map cells)"
                ),
            ));
        }
        if *kind == Symbol::Room && sym.starts_with('(') {
            errs.push(loc.error(
                at(),
                format!(
                    "room symbol `{sym}` cannot start with `(`: plain cells are named `(row,col)`"
                ),
            ));
        }
        if let Symbol::Door { color } = kind
            && !colors.contains(color)
            && !raw.colors.contains(color)
        {
            errs.push(loc.error(
                loc.nth_str(at(), 0),
                format!(
                    "door symbol `{sym}` has colour `{color}`, which `colors` does not list (listed: {})",
                    raw.colors.join(", ")
                ),
            ));
        }
        symbols.insert(sym.as_str(), k);
    }
    let known_symbols = || {
        raw.legend
            .0
            .iter()
            .map(|(s, _)| s.as_str())
            .collect::<Vec<_>>()
            .join(" ")
    };

    // Cells, symbol by symbol. Unknown symbols are grouped: the first cell and a count.
    let mut cells: Vec<Cell> = Vec::with_capacity(n_rows * n_cols);
    let mut unknown: BTreeMap<&str, (usize, usize, usize, usize)> = BTreeMap::new();
    let mut rooms: Vec<Room> = Vec::new();
    let mut room_at: BTreeMap<&str, (usize, usize)> = BTreeMap::new();
    let mut doors: Vec<(usize, usize, String)> = Vec::new();
    let mut crosswalk_cells: Vec<(usize, usize)> = Vec::new();
    // The map position (token, char offset) of each cell, to locate later problems.
    let mut cell_offset: Vec<usize> = Vec::with_capacity(n_rows * n_cols);
    for (i, row) in raw.map.iter().enumerate() {
        for (j, (offset, sym)) in tokens_with_offsets(row).enumerate() {
            let cell = match symbols.get(sym).map(|&k| &raw.legend.0[k].1) {
                None => {
                    let e = unknown.entry(sym).or_insert((i, j, offset, 0));
                    e.3 += 1;
                    Cell::Blocked
                }
                Some(Symbol::Blocked) => Cell::Blocked,
                Some(Symbol::Free) => Cell::Free,
                Some(Symbol::Room) => {
                    if room_at.contains_key(sym)
                        && loc
                            .pos_shifted(loc.nth_str(map_at(), i), 1 + offset)
                            .is_some_and(|pos| errs.beyond_cap(pos))
                    {
                        errs.count(1);
                        Cell::Free
                    } else if let Some(&(r0, c0)) = room_at.get(sym) {
                        errs.push(loc.error_shifted(
                            loc.nth_str(map_at(), i),
                            1 + offset,
                            format!(
                                "room `{sym}` appears twice: at row {r0}, column {c0} and at row {i}, column {j} (room names must be unique)"
                            ),
                        ));
                        Cell::Free
                    } else {
                        room_at.insert(sym, (i, j));
                        rooms.push(Room {
                            name: sym.to_string(),
                            cell: (i, j),
                            region: String::new(),
                        });
                        Cell::Room(rooms.len() as u32 - 1)
                    }
                }
                Some(Symbol::Door { color }) => {
                    doors.push((i, j, color.clone()));
                    Cell::Door(doors.len() as u32 - 1)
                }
                Some(Symbol::Crosswalk) => {
                    crosswalk_cells.push((i, j));
                    Cell::Crosswalk(crosswalk_cells.len() as u32 - 1)
                }
            };
            if widths[i] == n_cols {
                cells.push(cell);
                cell_offset.push(offset);
            }
        }
    }
    let mut unknown: Vec<_> = unknown.into_iter().collect();
    unknown.sort_by_key(|&(_, (i, _, offset, _))| (i, offset));
    for (sym, (i, j, offset, count)) in &unknown {
        let row_at = loc.nth_str(map_at(), *i);
        if loc
            .pos_shifted(row_at, 1 + offset)
            .is_some_and(|pos| errs.beyond_cap(pos))
        {
            errs.count(1);
            continue;
        }
        let more = and_more(*count);
        errs.push(loc.error_shifted(
            row_at,
            1 + offset,
            format!(
                "unknown map symbol `{sym}` at row {i}, column {j}{more}; the legend defines: {}",
                known_symbols()
            ),
        ));
    }
    if !ragged.is_empty() {
        // Without a rectangle, positions mean nothing: stop here.
        return Err(errs.into_sorted());
    }
    let cell_pos = |r: usize, c: usize| {
        loc.pos_shifted(loc.nth_str(map_at(), r), 1 + cell_offset[r * n_cols + c])
    };
    let cell_error = |r: usize, c: usize, message: String| {
        loc.error_shifted(
            loc.nth_str(map_at(), r),
            1 + cell_offset[r * n_cols + c],
            message,
        )
    };

    // Every state cell must have a walkable neighbour.
    for r in 0..n_rows {
        for c in 0..n_cols {
            let cell = cells[r * n_cols + c];
            if cell == Cell::Blocked {
                continue;
            }
            let open = neighbours(r, c, n_rows, n_cols)
                .any(|(a, b)| cells[a * n_cols + b] != Cell::Blocked);
            if !open && cell_pos(r, c).is_some_and(|pos| errs.beyond_cap(pos)) {
                errs.count(1);
            } else if !open {
                let what = match cell {
                    Cell::Room(k) => format!("room `{}`", rooms[k as usize].name),
                    Cell::Door(_) => "door".to_string(),
                    Cell::Crosswalk(_) => "crosswalk".to_string(),
                    _ => "free cell".to_string(),
                };
                errs.push(cell_error(
                    r,
                    c,
                    format!(
                        "{what} at row {r}, column {c} is walled in: none of its four neighbours is walkable"
                    ),
                ));
            }
        }
    }

    // Every walkable cell must reach every room: a random task may join any two rooms, and
    // the competence χ is solved over every state, so a pocket no path joins to the rest
    // would fail a run later (with state numbers). The walkable cells fall into components
    // (4-neighbours, both ways: a door can be opened and passed, a crosswalk crossed, from
    // either side); every component but the one of the task's start room (of the first room,
    // if the start is not a room) is reported once, at its first room or else its first cell.
    // A walled-in cell is its own component and was reported above.
    let component = components(&cells, n_rows, n_cols);
    let start_room = rooms.iter().find(|r| r.name == raw.task.start);
    if let Some(home) = start_room.or(rooms.first()) {
        let cell_of = |(r, c): (usize, usize)| r * n_cols + c;
        let home_component = component[cell_of(home.cell)];
        let home_text = format!(
            "room `{}` at row {}, column {}{}",
            home.name,
            home.cell.0,
            home.cell.1,
            if start_room.is_some() {
                " (the task's start)"
            } else {
                ""
            }
        );
        // Per other component: its first cell, its size, its rooms (in map order).
        let mut sealed: BTreeMap<u32, (usize, usize, Vec<&Room>)> = BTreeMap::new();
        for (k, &id) in component.iter().enumerate() {
            if id != u32::MAX && id != home_component {
                sealed.entry(id).or_insert((k, 0, Vec::new())).1 += 1;
            }
        }
        for room in &rooms {
            if let Some(group) = sealed.get_mut(&component[cell_of(room.cell)]) {
                group.2.push(room);
            }
        }
        for (first, size, group_rooms) in sealed.values() {
            let walled_in = *size == 1
                && !neighbours(first / n_cols, first % n_cols, n_rows, n_cols)
                    .any(|(a, b)| cells[a * n_cols + b] != Cell::Blocked);
            if walled_in {
                continue;
            }
            let (r, c) = group_rooms
                .first()
                .map_or((first / n_cols, first % n_cols), |room| room.cell);
            if cell_pos(r, c).is_some_and(|pos| errs.beyond_cap(pos)) {
                errs.count(1);
                continue;
            }
            let what = match group_rooms.as_slice() {
                [] => format!("the pocket of {size} walkable cells at row {r}, column {c}"),
                [room] => format!("room `{}` at row {r}, column {c}", room.name),
                [room, rest @ ..] => format!(
                    "room `{}` at row {r}, column {c} (and {} sealed off with it: {})",
                    room.name,
                    if rest.len() == 1 { "room" } else { "rooms" },
                    rest.iter()
                        .map(|r| format!("`{}`", r.name))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            };
            errs.push(cell_error(
                r,
                c,
                format!(
                    "{what} cannot reach {home_text}: no walkable path joins them, and every \
                     walkable cell must reach every room"
                ),
            ));
        }
    }

    // Crosswalk attributes.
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

    // Regions.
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

    // Dynamics.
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

    // The state count, which the limit on cells does not bound (traffic levels multiply it).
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

    // Costs.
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

    // The task.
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

    if !errs.is_empty() {
        return Err(errs.into_sorted());
    }

    let region_of = |r: usize, c: usize| region_names[region[r * n_cols + c] as usize].clone();
    for room in &mut rooms {
        room.region = region_of(room.cell.0, room.cell.1);
    }
    let doors = doors
        .into_iter()
        .map(|(r, c, color)| Door {
            cell: (r, c),
            color,
            region: region_of(r, c),
        })
        .collect();
    let crosswalks = crosswalk_cells
        .iter()
        .zip(&crosswalk_spec)
        .map(|(&(r, c), spec)| {
            let spec = &raw.crosswalks[spec.expect(
                "a crosswalk without an entry is reported above, and problems return early",
            )];
            Crosswalk {
                cell: (r, c),
                name: spec.name.clone(),
                visibility: match spec.visibility {
                    VisibilitySpec::Low => Visibility::Low,
                    VisibilitySpec::High => Visibility::High,
                },
                region: region_of(r, c),
            }
        })
        .collect();
    Ok(World {
        name: raw.name,
        n_rows,
        n_cols,
        cells,
        region,
        region_names,
        colors,
        rooms,
        doors,
        crosswalks,
        dynamics: Dynamics {
            traffic,
            entry_traffic: raw.dynamics.entry_traffic,
            wait_traffic: raw.dynamics.wait_traffic,
            open_success: p_open,
            inapplicable: match raw.dynamics.inapplicable {
                InapplicableSpec::SelfLoop => Inapplicable::SelfLoop,
                InapplicableSpec::Omit => Inapplicable::Omit,
            },
        },
        costs: Costs {
            r#move: c.r#move,
            cross: c.cross,
            open: c.open,
            wait: c.wait,
        },
        task: (raw.task.start, raw.task.goal),
    })
}

/// Names sorted and comma separated, for messages.
pub(crate) fn sorted_names<'a>(names: impl Iterator<Item = &'a str>) -> String {
    let mut names: Vec<&str> = names.collect();
    names.sort_unstable();
    names.join(", ")
}

/// " (and N more cells)" for `count` occurrences of a problem, of which the first is named.
fn and_more(count: usize) -> String {
    match count {
        0 | 1 => String::new(),
        2 => " (and 1 more cell)".to_string(),
        n => format!(" (and {} more cells)", n - 1),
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

/// The whitespace-separated symbols of a row with their char offsets in the row.
pub(crate) fn tokens_with_offsets(row: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut chars = 0usize;
    let mut rest = row;
    std::iter::from_fn(move || {
        let skip = rest.len() - rest.trim_start().len();
        chars += rest[..skip].chars().count();
        rest = &rest[skip..];
        if rest.is_empty() {
            return None;
        }
        let end = rest.find(char::is_whitespace).unwrap_or(rest.len());
        let (tok, tail) = rest.split_at(end);
        let at = chars;
        chars += tok.chars().count();
        rest = tail;
        Some((at, tok))
    })
}

/// The connected component of every walkable cell (4-neighbours), numbered from 0 in map order
/// (row-major by each component's first cell); `u32::MAX` for a blocked cell.
fn components(cells: &[Cell], n_rows: usize, n_cols: usize) -> Vec<u32> {
    let mut component = vec![u32::MAX; cells.len()];
    let mut next = 0u32;
    let mut stack = Vec::new();
    for k in 0..cells.len() {
        if cells[k] == Cell::Blocked || component[k] != u32::MAX {
            continue;
        }
        component[k] = next;
        stack.push(k);
        while let Some(j) = stack.pop() {
            for (a, b) in neighbours(j / n_cols, j % n_cols, n_rows, n_cols) {
                let i = a * n_cols + b;
                if cells[i] != Cell::Blocked && component[i] == u32::MAX {
                    component[i] = next;
                    stack.push(i);
                }
            }
        }
        next += 1;
    }
    component
}

/// The in-bounds 4-neighbours of (r, c).
pub(crate) fn neighbours(
    r: usize,
    c: usize,
    n_rows: usize,
    n_cols: usize,
) -> impl Iterator<Item = (usize, usize)> {
    [(1isize, 0isize), (0, -1), (-1, 0), (0, 1)]
        .into_iter()
        .filter_map(move |(dr, dc)| {
            let a = r.checked_add_signed(dr)?;
            let b = c.checked_add_signed(dc)?;
            (a < n_rows && b < n_cols).then_some((a, b))
        })
}
