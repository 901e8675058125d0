//! The contract of docs/domain-files.md, checked on every bundled domain directory as the real
//! loaders read it: each directory under `domains/` (and `domains/examples/`) with a
//! `domain.ron` loads through [`DomainBundle`] with each of its κ₀ files, and the AV's six files
//! decide what docs/domains.md says they decide, read from the loaded objects (κ₀ rules, the
//! simulated human's judgements, ℒ, ρ, the estimator, τ, `cas.ron`), not from a copy of the
//! files' schemas.

use std::fs;
use std::path::PathBuf;

use cas_autonomy::{Adjacency, LevelSet, Levels};
use cas_av::{Oncoming, Position, RoadState};
use cas_bundle::DomainBundle;
use cas_bundle::bundle::DOMAIN_FILES;
use cas_compose::OverrideEffect;
use cas_domain::{DomainModel, StateId};
use cas_feedback::{EstimatorSpec, HumanTransition};

use crate::root;

/// Every domain directory of the repository: a directory below `domains/` or
/// `domains/examples/` that holds a `domain.ron`.
fn domain_dirs() -> Vec<PathBuf> {
    let mut dirs = Vec::new();
    for parent in ["domains", "domains/examples"] {
        for entry in fs::read_dir(root().join(parent)).unwrap() {
            let dir = entry.unwrap().path();
            if dir.join("domain.ron").is_file() {
                dirs.push(dir);
            }
        }
    }
    dirs.sort();
    dirs
}

/// The κ₀ files of `dir`: `kappa.ron` and every `kappa-*.ron`.
fn kappa_files(dir: &PathBuf) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n == "kappa.ron" || (n.starts_with("kappa-") && n.ends_with(".ron")))
        .collect();
    names.sort();
    names
}

/// Every row (s, a) of `dm`.
fn rows(dm: &DomainModel) -> Vec<(StateId, cas_domain::ActionId)> {
    (0..dm.n_states())
        .map(StateId::new)
        .flat_map(|s| dm.rows(s).map(move |r| (s, dm.row_action(r))))
        .collect()
}

/// The rules of a rules file (`human.ron`, `kappa.ron`): its entries with a `when`, comments
/// aside. Only counted, to tell whether every rule decides some row.
fn rule_count(text: &str) -> usize {
    text.lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .map(|l| l.matches("when:").count())
        .sum()
}

fn names(levels: &Levels, set: LevelSet) -> Vec<String> {
    set.iter().map(|l| levels.name(l).to_string()).collect()
}

