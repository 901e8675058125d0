use cas_domain::{SourceFile, Ssp};

use super::*;

fn load(text: &str) -> Result<Generic, Vec<String>> {
    Generic::from_sources(&SourceFile::new("domain.ron", text))
        .map_err(|e| e.problems.iter().map(ToString::to_string).collect())
}

#[test]
fn the_bundled_toy_loads_with_its_start_goal_and_takeover() {
    let g = Generic::bundled().unwrap();
    let dm = g.model();
    assert_eq!(dm.n_states(), 5);
    assert_eq!(dm.n_actions(), 3);
    assert_eq!(dm.state_name(dm.initial_state()), "dock");
    assert_eq!(g.starts(), &[dm.state_id("dock").unwrap()]);
    assert_eq!(g.goals(), &[dm.state_id("office").unwrap()]);
    assert!(g.has_takeover());
    assert!(dm.schema().is_hidden(dm.schema().index("crowded").unwrap()));
    let corridor = dm.state_id("corridor").unwrap();
    let mv = dm.action_id("move").unwrap();
    // The catch-all rule: the attempted action as the domain does it.
    assert_eq!(
        g.takeover(corridor, mv),
        vec![(corridor, 0.2), (dm.state_id("door").unwrap(), 0.8)]
    );
}

#[test]
fn a_start_set_gives_one_model_per_start_with_the_same_goals() {
    let text = TWO.replace("start: [\"a\"]", "start: [\"a\", \"b\"]");
    let g = load(&text).unwrap();
    assert_eq!(g.starts().len(), 2);
    let b = g.model_from(g.starts()[1]).unwrap();
    assert_eq!(b.state_name(b.initial_state()), "b");
    assert_eq!(b.goals(), g.model().goals());
}

#[test]
fn without_takeover_rules_the_domain_has_none_and_tau_is_t() {
    let g = load(TWO).unwrap();
    assert!(!g.has_takeover());
    let dm = g.model();
    let a = dm.state_id("a").unwrap();
    let go = dm.action_id("go").unwrap();
    assert_eq!(g.takeover(a, go), vec![(dm.state_id("b").unwrap(), 1.0)]);
}

/// A small valid file the error tests break one field at a time.
const TWO: &str = r#"(
    kind: "generic",
    name: "two",
    features: [
        (name: "colour", values: ["red", "blue"]),
    ],
    actions: ["go", "stay"],
    states: [
        (name: "a", features: {"colour": "red"}),
        (name: "b", features: {"colour": "blue"}),
        (name: "g", features: {"colour": "red"}),
    ],
    transitions: [
        (from: "a", action: "go", cost: 1.0, to: {"b": 1.0}),
        (from: "b", action: "go", cost: 1.0, to: {"g": 0.5, "b": 0.5}),
    ],
    start: ["a"],
    goal: ["g"],
)"#;

/// The one problem of `TWO` with `from` replaced by `to`, as `file:line:col: message`.
fn problem(from: &str, to: &str) -> String {
    assert!(TWO.contains(from), "{from}");
    let errors = load(&TWO.replacen(from, to, 1)).unwrap_err();
    assert_eq!(errors.len(), 1, "{errors:#?}");
    errors.into_iter().next().unwrap()
}

