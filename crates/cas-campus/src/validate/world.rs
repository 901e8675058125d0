//! The checked world the validator produces, before it becomes an SSP.

use crate::{Costs, Crosswalk, Door, Dynamics, Room};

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