#[test]
fn every_domain_directory_loads_with_each_of_its_kappa_files_and_fits_its_model() {
    let dirs = domain_dirs();
    let found: Vec<String> = dirs
        .iter()
        .map(|d| d.strip_prefix(root()).unwrap().display().to_string())
        .collect();
    // The loop below must not pass by finding nothing.
    for want in [
        "domains/campus",
        "domains/av-passing",
        "domains/examples/five-state",
    ] {
        assert!(found.iter().any(|f| f == want), "{want} not in {found:?}");
    }
    for dir in &dirs {
        let kappas = kappa_files(dir);
        assert!(kappas.iter().any(|k| k == "kappa.ron"), "{}", dir.display());
        for kappa in &kappas {
            let at = format!("{} with {kappa}", dir.display());
            let b = DomainBundle::load_dir_with(dir, kappa).unwrap_or_else(|e| panic!("{at}: {e}"));
            // The six files are kept verbatim, under their own names.
            let mut want: Vec<&str> = DOMAIN_FILES.to_vec();
            want[2] = kappa;
            want.sort_unstable();
            assert_eq!(
                b.sources.keys().map(String::as_str).collect::<Vec<_>>(),
                want,
                "{at}"
            );
            let dm = b.base_model();
            let levels = b.levels();
            assert!(dm.n_states() > 0 && dm.n_rows() > 0, "{at}");
            // ℒ: unique names; μ finite and ≥ 0; ρ one finite cost ≥ 0 per level.
            let mut unique = levels.names().to_vec();
            unique.sort();
            unique.dedup();
            assert_eq!(unique.len(), levels.len(), "{at}");
            let mu = b.levels.autonomy_cost.switch_cost;
            assert!(mu.is_finite() && mu >= 0.0, "{at}");
            let rho = b.feedback.human_cost.costs();
            assert_eq!(rho.len(), levels.len(), "{at}");
            assert!(rho.iter().all(|c| c.is_finite() && *c >= 0.0), "{at}");
            // The estimator reads visible features only.
            let features = match &b.feedback.estimator {
                EstimatorSpec::Counts { key, prior } => {
                    assert!(*prior > 0.0, "{at}");
                    key
                }
                EstimatorSpec::Logistic { features, l2, .. } => {
                    assert!(*l2 > 0.0, "{at}");
                    features
                }
            };
            let schema = dm.schema();
            for f in features {
                let k = schema.names().iter().position(|n| n == f);
                let k = k.unwrap_or_else(|| panic!("{at}: unknown feature {f}"));
                assert!(!schema.is_hidden(k), "{at}: hidden feature {f}");
            }
            b.estimator(dm).unwrap_or_else(|e| panic!("{at}: {e}"));
            // cas.ron: finite weights ≥ 0.
            let w = b.cas.weights;
            for x in [w.domain, w.autonomy, w.human] {
                assert!(x.is_finite() && x >= 0.0, "{at}");
            }
            // κ₀ and κᴴ: a non-empty set of levels for every row; ε a probability.
            let eps = b.truth.epsilon();
            assert!((0.0..=1.0).contains(&eps), "{at}");
            let all = levels.all();
            let mut kappa_used = vec![false; rule_count(&b.sources[kappa.as_str()])];
            let mut human_used = vec![false; rule_count(&b.sources["human.ron"])];
            for (s, a) in rows(dm) {
                let (k0, rule) = b.kappa.decide(dm, s, a);
                assert!(!k0.is_empty() && k0.is_subset(all), "{at}");
                if let Some(r) = rule {
                    kappa_used[r] = true;
                }
                let kh = b.truth.kappa_h(s, a);
                assert!(!kh.is_empty() && kh.is_subset(all), "{at}");
                if let Some(r) = b.truth.rule(s, a) {
                    human_used[r] = true;
                }
            }
            // Every rule of both files decides at least one row (none is shadowed).
            assert!(
                kappa_used.iter().all(|&u| u),
                "{at}: κ₀ rules {kappa_used:?}"
            );
            assert!(
                human_used.iter().all(|&u| u),
                "{at}: human rules {human_used:?}"
            );
            // λᴴ and κᴴ evaluate on the base model.
            b.truth
                .profile(dm, levels)
                .unwrap_or_else(|e| panic!("{at}: {e}"));
            b.truth
                .kappa_profile(dm, levels)
                .unwrap_or_else(|e| panic!("{at}: {e}"));
        }
    }
}

#[test]
fn every_bundled_kind_loads_from_the_binary_as_from_its_directory() {
    for (kind, dir) in [
        ("campus", "domains/campus"),
        ("av-passing", "domains/av-passing"),
        ("generic", "domains/examples/five-state"),
    ] {
        let bundled = DomainBundle::bundled(kind, "kappa.ron").unwrap();
        let disk = DomainBundle::load_dir(root().join(dir)).unwrap();
        assert_eq!(bundled.sources, disk.sources, "{kind}");
        assert_eq!(bundled.domain.kind(), disk.domain.kind(), "{kind}");
        assert_eq!(bundled.truth, disk.truth, "{kind}");
    }
}

// ---------------------------------------------------------------------------------------------
// The AV's files (domains/av-passing/), decision by decision.

const ALL: [&str; 4] = ["none", "verified", "supervised", "unsupervised"];

fn av_bundle() -> DomainBundle {
    DomainBundle::load_dir(root().join("domains/av-passing")).unwrap_or_else(|e| panic!("{e}"))
}

fn set(names: &[&str]) -> Vec<String> {
    names.iter().map(|s| s.to_string()).collect()
}

/// CAS-jl's 5-factor override rule (`8445e6b`), on CAS-jl's integer encoding; `back` is ours.
fn casjl_disapproves(st: &RoadState, action: &str) -> bool {
    let pos: i32 = match st.position {
        Position::Behind => 0,
        Position::Edged => 1,
        Position::Lane(k) => 2 + k as i32,
        Position::Passed => 4,
        Position::Crashed => -1,
    };
    let o: i32 = match st.oncoming {
        Oncoming::Unseen => -1,
        Oncoming::Clear => 0,
        Oncoming::Vehicle(k) => 1 + k as i32,
    };
    match action {
        "stop" => pos > 1 || (o < 1 && st.trailing),
        "edge" => pos > 0 && st.trailing,
        "go" => o == -1 || (o > 1 && !st.priority),
        "back" => o <= 1 || st.priority,
        other => panic!("unknown action {other}"),
    }
}

