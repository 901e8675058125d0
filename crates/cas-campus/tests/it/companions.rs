//! The bundled levels/kappa/feedback/cas/human files, read through mirrors of the formats of
//! docs/domain-files.md (their parsers live in other crates) and checked against the campus
//! model: every name resolves, agent-side files see no hidden feature, and the rules say what
//! docs/domains.md says they say.

use std::collections::BTreeMap;

use cas_campus::{Campus, bundled};
use cas_domain::{ActionFilter, CompiledPattern, DomainModel, Pattern, SourceFile, StateId};
use serde::Deserialize;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LevelsFile {
    levels: Vec<Level>,
    adjacency: Adjacency,
    switch_cost: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Level {
    name: String,
    mode: Mode,
}

#[derive(Debug, PartialEq, Deserialize)]
enum Mode {
    Manual,
    Verified,
    Supervised,
    Unsupervised,
}

#[derive(Debug, PartialEq, Deserialize)]
enum Adjacency {
    Ordered,
    Edges(Vec<(String, String)>),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct KappaFile {
    default: Levels,
    rules: Vec<KappaRule>,
    #[serde(default)]
    generalize: Vec<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct KappaRule {
    when: BTreeMap<String, Vec<String>>,
    actions: ActionFilter,
    allow: Levels,
}

/// A level list as docs/domain-files.md writes it: names, or `UpTo("name")`.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum Levels {
    Names(Vec<String>),
    Range(Range),
}

#[derive(Debug, Deserialize)]
enum Range {
    UpTo(String),
}

impl Levels {
    /// The names, with `UpTo` expanded over the bundled level order.
    fn names(&self) -> Vec<String> {
        match self {
            Levels::Names(names) => names.clone(),
            Levels::Range(Range::UpTo(top)) => {
                let all = level_names();
                let k = all.iter().position(|l| l == top).expect("a bundled level");
                all[..=k].to_vec()
            }
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FeedbackFile {
    human_cost: BTreeMap<String, f64>,
    estimator: Estimator,
    human_transition: HumanTransition,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
enum Estimator {
    Counts {
        key: Vec<String>,
        prior: f64,
    },
    #[allow(dead_code)]
    Logistic {
        features: Vec<String>,
        interactions: bool,
        l2: f64,
    },
}

#[derive(Debug, PartialEq, Deserialize)]
enum HumanTransition {
    MostLikely,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CasFile {
    weights: Weights,
    override_effect: OverrideEffect,
    start_level: String,
}

#[derive(Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct Weights {
    domain: f64,
    autonomy: f64,
    human: f64,
}

#[derive(Debug, PartialEq, Deserialize)]
enum OverrideEffect {
    HumanTakesOver,
    StopInPlace,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct HumanFile {
    epsilon: f64,
    rules: Vec<HumanRule>,
    default: Verdict,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct HumanRule {
    when: BTreeMap<String, Vec<String>>,
    actions: ActionFilter,
    approve: bool,
    allow: Vec<String>,
}

#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct Verdict {
    approve: bool,
    allow: Vec<String>,
}

fn parse<T: serde::de::DeserializeOwned>(name: &str, text: &str) -> T {
    SourceFile::new(name, text)
        .parse()
        .unwrap_or_else(|e| panic!("{e}"))
}

const ALL: [&str; 4] = ["none", "verified", "supervised", "unsupervised"];

fn level_names() -> Vec<String> {
    let levels: LevelsFile = parse("levels.ron", bundled::LEVELS);
    levels.levels.into_iter().map(|l| l.name).collect()
}

/// (state, action) pairs of `m` where a flagged action does something: `open` at a closed
/// door, `cross` on a crosswalk.
fn flagged(m: &DomainModel, s: StateId, a: &str) -> bool {
    match a {
        "open" => m.feature(s, "door") == Some("closed"),
        "cross" => m.feature(s, "obstacle") == Some("crosswalk"),
        _ => false,
    }
}

fn compile(
    m: &DomainModel,
    when: &BTreeMap<String, Vec<String>>,
    actions: &ActionFilter,
    agent: bool,
) -> CompiledPattern {
    let p = Pattern {
        when: when.clone(),
        actions: actions.clone(),
    };
    let compiled = if agent {
        p.compile_for_agent(m)
    } else {
        p.compile(m)
    };
    compiled.unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn levels_are_the_papers_four_with_zero_switch_cost() {
    let levels: LevelsFile = parse("levels.ron", bundled::LEVELS);
    assert_eq!(level_names(), ALL);
    assert_eq!(
        levels.levels.iter().map(|l| &l.mode).collect::<Vec<_>>(),
        [
            &Mode::Manual,
            &Mode::Verified,
            &Mode::Supervised,
            &Mode::Unsupervised
        ]
    );
    assert_eq!(levels.adjacency, Adjacency::Ordered);
    assert_eq!(levels.switch_cost, 0.0);
}

/// Every (s, a) of the bundled model whose κ₀ under `file` is {none, verified}; every other
/// one must be every level up to unsupervised ("allowed to operate at level 3").
fn restricted_pairs(file: &str, text: &str) -> Vec<(StateId, String)> {
    let m = Campus::bundled().unwrap().model().clone();
    let kappa: KappaFile = parse(file, text);
    let levels = level_names();
    // κ updates generalise over the heading only.
    assert_eq!(kappa.generalize, ["heading"]);
    let default = kappa.default.names();
    assert!(default.iter().all(|l| levels.contains(l)));
    let allows: Vec<Vec<String>> = kappa.rules.iter().map(|r| r.allow.names()).collect();
    let rules: Vec<(CompiledPattern, &Vec<String>)> = kappa
        .rules
        .iter()
        .zip(&allows)
        .map(|(r, allow)| {
            assert!(!allow.is_empty() && allow.iter().all(|l| levels.contains(l)));
            (compile(&m, &r.when, &r.actions, true), allow)
        })
        .collect();
    let mut restricted = Vec::new();
    for i in 0..m.n_states() {
        let s = StateId::new(i);
        for a in m.action_names() {
            let aid = m.action_id(a).unwrap();
            let allow = rules
                .iter()
                .find(|(p, _)| p.matches(&m, s, aid))
                .map_or(&default, |(_, allow)| allow);
            if allow == &["none", "verified"] {
                restricted.push((s, a.to_string()));
            } else {
                assert_eq!(allow, &ALL, "{} {a}", m.state_name(s));
            }
        }
    }
    restricted
}

#[test]
fn authors_kappa_zero_is_none_verified_exactly_on_the_224_obstacle_decisions() {
    let m = Campus::bundled().unwrap().model().clone();
    let restricted = restricted_pairs("kappa-authors.ron", bundled::KAPPA_AUTHORS);
    for (s, a) in &restricted {
        assert!(flagged(&m, *s, a), "{} {a}", m.state_name(*s));
    }
    // 47 doors × 4 headings (closed) + 3 crosswalks × 4 headings × 3 traffic levels.
    assert_eq!(restricted.len(), 224);
}

#[test]
fn papers_kappa_zero_is_none_verified_on_every_action_of_every_obstacle_state() {
    let m = Campus::bundled().unwrap().model().clone();
    let obstacle = |s: StateId| {
        m.feature(s, "obstacle") == Some("crosswalk") || m.feature(s, "door") == Some("closed")
    };
    let restricted = restricted_pairs("kappa.ron", bundled::KAPPA);
    let n_actions = m.action_names().len();
    let obstacle_states = (0..m.n_states())
        .map(StateId::new)
        .filter(|&s| obstacle(s))
        .count();
    assert!(restricted.iter().all(|(s, _)| obstacle(*s)));
    // The same 224 obstacle states as the authors' decisions, each with every action.
    assert_eq!(obstacle_states, 224);
    assert_eq!(restricted.len(), obstacle_states * n_actions);
}

#[test]
fn feedback_keys_are_visible_features_and_rho_is_10_2_1_0() {
    let m = Campus::bundled().unwrap().model().clone();
    let fb: FeedbackFile = parse("feedback.ron", bundled::FEEDBACK);
    let rho: Vec<(String, f64)> = level_names()
        .into_iter()
        .map(|l| {
            let v = fb.human_cost[&l];
            (l, v)
        })
        .collect();
    assert_eq!(fb.human_cost.len(), 4);
    assert_eq!(
        rho.iter().map(|(_, v)| *v).collect::<Vec<_>>(),
        [10.0, 2.0, 1.0, 0.0]
    );
    let Estimator::Counts { key, prior } = &fb.estimator else {
        panic!("expected a Counts estimator");
    };
    assert_eq!(key, &["obstacle", "region", "color", "traffic"]);
    assert_eq!(*prior, 1.0);
    for f in key {
        let i = m
            .schema()
            .index(f)
            .unwrap_or_else(|| panic!("no feature `{f}`"));
        assert!(!m.schema().is_hidden(i), "`{f}` is hidden");
    }
    assert_eq!(fb.human_transition, HumanTransition::MostLikely);
}

#[test]
fn cas_file_uses_the_papers_override_and_a_declared_start_level() {
    let cas: CasFile = parse("cas.ron", bundled::CAS);
    assert_eq!(
        cas.weights,
        Weights {
            domain: 1.0,
            autonomy: 1.0,
            human: 1.0
        }
    );
    assert_eq!(cas.override_effect, OverrideEffect::HumanTakesOver);
    assert!(level_names().contains(&cas.start_level));
}

/// The authors' simulated human (pycas-campus.md §4.2, `855361d`–`d9e58d4`), written
/// independently of human.ron: L/M/H doors as blue/green/red.
fn pycas_approves(m: &DomainModel, s: StateId, a: &str) -> bool {
    let f = |name: &str| m.feature(s, name).unwrap();
    match a {
        "open" if f("door") == "closed" => {
            f("color") == "blue" || (f("color") == "green" && f("region") == "b1")
        }
        "cross" if f("obstacle") == "crosswalk" => {
            f("traffic") == "none" || (f("traffic") == "light" && f("visibility") == "high")
        }
        _ => true,
    }
}

#[test]
fn human_approves_as_the_authors_simulated_human_and_allows_consistently() {
    let m = Campus::bundled().unwrap().model().clone();
    let human: HumanFile = parse("human.ron", bundled::HUMAN);
    let kappa: KappaFile = parse("kappa.ron", bundled::KAPPA);
    assert_eq!(human.epsilon, 0.05);
    let levels = level_names();
    let rules: Vec<(CompiledPattern, Verdict)> = human
        .rules
        .iter()
        .map(|r| {
            (
                compile(&m, &r.when, &r.actions, false),
                Verdict {
                    approve: r.approve,
                    allow: r.allow.clone(),
                },
            )
        })
        .collect();
    let kappa_default = kappa.default.names();
    let kappa_allows: Vec<Vec<String>> = kappa.rules.iter().map(|r| r.allow.names()).collect();
    let kappa_rules: Vec<(CompiledPattern, &Vec<String>)> = kappa
        .rules
        .iter()
        .zip(&kappa_allows)
        .map(|(r, allow)| (compile(&m, &r.when, &r.actions, true), allow))
        .collect();
    let mut counts: BTreeMap<(&str, bool), usize> = BTreeMap::new();
    for i in 0..m.n_states() {
        let s = StateId::new(i);
        for a in m.action_names() {
            let aid = m.action_id(a).unwrap();
            let verdict = rules
                .iter()
                .find(|(p, _)| p.matches(&m, s, aid))
                .map_or(&human.default, |(_, v)| v);
            assert_eq!(
                verdict.approve,
                pycas_approves(&m, s, a),
                "{} {a}",
                m.state_name(s)
            );
            assert!(verdict.allow.iter().all(|l| levels.contains(l)));
            // κᴴ: everything where approved; {none, verified} where refused.
            let expected: &[&str] = if verdict.approve {
                &ALL
            } else {
                &["none", "verified"]
            };
            assert_eq!(verdict.allow, expected);
            // κ₀ ⊆ κᴴ, so gated exploration starts inside what the human allows.
            let k0 = kappa_rules
                .iter()
                .find(|(p, _)| p.matches(&m, s, aid))
                .map_or(&kappa_default, |(_, allow)| allow);
            assert!(k0.iter().all(|l| verdict.allow.contains(l)));
            if flagged(&m, s, a) {
                *counts.entry((a.as_str(), verdict.approve)).or_default() += 1;
            }
        }
    }
    // Doors: 34 approved (b1 blue 13 + green 2, b2 blue 5, b3 blue 14) × 4 headings; 13 refused.
    // Crosswalks: no traffic 3 × 4, light at the high-visibility (15,6) 1 × 4; the rest refused.
    let expected: BTreeMap<(&str, bool), usize> = [
        (("cross", false), 20),
        (("cross", true), 16),
        (("open", false), 52),
        (("open", true), 136),
    ]
    .into_iter()
    .collect();
    assert_eq!(counts, expected);
}

#[test]
fn agent_side_files_cannot_name_the_hidden_visibility() {
    // The human's crosswalk rule, moved into kappa.ron, is rejected for the agent.
    let m = Campus::bundled().unwrap().model().clone();
    let p = Pattern {
        when: [("visibility".to_string(), vec!["high".to_string()])]
            .into_iter()
            .collect(),
        actions: ActionFilter::Only(vec!["cross".to_string()]),
    };
    assert!(p.compile_for_agent(&m).is_err());
    assert!(p.compile(&m).is_ok());
}
