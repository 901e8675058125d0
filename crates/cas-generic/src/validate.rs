//! `domain.ron` checked entry by entry and built into a [`Generic`].

use std::collections::{BTreeMap, BTreeSet, VecDeque};

use cas_domain::{
    DomainBuilder, FeatureSchema, FileError, Pattern, PatternError, SourceFile, StateId,
    cost_too_large, in_file_order,
};

use crate::file::{DomainFile, TakeoverFile};
use crate::outline::{Node, outline};
use crate::{Generic, KIND, SUM_TOLERANCE, TakeoverRule};

/// Byte offsets to (line, column), columns counted in characters as ron counts them.
struct Lines<'a> {
    text: &'a str,
    starts: Vec<usize>,
}

impl<'a> Lines<'a> {
    fn new(text: &'a str) -> Lines<'a> {
        let starts = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(k, _)| k + 1))
            .collect();
        Lines { text, starts }
    }

    fn pos(&self, at: usize) -> (usize, usize) {
        let line = self.starts.partition_point(|&s| s <= at);
        let start = self.starts[line - 1];
        let at = at.min(self.text.len());
        (line, self.text[start..at].chars().count() + 1)
    }
}

/// Collects the problems of one file, each at a byte offset.
struct Report<'a> {
    src: &'a SourceFile,
    lines: Lines<'a>,
    errors: Vec<FileError>,
}

impl Report<'_> {
    fn at(&mut self, offset: usize, message: String) {
        let pos = self.lines.pos(offset);
        self.errors.push(self.src.error_at_pos(Some(pos), message));
    }
}

/// The offset of a node, or of `fallback` when the outline has none.
fn start(node: Option<&Node>, fallback: usize) -> usize {
    node.map_or(fallback, |n| n.start)
}

