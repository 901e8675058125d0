//! The declarations: features, actions, states, and the start and goal sets.

use std::collections::{BTreeMap, BTreeSet};

use super::report::{Report, known, start};
use crate::file::{DomainFile, FeatureFile, StateDecl};
use crate::outline::Node;

/// Features: names and values unique, every feature with a value. Returns each feature's
/// index by name.
pub(super) fn features<'f>(
    list: &'f [FeatureFile],
    top: &Node,
    r: &mut Report<'_>,
) -> BTreeMap<&'f str, usize> {
    let features_node = top.field("features");
    let mut feature_index: BTreeMap<&str, usize> = BTreeMap::new();
    for (k, f) in list.iter().enumerate() {
        let entry = features_node.and_then(|n| n.element(k));
        let here = start(entry, top.field_start("features"));
        let field = |name: &str| entry.map_or(here, |e| e.field_start(name));
        if f.name.is_empty() {
            r.at(
                field("name"),
                format!("features[{k}].name: must not be empty"),
            );
        } else if let Some(&first) = feature_index.get(f.name.as_str()) {
            r.at(
                field("name"),
                format!(
                    "features[{k}].name: feature `{}` is declared twice (first as features[{first}])",
                    f.name
                ),
            );
        } else {
            feature_index.insert(&f.name, k);
        }
        if f.values.is_empty() {
            r.at(
                field("values"),
                format!("features[{k}].values: feature `{}` has no values", f.name),
            );
        }
        if f.values.len() > usize::from(u16::MAX) {
            r.at(
                field("values"),
                format!(
                    "features[{k}].values: feature `{}` has more than 65535 values",
                    f.name
                ),
            );
        }
        let values_node = entry.and_then(|e| e.field("values"));
        for (j, v) in f.values.iter().enumerate() {
            if f.values[..j].contains(v) {
                r.at(
                    start(values_node.and_then(|n| n.element(j)), field("values")),
                    format!(
                        "features[{k}].values: feature `{}` lists value `{v}` twice",
                        f.name
                    ),
                );
            }
        }
    }
    feature_index
}

/// Actions: at least one, names unique. Returns each action's index by name.
pub(super) fn actions<'f>(
    list: &'f [String],
    top: &Node,
    r: &mut Report<'_>,
) -> BTreeMap<&'f str, usize> {
    let actions_node = top.field("actions");
    if list.is_empty() {
        r.at(
            top.field_start("actions"),
            "actions: the domain needs at least one action".into(),
        );
    }
    let mut action_index: BTreeMap<&str, usize> = BTreeMap::new();
    for (k, a) in list.iter().enumerate() {
        let here = start(
            actions_node.and_then(|n| n.element(k)),
            top.field_start("actions"),
        );
        if a.is_empty() {
            r.at(here, format!("actions[{k}]: must not be empty"));
        } else if action_index.contains_key(a.as_str()) {
            r.at(
                here,
                format!("actions[{k}]: action `{a}` is declared twice"),
            );
        } else {
            action_index.insert(a, k);
        }
    }
    action_index
}

/// States: names unique, a declared value for every declared feature. Returns each state's
/// index by name.
pub(super) fn states<'f, S: StateDecl>(
    list: &'f [S],
    features: &[FeatureFile],
    top: &Node,
    r: &mut Report<'_>,
    feature_index: &BTreeMap<&str, usize>,
) -> BTreeMap<&'f str, usize> {
    let states_node = top.field("states");
    if list.is_empty() {
        r.at(
            top.field_start("states"),
            "states: the domain needs at least one state".into(),
        );
    }
    let mut state_index: BTreeMap<&str, usize> = BTreeMap::new();
    for (k, s) in list.iter().enumerate() {
        let entry = states_node.and_then(|n| n.element(k));
        let here = start(entry, top.field_start("states"));
        let field = |name: &str| entry.map_or(here, |e| e.field_start(name));
        if s.name().is_empty() {
            r.at(
                field("name"),
                format!("states[{k}].name: must not be empty"),
            );
        } else if let Some(&first) = state_index.get(s.name()) {
            r.at(
                field("name"),
                format!(
                    "states[{k}].name: state `{}` is declared twice (first as states[{first}])",
                    s.name()
                ),
            );
        } else {
            state_index.insert(s.name(), k);
        }
        let map = entry.and_then(|e| e.field("features"));
        for (j, (feature, value)) in s.features().0.iter().enumerate() {
            let entry_at = map.and_then(|m| m.entry(j));
            let key_at = entry_at.map_or(field("features"), |(key, _)| key.start);
            let value_at = entry_at.map_or(key_at, |(_, v)| v.start);
            match feature_index.get(feature.as_str()) {
                None => r.at(
                    key_at,
                    format!(
                        "states[{k}].features: state `{}`: unknown feature `{feature}` (declared: {})",
                        s.name(),
                        known(features.iter().map(|f| f.name.as_str()))
                    ),
                ),
                // A feature without values is reported once, at its declaration.
                Some(&f)
                    if !features[f].values.is_empty()
                        && !features[f].values.contains(value) =>
                {
                    r.at(
                    value_at,
                    format!(
                        "states[{k}].features: state `{}`: feature `{feature}` has no value `{value}` (declared: {})",
                        s.name(),
                        known(features[f].values.iter().map(String::as_str))
                    ),
                    );
                }
                Some(_) => {}
            }
        }
        for f in features {
            if !f.values.is_empty() && !s.features().0.iter().any(|(name, _)| *name == f.name) {
                r.at(
                    field("name"),
                    format!(
                        "states[{k}].features: state `{}` gives no value for feature `{}`",
                        s.name(),
                        f.name
                    ),
                );
            }
        }
    }
    state_index
}

/// Start and goal sets: known states, each listed once, no start a goal. Returns the goals.
pub(super) fn start_and_goals(
    file: &DomainFile,
    top: &Node,
    r: &mut Report<'_>,
    state_index: &BTreeMap<&str, usize>,
) -> BTreeSet<usize> {
    let mut sets: [BTreeSet<usize>; 2] = Default::default();
    for (set, name) in sets.iter_mut().zip(["start", "goal"]) {
        let names = if name == "start" {
            &file.start
        } else {
            &file.goal
        };
        let node = top.field(name);
        if names.is_empty() {
            r.at(
                top.field_start(name),
                format!("{name}: needs at least one state"),
            );
        }
        for (k, s) in names.iter().enumerate() {
            let here = start(node.and_then(|n| n.element(k)), top.field_start(name));
            match state_index.get(s.as_str()) {
                None => r.at(
                    here,
                    format!(
                        "{name}[{k}]: unknown state `{s}` (states: {})",
                        known(file.states.iter().map(|s| s.name.as_str()))
                    ),
                ),
                Some(&id) => {
                    if !set.insert(id) {
                        r.at(here, format!("{name}[{k}]: state `{s}` is listed twice"));
                    }
                }
            }
        }
    }
    // The start set's duplicates are reported above; its members are checked below.
    let [_, goals] = sets;
    for (k, s) in file.start.iter().enumerate() {
        if state_index
            .get(s.as_str())
            .is_some_and(|id| goals.contains(id))
        {
            r.at(
                start(
                    top.field("start").and_then(|n| n.element(k)),
                    top.field_start("start"),
                ),
                format!(
                    "start[{k}]: state `{s}` is also a goal, so its episodes would have no step"
                ),
            );
        }
    }
    goals
}
