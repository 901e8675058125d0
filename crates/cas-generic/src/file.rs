//! `domain.ron` of a generic domain: the serde schema, as written.

use std::collections::BTreeMap;

use cas_domain::ActionFilter;
use serde::Deserialize;

/// A RON map read in file order: the workspace's one reader (a key given twice is refused by
/// `SourceFile::parse_all`).
pub(crate) use cas_domain::Entries;

/// `domain.ron` as written: the inline fields optional, since a file with a `model` has none
/// of them (which combination is given is checked, and reported, by the validator).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDomainFile {
    /// `generic`, if given (the runner picks this loader by it).
    #[serde(default, deserialize_with = "cas_domain::present")]
    pub(crate) kind: Option<String>,
    pub(crate) name: String,
    #[serde(default, deserialize_with = "cas_domain::present")]
    pub(crate) features: Option<Vec<FeatureFile>>,
    #[serde(default, deserialize_with = "cas_domain::present")]
    pub(crate) actions: Option<Vec<String>>,
    #[serde(default, deserialize_with = "cas_domain::present")]
    pub(crate) states: Option<Vec<StateFile>>,
    #[serde(default, deserialize_with = "cas_domain::present")]
    pub(crate) transitions: Option<Vec<TransitionFile>>,
    #[serde(default, deserialize_with = "cas_domain::present")]
    pub(crate) start: Option<Vec<String>>,
    #[serde(default, deserialize_with = "cas_domain::present")]
    pub(crate) goal: Option<Vec<String>>,
    /// The Storm/PRISM explicit files the model is read from, instead of the inline fields.
    #[serde(default, deserialize_with = "cas_domain::present")]
    pub(crate) model: Option<ModelFile>,
    #[serde(default, deserialize_with = "cas_domain::present")]
    pub(crate) takeover: Option<Vec<TakeoverFile>>,
}

/// An inline generic domain: every part of the model written out in `domain.ron`.
pub(crate) struct DomainFile {
    pub(crate) name: String,
    pub(crate) features: Vec<FeatureFile>,
    pub(crate) actions: Vec<String>,
    pub(crate) states: Vec<StateFile>,
    pub(crate) transitions: Vec<TransitionFile>,
    pub(crate) start: Vec<String>,
    pub(crate) goal: Vec<String>,
}

/// `model: (…)`: the model as a Storm/PRISM explicit triple plus a features file, each path
/// relative to the directory of `domain.ron`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ModelFile {
    pub(crate) tra: String,
    pub(crate) lab: String,
    pub(crate) trew: String,
    pub(crate) features: String,
    pub(crate) goal_label: String,
}

/// The features file of a `model`: the action alphabet, the feature schema, and each state of
/// the explicit model by index, with its name and feature values.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FeaturesFile {
    pub(crate) actions: Vec<String>,
    #[serde(default)]
    pub(crate) features: Vec<FeatureFile>,
    pub(crate) states: Vec<IndexedStateFile>,
}

/// A state of the explicit model: its index in the `.tra`/`.lab` files, name and features.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct IndexedStateFile {
    pub(crate) index: usize,
    pub(crate) name: String,
    #[serde(default)]
    pub(crate) features: Entries<String>,
}

/// A declared state, inline or from a features file: what the declaration checks read.
pub(crate) trait StateDecl {
    /// The state's name.
    fn name(&self) -> &str;
    /// Its feature values, in file order.
    fn features(&self) -> &Entries<String>;
}

impl StateDecl for StateFile {
    fn name(&self) -> &str {
        &self.name
    }
    fn features(&self) -> &Entries<String> {
        &self.features
    }
}

impl StateDecl for IndexedStateFile {
    fn name(&self) -> &str {
        &self.name
    }
    fn features(&self) -> &Entries<String> {
        &self.features
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FeatureFile {
    pub(crate) name: String,
    pub(crate) values: Vec<String>,
    #[serde(default)]
    pub(crate) hidden: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct StateFile {
    pub(crate) name: String,
    #[serde(default)]
    pub(crate) features: Entries<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TransitionFile {
    pub(crate) from: String,
    pub(crate) action: String,
    pub(crate) cost: f64,
    pub(crate) to: Entries<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TakeoverFile {
    pub(crate) when: BTreeMap<String, Vec<String>>,
    pub(crate) actions: ActionFilter,
    pub(crate) to: Option<String>,
}
