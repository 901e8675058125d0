//! The schema of `domain.ron`, as read.

use cas_domain::Entries;
use serde::Deserialize;

use super::Takeover;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct DomainFile {
    /// `av-passing`, if given (the runner's bundle picks this loader by it).
    #[serde(default, deserialize_with = "cas_domain::present")]
    pub(super) kind: Option<String>,
    pub(super) name: String,
    pub(super) costs: CostsFile,
    pub(super) road: RoadFile,
    pub(super) oncoming: OncomingFile,
    pub(super) obstacles: Vec<ObstacleFile>,
    pub(super) locations: Vec<LocationFile>,
    #[serde(default)]
    pub(super) takeover: Takeover,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct CostsFile {
    pub(super) step: f64,
    pub(super) crash: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RoadFile {
    pub(super) behind: String,
    pub(super) edged: String,
    pub(super) lane: Vec<String>,
    pub(super) passed: String,
    pub(super) crashed: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct OncomingFile {
    pub(super) unseen: String,
    pub(super) clear: String,
    pub(super) vehicles: Vec<String>,
    pub(super) waits_at: String,
    pub(super) wait: f64,
    pub(super) hits_at: String,
    pub(super) moves: Entries<Entries<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ObstacleFile {
    pub(super) name: String,
    pub(super) advance: f64,
    pub(super) creep: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct LocationFile {
    pub(super) name: String,
    pub(super) obstacle: String,
    pub(super) reveal: Entries<f64>,
    pub(super) rear_fill: f64,
    #[serde(default)]
    pub(super) moves: Entries<Entries<f64>>,
}
