//! Unit and property tests of the λ̂ estimators.

use proptest::prelude::*;

use super::*;
use crate::testutil::campus;

fn ids(dm: &DomainModel) -> (StateId, StateId, ActionId) {
    (
        dm.state_id("door").unwrap(),
        dm.state_id("door2").unwrap(),
        dm.action_id("open").unwrap(),
    )
}

const V: Level = Level::new(1);
const S: Level = Level::new(2);

#[test]
fn counts_generalise_across_features_left_out_of_the_key() {
    let dm = campus();
    let levels = Levels::paper();
    let (door, door2, open) = ids(&dm);
    let mut by_obstacle = CountsEstimator::new(&dm, &levels, &["obstacle"], 1.0, false).unwrap();
    let mut by_region =
        CountsEstimator::new(&dm, &levels, &["obstacle", "region"], 1.0, false).unwrap();
    for est in [&mut by_obstacle, &mut by_region] {
        for _ in 0..3 {
            est.observe(&dm, door, open, V, Signal::Approve).unwrap();
        }
        assert_eq!(est.n_observations(), 3);
    }
    // (3 + 1) / (3 + 2) at the observed door; the other door shares it only without `region`.
    let p = |e: &CountsEstimator, s| e.predict(&dm, s, open, V).prob(Signal::Approve);
    assert_eq!(p(&by_obstacle, door), 0.8);
    assert_eq!(p(&by_obstacle, door2), 0.8);
    assert_eq!(p(&by_region, door), 0.8);
    assert_eq!(p(&by_region, door2), 0.5);
    assert_eq!(by_region.counts(&dm, door, open, V), [3.0, 0.0]);
    // Other levels and actions are untouched.
    assert_eq!(
        by_obstacle.predict(&dm, door, open, S).prob(Signal::None),
        0.5
    );
    assert!(
        by_obstacle
            .predict(&dm, door, open, Level::new(3))
            .is_empty()
    );
}

#[test]
fn verified_observations_can_be_copied_to_supervised_levels() {
    let dm = campus();
    let levels = Levels::paper();
    let (door, _, open) = ids(&dm);
    let mut supervised = Vec::new();
    for copy in [false, true] {
        let mut est = CountsEstimator::new(&dm, &levels, &["obstacle"], 1.0, copy).unwrap();
        est.observe(&dm, door, open, V, Signal::Disapprove).unwrap();
        let expected = if copy { [0.0, 1.0] } else { [0.0, 0.0] };
        assert_eq!(est.counts(&dm, door, open, S), expected);
        assert_eq!(est.n_observations(), 1);
        let mut logit =
            LogisticEstimator::new(&dm, &levels, &["obstacle"], true, 1.0, copy).unwrap();
        for _ in 0..20 {
            logit
                .observe(&dm, door, open, V, Signal::Disapprove)
                .unwrap();
        }
        logit.fit();
        supervised.push(logit.predict(&dm, door, open, S).prob(Signal::None));
    }
    // Without copies the supervised level only shares the intercept and the obstacle terms
    // with the verified data; with copies it has its own data as well.
    assert!(
        supervised[1] < 0.1 && supervised[1] < supervised[0],
        "{supervised:?}"
    );
}

#[test]
fn impossible_signals_are_refused() {
    let dm = campus();
    let levels = Levels::paper();
    let (door, _, open) = ids(&dm);
    let mut est = CountsEstimator::new(&dm, &levels, &["obstacle"], 1.0, true).unwrap();
    let e = |r: Result<(), FeedbackError>| r.unwrap_err().to_string();
    assert_eq!(
        e(est.observe(&dm, door, open, S, Signal::Approve)),
        "signal ⊕ cannot occur at level 2 (Supervised levels produce ∅ and ⊘)"
    );
    assert_eq!(
        e(est.observe(&dm, door, open, Level::new(3), Signal::None)),
        "signal ∅ cannot occur at level 3 (Unsupervised levels produce no signal)"
    );
    assert_eq!(
        e(est.observe(&dm, door, open, Level::new(9), Signal::None)),
        "level 9 is not one of the 4 levels"
    );
    assert_eq!(est.n_observations(), 0);
    assert_eq!(est.counts(&dm, door, open, S), [0.0, 0.0]);
}

#[test]
fn estimator_parameters_are_validated() {
    let dm = campus();
    let levels = Levels::paper();
    let counts = |key: &[&str], prior| {
        CountsEstimator::new(&dm, &levels, key, prior, false)
            .unwrap_err()
            .to_string()
    };
    assert_eq!(
        counts(&["colour"], 1.0),
        "unknown feature `colour` (known: obstacle, region, visibility)"
    );
    assert_eq!(
        counts(&["visibility"], 1.0),
        "feature `visibility` is hidden from the agent (only the human sees it)"
    );
    assert_eq!(
        counts(&["region", "region"], 1.0),
        "feature `region` is listed twice"
    );
    assert_eq!(
        counts(&["region"], 0.0),
        "prior must be finite and positive (it keeps λ̂ strictly inside (0, 1)), got 0"
    );
    assert_eq!(
        LogisticEstimator::new(&dm, &levels, &["region"], true, -1.0, false)
            .unwrap_err()
            .to_string(),
        "l2 must be finite and positive (it keeps the fit unique and λ̂ inside (0, 1)), got -1"
    );
}

