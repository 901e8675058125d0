//! `domain.ron` checked entry by entry and built into a [`Generic`].

mod declarations;
mod model;
mod reach;
mod report;
mod transitions;

use cas_domain::{FileError, SourceFile, in_file_order};

use crate::file::DomainFile;
use crate::outline::{Node, outline};
use crate::{Generic, KIND};
use report::{Lines, Report, start};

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

    let feature_index = declarations::features(&file, &top, &mut r);
    let action_index = declarations::actions(&file, &top, &mut r);
    let state_index = declarations::states(&file, &top, &mut r, &feature_index);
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
    let takeover = model::takeover(&file, &top, &mut r, &model);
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
