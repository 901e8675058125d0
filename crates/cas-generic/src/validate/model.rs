//! The model built from a checked file, and the takeover rules compiled against it.

use std::collections::BTreeMap;

use cas_domain::{
    DomainBuilder, DomainError, DomainModel, FeatureSchema, Pattern, PatternError, StateId,
};

use super::report::{Report, known, start};
use crate::TakeoverRule;
use crate::file::{DomainFile, FeatureFile, TakeoverFile};
use crate::outline::Node;

/// The feature schema the declarations give, hidden features marked.
pub(super) fn schema(features: &[FeatureFile]) -> Result<FeatureSchema, DomainError> {
    FeatureSchema::new(features.iter().map(|f| (f.name.clone(), f.values.clone()))).and_then(
        |schema| {
            schema.with_hidden(
                features
                    .iter()
                    .filter(|f| f.hidden)
                    .map(|f| f.name.as_str()),
            )
        },
    )
}

/// The model with its start and goal states; `None` (the problems in `r`) if the builder
/// refuses what the checks let through.
pub(super) fn model(
    file: &DomainFile,
    top: &Node,
    r: &mut Report<'_>,
    state_index: &BTreeMap<&str, usize>,
) -> Option<(DomainModel, Vec<StateId>, Vec<StateId>)> {
    let schema = schema(&file.features);
    let unexpected = |r: &mut Report<'_>, e: String| {
        r.at(top.start, format!("the model could not be built: {e}"));
    };
    let schema = match schema {
        Ok(schema) => schema,
        Err(e) => {
            unexpected(r, e.to_string());
            return None;
        }
    };
    let mut b = DomainBuilder::new(file.name.clone(), file.actions.iter().cloned(), schema);
    for s in &file.states {
        if let Err(e) = b.add_state(
            s.name.clone(),
            s.features.0.iter().map(|(f, v)| (f.as_str(), v.as_str())),
        ) {
            unexpected(r, e.to_string());
        }
    }
    for t in &file.transitions {
        let from = StateId::new(state_index[t.from.as_str()]);
        let to =
            t.to.0
                .iter()
                .map(|(name, p)| (StateId::new(state_index[name.as_str()]), *p));
        if let Err(e) = b.add_action(from, &t.action, t.cost, to) {
            unexpected(r, e.to_string());
        }
    }
    if !r.errors.is_empty() {
        return None;
    }
    let start_ids: Vec<StateId> = file
        .start
        .iter()
        .map(|s| StateId::new(state_index[s.as_str()]))
        .collect();
    let goal_ids: Vec<StateId> = file
        .goal
        .iter()
        .map(|s| StateId::new(state_index[s.as_str()]))
        .collect();
    let model = match b.build(start_ids[0], goal_ids.iter().copied()) {
        Ok(model) => model,
        Err(e) => {
            unexpected(r, e.to_string());
            return None;
        }
    };
    Some((model, start_ids, goal_ids))
}

/// The takeover rules compiled against `model` (`None` without the field); problems into `r`.
pub(super) fn takeover(
    rules: Option<&[TakeoverFile]>,
    top: &Node,
    r: &mut Report<'_>,
    model: &DomainModel,
) -> Option<Vec<TakeoverRule>> {
    rules.map(|rules| {
        let node = top.field("takeover");
        rules
            .iter()
            .enumerate()
            .filter_map(|(k, rule)| {
                takeover_rule(
                    r,
                    k,
                    rule,
                    node.and_then(|n| n.element(k)),
                    top.field_start("takeover"),
                    model,
                )
            })
            .collect::<Vec<_>>()
    })
}

/// Takeover rule `k` compiled against the model (hidden features allowed: τ is the world's),
/// or its problems reported.
fn takeover_rule(
    r: &mut Report<'_>,
    k: usize,
    rule: &TakeoverFile,
    entry: Option<&Node>,
    fallback: usize,
    model: &DomainModel,
) -> Option<TakeoverRule> {
    let here = start(entry, fallback);
    let field = |name: &str| entry.map_or(here, |e| e.field_start(name));
    let pattern = Pattern {
        when: rule.when.clone(),
        actions: rule.actions.clone(),
    };
    let text = r.src.text();
    // The node among `nodes` whose text is the quoted `name`.
    let quoted = |nodes: Vec<&Node>, name: &str| {
        let needle = format!("\"{name}\"");
        nodes
            .into_iter()
            .find(|n| text[n.start..].starts_with(&needle))
            .map(|n| n.start)
    };
    let when = entry.and_then(|e| e.field("when"));
    let when_entry = |feature: &str| {
        let entries: Vec<(&Node, &Node)> = (0..).map_while(|j| when?.entry(j)).collect();
        let key = quoted(entries.iter().map(|e| e.0).collect(), feature)?;
        entries.into_iter().find(|e| e.0.start == key)
    };
    let compiled = pattern.compile_all(model).map_err(|errors| {
        for e in errors {
            let at = match &e {
                PatternError::UnknownAction { action, .. } => {
                    // `Only([…])`: the wrapper's one element is the list of names.
                    let list = entry
                        .and_then(|e| e.field("actions"))
                        .and_then(|a| a.element(0));
                    let names: Vec<&Node> = (0..)
                        .map_while(|j| list.and_then(|l| l.element(j)))
                        .collect();
                    quoted(names, action).unwrap_or_else(|| field("actions"))
                }
                PatternError::NoActions => field("actions"),
                PatternError::UnknownValue { feature, value, .. } => when_entry(feature)
                    .and_then(|(_, values)| {
                        let names: Vec<&Node> = (0..).map_while(|j| values.element(j)).collect();
                        quoted(names, value)
                    })
                    .unwrap_or_else(|| field("when")),
                PatternError::UnknownFeature { feature, .. }
                | PatternError::HiddenFeature { feature }
                | PatternError::NoValues { feature } => {
                    when_entry(feature).map_or_else(|| field("when"), |(key, _)| key.start)
                }
                _ => field("when"),
            };
            r.at(at, format!("takeover[{k}]: {e}"));
        }
    });
    let to = match &rule.to {
        None => Some(None),
        Some(name) => match model.state_id(name) {
            Some(id) => Some(Some(id)),
            None => {
                r.at(
                    field("to"),
                    format!(
                        "takeover[{k}].to: unknown state `{name}` (states: {})",
                        known((0..model.n_states()).map(|i| model.state_name(StateId::new(i))))
                    ),
                );
                None
            }
        },
    };
    Some(TakeoverRule {
        pattern: compiled.ok()?,
        to: to?,
    })
}
