//! A generic domain whose `model` is a Storm/PRISM explicit triple plus a features file: every
//! malformed input is an error naming its file, line and field.

use std::io;
use std::path::Path;

use cas_domain::{SourceFile, Ssp};
use cas_generic::Generic;

/// The files of `domains/examples/five-state-storm`, as text the tests break one at a time.
#[derive(Clone)]
struct Files {
    domain: String,
    tra: String,
    lab: String,
    trew: String,
    features: String,
}

fn example() -> Files {
    Files {
        domain: include_str!("../../../domains/examples/five-state-storm/domain.ron").into(),
        tra: include_str!("../../../domains/examples/five-state-storm/five-state.tra").into(),
        lab: include_str!("../../../domains/examples/five-state-storm/five-state.lab").into(),
        trew: include_str!("../../../domains/examples/five-state-storm/five-state.trew").into(),
        features: include_str!("../../../domains/examples/five-state-storm/five-state.features")
            .into(),
    }
}

/// The example's `domain.ron` without its comments, so the tests' line numbers stay put when
/// the example's comments change.
const DOMAIN: &str = r#"(
    kind: "generic",
    name: "storm",
    model: (
        tra: "m.tra",
        lab: "m.lab",
        trew: "m.trew",
        features: "m.features",
        goal_label: "goal",
    ),
)"#;

fn files() -> Files {
    Files {
        domain: DOMAIN.into(),
        ..example()
    }
}

fn load(f: &Files) -> Result<Generic, Vec<String>> {
    let src = SourceFile::new("d/domain.ron", f.domain.clone());
    let mut read = |p: &Path| -> io::Result<Vec<u8>> {
        let text = match p.to_str() {
            Some("d/m.tra") => &f.tra,
            Some("d/m.lab") => &f.lab,
            Some("d/m.trew") => &f.trew,
            Some("d/m.features") => &f.features,
            _ => return Err(io::Error::new(io::ErrorKind::NotFound, "no such file")),
        };
        Ok(text.clone().into_bytes())
    };
    Generic::from_sources_with(&src, &mut read)
        .map_err(|e| e.problems.iter().map(ToString::to_string).collect())
}

/// A break of the files and the problem it gives.
type Case<'a> = (&'a dyn Fn(&mut Files), &'a str);

/// The one problem of the files after `edit`.
fn problem(edit: impl FnOnce(&mut Files)) -> String {
    let mut f = files();
    edit(&mut f);
    let errors = load(&f).unwrap_err();
    assert_eq!(errors.len(), 1, "{errors:#?}");
    errors.into_iter().next().unwrap()
}

/// `text` with `from` replaced by `to` once (`from` must be there).
fn replace(text: &mut String, from: &str, to: &str) {
    assert!(text.contains(from), "{from:?} not in {text}");
    *text = text.replacen(from, to, 1);
}

#[test]
fn the_example_loads_with_its_start_goal_hidden_feature_and_takeover() {
    let g = load(&example_at_d()).unwrap();
    let dm = g.model();
    assert_eq!((dm.n_states(), dm.n_actions(), dm.n_rows()), (5, 3, 6));
    assert_eq!(dm.state_name(dm.initial_state()), "dock");
    assert_eq!(g.goals(), &[dm.state_id("office").unwrap()]);
    assert!(dm.schema().is_hidden(dm.schema().index("crowded").unwrap()));
    let door = dm.state_id("door").unwrap();
    let open = dm.action_id("open").unwrap();
    assert_eq!(
        g.takeover(door, open),
        vec![(dm.state_id("office").unwrap(), 1.0)]
    );
    let r = dm.row_of(
        dm.state_id("corridor").unwrap(),
        dm.action_id("detour").unwrap(),
    );
    assert_eq!(dm.row_cost(r.unwrap()), 3.0);
}

/// The example itself, its files renamed as [`load`] serves them.
fn example_at_d() -> Files {
    let mut f = example();
    for name in ["tra", "lab", "trew", "features"] {
        replace(
            &mut f.domain,
            &format!("\"five-state.{name}\""),
            &format!("\"m.{name}\""),
        );
    }
    f
}

