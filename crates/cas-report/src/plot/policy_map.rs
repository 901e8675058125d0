//! The policy maps: the action and level chosen in every state of a grid cell.

use super::*;

/// The grid size `(rows, cols)` of policy rows with coordinates (largest index + 1, in u64: a
/// row index of u32::MAX does not wrap to an empty grid); `None` when the rows have no
/// coordinates or there are none.
pub(crate) fn grid_size(rows: &[PolicyRow]) -> Option<(u64, u64)> {
    let r = rows.iter().filter_map(|p| p.row).max()?;
    let c = rows.iter().filter_map(|p| p.col).max()?;
    Some((u64::from(r) + 1, u64::from(c) + 1))
}

/// A policy map is drawn for a grid of at most this many rows and columns …
pub const MAX_MAP_SIDE: u64 = 2000;
/// … and at most this many cells: with cells of at least 4 pixels the image then stays below
/// 8000 × 8000 pixels and its bitmap below 50 MB, whatever `policy.csv` says.
pub const MAX_MAP_CELLS: u64 = 1_000_000;

/// `(rows, cols)` as u32 if a policy map of that grid is drawn ([`MAX_MAP_SIDE`],
/// [`MAX_MAP_CELLS`]).
pub(crate) fn drawable(rows: u64, cols: u64) -> Option<(u32, u32)> {
    let fits = rows <= MAX_MAP_SIDE && cols <= MAX_MAP_SIDE && rows * cols <= MAX_MAP_CELLS;
    fits.then_some((rows as u32, cols as u32))
}

/// Why the policy maps of a `rows × cols` grid are not drawn.
pub(crate) fn too_large(trial: u32, rows: u64, cols: u64) -> String {
    format!(
        "trial {trial}'s policy.csv spans a {rows} × {cols} grid, more than a policy map draws \
         (at most {MAX_MAP_SIDE} rows, {MAX_MAP_SIDE} columns and {MAX_MAP_CELLS} cells)"
    )
}

/// One action and level a policy chose in a map cell, and how many of the cell's states chose
/// it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CellChoice {
    /// The action's name.
    pub action: String,
    /// The level's index (its position in the level order).
    pub level: usize,
    /// How many of the cell's states chose this action at this level.
    pub states: usize,
}

/// What a policy map shows in each cell of a `rows × cols` grid for `episode`'s policy rows:
/// every (action, level) the cell's states chose, lowest level first (then by action name),
/// each with its number of states; empty for a cell without states. A cell with several
/// states (an obstacle: a door or crosswalk with its heading, door and traffic variants) thus
/// shows the decision at the obstacle beside the moves of its other states. Rows of other
/// episodes, rows without coordinates, rows outside the grid and rows with unknown levels are
/// ignored.
pub fn cell_choices(
    policy: &[PolicyRow],
    episode: u32,
    levels: &[String],
    rows: u32,
    cols: u32,
) -> Vec<Vec<Vec<CellChoice>>> {
    let (n_rows, n_cols) = (rows as usize, cols as usize);
    let mut cells: Vec<Vec<CellChoice>> = vec![Vec::new(); n_rows * n_cols];
    for p in policy.iter().filter(|p| p.episode == episode) {
        let (Some(r), Some(c)) = (p.row, p.col) else {
            continue;
        };
        let Some(level) = levels.iter().position(|l| *l == p.level) else {
            continue;
        };
        if r >= rows || c >= cols {
            continue;
        }
        let cell = &mut cells[r as usize * n_cols + c as usize];
        match cell
            .iter_mut()
            .find(|x| x.level == level && x.action == p.action)
        {
            Some(x) => x.states += 1,
            None => cell.push(CellChoice {
                action: p.action.clone(),
                level,
                states: 1,
            }),
        }
    }
    for cell in &mut cells {
        cell.sort_by(|a, b| a.level.cmp(&b.level).then_with(|| a.action.cmp(&b.action)));
    }
    let mut cells = cells.into_iter();
    (0..n_rows)
        .map(|_| cells.by_ref().take(n_cols).collect())
        .collect()
}

/// The shortest prefixes (at least one character) that tell `names` apart, in `names`' order.
fn short_names(names: &[String]) -> Vec<String> {
    let prefix = |n: &str, k: usize| n.chars().take(k).collect::<String>();
    let longest = names.iter().map(|n| n.chars().count()).max().unwrap_or(1);
    (1..=longest.max(1))
        .map(|k| names.iter().map(|n| prefix(n, k)).collect::<Vec<_>>())
        .find(|p| {
            let mut sorted = p.clone();
            sorted.sort();
            sorted.dedup();
            sorted.len() == p.len()
        })
        .unwrap_or_else(|| names.to_vec())
}

pub(super) struct PolicyMap<'a> {
    cells: Vec<Vec<Vec<CellChoice>>>,
    levels: &'a [String],
    header: Header,
    cell: u32,
    /// The actions chosen in obstacle cells, sorted, with their letters.
    keys: Vec<(String, String)>,
    /// Over the obstacle cells' states: (action, level, states), as in the cells.
    decisions: Vec<CellChoice>,
}