/// κᴴ as docs/domains.md derives it.
fn expected_allow(st: &RoadState, disapproved: bool) -> Vec<String> {
    let in_lane = matches!(st.position, Position::Lane(_));
    let levels: &[&str] = match () {
        _ if st.position == Position::Crashed => &ALL,
        _ if disapproved && in_lane => &["none"],
        _ if disapproved => &["none", "verified"],
        // An approved action at any level (§6: the learned pass is "solely taken in
        // unsupervised autonomy"), `go` with a vehicle in view included.
        _ if in_lane => &["none", "supervised", "unsupervised"],
        _ => &ALL,
    };
    set(levels)
}

#[test]
fn the_av_simulated_human_follows_the_authors_rules_and_ignores_location() {
    let b = av_bundle();
    let av = b.domain_as::<cas_av::AvPassing>().expect("the AV kind");
    let dm = b.base_model();
    let levels = b.levels();
    assert_eq!(b.truth.epsilon(), 0.05);
    let mut disapproved = 0;
    for (s, a) in rows(dm) {
        let st = av.road_state(s).unwrap();
        let action = dm.action_name(a);
        let name = dm.state_name(s);
        let judgement = b.truth.judgement(s, a);
        if st.position == Position::Crashed {
            assert!(judgement.approve, "{name} {action}");
        } else {
            assert_eq!(
                !judgement.approve,
                casjl_disapproves(&st, action),
                "{name} {action}"
            );
        }
        let allow = names(levels, judgement.allow);
        assert_eq!(
            allow,
            expected_allow(&st, !judgement.approve),
            "{name} {action}"
        );
        // A row no rule decides gets the default: every level.
        if b.truth.rule(s, a).is_none() {
            assert_eq!(allow, set(&ALL), "{name} {action}");
        }
        disapproved += usize::from(!judgement.approve);
    }
    // 448 rows; the count pins the rules (it moves if a rule changes).
    assert_eq!(disapproved, 240);
}

#[test]
fn the_av_kappa_zero_is_verified_before_the_lane_and_supervised_inside_it() {
    let b = av_bundle();
    let av = b.domain_as::<cas_av::AvPassing>().expect("the AV kind");
    let dm = b.base_model();
    // κ updates generalise over the map location and nothing else (§6).
    assert_eq!(b.kappa.generalized(dm), Some(vec!["location"]));
    let kappa0 = b.kappa0(dm);
    for (s, a) in rows(dm) {
        let st = av.road_state(s).unwrap();
        let allow = names(b.levels(), b.kappa.decide(dm, s, a).0);
        let want = match st.position {
            Position::Behind | Position::Edged => set(&["none", "verified"]),
            _ => set(&["none", "supervised"]),
        };
        assert_eq!(allow, want, "{}", dm.state_name(s));
        // The profile the agent starts from is the rules' decision.
        assert_eq!(names(b.levels(), kappa0.allowed(s, a)), want);
    }
}

#[test]
fn the_av_levels_feedback_and_cas_files_fit_the_contract_and_the_model() {
    let b = av_bundle();
    let dm = b.base_model();
    let levels = b.levels();
    assert_eq!(levels.names(), set(&ALL));
    assert!(matches!(levels.adjacency(), Adjacency::Ordered));
    assert_eq!(b.levels.autonomy_cost.switch_cost, 0.0);
    assert_eq!(b.feedback.human_cost.costs(), [10.0, 1.0, 1.0, 0.0]);
    let EstimatorSpec::Counts { key, prior } = &b.feedback.estimator else {
        panic!("the AV uses the counts estimator")
    };
    assert_eq!(*prior, 1.0);
    // Every feature but the location, none hidden.
    let schema = dm.schema();
    let mut expected: Vec<String> = schema.names().to_vec();
    expected.retain(|n| n != "location");
    assert_eq!(key, &expected);
    assert!((0..schema.len()).all(|f| !schema.is_hidden(f)));
    // τ is the domain's own takeover (`human_transition: DomainTakeover`, resolved on load to
    // `AvPassing::takeover`), not `MostLikely`, which is ambiguous here (cas-av's
    // `most_likely_takeover_is_ambiguous_…`).
    assert!(b.sources["feedback.ron"].contains("human_transition: DomainTakeover"));
    assert!(matches!(
        b.feedback.human_transition,
        HumanTransition::Explicit(_)
    ));
    let w = b.cas.weights;
    assert_eq!((w.domain, w.autonomy, w.human), (1.0, 1.0, 1.0));
    assert_eq!(b.cas.override_effect, OverrideEffect::HumanTakesOver);
    assert!(ALL.contains(&levels.name(b.cas.start_level)));
}