#[test]
fn each_malformed_domain_file_names_its_line_and_field() {
    let cases: [Case; 10] = [
        (
            &|f| replace(&mut f.domain, "    model:", "    states: [],\n    model:"),
            "d/domain.ron:4:5: states: not allowed beside `model`: the model's files give the states, actions, transitions, start and goals, its features file the features (remove `states`, or `model` and write the domain out inline)",
        ),
        (
            &|f| replace(&mut f.domain, "    model:", "    features: [],\n    model:"),
            "d/domain.ron:4:5: features: not allowed beside `model`: the model's files give the states, actions, transitions, start and goals, its features file the features (remove `features`, or `model` and write the domain out inline)",
        ),
        (
            &|f| f.domain = "(\n    kind: \"generic\",\n    name: \"x\",\n)".into(),
            "d/domain.ron:1:1: the domain gives neither `model` (its model read from Storm/PRISM explicit files) nor the inline `actions`, `states`, `transitions`, `start` and `goal`",
        ),
        (
            &|f| replace(&mut f.domain, "\"m.trew\"", "\"gone.trew\""),
            "d/domain.ron:7:9: model.trew: cannot read `d/gone.trew`: no such file",
        ),
        (
            &|f| replace(&mut f.domain, "\"m.lab\"", "\"../m.lab\""),
            "d/domain.ron:6:9: model.lab: `../m.lab` is not a path inside the domain's directory (give it relative to the directory of domain.ron, without `..`)",
        ),
        (
            &|f| replace(&mut f.domain, "\"m.lab\"", "\"/dev/zero\""),
            "d/domain.ron:6:9: model.lab: `/dev/zero` is not a path inside the domain's directory (give it relative to the directory of domain.ron, without `..`)",
        ),
        (
            &|f| replace(&mut f.domain, "goal_label: \"goal\"", "goal_label: \"\""),
            "d/domain.ron:9:9: model.goal_label: must not be empty",
        ),
        (
            &|f| replace(&mut f.lab, "0 init", "0 init goal"),
            "d/domain.ron:9:9: model.goal_label: the start `dock` (labelled `init` in d/m.lab) is also labelled `goal`, so its episodes would have no step",
        ),
        (
            // From the ramp, the only way is back to itself.
            &|f| {
                replace(&mut f.tra, "3 0 4 0.9 move\n3 0 3 0.1 move", "3 0 3 1 move");
                replace(&mut f.trew, "3 0 4 2\n3 0 3 2", "3 0 3 2");
                replace(&mut f.tra, "5 6 10", "5 6 9");
                replace(&mut f.trew, "5 6 10", "5 6 9");
            },
            "d/domain.ron:9:9: model.goal_label: goal not reachable: from the start `dock` the agent can get to `ramp` (state 3), from which no state labelled `goal` can be reached",
        ),
        (
            &|f| {
                replace(
                    &mut f.domain,
                    "    ),\n)",
                    "    ),\n    takeover: [(when: {}, actions: Any, to: Some(\"roof\"))],\n)",
                )
            },
            "d/domain.ron:11:41: takeover[0].to: unknown state `roof` (states: `dock`, `corridor`, `door`, `ramp`, `office`)",
        ),
    ];
    for (edit, expected) in cases {
        let mut f = files();
        edit(&mut f);
        assert_eq!(load(&f).unwrap_err(), vec![expected.to_string()]);
    }
}

#[test]
fn an_inline_domain_missing_a_field_names_it() {
    let text = r#"(
    kind: "generic",
    name: "x",
    actions: ["go"],
    states: [(name: "a"), (name: "g")],
    start: ["a"],
    goal: ["g"],
)"#;
    let mut f = files();
    f.domain = text.into();
    assert_eq!(
        load(&f).unwrap_err(),
        vec!["d/domain.ron:1:1: transitions: missing: an inline generic domain writes out `actions`, `states`, `transitions`, `start` and `goal` (or reads its model from files with `model`)".to_string()]
    );
}

