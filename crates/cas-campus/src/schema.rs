//! The serde schema of `domain.ron`: what the file says, before any check of what it means.

use cas_domain::Entries;
use serde::Deserialize;

/// The whole of `domain.ron`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct DomainFile {
    /// `campus`, if given (the runner's bundle picks this loader by it).
    #[serde(default, deserialize_with = "cas_domain::present")]
    pub(crate) kind: Option<String>,
    pub(crate) name: String,
    pub(crate) map: Vec<String>,
    pub(crate) legend: Legend,
    pub(crate) colors: Vec<String>,
    pub(crate) regions: Vec<RegionRule>,
    pub(crate) crosswalks: Vec<CrosswalkSpec>,
    pub(crate) dynamics: Dynamics,
    pub(crate) costs: Costs,
    pub(crate) task: Task,
}

/// What the cells of one map symbol are.
#[derive(Clone, Debug, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) enum Symbol {
    /// A plain walkable cell.
    Free,
    /// Not a state: wall, building, road, tree.
    Blocked,
    /// A crosswalk (attributes in `crosswalks`).
    Crosswalk,
    /// A door of the given colour.
    Door { color: String },
    /// A room, named by its symbol.
    Room,
}

/// The legend, in file order (a symbol defined twice is refused by `SourceFile::parse`, as every
/// map key given twice is).
pub(crate) type Legend = Entries<Symbol>;

/// One rectangle of a region: inclusive row and column ranges.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RegionRule {
    pub(crate) name: String,
    pub(crate) rows: (usize, usize),
    pub(crate) cols: (usize, usize),
}

/// A crosswalk's visibility: hidden from the agent.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
pub(crate) enum VisibilitySpec {
    Low,
    High,
}

/// The attributes of one crosswalk cell.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CrosswalkSpec {
    pub(crate) at: (usize, usize),
    pub(crate) name: String,
    pub(crate) visibility: VisibilitySpec,
}

/// What happens to an action that cannot change the state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
pub(crate) enum InapplicableSpec {
    SelfLoop,
    Omit,
}

/// The numbers of T.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Dynamics {
    pub(crate) traffic: Vec<String>,
    pub(crate) entry_traffic: Vec<f64>,
    pub(crate) wait_traffic: Vec<Vec<f64>>,
    pub(crate) open_success: f64,
    pub(crate) inapplicable: InapplicableSpec,
}

/// C(s, a) per action kind.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Costs {
    pub(crate) r#move: f64,
    pub(crate) cross: f64,
    pub(crate) open: f64,
    pub(crate) wait: f64,
}

/// The default task, by room name.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Task {
    pub(crate) start: String,
    pub(crate) goal: String,
}
