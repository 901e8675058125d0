//! Every state cell has a walkable neighbour, and every walkable cell reaches every room.

use std::collections::BTreeMap;

use cas_domain::Problems;

use super::map::Grid;
use super::world::Cell;
use crate::Room;
use crate::locate::Locator;
use crate::schema::DomainFile;

/// Reports every walled-in cell and every part of the map sealed off from the task's start.
pub(super) fn check(raw: &DomainFile, loc: &Locator<'_>, grid: &Grid<'_>, errs: &mut Problems) {
    let (n_rows, n_cols) = (grid.n_rows, grid.n_cols);
    let (cells, rooms) = (&grid.cells, &grid.rooms);
    let cell_pos = |r: usize, c: usize| grid.cell_pos(loc, r, c);
    let cell_error = |r: usize, c: usize, message: String| grid.cell_error(loc, r, c, message);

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
    let component = components(cells, n_rows, n_cols);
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
        for room in rooms {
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