#[test]
fn each_malformed_features_file_names_its_line_and_field() {
    let cases: [Case; 6] = [
        (
            &|f| {
                replace(
                    &mut f.features,
                    "    ],\n)",
                    "        (index: 7, name: \"roof\", features: {\"area\": \"yard\", \"hazard\": \"none\", \"crowded\": \"no\"}),\n    ],\n)",
                );
            },
            "d/m.features:25:10: states[5].index: unknown state index 7: the model in d/m.tra has 5 states (0 to 4)",
        ),
        (
            &|f| replace(&mut f.features, "(index: 3,", "(index: 1,"),
            "d/m.features:23:10: states[3].index: state 1 is given twice (first as states[1])",
        ),
        (
            &|f| {
                let line = f
                    .features
                    .lines()
                    .find(|l| l.contains("(index: 3,"))
                    .unwrap()
                    .to_string();
                replace(&mut f.features, &format!("{line}\n"), "");
            },
            "d/m.features:19:13: states: state 3 of the model in d/m.tra has no entry (give each `(index: …, name: …, features: {…})`)",
        ),
        (
            &|f| replace(&mut f.features, "\"hazard\": \"ramp\", ", ""),
            "d/m.features:23:20: states[3].features: state `ramp` gives no value for feature `hazard`",
        ),
        (
            &|f| {
                replace(
                    &mut f.features,
                    "\"hazard\": \"ramp\"",
                    "\"hazard\": \"lift\"",
                )
            },
            "d/m.features:23:71: states[3].features: state `ramp`: feature `hazard` has no value `lift` (declared: `none`, `door`, `ramp`)",
        ),
        (
            &|f| replace(&mut f.features, "(index: 3, ", "(index: 3, colour: 1, "),
            "d/m.features:23:20: Unexpected field named `colour` in `IndexedStateFile`, expected one of `index`, `name`, or `features` instead",
        ),
    ];
    for (edit, expected) in cases {
        assert_eq!(problem(edit), expected);
    }
}

#[test]
fn a_features_file_that_is_not_utf8_is_an_error_naming_it() {
    let mut f = files();
    f.features = String::new();
    let src = SourceFile::new("d/domain.ron", f.domain.clone());
    let mut read = |p: &Path| -> io::Result<Vec<u8>> {
        Ok(match p.to_str() {
            Some("d/m.features") => vec![0xff, 0xfe],
            Some("d/m.tra") => f.tra.clone().into_bytes(),
            Some("d/m.lab") => f.lab.clone().into_bytes(),
            _ => f.trew.clone().into_bytes(),
        })
    };
    let e = Generic::from_sources_with(&src, &mut read).unwrap_err();
    assert_eq!(e.problems.len(), 1);
    assert!(
        e.to_string()
            .starts_with("d/m.features:?: the file is not UTF-8"),
        "{e}"
    );
}

