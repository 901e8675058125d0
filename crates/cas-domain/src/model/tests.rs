use super::*;
use crate::{ActionFilter, ActionId, Pattern, PatternError, Ssp, StateId, Successor};

fn schema() -> FeatureSchema {
    FeatureSchema::new([
        ("kind", vec!["floor", "door"]),
        ("color", vec!["none", "blue", "red"]),
    ])
    .unwrap()
}

/// hall → door → room; the door can also be waited at.
fn corridor() -> DomainBuilder {
    let mut b = DomainBuilder::new("corridor", ["go", "wait"], schema());
    let hall = b
        .add_state("hall", [("kind", "floor"), ("color", "none")])
        .unwrap();
    let door = b
        .add_state("door", [("kind", "door"), ("color", "red")])
        .unwrap();
    let room = b
        .add_state("room", [("kind", "floor"), ("color", "none")])
        .unwrap();
    b.add_action(hall, "go", 1.0, [(door, 1.0)]).unwrap();
    b.add_action(door, "wait", 1.0, [(door, 1.0)]).unwrap();
    b.add_action(door, "go", 2.0, [(room, 0.5), (door, 0.25), (door, 0.25)])
        .unwrap();
    b.add_action(room, "go", 1.0, [(hall, 1.0)]).unwrap();
    b
}

#[test]
fn builder_sorts_actions_coalesces_successors_and_absorbs_goals() {
    let b = corridor();
    let (hall, door, room) = (StateId::new(0), StateId::new(1), StateId::new(2));
    let dm = b.build(hall, [room]).unwrap();
    assert_eq!(
        dm.to_string(),
        "corridor: 3 states, 2 actions, 4 rows, 5 transitions"
    );
    let mut acts = Vec::new();
    dm.actions(door, &mut acts);
    assert_eq!(acts, vec![ActionId::new(0), ActionId::new(1)]);
    let mut succ = Vec::new();
    dm.successors(door, ActionId::new(0), &mut succ);
    assert_eq!(
        succ,
        vec![Successor::new(door, 0.5), Successor::new(room, 0.5)]
    );
    // The goal's "go" back to the hall became a free self-loop.
    succ.clear();
    dm.successors(room, ActionId::new(0), &mut succ);
    assert_eq!(
        (succ, dm.cost(room, ActionId::new(0))),
        (vec![Successor::new(room, 1.0)], 0.0)
    );
    assert_eq!(dm.feature(door, "color"), Some("red"));
    assert_eq!(dm.feature(door, "size"), None);
    assert_eq!(dm.state_id("door"), Some(door));
}

#[test]
fn retargeting_restores_the_old_goal_and_absorbs_the_new_one() {
    let dm = corridor()
        .build(StateId::new(0), [StateId::new(2)])
        .unwrap();
    let back = dm.with_task(StateId::new(2), [StateId::new(0)]).unwrap();
    let mut succ = Vec::new();
    back.successors(StateId::new(2), ActionId::new(0), &mut succ);
    assert_eq!(succ, vec![Successor::new(StateId::new(0), 1.0)]);
    assert_eq!(back.cost(StateId::new(2), ActionId::new(0)), 1.0);
    assert_eq!(back.goals(), vec![StateId::new(0)]);
    assert!(matches!(
        dm.with_task(StateId::new(9), []),
        Err(DomainError::UnknownState(_))
    ));
}

#[test]
fn validation_reports_every_defect_by_name() {
    let mut b = DomainBuilder::new("broken", ["go"], schema());
    let a = b
        .add_state("a", [("kind", "floor"), ("color", "none")])
        .unwrap();
    let z = b
        .add_state("z", [("kind", "floor"), ("color", "none")])
        .unwrap();
    let g = b
        .add_state("g", [("kind", "floor"), ("color", "none")])
        .unwrap();
    b.add_action(a, "go", -1.0, [(a, 0.5), (z, 0.3)]).unwrap();
    b.add_action(g, "go", 0.0, [(g, 1.0)]).unwrap();
    let err = b.build(a, [g]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "domain model `broken` has 4 defect(s):\n\
         state `a`, action `go`: probabilities sum to 0.8, expected 1\n\
         state `a`, action `go`: cost -1 is not finite and non-negative\n\
         state `z` is not a goal and has no action\n\
         no goal can be reached from the start, state `a`"
    );
}

