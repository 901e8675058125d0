//! Unit tests of the simulated human's truth (human.ron): λᴴ, κᴴ, ε and every error message.

use super::*;
use crate::testutil::campus;

const HUMAN: &str = r#"(
    epsilon: 0.1,
    rules: [
        (when: {"obstacle": ["door"], "visibility": ["high"]}, actions: Only(["open"]),
         approve: true, allow: ["none", "verified", "supervised", "unsupervised"]),
        (when: {"obstacle": ["door", "crosswalk"]}, actions: Any,
         approve: false, allow: ["none", "verified"]),
    ],
    default: (approve: true, allow: ["none", "verified", "supervised", "unsupervised"]),
)"#;

fn load(text: &str) -> Result<HumanTruth, Vec<FileError>> {
    HumanTruth::load(
        &SourceFile::new("human.ron", text),
        &campus(),
        &Levels::paper(),
    )
}

fn err(text: &str) -> String {
    lines(&load(text).unwrap_err())
}

/// Every reported problem, one per line.
fn lines(errors: &[FileError]) -> String {
    errors
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn the_truth_follows_first_match_rules_over_hidden_features() {
    let dm = campus();
    let levels = Levels::paper();
    let mut h = load(HUMAN).unwrap();
    let id = |s: &str, a: &str| (dm.state_id(s).unwrap(), dm.action_id(a).unwrap());
    let (door, open) = id("door", "open");
    let (door2, _) = id("door2", "open");
    let (cross, c) = id("crosswalk", "cross");
    let (hall, go) = id("hall", "go");
    let (v, sup, un) = (Level::new(1), Level::new(2), Level::new(3));
    assert_eq!(h.epsilon(), 0.1);
    // The visible door (high visibility, hidden) is approved; the low-visibility one is not.
    assert_eq!(
        (h.rule(door, open), h.rule(door2, open), h.rule(hall, go)),
        (Some(0), Some(1), None)
    );
    assert!((h.lambda_h(door, open, v).prob(Signal::Approve) - 0.95).abs() < 1e-15);
    assert!((h.lambda_h(door2, open, v).prob(Signal::Approve) - 0.05).abs() < 1e-15);
    assert!((h.lambda_h(cross, c, sup).prob(Signal::Override) - 0.95).abs() < 1e-15);
    assert!(h.lambda_h(door, open, un).is_empty());
    assert!(h.lambda_h(door, open, Level::new(0)).is_empty());
    assert_eq!(levels.display_set(h.kappa_h(cross, c)), "{none, verified}");
    assert!(h.judgement(hall, go).approve);
    // Draws: below λᴴ(proceed) the action proceeds.
    assert_eq!(h.feedback(door, open, v, 0.94), Signal::Approve);
    assert_eq!(h.feedback(door, open, v, 0.96), Signal::Disapprove);
    assert_eq!(h.feedback(cross, c, sup, 0.04), Signal::None);
    assert_eq!(h.feedback(cross, c, sup, 0.06), Signal::Override);
    assert_eq!(h.feedback(cross, c, un, 0.99), Signal::None);
    assert!(h.permit(cross, c, v) && !h.permit(cross, c, sup));
    let lambda = h.profile(&dm, &levels).unwrap();
    assert!(lambda.is_interior());
    assert_eq!(lambda.get(door, open, v), h.lambda_h(door, open, v));
    let kappa_h = h.kappa_profile(&dm, &levels).unwrap();
    assert_eq!(kappa_h.allowed(cross, c), h.kappa_h(cross, c));
}

#[test]
fn a_noiseless_human_is_deterministic() {
    let mut h = load(&HUMAN.replace("0.1", "0.0")).unwrap();
    let dm = campus();
    let (door2, open) = (dm.state_id("door2").unwrap(), dm.action_id("open").unwrap());
    assert_eq!(
        h.lambda_h(door2, open, Level::new(1)).prob(Signal::Approve),
        0.0
    );
    assert_eq!(
        h.feedback(door2, open, Level::new(1), 0.0),
        Signal::Disapprove
    );
    assert!(!h.profile(&dm, &Levels::paper()).unwrap().is_interior());
}

#[test]
fn human_file_reports_every_problem_at_once() {
    let text = r#"(
    epsilon: -0.5,
    rules: [
        (when: {"obstacle": ["gate"], "lighting": ["dim"]}, actions: Only(["fly"]),
         approve: true, allow: ["none", "autopilot"]),
        (when: {"visibility": []}, actions: Only([]),
         approve: false, allow: []),
        (when: {"obstacle": ["door"]}, actions: Any, approve: false, allow: ["none"]),
    ],
    default: (approve: true, allow: ["nobody"]),
)"#;
    assert_eq!(
        err(text),
        "human.ron:2:5: epsilon must be a probability in [0, 1], got -0.5
human.ron:4:30: rule 1: feature `obstacle` has no value `gate` (known: none, door, crosswalk)
human.ron:4:39: rule 1: unknown feature `lighting` (known: obstacle, region, visibility)
human.ron:4:76: rule 1: unknown action `fly` (known: go, open, cross, wait)
human.ron:5:41: rule 1: allow: unknown level `autopilot` (known: none, verified, supervised, unsupervised)
human.ron:6:17: rule 2: feature `visibility` lists no value, so the pattern never matches
human.ron:6:45: rule 2: `Only([])` lists no action, so the pattern never matches
human.ron:7:33: rule 2: allow lists no level; an allowed set may never be empty
human.ron:10:38: default: allow: unknown level `nobody` (known: none, verified, supervised, unsupervised)"
    );
}

