//! Unit tests of feedback.ron: loading, and every error message with its location.

use super::*;
use crate::testutil::campus;

const FEEDBACK: &str = r#"(
    human_cost: {"none": 10.0, "verified": 2.0, "supervised": 1.0, "unsupervised": 0.0},
    estimator: Counts(key: ["obstacle", "region"], prior: 1.0),
    human_transition: MostLikely,
)"#;

fn load(text: &str) -> Result<FeedbackConfig, Vec<FileError>> {
    FeedbackConfig::load(
        &SourceFile::new("feedback.ron", text),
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
fn feedback_file_loads() {
    let cfg = load(FEEDBACK).unwrap();
    assert_eq!(cfg.human_cost.costs(), &[10.0, 2.0, 1.0, 0.0]);
    assert_eq!(
        cfg.estimator,
        EstimatorSpec::Counts {
            key: vec!["obstacle".into(), "region".into()],
            prior: 1.0
        }
    );
    assert_eq!(cfg.human_transition, HumanTransition::MostLikely);
    assert!(!cfg.copy_verified_to_supervised);
    let dm = campus();
    let est = cfg.estimator(&dm, &Levels::paper()).unwrap();
    assert_eq!(est.n_observations(), 0);

    let logistic = FEEDBACK
        .replace(
            "Counts(key: [\"obstacle\", \"region\"], prior: 1.0)",
            "Logistic(features: [\"region\"], interactions: true, l2: 1.0)",
        )
        .replace(
            "MostLikely,",
            "SameAsDomain,\n    copy_verified_to_supervised: true,",
        );
    let cfg = load(&logistic).unwrap();
    assert_eq!(cfg.human_transition, HumanTransition::SameAsDomain);
    assert!(cfg.copy_verified_to_supervised);
    assert!(matches!(
        cfg.estimator,
        EstimatorSpec::Logistic { l2: 1.0, .. }
    ));
}

#[test]
fn feedback_file_errors_name_file_and_line() {
    assert_eq!(
        err(&FEEDBACK.replace(", \"unsupervised\": 0.0", "")),
        "feedback.ron:2:5: human_cost gives no cost for level `unsupervised` (every level needs one)"
    );
    assert_eq!(
        err(&FEEDBACK.replace("\"verified\": 2.0", "\"verified\": -2.0")),
        "feedback.ron:2:32: human cost of level `verified` must be finite and non-negative, got -2"
    );
    assert_eq!(
        err(&FEEDBACK.replace(
            "\"supervised\": 1.0",
            "\"supervised\": 1.0, \"manual\": 3.0"
        )),
        "feedback.ron:2:68: human_cost: unknown level `manual` \
         (known: none, verified, supervised, unsupervised)"
    );
    assert_eq!(
        err(&FEEDBACK.replace("\"supervised\": 1.0", "\"supervised\": 1.0, \"none\": 3.0")),
        "feedback.ron:2:68: `human_cost` gives the key \"none\" twice (first at \
         feedback.ron:2:18); a map holds one value per key, so one of them would be lost"
    );
    assert_eq!(
        err(&FEEDBACK.replace("\"none\": 10.0", "\"none\": 1e101")),
        "feedback.ron:2:18: human_cost: the human cost of level `none` is 1e101, more than the \
         largest accepted cost 1e100: larger costs can overflow the sums of costs the solver \
         computes"
    );
    assert_eq!(
        err(&FEEDBACK.replace("\"region\"]", "\"colour\"]")),
        "feedback.ron:3:41: estimator: unknown feature `colour` (known: obstacle, region, visibility)"
    );
    assert_eq!(
        err(&FEEDBACK.replace("\"region\"]", "\"visibility\"]")),
        "feedback.ron:3:41: estimator: feature `visibility` is hidden from the agent \
         (only the human sees it)"
    );
    assert_eq!(
        err(&FEEDBACK.replace("\"region\"]", "\"region\", \"region\"]")),
        "feedback.ron:3:51: estimator: feature `region` is listed twice"
    );
    assert_eq!(
        err(&FEEDBACK.replace("prior: 1.0", "prior: 0.0")),
        "feedback.ron:3:52: estimator: prior must be finite and positive \
         (it keeps λ̂ strictly inside (0, 1)), got 0"
    );
    assert_eq!(
        err(&FEEDBACK.replace(
            "Counts(key: [\"obstacle\", \"region\"], prior: 1.0)",
            "Logistic(features: [\"region\"], interactions: false, l2: 0.0)"
        )),
        "feedback.ron:3:68: estimator: l2 must be finite and positive \
         (it keeps the fit unique and λ̂ inside (0, 1)), got 0"
    );
    assert!(err(&FEEDBACK.replace("MostLikely", "Likeliest")).starts_with("feedback.ron:4:"));
    assert!(err(&FEEDBACK.replace("prior", "weight")).starts_with("feedback.ron:3:"));
}

#[test]
fn feedback_file_reports_every_problem_at_once() {
    let text = r#"(
    human_cost: {"none": -1.0, "manual": 3.0, "verified": NaN},
    estimator: Counts(key: ["colour", "visibility", "obstacle", "obstacle"], prior: -1.0),
    human_transition: DomainTakeover,
)"#;
    assert_eq!(
        err(text),
        "feedback.ron:2:5: human_cost gives no cost for levels `supervised`, `unsupervised` (every level needs one)
feedback.ron:2:18: human cost of level `none` must be finite and non-negative, got -1
feedback.ron:2:32: human_cost: unknown level `manual` (known: none, verified, supervised, unsupervised)
feedback.ron:2:47: human cost of level `verified` must be finite and non-negative, got NaN
feedback.ron:3:29: estimator: unknown feature `colour` (known: obstacle, region, visibility)
feedback.ron:3:39: estimator: feature `visibility` is hidden from the agent (only the human sees it)
feedback.ron:3:65: estimator: feature `obstacle` is listed twice
feedback.ron:3:78: estimator: prior must be finite and positive (it keeps λ̂ strictly inside (0, 1)), got -1
feedback.ron:4:23: human_transition: this domain defines no takeover of its own; use `MostLikely` or `SameAsDomain`"
    );
    let logistic = FEEDBACK.replace(
        "Counts(key: [\"obstacle\", \"region\"], prior: 1.0)",
        "Logistic(features: [\"region\", \"region\"], interactions: false, l2: inf)",
    );
    assert_eq!(
        err(&logistic),
        "feedback.ron:3:46: estimator: feature `region` is listed twice
feedback.ron:3:78: estimator: l2 must be finite and positive \
         (it keeps the fit unique and λ̂ inside (0, 1)), got inf"
    );
}

#[test]
fn domain_takeover_needs_a_domain_that_defines_one() {
    let (dm, levels) = (campus(), Levels::paper());
    let text = FEEDBACK.replace("MostLikely", "DomainTakeover");
    let src = SourceFile::new("feedback.ron", text);
    let err = lines(&FeedbackConfig::load(&src, &dm, &levels).unwrap_err());
    assert!(err.starts_with("feedback.ron:4:"), "{err}");
    assert!(
        err.contains("this domain defines no takeover of its own"),
        "{err}"
    );
    let stay = |s: StateId, _a: ActionId| vec![(s, 1.0)];
    let cfg = FeedbackConfig::load_with_takeover(&src, &dm, &levels, Some(&stay)).unwrap();
    assert!(matches!(cfg.human_transition, HumanTransition::Explicit(_)));
    let broken = |s: StateId, _a: ActionId| vec![(s, 0.5)];
    let err =
        lines(&FeedbackConfig::load_with_takeover(&src, &dm, &levels, Some(&broken)).unwrap_err());
    assert!(
        err.starts_with("feedback.ron:4:") && err.contains("human_transition:"),
        "{err}"
    );
}

#[test]
fn signal_costs_are_optional_named_and_checked() {
    assert!(!load(FEEDBACK).unwrap().human_cost.has_signal_costs());
    let with = |costs: &str| {
        FEEDBACK.replace(
            "    estimator:",
            &format!("    signal_cost: {costs},\n    estimator:"),
        )
    };
    let cfg = load(&with(r#"{"disapprove": 1.0, "override": 3.0}"#)).unwrap();
    let rho = &cfg.human_cost;
    assert_eq!(
        Signal::ALL.map(|s| rho.signal_cost(s)),
        [0.0, 0.0, 1.0, 3.0]
    );
    assert_eq!(
        err(&with(r#"{"overide": 3.0}"#)),
        "feedback.ron:3:19: signal_cost: unknown signal `overide` (known: none, approve, \
         disapprove, override)"
    );
    assert_eq!(
        err(&with(r#"{"override": 3.0, "override": 1.0}"#)),
        "feedback.ron:3:36: `signal_cost` gives the key \"override\" twice (first at \
         feedback.ron:3:19); a map holds one value per key, so one of them would be lost"
    );
    assert_eq!(
        err(&with(r#"{"override": 2e100}"#)),
        "feedback.ron:3:19: signal_cost: the cost of signal `override` is 2e100, more than the \
         largest accepted cost 1e100: larger costs can overflow the sums of costs the solver \
         computes"
    );
    assert_eq!(
        err(&with(r#"{"override": -3.0}"#)),
        "feedback.ron:3:19: signal_cost: cost of signal `override` must be finite and \
         non-negative, got -3"
    );
    let e = err(&with(r#"{"override": "high"}"#));
    assert!(e.starts_with("feedback.ron:3:"), "{e}");
}