#[test]
fn each_malformed_explicit_file_names_its_line() {
    let cases: [Case; 8] = [
        (
            &|f| replace(&mut f.tra, "1 1 3 1 detour", "1 1 3 1"),
            "d/m.tra:6: state 1 choice 1 has no action label: a generic domain names each choice by the fifth field of its lines (`src choice dst prob action`, as PRISM exports a model with its action labels)",
        ),
        (
            &|f| replace(&mut f.tra, "1 1 3 1 detour", "1 1 3 1 fly"),
            "d/m.tra:6: state 1 choice 1: unknown action `fly` (the features file declares: `move`, `open`, `detour`)",
        ),
        (
            &|f| replace(&mut f.tra, "1 1 3 1 detour", "1 1 3 1 move"),
            "d/m.tra:6: state 1 choice 1: action `move` is already choice 0 of state 1 (line 4)",
        ),
        (
            &|f| replace(&mut f.tra, "2 0 2 0.3 open", "2 0 2 0.3 move"),
            "d/m.tra:8: state 2 choice 0: the action label differs from the one on the choice's first line (7): a choice is one action",
        ),
        (
            &|f| replace(&mut f.tra, "0 0 0 0.1 move", "0 0 0 0.2 move"),
            "d/m.tra:2: the probabilities of state 0 choice 0 sum to 1.1, expected 1 (within 1e-9)",
        ),
        (
            &|f| {
                replace(
                    &mut f.domain,
                    "goal_label: \"goal\"",
                    "goal_label: \"done\"",
                )
            },
            "d/m.lab:2: the goal label `done` is not declared (declared: init goal)",
        ),
        (
            &|f| replace(&mut f.trew, "1 1 3 3", "1 1 3 -3"),
            "d/m.trew:6: reward -3 is not a finite non-negative number",
        ),
        (
            &|f| replace(&mut f.trew, "1 1 3 3", "1 1 3 1e300"),
            "d/m.trew:6: the cost of state 1 choice 1 is 1e300, more than the largest accepted cost",
        ),
    ];
    for (edit, expected) in cases {
        let p = problem(edit);
        assert!(
            p.starts_with(expected),
            "{p}\n  expected to start with\n{expected}"
        );
    }
}

#[test]
fn a_storm_form_tra_without_labels_is_refused_at_each_choice() {
    let mut f = files();
    f.tra = "mdp\n0 0 1 1\n1 0 2 1\n2 0 3 1\n3 0 4 1\n".into();
    f.trew = "0 0 1 1\n1 0 2 1\n2 0 3 1\n3 0 4 1\n".into();
    let errors = load(&f).unwrap_err();
    assert_eq!(errors.len(), 4, "{errors:#?}");
    assert!(errors[0].starts_with("d/m.tra:2: state 0 choice 0 has no action label"));
}

#[test]
fn the_example_with_any_line_of_any_file_dropped_is_an_error_never_a_panic() {
    let whole = example_at_d();
    type Field = fn(&mut Files) -> &mut String;
    let fields: [Field; 5] = [
        |f| &mut f.domain,
        |f| &mut f.tra,
        |f| &mut f.lab,
        |f| &mut f.trew,
        |f| &mut f.features,
    ];
    let mut errors = 0;
    for field in fields {
        let text = field(&mut whole.clone()).clone();
        let lines: Vec<&str> = text.lines().collect();
        for k in 0..lines.len() {
            let mut f = whole.clone();
            *field(&mut f) = [&lines[..k], &lines[k + 1..]].concat().join("\n");
            if let Err(problems) = load(&f) {
                assert!(!problems.is_empty());
                assert!(
                    problems.iter().all(|p| p.starts_with("d/")),
                    "{problems:#?}"
                );
                errors += 1;
            }
        }
    }
    assert!(
        errors > 20,
        "only {errors} of the dropped lines were errors"
    );
}

#[test]
fn a_start_from_which_no_goal_can_be_reached_is_an_error_at_the_goal_label() {
    let p = problem(|f| {
        replace(&mut f.tra, "0 0 1 0.9 move\n0 0 0 0.1 move", "0 0 0 1 move");
        replace(&mut f.trew, "0 0 1 1\n0 0 0 1", "0 0 0 1");
        replace(&mut f.tra, "5 6 10", "5 6 9");
        replace(&mut f.trew, "5 6 10", "5 6 9");
    });
    assert_eq!(
        p,
        "d/domain.ron:9:9: model.goal_label: no state labelled `goal` can be reached from the start `dock`"
    );
}

#[test]
fn more_explicit_problems_than_reported_are_counted() {
    let mut f = files();
    f.tra.push_str(&"x y z 1 move\n".repeat(50));
    let errors = load(&f).unwrap_err();
    assert_eq!(errors.len(), 101, "{errors:#?}");
    assert!(errors[0].starts_with("d/m.tra:12: "), "{}", errors[0]);
    assert!(
        errors[100].starts_with("d/m.tra:?: … and ")
            && errors[100].ends_with(" more problems in the explicit files"),
        "{}",
        errors[100]
    );
}