#[test]
fn builder_errors_name_the_state_and_the_problem() {
    let mut b = DomainBuilder::new("m", ["go"], schema());
    let cases: Vec<(Result<StateId, DomainError>, &str)> = vec![
        (
            b.add_state("x", [("kind", "floor")]),
            "state `x`: feature `color` is missing",
        ),
        (
            b.add_state("x", [("kind", "wall"), ("color", "none")]),
            "state `x`: feature `kind` has no value `wall`",
        ),
        (
            b.add_state("x", [("size", "big")]),
            "state `x`: unknown feature `size`",
        ),
        (
            b.add_state("x", [("kind", "floor"), ("kind", "door")]),
            "state `x`: feature `kind` is given twice",
        ),
    ];
    for (got, want) in cases {
        assert_eq!(got.unwrap_err().to_string(), want);
    }
    let x = b
        .add_state("x", [("kind", "floor"), ("color", "none")])
        .unwrap();
    assert_eq!(b.n_states(), 1);
    assert_eq!(
        b.add_state("x", []).unwrap_err().to_string(),
        "state name `x` is used twice"
    );
    assert_eq!(
        b.add_action(x, "jump", 1.0, []).unwrap_err().to_string(),
        "state `x`: unknown action `jump` (known: go)"
    );
    b.add_action(x, "go", 1.0, [(x, 1.0)]).unwrap();
    assert_eq!(
        b.add_action(x, "go", 1.0, []).unwrap_err().to_string(),
        "state `x`: action `go` is added twice"
    );
    assert_eq!(
        b.add_action(StateId::new(4), "go", 1.0, [])
            .unwrap_err()
            .to_string(),
        "state id 4 does not exist"
    );
}

#[test]
fn schema_errors() {
    let dup = FeatureSchema::new([("k", vec!["a"]), ("k", vec!["b"])]).unwrap_err();
    assert_eq!(
        dup.to_string(),
        "invalid feature schema: feature `k` is declared twice"
    );
    let empty = FeatureSchema::new([("k", Vec::<&str>::new())]).unwrap_err();
    assert_eq!(
        empty.to_string(),
        "invalid feature schema: feature `k` has no values"
    );
    let twice = FeatureSchema::new([("k", vec!["a", "a"])]).unwrap_err();
    assert_eq!(
        twice.to_string(),
        "invalid feature schema: feature `k` lists value `a` twice"
    );
}

#[test]
fn patterns_match_features_and_actions() {
    let dm = corridor()
        .build(StateId::new(0), [StateId::new(2)])
        .unwrap();
    let p: Pattern = ron::from_str(
        r#"(when: {"kind": ["door"], "color": ["red", "blue"]}, actions: Only(["go"]))"#,
    )
    .unwrap();
    let c = p.compile(&dm).unwrap();
    let (go, wait) = (ActionId::new(0), ActionId::new(1));
    assert!(c.matches(&dm, StateId::new(1), go));
    assert!(!c.matches(&dm, StateId::new(1), wait));
    assert!(!c.matches(&dm, StateId::new(0), go));
    let any = Pattern {
        when: Default::default(),
        actions: ActionFilter::Any,
    }
    .compile(&dm)
    .unwrap();
    assert!(any.matches(&dm, StateId::new(0), wait));
}

