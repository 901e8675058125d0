//! Unit tests of levels.ron and kappa.ron: loading, and every error message with its location.

use super::*;
use crate::testutil::campus;

const LEVELS: &str = r#"(
    levels: [
        (name: "none", mode: Manual),
        (name: "verified", mode: Verified),
        (name: "supervised", mode: Supervised),
        (name: "unsupervised", mode: Unsupervised),
    ],
    adjacency: Ordered,
    switch_cost: 0.25,
)"#;

/// Every reported problem, one per line.
fn lines(errors: &[FileError]) -> String {
    errors
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join("\n")
}

fn levels_err(text: &str) -> String {
    lines(&LevelsConfig::load(&SourceFile::new("levels.ron", text)).unwrap_err())
}

fn kappa_err(text: &str) -> String {
    let dm = campus();
    lines(
        &KappaRules::load(&SourceFile::new("kappa.ron", text), &dm, &Levels::paper()).unwrap_err(),
    )
}

#[test]
fn levels_file_loads() {
    let cfg = LevelsConfig::load(&SourceFile::new("levels.ron", LEVELS)).unwrap();
    assert_eq!(cfg.levels, Levels::paper());
    assert_eq!(cfg.autonomy_cost, SwitchCost { switch_cost: 0.25 });
    let edges = LEVELS.replace(
        "Ordered",
        r#"Edges([("none", "unsupervised"), ("verified", "supervised")])"#,
    );
    let cfg = LevelsConfig::load(&SourceFile::new("levels.ron", edges)).unwrap();
    assert_eq!(
        cfg.levels.display_set(cfg.levels.adjacent(Level::new(0))),
        "{unsupervised}"
    );
    assert_eq!(
        cfg.levels.adjacency(),
        &Adjacency::Edges(vec![
            (Level::new(0), Level::new(3)),
            (Level::new(1), Level::new(2))
        ])
    );
}

#[test]
fn levels_file_errors_name_file_and_line() {
    assert_eq!(
        levels_err(&LEVELS.replace("\"supervised\", mode", "\"verified\", mode")),
        "levels.ron:5:16: level name `verified` is declared twice"
    );
    assert_eq!(
        levels_err(&LEVELS.replace(
            "Ordered",
            "Edges([\n        (\"none\", \"verified\"),\n        (\"verified\", \"autopilot\"),\n    ])"
        )),
        "levels.ron:10:22: adjacency edge names unknown level `autopilot` \
         (known: none, verified, supervised, unsupervised)"
    );
    assert_eq!(
        levels_err(&LEVELS.replace("Ordered", r#"Edges([("none", "none")])"#)),
        "levels.ron:8:16: edge connects level `none` to itself"
    );
    assert_eq!(
        levels_err(&LEVELS.replace("0.25", "-1.0")),
        "levels.ron:9:5: switch_cost must be finite and non-negative, got -1"
    );
    assert_eq!(
        levels_err("(levels: [], adjacency: Ordered, switch_cost: 0.0)"),
        "levels.ron:1:2: no level is declared (ℒ must not be empty)"
    );
    assert_eq!(
        levels_err(&LEVELS.replace("\"none\"", "\"\"")),
        "levels.ron:3:16: a level name is empty"
    );
    assert!(
        levels_err(&LEVELS.replace("Manual", "Manaul")).starts_with("levels.ron:3:30: "),
        "{}",
        levels_err(&LEVELS.replace("Manual", "Manaul"))
    );
    assert!(levels_err(&LEVELS.replace("switch_cost", "switch")).starts_with("levels.ron:9:5: "));
}

#[test]
fn levels_file_reports_every_problem_at_once() {
    let text = r#"(
    levels: [
        (name: "none", mode: Manual),
        (name: "", mode: Verified),
        (name: "none", mode: Supervised),
        (name: "", mode: Unsupervised),
        (name: "none", mode: Unsupervised),
    ],
    adjacency: Edges([("none", "none"), ("x", "none"), ("none", "x"), ("y", "y")]),
    switch_cost: inf,
)"#;
    assert_eq!(
        levels_err(text),
        "levels.ron:4:16: a level name is empty
levels.ron:5:16: level name `none` is declared twice
levels.ron:6:16: a level name is empty
levels.ron:7:16: level name `none` is declared twice
levels.ron:9:16: edge connects level `none` to itself
levels.ron:9:16: edge connects level `y` to itself
levels.ron:9:42: adjacency edge names unknown level `x` (known: none)
levels.ron:9:65: adjacency edge names unknown level `x` (known: none)
levels.ron:9:72: adjacency edge names unknown level `y` (known: none)
levels.ron:9:77: adjacency edge names unknown level `y` (known: none)
levels.ron:10:5: switch_cost must be finite and non-negative, got inf"
    );
    let many: Vec<String> = (0..17)
        .map(|i| format!("(name: \"l{i}\", mode: Manual)"))
        .collect();
    let text = format!(
        "(levels: [{}], adjacency: Ordered, switch_cost: -1.0)",
        many.join(", ")
    );
    let err = levels_err(&text);
    assert_eq!(err.lines().count(), 2, "{err}");
    assert!(
        err.starts_with("levels.ron:1:2: 17 levels are declared, at most 16"),
        "{err}"
    );
    assert!(
        err.contains("switch_cost must be finite and non-negative, got -1"),
        "{err}"
    );
}

const KAPPA: &str = r#"(
    default: ["unsupervised"],
    rules: [
        (when: {"obstacle": ["crosswalk"]}, actions: Only(["cross"]), allow: ["none", "verified"]),
        (when: {"obstacle": ["door"]}, actions: Only(["open"]), allow: ["none", "supervised"]),
    ],
)"#;

