//! The map read cell by cell: its size, the legend and the colours, every cell's symbol.

use std::collections::BTreeMap;

use cas_domain::{FileError, Problems};

use super::messages::and_more;
use super::world::Cell;
use crate::Room;
use crate::locate::{At, Locator};
use crate::schema::{DomainFile, Symbol};

/// The map as read: its cells and what stands on them, with each cell's place in the file.
pub(super) struct Grid<'r> {
    pub(super) n_rows: usize,
    pub(super) n_cols: usize,
    /// Row-major.
    pub(super) cells: Vec<Cell>,
    /// The char offset of each cell in its map row (row-major), to locate later problems.
    pub(super) cell_offset: Vec<usize>,
    pub(super) colors: Vec<String>,
    pub(super) rooms: Vec<Room>,
    /// Each room's cell, by name.
    pub(super) room_at: BTreeMap<&'r str, (usize, usize)>,
    /// Each door's cell and colour, in map order.
    pub(super) doors: Vec<(usize, usize, String)>,
    pub(super) crosswalk_cells: Vec<(usize, usize)>,
}

/// Where the map's value starts.
pub(super) fn map_start(loc: &Locator<'_>) -> Option<At> {
    loc.field(None, "map")
}

impl Grid<'_> {
    /// The position of cell (r, c) in the file.
    pub(super) fn cell_pos(&self, loc: &Locator<'_>, r: usize, c: usize) -> Option<(usize, usize)> {
        loc.pos_shifted(
            loc.nth_str(map_start(loc), r),
            1 + self.cell_offset[r * self.n_cols + c],
        )
    }

    /// An error at cell (r, c).
    pub(super) fn cell_error(
        &self,
        loc: &Locator<'_>,
        r: usize,
        c: usize,
        message: String,
    ) -> FileError {
        loc.error_shifted(
            loc.nth_str(map_start(loc), r),
            1 + self.cell_offset[r * self.n_cols + c],
            message,
        )
    }
}

/// Reads the map of `raw`, rejecting a map of more than `max_cells` cells before any work per
/// cell. Problems go into `errs`; a map whose size or shape leaves its positions meaningless
/// ends the check (`Err`: the problems to report).
pub(super) fn read<'r>(
    raw: &'r DomainFile,
    loc: &Locator<'_>,
    max_cells: usize,
    errs: &mut Problems,
) -> Result<Grid<'r>, Vec<FileError>> {
    let map_at = || map_start(loc);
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
        return Err(std::mem::take(errs).into_sorted());
    }
    Ok(Grid {
        n_rows,
        n_cols,
        cells,
        cell_offset,
        colors,
        rooms,
        room_at,
        doors,
        crosswalk_cells,
    })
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
