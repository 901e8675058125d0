//! From the parsed `domain.ron` to a checked world: every problem is collected, located, and
//! reported at once.

mod fields;
mod map;
mod messages;
mod reach;
mod world;

use cas_domain::{FileError, Problems, SourceFile};

use crate::locate::Locator;
use crate::schema::{DomainFile, InapplicableSpec, VisibilitySpec};
use crate::{Costs, Crosswalk, Door, Dynamics, Inapplicable, Visibility};
use map::Grid;

#[cfg(test)]
pub(crate) use map::tokens_with_offsets;
pub(crate) use messages::sorted_names;
pub(crate) use world::{Cell, World};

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
    if let Some(kind) = &raw.kind
        && kind != "campus"
    {
        errs.push(loc.error(
            loc.field(None, "kind"),
            format!("kind `{kind}`: this file is read as a campus domain, whose kind is `campus`"),
        ));
    }

    let grid = map::read(&raw, &loc, max_cells, &mut errs)?;
    reach::check(&raw, &loc, &grid, &mut errs);
    let crosswalk_spec = fields::crosswalks(&raw, &loc, &grid, &mut errs);
    let (region_names, region) = fields::regions(&raw, &loc, &grid, &mut errs);
    let (traffic, p_open) = fields::dynamics(&raw, &loc, &mut errs);
    fields::state_count(&loc, &grid, traffic.len(), max_states, &mut errs);
    fields::costs(&raw, &loc, &mut errs);
    fields::task(&raw, &loc, &grid, &mut errs);

    if !errs.is_empty() {
        return Err(errs.into_sorted());
    }

    let Grid {
        n_rows,
        n_cols,
        cells,
        colors,
        mut rooms,
        doors,
        crosswalk_cells,
        ..
    } = grid;
    let c = &raw.costs;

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