#[test]
fn kappa_rules_first_match_wins() {
    let dm = campus();
    let levels = Levels::paper();
    let rules = KappaRules::load(&SourceFile::new("kappa.ron", KAPPA), &dm, &levels).unwrap();
    assert_eq!(rules.len(), 2);
    let kappa = rules.profile(&dm, &levels);
    let id = |s: &str, a: &str| (dm.state_id(s).unwrap(), dm.action_id(a).unwrap());
    let (cross, c) = id("crosswalk", "cross");
    let (door, open) = id("door", "open");
    let (_, wait) = id("door", "wait");
    assert_eq!(
        levels.display_set(kappa.allowed(cross, c)),
        "{none, verified}"
    );
    // Not a prefix: {none, supervised}.
    assert_eq!(
        levels.display_set(kappa.allowed(door, open)),
        "{none, supervised}"
    );
    assert_eq!(
        levels.display_set(kappa.allowed(door, wait)),
        "{unsupervised}"
    );
    assert_eq!(rules.decide(&dm, door, open).1, Some(1));
    assert_eq!(rules.decide(&dm, door, wait).1, None);
}

#[test]
fn kappa_errors_name_file_and_line() {
    assert_eq!(
        kappa_err(&KAPPA.replace("\"none\", \"supervised\"", "\"none\", \"autopilot\"")),
        "kappa.ron:5:81: rule 2: allow: unknown level `autopilot` \
         (known: none, verified, supervised, unsupervised)"
    );
    assert_eq!(
        kappa_err(&KAPPA.replace("allow: [\"none\", \"supervised\"]", "allow: []")),
        "kappa.ron:5:72: rule 2: allow lists no level; an allowed set may never be empty"
    );
    assert_eq!(
        kappa_err(&KAPPA.replace("[\"unsupervised\"]", "[]")),
        "kappa.ron:2:14: default lists no level; an allowed set may never be empty"
    );
    assert_eq!(
        kappa_err(&KAPPA.replace("[\"unsupervised\"]", "[\"unsupervised\", \"sometimes\"]")),
        "kappa.ron:2:31: default: unknown level `sometimes` \
         (known: none, verified, supervised, unsupervised)"
    );
    assert_eq!(
        kappa_err(&KAPPA.replace("{\"obstacle\": [\"door\"]}", "{\"colour\": [\"door\"]}")),
        "kappa.ron:5:17: rule 2: unknown feature `colour` (known: obstacle, region, visibility)"
    );
    assert_eq!(
        kappa_err(&KAPPA.replace(
            "{\"obstacle\": [\"door\"]}",
            "{\"obstacle\": [\"door\"], \"visibility\": [\"low\"]}"
        )),
        "kappa.ron:5:39: rule 2: feature `visibility` is hidden from the agent (only the human sees it)"
    );
    assert_eq!(
        kappa_err(&KAPPA.replace("[\"door\"]", "[\"gate\"]")),
        "kappa.ron:5:30: rule 2: feature `obstacle` has no value `gate` \
         (known: none, door, crosswalk)"
    );
    assert_eq!(
        kappa_err(&KAPPA.replace("Only([\"open\"])", "Only([\"push\"])")),
        "kappa.ron:5:55: rule 2: unknown action `push` (known: go, open, cross, wait)"
    );
    assert_eq!(
        kappa_err(&KAPPA.replace("Only([\"open\"])", "Only([])")),
        "kappa.ron:5:49: rule 2: `Only([])` lists no action, so the pattern never matches"
    );
    assert!(kappa_err(&KAPPA.replace("allow", "alow")).starts_with("kappa.ron:4:"));
}