const MAP_SIDE: u32 = 20;
const LEGEND_WIDTH: u32 = 340;

impl<'a> PolicyMap<'a> {
    pub(super) fn new(
        cells: Vec<Vec<Vec<CellChoice>>>,
        levels: &'a [String],
        header: Header,
        cell: u32,
    ) -> PolicyMap<'a> {
        let mut decisions: Vec<CellChoice> = Vec::new();
        for choices in cells.iter().flatten() {
            if choices.iter().map(|c| c.states).sum::<usize>() < 2 {
                continue;
            }
            for c in choices {
                match decisions
                    .iter_mut()
                    .find(|d| d.level == c.level && d.action == c.action)
                {
                    Some(d) => d.states += c.states,
                    None => decisions.push(c.clone()),
                }
            }
        }
        decisions.sort_by(|a, b| a.level.cmp(&b.level).then_with(|| a.action.cmp(&b.action)));
        let mut actions: Vec<String> = decisions.iter().map(|d| d.action.clone()).collect();
        actions.sort();
        actions.dedup();
        let keys = actions.iter().cloned().zip(short_names(&actions)).collect();
        PolicyMap {
            cells,
            levels,
            header,
            cell,
            keys,
            decisions,
        }
    }

    fn grid(&self) -> (u32, u32) {
        (
            self.cells.len() as u32,
            self.cells.first().map_or(0, |r| r.len() as u32),
        )
    }

    fn key(&self, action: &str) -> &str {
        self.keys
            .iter()
            .find(|(a, _)| a == action)
            .map_or("", |(_, k)| k.as_str())
    }

    fn legend_height(&self) -> u32 {
        40 + 30 * (self.levels.len() as u32 + 1) + 90 + 20 * (self.decisions.len() as u32 + 2)
    }
}