/// `name` listed with its known alternatives, for "unknown …" messages.
fn known<'a>(names: impl IntoIterator<Item = &'a str>) -> String {
    names
        .into_iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

pub(crate) fn load(src: &SourceFile) -> Result<Generic, Vec<FileError>> {
    let file: DomainFile = src.parse_all()?;
    let top = outline(src.text()).unwrap_or(Node {
        start: 0,
        kind: crate::outline::Kind::Scalar,
    });
    let mut r = Report {
        src,
        lines: Lines::new(src.text()),
        errors: Vec::new(),
    };

    if let Some(kind) = &file.kind
        && kind != KIND
    {
        r.at(
            start(top.field("kind"), top.start),
            format!("kind: `{kind}` is not `{KIND}` (this loader reads generic domains)"),
        );
    }
    if file.name.trim().is_empty() {
        r.at(top.field_start("name"), "name: must not be empty".into());
    }

    // Features: names and values unique, every feature with a value.
    let features_node = top.field("features");
    let mut feature_index: BTreeMap<&str, usize> = BTreeMap::new();
    for (k, f) in file.features.iter().enumerate() {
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

    // Actions: at least one, names unique.
    let actions_node = top.field("actions");
    if file.actions.is_empty() {
        r.at(
            top.field_start("actions"),
            "actions: the domain needs at least one action".into(),
        );
    }
    let mut action_index: BTreeMap<&str, usize> = BTreeMap::new();
    for (k, a) in file.actions.iter().enumerate() {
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

    // States: names unique, a declared value for every declared feature.
    let states_node = top.field("states");
    if file.states.is_empty() {
        r.at(
            top.field_start("states"),
            "states: the domain needs at least one state".into(),
        );
    }
    let mut state_index: BTreeMap<&str, usize> = BTreeMap::new();
    for (k, s) in file.states.iter().enumerate() {
        let entry = states_node.and_then(|n| n.element(k));
        let here = start(entry, top.field_start("states"));
        let field = |name: &str| entry.map_or(here, |e| e.field_start(name));
        if s.name.is_empty() {
            r.at(
                field("name"),
                format!("states[{k}].name: must not be empty"),
            );
        } else if let Some(&first) = state_index.get(s.name.as_str()) {
            r.at(
                field("name"),
                format!(
                    "states[{k}].name: state `{}` is declared twice (first as states[{first}])",
                    s.name
                ),
            );
        } else {
            state_index.insert(&s.name, k);
        }
        let map = entry.and_then(|e| e.field("features"));
        for (j, (feature, value)) in s.features.0.iter().enumerate() {
            let entry_at = map.and_then(|m| m.entry(j));
            let key_at = entry_at.map_or(field("features"), |(key, _)| key.start);
            let value_at = entry_at.map_or(key_at, |(_, v)| v.start);
            match feature_index.get(feature.as_str()) {
                None => r.at(
                    key_at,
                    format!(
                        "states[{k}].features: state `{}`: unknown feature `{feature}` (declared: {})",
                        s.name,
                        known(file.features.iter().map(|f| f.name.as_str()))
                    ),
                ),
                // A feature without values is reported once, at its declaration.
                Some(&f)
                    if !file.features[f].values.is_empty()
                        && !file.features[f].values.contains(value) =>
                {
                    r.at(
                    value_at,
                    format!(
                        "states[{k}].features: state `{}`: feature `{feature}` has no value `{value}` (declared: {})",
                        s.name,
                        known(file.features[f].values.iter().map(String::as_str))
                    ),
                    );
                }
                Some(_) => {}
            }
        }
        for f in &file.features {
            if !f.values.is_empty() && !s.features.0.iter().any(|(name, _)| *name == f.name) {
                r.at(
                    field("name"),
                    format!(
                        "states[{k}].features: state `{}` gives no value for feature `{}`",
                        s.name, f.name
                    ),
                );
            }
        }
    }

    // Start and goal sets.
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

    // Transitions: known names, one row per (state, action), costs and distributions.
    let transitions_node = top.field("transitions");
    let mut rows: BTreeMap<(usize, usize), usize> = BTreeMap::new();
    let mut successors: Vec<Vec<usize>> = vec![Vec::new(); file.states.len()];
    // A transition from an unknown state may be the one a state without transitions lacks
    // (a misspelt `from`): that state is then not reported as well.
    let mut unknown_from = false;
    for (k, t) in file.transitions.iter().enumerate() {
        let entry = transitions_node.and_then(|n| n.element(k));
        let here = start(entry, top.field_start("transitions"));
        let field = |name: &str| entry.map_or(here, |e| e.field_start(name));
        let label = format!("transitions[{k}] (`{}`, `{}`)", t.from, t.action);
        let from = state_index.get(t.from.as_str()).copied();
        if from.is_none() {
            unknown_from = true;
            r.at(
                field("from"),
                format!(
                    "{label}.from: unknown state `{}` (states: {})",
                    t.from,
                    known(file.states.iter().map(|s| s.name.as_str()))
                ),
            );
        }
        let action = action_index.get(t.action.as_str()).copied();
        // An empty action list is reported once, at `actions`.
        if action.is_none() && !file.actions.is_empty() {
            r.at(
                field("action"),
                format!(
                    "{label}.action: unknown action `{}` (actions: {})",
                    t.action,
                    known(file.actions.iter().map(String::as_str))
                ),
            );
        }
        if let (Some(s), Some(a)) = (from, action)
            && let Some(first) = rows.insert((s, a), k)
        {
            r.at(
                here,
                format!(
                    "{label}: state `{}` has action `{}` twice (first in transitions[{first}])",
                    t.from, t.action
                ),
            );
        }
        if !(t.cost.is_finite() && t.cost >= 0.0) {
            r.at(
                field("cost"),
                format!(
                    "{label}.cost: {} is not a cost: costs must be finite and ≥ 0",
                    t.cost
                ),
            );
        } else if let Some(message) = cost_too_large(&format!("{label}.cost"), t.cost) {
            r.at(field("cost"), message);
        }
        let to = entry.and_then(|e| e.field("to"));
        if t.to.0.is_empty() {
            r.at(field("to"), format!("{label}.to: lists no successor"));
        }
        let mut sum = 0.0;
        let mut well_formed = true;
        for (j, (name, p)) in t.to.0.iter().enumerate() {
            let entry_at = to.and_then(|m| m.entry(j));
            let key_at = entry_at.map_or(field("to"), |(key, _)| key.start);
            let value_at = entry_at.map_or(key_at, |(_, v)| v.start);
            match state_index.get(name.as_str()) {
                None => {
                    well_formed = false;
                    r.at(
                        key_at,
                        format!(
                            "{label}.to: unknown state `{name}` (states: {})",
                            known(file.states.iter().map(|s| s.name.as_str()))
                        ),
                    );
                }
                Some(&id) => {
                    if let Some(s) = from {
                        successors[s].push(id);
                    }
                }
            }
            if p.is_finite() && *p > 0.0 && *p <= 1.0 {
                sum += p;
            } else {
                well_formed = false;
                r.at(
                    value_at,
                    format!("{label}.to: the probability {p} of `{name}` is not in (0, 1]"),
                );
            }
        }
        if well_formed && !t.to.0.is_empty() && (sum - 1.0).abs() > SUM_TOLERANCE {
            r.at(
                field("to"),
                format!("{label}.to: the probabilities sum to {sum}, not 1"),
            );
        }
    }
    // Likewise a misspelt (or missing) goal may be the state that has no transitions.
    let unknown_goal = file.goal.is_empty()
        || file
            .goal
            .iter()
            .any(|g| !state_index.contains_key(g.as_str()));
    for (k, s) in file.states.iter().enumerate() {
        let Some(&id) = state_index.get(s.name.as_str()) else {
            continue;
        };
        if id == k
            && !unknown_from
            && !unknown_goal
            && !goals.contains(&id)
            && !file.transitions.iter().any(|t| t.from == s.name)
        {
            r.at(
                start(states_node.and_then(|n| n.element(k)), top.field_start("states")),
                format!(
                    "states[{k}]: state `{}` is not a goal and has no transition (give it one in `transitions`, or list it in `goal`)",
                    s.name
                ),
            );
        }
    }

    if !r.errors.is_empty() {
        return Err(in_file_order(r.errors));
    }

    // Reachability: from every state a start leads to, some goal must stay reachable.
    let n = file.states.len();
    let mut predecessors: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (s, succ) in successors.iter().enumerate() {
        for &t in succ {
            predecessors[t].push(s);
        }
    }
    let can_reach_goal = search(n, goals.iter().copied(), &predecessors);
    for (k, name) in file.start.iter().enumerate() {
        let s = state_index[name.as_str()];
        let here = start(
            top.field("start").and_then(|n| n.element(k)),
            top.field_start("start"),
        );
        if !can_reach_goal[s] {
            r.at(
                here,
                format!("start[{k}]: no goal can be reached from start `{name}`"),
            );
            continue;
        }
        let reached = search(n, [s], &successors);
        if let Some(dead) = (0..n).find(|&t| reached[t] && !can_reach_goal[t]) {
            r.at(
                here,
                format!(
                    "start[{k}]: goal not reachable: from start `{name}` the agent can get to `{}`, from which no goal can be reached",
                    file.states[dead].name
                ),
            );
        }
    }
    if !r.errors.is_empty() {
        return Err(in_file_order(r.errors));
    }

    // The model.
    let schema = FeatureSchema::new(
        file.features
            .iter()
            .map(|f| (f.name.clone(), f.values.clone())),
    )
    .and_then(|schema| {
        schema.with_hidden(
            file.features
                .iter()
                .filter(|f| f.hidden)
                .map(|f| f.name.as_str()),
        )
    });
    let unexpected = |r: &mut Report<'_>, e: String| {
        r.at(top.start, format!("the model could not be built: {e}"));
    };
    let schema = match schema {
        Ok(schema) => schema,
        Err(e) => {
            unexpected(&mut r, e.to_string());
            return Err(r.errors);
        }
    };
    let mut b = DomainBuilder::new(file.name.clone(), file.actions.iter().cloned(), schema);
    for s in &file.states {
        if let Err(e) = b.add_state(
            s.name.clone(),
            s.features.0.iter().map(|(f, v)| (f.as_str(), v.as_str())),
        ) {
            unexpected(&mut r, e.to_string());
        }
    }
    for t in &file.transitions {
        let from = StateId::new(state_index[t.from.as_str()]);
        let to =
            t.to.0
                .iter()
                .map(|(name, p)| (StateId::new(state_index[name.as_str()]), *p));
        if let Err(e) = b.add_action(from, &t.action, t.cost, to) {
            unexpected(&mut r, e.to_string());
        }
    }
    if !r.errors.is_empty() {
        return Err(r.errors);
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
            unexpected(&mut r, e.to_string());
            return Err(r.errors);
        }
    };

    let takeover = file.takeover.as_ref().map(|rules| {
        let node = top.field("takeover");
        rules
            .iter()
            .enumerate()
            .filter_map(|(k, rule)| {
                takeover_rule(
                    &mut r,
                    k,
                    rule,
                    node.and_then(|n| n.element(k)),
                    top.field_start("takeover"),
                    &model,
                )
            })
            .collect::<Vec<_>>()
    });
    if !r.errors.is_empty() {
        return Err(in_file_order(r.errors));
    }
    Ok(Generic {
        model,
        starts: start_ids,
        goals: goal_ids,
        takeover,
    })
}

/// Every state reachable from `from` along `edges`.
fn search(n: usize, from: impl IntoIterator<Item = usize>, edges: &[Vec<usize>]) -> Vec<bool> {
    let mut seen = vec![false; n];
    let mut queue: VecDeque<usize> = VecDeque::new();
    for s in from {
        if !seen[s] {
            seen[s] = true;
            queue.push_back(s);
        }
    }
    while let Some(s) = queue.pop_front() {
        for &t in &edges[s] {
            if !seen[t] {
                seen[t] = true;
                queue.push_back(t);
            }
        }
    }
    seen
}

/// Takeover rule `k` compiled against the model (hidden features allowed: τ is the world's),
/// or its problems reported.
fn takeover_rule(
    r: &mut Report<'_>,
    k: usize,
    rule: &TakeoverFile,
    entry: Option<&Node>,
    fallback: usize,
    model: &cas_domain::DomainModel,
) -> Option<TakeoverRule> {
    let here = start(entry, fallback);
    let field = |name: &str| entry.map_or(here, |e| e.field_start(name));
    let pattern = Pattern {
        when: rule.when.clone(),
        actions: rule.actions.clone(),
    };
    let text = r.lines.text;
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
