//! A `model`: the domain read from a Storm/PRISM explicit triple (`.tra`, `.lab`, `.trew`,
//! parsed and checked by `cas-explicit`) and a features file that names each state, gives its
//! features and declares the action alphabet the `.tra`'s action labels come from.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Component, Path};

use cas_domain::{
    ActionId, DomainBuilder, DomainModel, FileError, SourceFile, Ssp, StateId, cost_too_large,
    in_file_order,
};
use cas_explicit::{ChoiceLine, ExplicitError, ExplicitMdp, FileNames, choice_lines};

use super::report::{Report, known, start};
use super::{declarations, directory, model, reach};
use crate::ReadFile;
use crate::file::{FeaturesFile, ModelFile, RawDomainFile};
use crate::outline::{Kind, Node, outline};

/// The model, its start and its goals. Problems of `domain.ron` go into `r`; those of the
/// other files are returned (in file order, the features file's first) and end the load.
pub(super) fn load(
    src: &SourceFile,
    raw: &RawDomainFile,
    m: &ModelFile,
    top: &Node,
    r: &mut Report<'_>,
    read: ReadFile<'_>,
) -> Result<(DomainModel, Vec<StateId>, Vec<StateId>), Vec<FileError>> {
    let model_node = top.field("model");
    let field_at =
        |name: &str| model_node.map_or(top.field_start("model"), |n| n.field_start(name));
    let dir = directory(src);
    // Every file is read before any is checked, so one run reports every unreadable file.
    let mut bytes = |r: &mut Report<'_>, field: &str, rel: &str| {
        // A domain directory is self-contained (copied as a unit, as `cas new` copies one), and
        // a fuzzed or foreign file cannot make the loader read `/dev/zero`.
        let relative = Path::new(rel);
        if rel.is_empty()
            || relative.is_absolute()
            || relative
                .components()
                .any(|c| !matches!(c, Component::Normal(_) | Component::CurDir))
        {
            r.at(
                field_at(field),
                format!(
                    "model.{field}: `{rel}` is not a path inside the domain's directory (give it relative to the directory of domain.ron, without `..`)"
                ),
            );
            return None;
        }
        let path = dir.join(relative);
        match read(&path) {
            Ok(b) => Some((path.display().to_string(), b)),
            Err(e) => {
                r.at(
                    field_at(field),
                    format!("model.{field}: cannot read `{}`: {e}", path.display()),
                );
                None
            }
        }
    };
    let tra = bytes(r, "tra", &m.tra);
    let lab = bytes(r, "lab", &m.lab);
    let trew = bytes(r, "trew", &m.trew);
    let features = bytes(r, "features", &m.features);
    if m.goal_label.is_empty() {
        r.at(
            field_at("goal_label"),
            "model.goal_label: must not be empty".into(),
        );
    }
    let (Some(tra), Some(lab), Some(trew), Some(features)) = (tra, lab, trew, features) else {
        // Each unreadable file is reported in `r`, at the field naming it.
        return Err(Vec::new());
    };
    if !r.errors.is_empty() {
        return Err(Vec::new());
    }

    let feature_src = match String::from_utf8(features.1) {
        Ok(text) => SourceFile::new(features.0, text),
        Err(e) => {
            return Err(vec![FileError {
                file: features.0,
                line: 0,
                column: 0,
                message: format!("the file is not UTF-8: {e}"),
            }]);
        }
    };
    let declared = declare(&feature_src);
    let names = FileNames {
        tra: tra.0,
        lab: lab.0,
        trew: trew.0,
    };
    let mdp = ExplicitMdp::parse_bytes(&tra.1, &lab.1, Some(&trew.1), &m.goal_label, &names)
        .map_err(|e| explicit_errors(&e, &names.tra));
    let (declared, mdp) = match (declared, mdp) {
        (Ok(d), Ok(mdp)) => (d, mdp),
        (d, mdp) => {
            let mut errors = d.err().unwrap_or_default();
            errors.extend(mdp.err().unwrap_or_default());
            return Err(errors);
        }
    };
    let mut fr = Report::new(&feature_src);
    let states = state_order(&declared, &mdp, &mut fr, &names.tra);
    let rows = rows(&declared.file, &mdp, &tra.1, &trew.1, &names);
    let (states, rows) = match (states, rows) {
        (Some(s), Ok(rows)) if fr.errors.is_empty() => (s, rows),
        (_, rows) => {
            let mut errors = in_file_order(fr.errors);
            errors.extend(rows.err().unwrap_or_default());
            return Err(errors);
        }
    };
    let name_of = |s: StateId| declared.file.states[states[s.index()]].name.as_str();
    let init = mdp.initial_state();
    let goals: Vec<StateId> = (0..mdp.n_states())
        .map(StateId::new)
        .filter(|&s| mdp.is_goal(s))
        .collect();
    if mdp.is_goal(init) {
        r.at(
            field_at("goal_label"),
            format!(
                "model.goal_label: the start `{}` (labelled `init` in {}) is also labelled `{}`, so its episodes would have no step",
                name_of(init),
                names.lab,
                m.goal_label
            ),
        );
        return Err(Vec::new());
    }
    if let Some(dead) = dead_end(&mdp, init) {
        let message = if dead == init {
            format!(
                "model.goal_label: no state labelled `{}` can be reached from the start `{}`",
                m.goal_label,
                name_of(init)
            )
        } else {
            format!(
                "model.goal_label: goal not reachable: from the start `{}` the agent can get to `{}` (state {}), from which no state labelled `{}` can be reached",
                name_of(init),
                name_of(dead),
                dead.index(),
                m.goal_label
            )
        };
        r.at(field_at("goal_label"), message);
        return Err(Vec::new());
    }

    let schema = match model::schema(&declared.file.features) {
        Ok(schema) => schema,
        Err(e) => return Err(vec![feature_src.error_at_start(e.to_string())]),
    };
    let unexpected =
        |e: String| vec![feature_src.error_at_start(format!("the model could not be built: {e}"))];
    let mut b = DomainBuilder::new(
        raw.name.clone(),
        declared.file.actions.iter().cloned(),
        schema,
    );
    for &k in &states {
        let s = &declared.file.states[k];
        b.add_state(
            s.name.clone(),
            s.features.0.iter().map(|(f, v)| (f.as_str(), v.as_str())),
        )
        .map_err(|e| unexpected(e.to_string()))?;
    }
    let mut succ = Vec::new();
    for row in &rows {
        succ.clear();
        mdp.successors(row.state, ActionId::new(row.choice), &mut succ);
        b.add_action(
            row.state,
            &row.action,
            row.cost,
            succ.iter().map(|x| (x.state, x.prob)),
        )
        .map_err(|e| unexpected(e.to_string()))?;
    }
    let dm = b
        .build(init, goals.iter().copied())
        .map_err(|e| unexpected(e.to_string()))?;
    Ok((dm, vec![init], goals))
}