impl Figure for PolicyMap<'_> {
    fn size(&self) -> (u32, u32) {
        let (rows, cols) = self.grid();
        (
            MAP_SIDE + cols * self.cell + MAP_SIDE + LEGEND_WIDTH,
            Header::HEIGHT + 10 + (rows * self.cell + MAP_SIDE).max(self.legend_height()),
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(e2s)?;
        let area = self.header.draw(root)?;
        let (x0, y0, cell) = (MAP_SIDE as i32, 10, self.cell as i32);
        let gap = i32::from(cell >= 8);
        let letter_size = (cell * 3 / 5).clamp(8, 16);
        let letters = TextStyle::from((FONT, letter_size).into_font())
            .color(&BLACK)
            .pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Center,
            ));
        for (r, row) in self.cells.iter().enumerate() {
            for (c, choices) in row.iter().enumerate() {
                let (x, y) = (x0 + c as i32 * cell, y0 + r as i32 * cell);
                let (x1, y1) = (x + cell - gap, y + cell - gap);
                let states: usize = choices.iter().map(|c| c.states).sum();
                if states < 2 {
                    let colour = choices
                        .first()
                        .map_or(EMPTY_CELL, |c| level_colour(c.level));
                    area.draw(&Rectangle::new([(x, y), (x1, y1)], colour.filled()))
                        .map_err(e2s)?;
                    continue;
                }
                // An obstacle cell: one stripe per (action, level), lettered by the action.
                let n = choices.len() as i32;
                let width = x1 - x;
                for (k, choice) in choices.iter().enumerate() {
                    let k = k as i32;
                    let (sx, ex) = (x + width * k / n, x + width * (k + 1) / n);
                    area.draw(&Rectangle::new(
                        [(sx, y), (ex, y1)],
                        level_colour(choice.level).filled(),
                    ))
                    .map_err(e2s)?;
                    if ex - sx >= letter_size / 2 + 2 && y1 - y >= letter_size {
                        area.draw(&Text::new(
                            self.key(&choice.action).to_string(),
                            ((sx + ex) / 2, (y + y1) / 2),
                            letters.clone(),
                        ))
                        .map_err(e2s)?;
                    }
                }
                area.draw(&Rectangle::new([(x, y), (x1, y1)], BLACK.stroke_width(1)))
                    .map_err(e2s)?;
            }
        }
        let (rows, cols) = self.grid();
        area.draw(&Rectangle::new(
            [
                (x0 - 1, y0 - 1),
                (x0 + cols as i32 * cell, y0 + rows as i32 * cell),
            ],
            BLACK.stroke_width(1),
        ))
        .map_err(e2s)?;

        let lx = x0 + cols as i32 * cell + MAP_SIDE as i32;
        let text = TextStyle::from((FONT, 18).into_font()).color(&BLACK);
        let small = TextStyle::from((FONT, 14).into_font()).color(&BLACK);
        area.draw(&Text::new("level chosen", (lx, y0), text.clone()))
            .map_err(e2s)?;
        let entries = self
            .levels
            .iter()
            .enumerate()
            .map(|(i, l)| (level_colour(i), format!("{i}: {l}")))
            .chain(std::iter::once((EMPTY_CELL, "no state".to_string())));
        let mut y = y0 + 34;
        for (colour, label) in entries {
            area.draw(&Rectangle::new(
                [(lx, y), (lx + 20, y + 20)],
                colour.filled(),
            ))
            .map_err(e2s)?;
            area.draw(&Rectangle::new(
                [(lx, y), (lx + 20, y + 20)],
                BLACK.stroke_width(1),
            ))
            .map_err(e2s)?;
            area.draw(&Text::new(label, (lx + 30, y + 2), text.clone()))
                .map_err(e2s)?;
            y += 30;
        }
        y += 10;
        for line in [
            "outlined: a cell of several states (an",
            "obstacle), one stripe per action and",
            "level chosen there, lettered by action",
        ] {
            area.draw(&Text::new(line, (lx, y), small.clone()))
                .map_err(e2s)?;
            y += 18;
        }
        y += 16;
        if !self.decisions.is_empty() {
            area.draw(&Text::new(
                "at obstacle states (states):",
                (lx, y),
                small.clone(),
            ))
            .map_err(e2s)?;
            y += 20;
            for d in &self.decisions {
                let line = format!(
                    "{} = {} at {}: {}",
                    self.key(&d.action),
                    d.action,
                    self.levels[d.level],
                    d.states
                );
                area.draw(&Rectangle::new(
                    [(lx, y + 2), (lx + 12, y + 14)],
                    level_colour(d.level).filled(),
                ))
                .map_err(e2s)?;
                area.draw(&Text::new(line, (lx + 18, y), small.clone()))
                    .map_err(e2s)?;
                y += 20;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(episode: u32, state: &str, row: u32, col: u32, level: &str) -> PolicyRow {
        PolicyRow {
            trial: 0,
            episode,
            state: state.into(),
            row: Some(row),
            col: Some(col),
            action: "go".into(),
            level: level.into(),
        }
    }

    fn levels() -> Vec<String> {
        ["none", "verified", "supervised", "unsupervised"]
            .map(String::from)
            .to_vec()
    }

    fn choice(action: &str, level: usize, states: usize) -> CellChoice {
        CellChoice {
            action: action.into(),
            level,
            states,
        }
    }

    #[test]
    fn a_cell_lists_every_action_and_level_its_states_chose_lowest_level_first() {
        let mut door = vec![
            // cell (0,0), a door: open at verified where closed, go on at unsupervised
            p(0, "a-n closed", 0, 0, "unsupervised"),
            p(0, "a-e open", 0, 0, "unsupervised"),
            p(0, "a-s open", 0, 0, "unsupervised"),
            // cell (0,1): one state
            p(0, "b", 0, 1, "supervised"),
            // cell (1,1): only in episode 5 → empty for episode 0
            p(5, "c", 1, 1, "none"),
        ];
        door[0].action = "open".into();
        door[0].level = "verified".into();
        let cells = cell_choices(&door, 0, &levels(), 2, 2);
        assert_eq!(
            cells,
            vec![
                vec![
                    vec![choice("open", 1, 1), choice("go", 3, 2)],
                    vec![choice("go", 2, 1)]
                ],
                vec![vec![], vec![]]
            ]
        );
        let cells = cell_choices(&door, 5, &levels(), 2, 2);
        assert_eq!(cells[1][1], vec![choice("go", 0, 1)]);
        assert!(cells[0][0].is_empty());
        // The map's key and its totals over obstacle cells (those of several states).
        let map = PolicyMap::new(
            cell_choices(&door, 0, &levels(), 2, 2),
            &[],
            Header::new(&RunSettings::default(), "t", "1 trial"),
            10,
        );
        assert_eq!(
            map.decisions,
            vec![choice("open", 1, 1), choice("go", 3, 2)]
        );
        assert_eq!(map.key("open"), "o");
    }

    #[test]
    fn short_names_are_the_shortest_distinct_prefixes() {
        let names = |xs: &[&str]| xs.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        assert_eq!(
            short_names(&names(&["east", "north", "open"])),
            names(&["e", "n", "o"])
        );
        assert_eq!(
            short_names(&names(&["south", "stop", "wait"])),
            names(&["so", "st", "wa"])
        );
        assert_eq!(short_names(&names(&["a", "ab"])), names(&["a", "ab"]));
        assert!(short_names(&[]).is_empty());
    }

    #[test]
    fn grid_size_is_the_largest_index_plus_one() {
        let rows = vec![p(0, "a", 3, 1, "none"), p(0, "b", 0, 6, "none")];
        assert_eq!(grid_size(&rows), Some((4, 7)));
        let mut no_coords = rows.clone();
        for r in &mut no_coords {
            r.row = None;
            r.col = None;
        }
        assert_eq!(grid_size(&no_coords), None);
    }
}