#[test]
fn each_malformed_input_names_file_line_and_field() {
    let cases: &[(&str, &str, &str)] = &[
        (
            r#"to: {"b": 1.0}"#,
            r#"to: {"nowhere": 1.0}"#,
            "domain.ron:14:51: transitions[0] (`a`, `go`).to: unknown state `nowhere`",
        ),
        (
            r#"(from: "a","#,
            r#"(from: "z","#,
            "domain.ron:14:10: transitions[0] (`z`, `go`).from: unknown state `z`",
        ),
        (
            r#"action: "go", cost: 1.0, to: {"g""#,
            r#"action: "fly", cost: 1.0, to: {"g""#,
            "domain.ron:15:21: transitions[1] (`b`, `fly`).action: unknown action `fly`",
        ),
        (
            r#"{"g": 0.5, "b": 0.5}"#,
            r#"{"g": 0.5, "b": 0.4}"#,
            "domain.ron:15:46: transitions[1] (`b`, `go`).to: the probabilities sum to 0.9, not 1",
        ),
        (
            r#"{"g": 0.5, "b": 0.5}"#,
            r#"{"g": 1.5, "b": 0.5}"#,
            "domain.ron:15:56: transitions[1] (`b`, `go`).to: the probability 1.5 of `g` is not in (0, 1]",
        ),
        (
            "cost: 1.0, to: {\"b\"",
            "cost: -1.0, to: {\"b\"",
            "domain.ron:14:35: transitions[0] (`a`, `go`).cost: -1 is not a cost: costs must be finite and ≥ 0",
        ),
        (
            "cost: 1.0, to: {\"b\"",
            "cost: NaN, to: {\"b\"",
            "domain.ron:14:35: transitions[0] (`a`, `go`).cost: NaN is not a cost",
        ),
        (
            "cost: 1.0, to: {\"b\"",
            "cost: 1e200, to: {\"b\"",
            "domain.ron:14:35: transitions[0] (`a`, `go`).cost is 1e200, more than the largest accepted cost",
        ),
        (
            "    ],\n    start:",
            "        (from: \"b\", action: \"go\", cost: 1.0, to: {\"g\": 1.0}),\n    ],\n    start:",
            "domain.ron:16:9: transitions[2] (`b`, `go`): state `b` has action `go` twice (first in transitions[1])",
        ),
        (
            r#"goal: ["g"]"#,
            r#"goal: ["h"]"#,
            "domain.ron:18:12: goal[0]: unknown state `h`",
        ),
        (
            r#"goal: ["g"]"#,
            r#"goal: []"#,
            "domain.ron:18:5: goal: needs at least one state",
        ),
        (
            r#"start: ["a"]"#,
            r#"start: ["a", "a"]"#,
            "domain.ron:17:18: start[1]: state `a` is listed twice",
        ),
        (
            r#"start: ["a"]"#,
            r#"start: ["g"]"#,
            "domain.ron:17:13: start[0]: state `g` is also a goal",
        ),
        (
            r#"(name: "g", features: {"colour": "red"}),"#,
            "(name: \"g\", features: {\"colour\": \"red\"}),\n        (name: \"g\", features: {\"colour\": \"blue\"}),",
            "domain.ron:12:10: states[3].name: state `g` is declared twice (first as states[2])",
        ),
        (
            r#"{"colour": "blue"}"#,
            r#"{"colour": "green"}"#,
            "domain.ron:10:42: states[1].features: state `b`: feature `colour` has no value `green` (declared: `red`, `blue`)",
        ),
        (
            r#"{"colour": "blue"}"#,
            r#"{"colour": "blue", "color": "blue"}"#,
            "domain.ron:10:50: states[1].features: state `b`: unknown feature `color` (declared: `colour`)",
        ),
        (
            r#"values: ["red", "blue"]"#,
            r#"values: ["red", "blue", "red"]"#,
            "domain.ron:5:50: features[0].values: feature `colour` lists value `red` twice",
        ),
        (
            r#"actions: ["go", "stay"]"#,
            r#"actions: ["go", "go"]"#,
            "domain.ron:7:21: actions[1]: action `go` is declared twice",
        ),
        (
            r#"name: "two""#,
            r#"name: """#,
            "domain.ron:3:5: name: must not be empty",
        ),
        (
            r#"values: ["red", "blue"]"#,
            r#"values: []"#,
            "domain.ron:5:26: features[0].values: feature `colour` has no values",
        ),
        (
            r#"actions: ["go", "stay"]"#,
            r#"actions: []"#,
            "domain.ron:7:5: actions: the domain needs at least one action",
        ),
        (
            r#"to: {"b": 1.0}"#,
            r#"to: {}"#,
            "domain.ron:14:46: transitions[0] (`a`, `go`).to: lists no successor",
        ),
        (
            r#"start: ["a"]"#,
            r#"start: ["q"]"#,
            "domain.ron:17:13: start[0]: unknown state `q`",
        ),
        (
            r#"start: ["a"]"#,
            r#"start: []"#,
            "domain.ron:17:5: start: needs at least one state",
        ),
        (
            r#"kind: "generic""#,
            r#"kind: "campus""#,
            "domain.ron:2:11: kind: `campus` is not `generic`",
        ),
    ];
    let wrong: Vec<String> = cases
        .iter()
        .filter_map(|(from, to, expected)| {
            let got = problem(from, to);
            (!got.starts_with(expected))
                .then(|| format!("{from} → {to}:\n got  {got}\n want {expected}"))
        })
        .collect();
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn a_state_without_a_value_for_a_feature_is_an_error_at_the_state() {
    let got = problem(
        r#"(name: "g", features: {"colour": "red"})"#,
        r#"(name: "g")"#,
    );
    assert!(
        got.starts_with(
            "domain.ron:11:10: states[2].features: state `g` gives no value for feature `colour`"
        ),
        "{got}"
    );
}

#[test]
fn a_state_that_is_not_a_goal_needs_a_transition() {
    let text = TWO.replace(
        r#"        (name: "g", features"#,
        r#"        (name: "c", features: {"colour": "red"}),
        (name: "g", features"#,
    );
    let errors = load(&text).unwrap_err();
    assert_eq!(errors.len(), 1, "{errors:#?}");
    assert!(
        errors[0].starts_with(
            "domain.ron:11:9: states[2]: state `c` is not a goal and has no transition"
        ),
        "{errors:#?}"
    );
}

#[test]
fn a_goal_that_cannot_be_reached_is_an_error_at_the_start() {
    // b only loops: no goal from the start at all.
    let got = problem(r#"{"g": 0.5, "b": 0.5}"#, r#"{"b": 1.0}"#);
    assert!(
        got.starts_with("domain.ron:17:13: start[0]: no goal can be reached from start `a`"),
        "{got}"
    );
    // A dead end on the way: the goal is reachable from the start, but not from `c`.
    let text = TWO
        .replace(
            r#"        (name: "g", features"#,
            r#"        (name: "c", features: {"colour": "red"}),
        (name: "g", features"#,
        )
        .replace(
            r#"to: {"b": 1.0}),"#,
            r#"to: {"b": 0.5, "c": 0.5}),
        (from: "c", action: "stay", cost: 1.0, to: {"c": 1.0}),"#,
        );
    let errors = load(&text).unwrap_err();
    assert_eq!(errors.len(), 1, "{errors:#?}");
    assert!(
        errors[0].contains(
            "start[0]: goal not reachable: from start `a` the agent can get to `c`, from which no goal can be reached"
        ),
        "{errors:#?}"
    );
}

#[test]
fn takeover_rules_name_known_states_features_and_actions() {
    let with = |rules: &str| {
        TWO.replace(
            "    goal: [\"g\"],",
            &format!("    goal: [\"g\"],\n    takeover: [{rules}],"),
        )
    };
    let g = load(&with(
        r#"(when: {"colour": ["blue"]}, actions: Any, to: Some("g"))"#,
    ))
    .unwrap();
    let dm = g.model();
    let b = dm.state_id("b").unwrap();
    let go = dm.action_id("go").unwrap();
    assert_eq!(g.takeover(b, go), vec![(dm.state_id("g").unwrap(), 1.0)]);
    let errors = load(&with(
        r#"(when: {"shade": ["blue"]}, actions: Only(["fly"]), to: Some("h"))"#,
    ))
    .unwrap_err();
    assert_eq!(errors.len(), 3, "{errors:#?}");
    assert!(
        errors[0].starts_with("domain.ron:19:24: takeover[0]: unknown feature `shade`"),
        "{errors:#?}"
    );
    assert!(
        errors[1].starts_with("domain.ron:19:59: takeover[0]: unknown action `fly`"),
        "{errors:#?}"
    );
    assert!(
        errors[2].starts_with("domain.ron:19:68: takeover[0].to: unknown state `h`"),
        "{errors:#?}"
    );
}

#[test]
fn every_problem_is_reported_at_once_in_file_order() {
    let text = TWO
        .replacen(r#"{"colour": "blue"}"#, r#"{"colour": "green"}"#, 1)
        .replacen(r#"to: {"b": 1.0}"#, r#"to: {"x": 1.0}"#, 1)
        .replacen(r#"goal: ["g"]"#, r#"goal: ["g", "h"]"#, 1);
    let errors = load(&text).unwrap_err();
    assert_eq!(errors.len(), 3, "{errors:#?}");
    let lines: Vec<&str> = errors
        .iter()
        .map(|e| e.split(':').nth(1).unwrap())
        .collect();
    assert_eq!(lines, ["10", "14", "18"]);
}

#[test]
fn a_schema_error_is_reported_alone_at_its_position() {
    let errors = load(&TWO.replace("cost: 1.0, to: {\"b\"", "price: 1.0, to: {\"b\"")).unwrap_err();
    assert_eq!(errors.len(), 1, "{errors:#?}");
    assert!(errors[0].starts_with("domain.ron:14:"), "{errors:#?}");
    assert!(errors[0].contains("price"), "{errors:#?}");
}

/// Every problem of `text` (if it fails) is located: a line ≥ 1 in `domain.ron`.
fn loads_or_is_located(text: &str) {
    if let Err(errors) = Generic::from_sources(&SourceFile::new("domain.ron", text)) {
        assert!(
            !errors.problems.is_empty(),
            "an error without a problem:\n{text}"
        );
        for e in &errors.problems {
            assert!(
                e.file == "domain.ron" && e.line >= 1,
                "unlocated {e}:\n{text}"
            );
        }
    }
}

#[test]
fn the_toy_with_any_line_dropped_or_any_name_broken_is_an_error_never_a_panic() {
    let toy = bundled::DOMAIN;
    let lines: Vec<&str> = toy.lines().collect();
    for k in 0..lines.len() {
        let mut cut = lines.clone();
        cut.remove(k);
        loads_or_is_located(&cut.join("\n"));
    }
    // Each quoted name or number replaced by another, one occurrence at a time.
    let swaps = [
        ("\"dock\"", "\"nowhere\""),
        ("\"office\"", "\"dock\""),
        ("\"move\"", "\"fly\""),
        ("\"area\"", "\"zone\""),
        ("\"door\"", "\"wall\""),
        ("0.9", "0.8"),
        ("1.0", "-1.0"),
        ("Some(\"office\")", "Some(\"\\u{e9}\")"),
    ];
    for (from, to) in swaps {
        for (at, _) in toy.match_indices(from) {
            let text = format!("{}{to}{}", &toy[..at], &toy[at + from.len()..]);
            loads_or_is_located(&text);
        }
    }
    // Cut anywhere (on a character boundary): a syntax error, located.
    for at in (0..toy.len())
        .filter(|&k| toy.is_char_boundary(k))
        .step_by(7)
    {
        loads_or_is_located(&toy[..at]);
    }
}