/// The features file, parsed and its declarations checked.
struct Declared {
    file: FeaturesFile,
    top: Node,
}

/// The features file parsed, its features, actions and states checked as the inline
/// declarations are (names unique, a declared value for every feature), and each index given
/// once.
fn declare(src: &SourceFile) -> Result<Declared, Vec<FileError>> {
    let file: FeaturesFile = src.parse_all()?;
    let top = outline(src.text()).unwrap_or(Node {
        start: 0,
        kind: Kind::Scalar,
    });
    let mut r = Report::new(src);
    let feature_index = declarations::features(&file.features, &top, &mut r);
    declarations::actions(&file.actions, &top, &mut r);
    declarations::states(&file.states, &file.features, &top, &mut r, &feature_index);
    let mut first: BTreeMap<usize, usize> = BTreeMap::new();
    for (k, s) in file.states.iter().enumerate() {
        if let Some(&j) = first.get(&s.index) {
            r.at(
                index_at(&top, k),
                format!(
                    "states[{k}].index: state {} is given twice (first as states[{j}])",
                    s.index
                ),
            );
        } else {
            first.insert(s.index, k);
        }
    }
    if r.errors.is_empty() {
        Ok(Declared { file, top })
    } else {
        Err(in_file_order(r.errors))
    }
}

/// Where `states[k].index` is written.
fn index_at(top: &Node, k: usize) -> usize {
    let entry = top.field("states").and_then(|n| n.element(k));
    entry.map_or(top.field_start("states"), |e| e.field_start("index"))
}

/// The entry of each state of the model, by state id (`None`: problems in `r`): every index
/// one the model has, every state of the model given.
fn state_order(
    d: &Declared,
    mdp: &ExplicitMdp,
    r: &mut Report<'_>,
    tra: &str,
) -> Option<Vec<usize>> {
    let n = mdp.n_states();
    let mut order: Vec<Option<usize>> = vec![None; n];
    for (k, s) in d.file.states.iter().enumerate() {
        match order.get_mut(s.index) {
            Some(slot) => *slot = Some(k),
            None => r.at(
                index_at(&d.top, k),
                format!(
                    "states[{k}].index: unknown state index {}: the model in {tra} has {n} states (0 to {})",
                    s.index,
                    n.saturating_sub(1)
                ),
            ),
        }
    }
    let missing: Vec<usize> = (0..n).filter(|&s| order[s].is_none()).collect();
    if !missing.is_empty() {
        r.at(
            start(d.top.field("states"), d.top.field_start("states")),
            format!(
                "states: state{} {} of the model in {tra} ha{} no entry (give each `(index: …, name: …, features: {{…}})`)",
                if missing.len() == 1 { "" } else { "s" },
                missing
                    .iter()
                    .map(ToString::to_string)
                    .collect::<Vec<_>>()
                    .join(", "),
                if missing.len() == 1 { "s" } else { "ve" },
            ),
        );
    }
    order.into_iter().collect()
}

/// A row of the domain model: a non-goal state's choice, named by its action label.
struct Row {
    state: StateId,
    choice: usize,
    action: String,
    cost: f64,
}

