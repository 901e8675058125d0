//! `domain.ron` checked entry by entry and built into a [`Generic`].

mod declarations;
mod model;
mod reach;
mod report;
mod storm;
mod transitions;

use std::path::Path;

use cas_domain::{FileError, SourceFile, in_file_order};

use crate::file::{DomainFile, RawDomainFile};
use crate::outline::{Node, outline};
use crate::{Generic, KIND, ReadFile};
use report::{Report, start};

/// The inline fields, in the order `domain.ron` writes them; `features` may be left out.
const INLINE: [&str; 5] = ["actions", "states", "transitions", "start", "goal"];

pub(crate) fn load(src: &SourceFile, read: ReadFile<'_>) -> Result<Generic, Vec<FileError>> {
    let raw: RawDomainFile = src.parse_all()?;
    let top = outline(src.text()).unwrap_or(Node {
        start: 0,
        kind: crate::outline::Kind::Scalar,
    });
    let mut r = Report::new(src);

    if let Some(kind) = &raw.kind
        && kind != KIND
    {
        r.at(
            start(top.field("kind"), top.start),
            format!("kind: `{kind}` is not `{KIND}` (this loader reads generic domains)"),
        );
    }
    if raw.name.trim().is_empty() {
        r.at(top.field_start("name"), "name: must not be empty".into());
    }
    let given = [
        raw.actions.is_some(),
        raw.states.is_some(),
        raw.transitions.is_some(),
        raw.start.is_some(),
        raw.goal.is_some(),
    ];
    if let Some(model) = &raw.model {
        // The model's files give what the inline fields would: both would be two models.
        for (field, _) in INLINE
            .iter()
            .zip(given)
            .filter(|(_, g)| *g)
            .chain(raw.features.is_some().then_some((&"features", true)))
        {
            r.at(
                top.field_start(field),
                format!(
                    "{field}: not allowed beside `model`: the model's files give the states, \
                     actions, transitions, start and goals, its features file the features \
                     (remove `{field}`, or `model` and write the domain out inline)"
                ),
            );
        }
        let read_model = storm::load(src, &raw, model, &top, &mut r, read);
        let (dm, starts, goals) = match read_model {
            Ok(parts) if r.errors.is_empty() => parts,
            Ok(_) => return Err(in_file_order(r.errors)),
            Err(mut others) => {
                let mut errors = in_file_order(r.errors);
                errors.append(&mut others);
                return Err(errors);
            }
        };
        let takeover = model::takeover(raw.takeover.as_deref(), &top, &mut r, &dm);
        if !r.errors.is_empty() {
            return Err(in_file_order(r.errors));
        }
        return Ok(Generic {
            model: dm,
            starts,
            goals,
            takeover,
            model_files: Vec::new(),
        });
    }
    if given.iter().all(|g| !g) {
        r.at(
            top.start,
            "the domain gives neither `model` (its model read from Storm/PRISM explicit files) \
             nor the inline `actions`, `states`, `transitions`, `start` and `goal`"
                .into(),
        );
        return Err(r.errors);
    }
    for (field, _) in INLINE.iter().zip(given).filter(|(_, g)| !*g) {
        r.at(
            top.start,
            format!(
                "{field}: missing: an inline generic domain writes out `actions`, `states`, \
                 `transitions`, `start` and `goal` (or reads its model from files with `model`)"
            ),
        );
    }
    let (Some(actions), Some(states), Some(transitions), Some(start_set), Some(goal_set)) = (
        raw.actions,
        raw.states,
        raw.transitions,
        raw.start,
        raw.goal,
    ) else {
        return Err(in_file_order(r.errors));
    };
    let file = DomainFile {
        name: raw.name,
        features: raw.features.unwrap_or_default(),
        actions,
        states,
        transitions,
        start: start_set,
        goal: goal_set,
    };

    let feature_index = declarations::features(&file.features, &top, &mut r);
    let action_index = declarations::actions(&file.actions, &top, &mut r);
    let state_index =
        declarations::states(&file.states, &file.features, &top, &mut r, &feature_index);
    let goals = declarations::start_and_goals(&file, &top, &mut r, &state_index);
    let (successors, unknown_from) =
        transitions::transitions(&file, &top, &mut r, &state_index, &action_index);
    transitions::states_without_transitions(
        &file,
        &top,
        &mut r,
        &state_index,
        &goals,
        unknown_from,
    );
    if !r.errors.is_empty() {
        return Err(in_file_order(r.errors));
    }

    reach::check(&file, &top, &mut r, &state_index, &goals, &successors);
    if !r.errors.is_empty() {
        return Err(in_file_order(r.errors));
    }

    let Some((model, start_ids, goal_ids)) = model::model(&file, &top, &mut r, &state_index) else {
        return Err(r.errors);
    };
    let takeover = model::takeover(raw.takeover.as_deref(), &top, &mut r, &model);
    if !r.errors.is_empty() {
        return Err(in_file_order(r.errors));
    }
    Ok(Generic {
        model,
        starts: start_ids,
        goals: goal_ids,
        takeover,
        model_files: Vec::new(),
    })
}

/// The directory the paths in `domain.ron` are relative to: the one `src` is named in.
fn directory(src: &SourceFile) -> &Path {
    Path::new(src.name()).parent().unwrap_or(Path::new(""))
}