#[test]
fn kappa_file_reports_every_problem_at_once() {
    let text = r#"(
    default: ["unsupervised", "sometimes", "never"],
    rules: [
        (when: {"obstacle": ["gate", "door", "wall"], "colour": []}, actions: Only(["push", "open", "pull"]), allow: []),
        (when: {"visibility": ["low"]}, actions: Only([]), allow: ["none", "maybe", "maybe"]),
        (when: {"obstacle": ["door"]}, actions: Any, allow: ["none"]),
    ],
)"#;
    assert_eq!(
        kappa_err(text),
        "kappa.ron:2:31: default: unknown level `sometimes` (known: none, verified, supervised, unsupervised)
kappa.ron:2:44: default: unknown level `never` (known: none, verified, supervised, unsupervised)
kappa.ron:4:30: rule 1: feature `obstacle` has no value `gate` (known: none, door, crosswalk)
kappa.ron:4:46: rule 1: feature `obstacle` has no value `wall` (known: none, door, crosswalk)
kappa.ron:4:55: rule 1: unknown feature `colour` (known: obstacle, region, visibility)
kappa.ron:4:85: rule 1: unknown action `push` (known: go, open, cross, wait)
kappa.ron:4:101: rule 1: unknown action `pull` (known: go, open, cross, wait)
kappa.ron:4:118: rule 1: allow lists no level; an allowed set may never be empty
kappa.ron:5:17: rule 2: feature `visibility` is hidden from the agent (only the human sees it)
kappa.ron:5:50: rule 2: `Only([])` lists no action, so the pattern never matches
kappa.ron:5:76: rule 2: allow: unknown level `maybe` (known: none, verified, supervised, unsupervised)
kappa.ron:5:85: rule 2: allow: unknown level `maybe` (known: none, verified, supervised, unsupervised)"
    );
}

/// Found by an attack with 412 unseen bad inputs (issue 16): a `when` naming a feature twice
/// kept only the last one (a map), so a rule silently lost a condition.
#[test]
fn a_feature_named_twice_in_a_rule_is_refused_with_both_positions() {
    let text = KAPPA.replace(
        "{\"obstacle\": [\"door\"]}",
        "{\"obstacle\": [\"door\"], \"region\": [\"b1\"], \"obstacle\": [\"crosswalk\"]}",
    );
    assert_eq!(
        kappa_err(&text),
        "kappa.ron:5:57: `when` gives the key \"obstacle\" twice (first at kappa.ron:5:17); a map \
         holds one value per key, so one of them would be lost"
    );
}

/// Locating a problem in every one of many rules was quadratic (each anchor rescanned the file):
/// 1000 bad rules must give exactly the first 100 problems, each at its own rule's line, and a
/// count of the rest (not a timing test: the cost is measured in docs/reliability.md).
#[test]
fn a_thousand_bad_rules_are_located_in_order_and_capped() {
    let n = 1000;
    let rule = "        (when: {\"colour\": [\"red\"]}, actions: Any, allow: [\"autopilot\"]),\n";
    let text = format!(
        "(\n    default: [\"unsupervised\"],\n    rules: [\n{}    ],\n)",
        rule.repeat(n)
    );
    let errors = KappaRules::load(
        &SourceFile::new("kappa.ron", text),
        &campus(),
        &Levels::paper(),
    )
    .unwrap_err();
    assert_eq!(errors.len(), cas_domain::MAX_REPORTED + 1);
    for (k, pair) in errors[..cas_domain::MAX_REPORTED].chunks(2).enumerate() {
        let line = 4 + k;
        assert_eq!(
            pair[0].to_string(),
            format!(
                "kappa.ron:{line}:17: rule {}: unknown feature `colour` (known: obstacle, region, \
                 visibility)",
                k + 1
            )
        );
        assert_eq!((pair[1].line, pair[1].column), (line, 59));
        assert!(
            pair[1].message.contains("unknown level `autopilot`"),
            "{}",
            pair[1]
        );
    }
    assert_eq!(
        errors[cas_domain::MAX_REPORTED].to_string(),
        format!(
            "kappa.ron:?: … and {} more problems",
            2 * n - cas_domain::MAX_REPORTED
        )
    );
}

/// Each repetition of a level name is located after the previous one (was a rescan per
/// occurrence per name: 200 duplicates took 16 s).
#[test]
fn many_repeated_level_names_are_each_located() {
    let entries: String = (0..200)
        .map(|_| "        (name: \"none\", mode: Manual),\n")
        .collect();
    let text = format!(
        "(\n    levels: [\n{entries}    ],\n    adjacency: Ordered,\n    switch_cost: 0.0,\n)"
    );
    let errors = LevelsConfig::load(&SourceFile::new("levels.ron", text)).unwrap_err();
    // Too many levels (at `levels`), then each repetition at its own line, capped.
    assert_eq!(
        errors[0].message,
        "200 levels are declared, at most 16 are supported"
    );
    for (k, e) in errors[1..cas_domain::MAX_REPORTED].iter().enumerate() {
        assert_eq!((e.line, e.column), (4 + k, 16), "{e}");
        assert_eq!(e.message, "level name `none` is declared twice");
    }
    assert_eq!(
        errors[cas_domain::MAX_REPORTED].message,
        format!("… and {} more problems", 200 - cas_domain::MAX_REPORTED)
    );
}