/// Every non-goal choice of the `.tra` file as a row: its action label declared, given on
/// each of its lines, not another choice's of the same state; its cost within bounds.
fn rows(
    file: &FeaturesFile,
    mdp: &ExplicitMdp,
    tra: &[u8],
    trew: &[u8],
    names: &FileNames,
) -> Result<Vec<Row>, Vec<FileError>> {
    let at = |file: &str, line: usize, message: String| FileError {
        file: file.to_string(),
        line,
        column: 0,
        message,
    };
    let reward_lines: BTreeMap<(StateId, usize), usize> = choice_lines(trew)
        .into_iter()
        .map(|c| ((c.state, c.choice), c.line))
        .collect();
    let mut errors = Vec::new();
    let mut rows = Vec::new();
    // Per state, each action's choice and line.
    let mut seen: BTreeMap<(StateId, &str), (usize, usize)> = BTreeMap::new();
    let lines: Vec<ChoiceLine> = choice_lines(tra);
    for c in &lines {
        if mdp.is_goal(c.state) {
            // A goal is absorbing whatever the file lists for it (cas-explicit's rule).
            continue;
        }
        let here = format!("state {} choice {}", c.state.index(), c.choice);
        if let Some(line) = c.conflict {
            errors.push(at(
                &names.tra,
                line,
                format!(
                    "{here}: the action label differs from the one on the choice's first line ({}): a choice is one action",
                    c.line
                ),
            ));
        }
        let Some(label) = &c.label else {
            errors.push(at(
                &names.tra,
                c.line,
                format!(
                    "{here} has no action label: a generic domain names each choice by the fifth field of its lines (`src choice dst prob action`, as PRISM exports a model with its action labels)"
                ),
            ));
            continue;
        };
        if !file.actions.iter().any(|a| a == label) {
            errors.push(at(
                &names.tra,
                c.line,
                format!(
                    "{here}: unknown action `{label}` (the features file declares: {})",
                    known(file.actions.iter().map(String::as_str))
                ),
            ));
            continue;
        }
        if let Some(&(first, line)) = seen.get(&(c.state, label.as_str())) {
            errors.push(at(
                &names.tra,
                c.line,
                format!(
                    "{here}: action `{label}` is already choice {first} of state {} (line {line})",
                    c.state.index()
                ),
            ));
            continue;
        }
        seen.insert((c.state, label.as_str()), (c.choice, c.line));
        let cost = mdp.cost(c.state, ActionId::new(c.choice));
        if let Some(message) = cost_too_large(&format!("the cost of {here}"), cost) {
            match reward_lines.get(&(c.state, c.choice)) {
                Some(&line) => errors.push(at(&names.trew, line, message)),
                None => errors.push(at(&names.tra, c.line, message)),
            }
        }
        rows.push(Row {
            state: c.state,
            choice: c.choice,
            action: label.clone(),
            cost,
        });
    }
    if errors.is_empty() {
        Ok(rows)
    } else {
        // The `.tra`'s problems first, each file's in line order.
        errors.sort_by_key(|e| (e.file != names.tra, e.line));
        Err(errors)
    }
}

/// The start itself if no goal can be reached from it, else the first state (by id) the
/// agent can get to from which no goal can be reached, if any.
fn dead_end(mdp: &ExplicitMdp, init: StateId) -> Option<StateId> {
    let n = mdp.n_states();
    let mut successors: Vec<Vec<usize>> = vec![Vec::new(); n];
    let (mut actions, mut succ) = (Vec::new(), Vec::new());
    for s in (0..n).map(StateId::new) {
        actions.clear();
        mdp.actions(s, &mut actions);
        let mut next = BTreeSet::new();
        for &a in &actions {
            succ.clear();
            mdp.successors(s, a, &mut succ);
            next.extend(succ.iter().map(|x| x.state.index()));
        }
        successors[s.index()] = next.into_iter().collect();
    }
    let mut predecessors: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (s, next) in successors.iter().enumerate() {
        for &t in next {
            predecessors[t].push(s);
        }
    }
    let goals = (0..n).filter(|&s| mdp.is_goal(StateId::new(s)));
    let can_reach_goal = reach::search(n, goals, &predecessors);
    if !can_reach_goal[init.index()] {
        return Some(init);
    }
    let reached = reach::search(n, [init.index()], &successors);
    (0..n)
        .find(|&t| reached[t] && !can_reach_goal[t])
        .map(StateId::new)
}

/// cas-explicit's problems as located file errors (no column: its messages name the field).
fn explicit_errors(e: &ExplicitError, tra: &str) -> Vec<FileError> {
    let mut out: Vec<FileError> = e
        .diagnostics()
        .iter()
        .map(|d| FileError {
            file: d.file.clone(),
            line: d.line,
            column: 0,
            message: d.problem.to_string(),
        })
        .collect();
    match e {
        ExplicitError::Invalid { omitted, .. } if *omitted > 0 => out.push(FileError {
            file: tra.to_string(),
            line: 0,
            column: 0,
            message: format!("… and {omitted} more problems in the explicit files"),
        }),
        ExplicitError::Invalid { .. } => {}
        // Parsing reads no file, so no I/O error; `ExplicitError` may grow (non-exhaustive).
        other => out.push(FileError {
            file: tra.to_string(),
            line: 0,
            column: 0,
            message: other.to_string(),
        }),
    }
    out
}