#[test]
fn human_file_errors_name_file_and_line() {
    assert_eq!(
        err(&HUMAN.replace("0.1", "1.5")),
        "human.ron:2:5: epsilon must be a probability in [0, 1], got 1.5"
    );
    assert_eq!(
        err(&HUMAN.replace(
            "allow: [\"none\", \"verified\"]",
            "allow: [\"none\", \"checked\"]"
        )),
        "human.ron:7:42: rule 2: allow: unknown level `checked` \
         (known: none, verified, supervised, unsupervised)"
    );
    assert_eq!(
        err(&HUMAN.replace("allow: [\"none\", \"verified\"]", "allow: []")),
        "human.ron:7:33: rule 2: allow lists no level; an allowed set may never be empty"
    );
    assert_eq!(
        err(&HUMAN.replace(
            "default: (approve: true, allow: [\"none\", \"verified\", \"supervised\", \"unsupervised\"])",
            "default: (approve: true, allow: [])"
        )),
        "human.ron:9:37: default: allow lists no level; an allowed set may never be empty"
    );
    assert_eq!(
        err(&HUMAN.replace("\"door\", \"crosswalk\"", "\"door\", \"bridge\"")),
        "human.ron:6:38: rule 2: feature `obstacle` has no value `bridge` \
         (known: none, door, crosswalk)"
    );
    assert_eq!(
        err(&HUMAN.replace("\"visibility\"", "\"lighting\"")),
        "human.ron:4:39: rule 1: unknown feature `lighting` (known: obstacle, region, visibility)"
    );
    assert!(err(&HUMAN.replace("approve: false", "aprove: false")).starts_with("human.ron:7:"));
}

#[test]
fn programmatic_truths_are_validated() {
    let dm = campus();
    let levels = Levels::paper();
    let j = |allow| Judgement {
        approve: true,
        allow,
    };
    assert_eq!(
        HumanTruth::from_fn(&dm, &levels, -0.1, |_, _| j(LevelSet::first(1)))
            .unwrap_err()
            .to_string(),
        "epsilon must be a probability in [0, 1], got -0.1"
    );
    assert_eq!(
        HumanTruth::from_fn(&dm, &levels, 0.0, |_, _| j(LevelSet::EMPTY))
            .unwrap_err()
            .to_string(),
        "κᴴ(0, 0) is empty; the human must allow at least one level"
    );
    assert_eq!(
        HumanTruth::from_fn(&dm, &levels, 0.0, |_, _| j(LevelSet::first(5)))
            .unwrap_err()
            .to_string(),
        "level 4 is not one of the 4 levels"
    );
    let h = HumanTruth::from_fn(&dm, &levels, 0.0, |_, _| j(LevelSet::first(1))).unwrap();
    let other = crate::testutil::tie();
    assert_eq!(h.profile(&other, &levels), Err(FeedbackError::Mismatch));
    let three = Levels::new(
        [
            ("a", Mode::Manual),
            ("b", Mode::Verified),
            ("c", Mode::Unsupervised),
        ],
        cas_autonomy::Adjacency::Ordered,
    )
    .unwrap();
    assert_eq!(h.kappa_profile(&dm, &three), Err(FeedbackError::Mismatch));
}

#[test]
fn with_epsilon_changes_only_the_noise() {
    let h = load(HUMAN).unwrap();
    let dm = campus();
    let (door2, open) = (dm.state_id("door2").unwrap(), dm.action_id("open").unwrap());
    let quiet = h.with_epsilon(0.0).unwrap();
    assert_eq!(quiet.epsilon(), 0.0);
    assert_eq!(quiet.judgement(door2, open), h.judgement(door2, open));
    assert_eq!(
        quiet
            .lambda_h(door2, open, Level::new(1))
            .prob(Signal::Approve),
        0.0
    );
    assert_eq!(
        h.with_epsilon(1.5).unwrap_err().to_string(),
        FeedbackError::Epsilon(1.5).to_string()
    );
}