#[test]
fn logistic_learns_frequencies_and_shares_strength_through_factors() {
    let dm = campus();
    let levels = Levels::paper();
    let (door, door2, open) = ids(&dm);
    let mut est =
        LogisticEstimator::new(&dm, &levels, &["obstacle", "region"], true, 1e-3, false).unwrap();
    assert_eq!(est.n_columns(), 1 + 4 + 3 + 3 + 12 + 12 + 9);
    assert_eq!(est.predict(&dm, door, open, V).prob(Signal::Approve), 0.5);
    for k in 0..40 {
        let signal = if k % 4 == 0 {
            Signal::Disapprove
        } else {
            Signal::Approve
        };
        est.observe(&dm, door, open, V, signal).unwrap();
        est.observe(&dm, door2, open, V, Signal::Disapprove)
            .unwrap();
    }
    est.fit();
    let p = |s| est.predict(&dm, s, open, V).prob(Signal::Approve);
    // A nearly unpenalised saturated model reproduces the empirical frequencies.
    assert!((p(door) - 0.75).abs() < 0.01, "{}", p(door));
    assert!(
        p(door2) < 0.01 && p(door2) >= PROBABILITY_FLOOR,
        "{}",
        p(door2)
    );
    // Unobserved levels of the same action stay uninformed, up to the shared intercept.
    let supervised = est.predict(&dm, door, open, S).prob(Signal::None);
    assert!(supervised > 0.0 && supervised < 1.0);
    // Deterministic: refitting gives bit-identical predictions.
    let before = est.profile(&dm);
    est.fit();
    assert_eq!(est.profile(&dm), before);
    assert!(before.is_interior());
}

#[test]
fn a_heavier_penalty_pulls_towards_one_half() {
    let dm = campus();
    let levels = Levels::paper();
    let (door, _, open) = ids(&dm);
    let fit = |l2| {
        let mut est =
            LogisticEstimator::new(&dm, &levels, &["obstacle"], false, l2, false).unwrap();
        for _ in 0..10 {
            est.observe(&dm, door, open, V, Signal::Approve).unwrap();
        }
        est.fit();
        est.predict(&dm, door, open, V).prob(Signal::Approve)
    };
    let (weak, strong) = (fit(0.1), fit(100.0));
    assert!(weak > strong && strong > 0.5, "{weak} {strong}");
}

proptest! {
    #[test]
    fn estimators_stay_strictly_inside_the_unit_interval(
        obs in prop::collection::vec((0usize..7, 1usize..3, any::<bool>()), 0..200),
        prior in 0.01f64..5.0,
        l2 in 0.01f64..5.0,
    ) {
        let dm = campus();
        let levels = Levels::paper();
        let index = cas_autonomy::RowIndex::of(&dm);
        let rows: Vec<(StateId, ActionId)> = (0..dm.n_rows())
            .map(|r| (index.row_state(r), dm.row_action(r)))
            .collect();
        let mut counts = CountsEstimator::new(&dm, &levels, &["obstacle", "region"], prior, true).unwrap();
        let mut logit = LogisticEstimator::new(&dm, &levels, &["obstacle", "region"], true, l2, true).unwrap();
        for &(r, l, yes) in &obs {
            let (s, a) = rows[r % rows.len()];
            let level = Level::new(l);
            let signal = Signal::of_mode(levels.mode(level))[usize::from(!yes)];
            counts.observe(&dm, s, a, level, signal).unwrap();
            logit.observe(&dm, s, a, level, signal).unwrap();
        }
        for est in [&mut counts as &mut dyn FeedbackEstimator, &mut logit] {
            let lambda = est.profile(&dm);
            prop_assert!(lambda.is_interior());
            prop_assert_eq!(est.n_observations(), obs.len());
        }
    }
}

/// λ̂ for every row and level, as the trait's default `profile` builds it.
fn full_profile(est: &CountsEstimator, dm: &DomainModel) -> FeedbackProfile {
    FeedbackProfile::from_fn(dm, est.levels(), |s, a, l| {
        est.predict(dm, s, a, l).proceed()
    })
    .unwrap()
}

proptest! {
    /// The count model rebuilds only the rows whose counts changed; the profile it returns
    /// must be, bit for bit, the full rebuild, after any observations, on the domain or a
    /// retargeted copy of it, and keyed on any features.
    #[test]
    fn incremental_counts_profiles_equal_full_rebuilds(
        batches in prop::collection::vec(
            prop::collection::vec((0usize..5, 0usize..4, 1usize..3, any::<bool>()), 0..6),
            1..6,
        ),
        by_region in any::<bool>(),
        retarget in any::<bool>(),
    ) {
        let base = campus();
        let retargeted = base.with_task(StateId::new(1), [StateId::new(3)]).unwrap();
        let levels = Levels::paper();
        let key: &[&str] = if by_region { &["obstacle", "region"] } else { &["obstacle"] };
        let mut est = CountsEstimator::new(&base, &levels, key, 1.0, true).unwrap();
        for (k, batch) in batches.iter().enumerate() {
            let dm = if retarget && k % 2 == 1 { &retargeted } else { &base };
            for &(s, a, l, yes) in batch {
                let (s, a, l) = (StateId::new(s), ActionId::new(a), Level::new(l));
                if dm.row_of(s, a).is_none() {
                    continue;
                }
                let signal = match (l.index(), yes) {
                    (1, true) => Signal::Approve,
                    (1, false) => Signal::Disapprove,
                    (_, true) => Signal::None,
                    (_, false) => Signal::Override,
                };
                est.observe(dm, s, a, l, signal).unwrap();
            }
            let profile = est.profile(dm);
            prop_assert_eq!(&profile, &full_profile(&est, dm));
        }
    }
}