#[test]
fn a_switch_cost_too_large_to_sum_is_refused() {
    assert_eq!(
        levels_err(&LEVELS.replace("0.25", "1e300")),
        "levels.ron:9:5: switch_cost is 1e300, more than the largest accepted cost 1e100: larger \
         costs can overflow the sums of costs the solver computes"
    );
}

#[test]
fn up_to_names_a_downward_closed_set() {
    let dm = campus();
    let levels = Levels::paper();
    let text = KAPPA
        .replace("[\"unsupervised\"]", "UpTo(\"unsupervised\")")
        .replace("[\"none\", \"verified\"]", "UpTo(\"verified\")");
    let rules = KappaRules::load(&SourceFile::new("kappa.ron", text), &dm, &levels).unwrap();
    let kappa = rules.profile(&dm, &levels);
    let id = |s: &str, a: &str| (dm.state_id(s).unwrap(), dm.action_id(a).unwrap());
    let (cross, c) = id("crosswalk", "cross");
    let (door, wait) = id("door", "wait");
    assert_eq!(
        levels.display_set(kappa.allowed(cross, c)),
        "{none, verified}"
    );
    assert_eq!(
        levels.display_set(kappa.allowed(door, wait)),
        "{none, verified, supervised, unsupervised}"
    );
    // UpTo the first level is that level alone.
    let text = KAPPA.replace("[\"unsupervised\"]", "UpTo(\"none\")");
    let rules = KappaRules::load(&SourceFile::new("kappa.ron", text), &dm, &levels).unwrap();
    assert_eq!(
        levels.display_set(rules.profile(&dm, &levels).allowed(door, wait)),
        "{none}"
    );
}

#[test]
fn level_list_errors_name_file_and_line() {
    assert_eq!(
        kappa_err(&KAPPA.replace("[\"unsupervised\"]", "UpTo(\"autopilot\")")),
        "kappa.ron:2:19: default: unknown level `autopilot` \
         (known: none, verified, supervised, unsupervised)"
    );
    let err = kappa_err(&KAPPA.replace("[\"unsupervised\"]", "Upto(\"unsupervised\")"));
    assert!(
        err.starts_with("kappa.ron:2:")
            && err.contains("a list of level names, or UpTo(\"level\")"),
        "{err}"
    );
    let err = kappa_err(&KAPPA.replace("[\"unsupervised\"]", "\"unsupervised\""));
    assert!(
        err.contains("a list of level names, or UpTo(\"level\")"),
        "{err}"
    );
}

#[test]
fn generalize_groups_rows_by_the_other_visible_features() {
    let dm = campus();
    let levels = Levels::paper();
    let load = |generalize: &str| {
        let text = KAPPA.replace("    rules:", &format!("    {generalize}\n    rules:"));
        KappaRules::load(&SourceFile::new("kappa.ron", text), &dm, &levels).unwrap()
    };
    let id = |s: &str, a: &str| dm.row_of(dm.state_id(s).unwrap(), dm.action_id(a).unwrap());
    let (hall, room) = (id("hall", "go").unwrap(), id("room", "go").unwrap());
    // Without the field, every row is alone.
    let alone = KappaRules::load(&SourceFile::new("kappa.ron", KAPPA), &dm, &levels).unwrap();
    assert_eq!(alone.generalized(&dm), None);
    assert_eq!(alone.classes(&dm).rows_like(hall), &[hall]);
    // hall and room differ only in `region`: generalising over it puts their `go` together.
    let over_region = load("generalize: [\"region\"],");
    assert_eq!(over_region.generalized(&dm), Some(vec!["region"]));
    assert_eq!(over_region.classes(&dm).rows_like(hall), &[hall, room]);
    assert_eq!(
        load("generalize: [],").classes(&dm).rows_like(hall),
        &[hall]
    );
}

#[test]
fn generalize_errors_name_file_and_line() {
    let with = |list: &str| {
        kappa_err(&KAPPA.replace(
            "    rules:",
            &format!("    generalize: {list},\n    rules:"),
        ))
    };
    assert_eq!(
        with("[\"place\", \"region\", \"region\", \"visibility\"]"),
        "kappa.ron:3:18: generalize: unknown feature `place` (known: obstacle, region, visibility)
kappa.ron:3:37: generalize: feature `region` is listed twice
kappa.ron:3:47: generalize: feature `visibility` is hidden from the agent, which never tells \
states apart by it; leave it out"
    );
}