#[test]
fn pattern_errors_name_what_is_unknown() {
    let dm = corridor()
        .build(StateId::new(0), [StateId::new(2)])
        .unwrap();
    let err = |text: &str| -> PatternError {
        ron::from_str::<Pattern>(text)
            .unwrap()
            .compile(&dm)
            .unwrap_err()
    };
    assert_eq!(
        err(r#"(when: {"colour": ["red"]}, actions: Any)"#).to_string(),
        "unknown feature `colour` (known: kind, color)"
    );
    assert_eq!(
        err(r#"(when: {"color": ["green"]}, actions: Any)"#).to_string(),
        "feature `color` has no value `green` (known: none, blue, red)"
    );
    assert_eq!(
        err(r#"(when: {"color": []}, actions: Any)"#).to_string(),
        "feature `color` lists no value, so the pattern never matches"
    );
    assert_eq!(
        err(r#"(when: {}, actions: Only(["fly"]))"#).to_string(),
        "unknown action `fly` (known: go, wait)"
    );
    assert_eq!(
        err(r#"(when: {}, actions: Only([]))"#).to_string(),
        "`Only([])` lists no action, so the pattern never matches"
    );
}

#[test]
fn compile_all_reports_every_problem_of_a_pattern() {
    let dm = corridor()
        .build(StateId::new(0), [StateId::new(2)])
        .unwrap();
    let p: Pattern = ron::from_str(
        r#"(when: {"colour": ["red"], "color": ["green", "red", "pink"], "kind": []},
            actions: Only(["go", "fly", "swim"]))"#,
    )
    .unwrap();
    let all: Vec<String> = p
        .compile_all(&dm)
        .unwrap_err()
        .iter()
        .map(ToString::to_string)
        .collect();
    assert_eq!(
        all,
        [
            "feature `color` has no value `green` (known: none, blue, red)",
            "feature `color` has no value `pink` (known: none, blue, red)",
            "unknown feature `colour` (known: kind, color)",
            "feature `kind` lists no value, so the pattern never matches",
            "unknown action `fly` (known: go, wait)",
            "unknown action `swim` (known: go, wait)",
        ]
    );
    // The single-error form reports the first of them.
    assert_eq!(p.compile(&dm).unwrap_err().to_string(), all[0]);
    let empty: Pattern = ron::from_str(r#"(when: {}, actions: Only([]))"#).unwrap();
    assert_eq!(
        empty.compile_for_agent_all(&dm).unwrap_err(),
        [PatternError::NoActions]
    );
    let fine: Pattern = ron::from_str(r#"(when: {"kind": ["door"]}, actions: Any)"#).unwrap();
    assert_eq!(
        fine.compile_all(&dm),
        fine.compile(&dm).map_err(|e| vec![e])
    );
}

#[test]
fn hidden_features_are_refused_to_the_agent_but_not_to_the_human() {
    let schema = FeatureSchema::new([
        ("kind", vec!["floor", "door"]),
        ("visibility", vec!["low", "high"]),
    ])
    .unwrap()
    .with_hidden(["visibility"])
    .unwrap();
    assert!(schema.is_hidden(1) && !schema.is_hidden(0));
    let mut b = DomainBuilder::new("h", ["go"], schema);
    let s = b
        .add_state("s", [("kind", "floor"), ("visibility", "low")])
        .unwrap();
    b.add_action(s, "go", 0.0, [(s, 1.0)]).unwrap();
    let dm = b.build(s, [s]).unwrap();
    let p: Pattern = ron::from_str(r#"(when: {"visibility": ["low"]}, actions: Any)"#).unwrap();
    assert!(p.compile(&dm).is_ok());
    assert_eq!(
        p.compile_for_agent(&dm).unwrap_err().to_string(),
        "feature `visibility` is hidden from the agent (only the human sees it)"
    );
    let bad = FeatureSchema::new([("kind", vec!["a"])])
        .unwrap()
        .with_hidden(["nope"])
        .unwrap_err();
    assert_eq!(
        bad.to_string(),
        "invalid feature schema: hidden feature `nope` is not declared"
    );
}
