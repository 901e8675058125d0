//! Unit tests of the metrics on the two-door chain, checked by hand.

use cas_autonomy::{AutonomyProfile, KappaRules, Level};
use cas_domain::{SourceFile, StateId};
use cas_feedback::{HumanCost, HumanTruth, Judgement};

use super::*;
use crate::testutil::{Fixture, solver, two_doors};

/// The human approves everything but opening the red door; κᴴ there is {none, verified}.
fn truth(f: &Fixture, epsilon: f64) -> HumanTruth {
    let (open, red) = (f.action("open"), f.state("red"));
    let refuse = f.set(&["none", "verified"]);
    HumanTruth::from_fn(&f.dm, &f.levels, epsilon, |s, a| {
        let approve = !(s == red && a == open);
        Judgement {
            approve,
            allow: if approve { f.levels.all() } else { refuse },
        }
    })
    .unwrap()
}

fn s_bar(f: &Fixture, state: &str, level: &str) -> StateId {
    CasIndex::new(f.levels.len()).state(f.state(state), f.level(level))
}

#[test]
fn competence_is_the_argmin_of_q_under_the_humans_truth() {
    let f = two_doors();
    let chi = Competence::compute(&f.world(), &truth(&f, 0.05), &solver()).unwrap();
    let (go, open) = (f.action("go"), f.action("open"));
    let unsupervised = Some(f.level("unsupervised"));
    for prev in ["none", "verified", "supervised", "unsupervised"] {
        assert_eq!(chi.level(s_bar(&f, "s0", prev), go), unsupervised);
        assert_eq!(chi.level(s_bar(&f, "blue", prev), open), unsupervised);
        // At the red door: q(none) = 11; q(verified) = 3 + 0.025·0 + 0.975·V(red) with
        // V(red) = 11, i.e. 13.725. Unsupervised is not in κᴴ.
        assert_eq!(
            chi.level(s_bar(&f, "red", prev), open),
            Some(f.level("none"))
        );
        assert_eq!(
            chi.optimal_levels(s_bar(&f, "red", prev), open),
            f.set(&["none"])
        );
    }
    // Not applicable, and goals.
    assert_eq!(chi.level(s_bar(&f, "s0", "none"), open), None);
    assert_eq!(chi.level(s_bar(&f, "g", "none"), go), None);
    // V* from s̄₀: go, open, go (1 each) and the human opens the red door (11).
    assert!((chi.optimal_cost() - 14.0).abs() < 1e-6);
    assert_eq!(chi.n_states(), 20);
}

#[test]
fn tied_levels_are_all_optimal_and_the_highest_is_reported() {
    // ρ(supervised) = ρ(unsupervised) = 0 and ε = 0: at every approved (s, a) supervised and
    // unsupervised cost the same.
    let mut f = two_doors();
    f.rho = HumanCost::new(&f.levels, vec![10.0, 2.0, 0.0, 0.0]).unwrap();
    let chi = Competence::compute(&f.world(), &truth(&f, 0.0), &solver()).unwrap();
    let blue = s_bar(&f, "blue", "unsupervised");
    let open = f.action("open");
    assert_eq!(
        chi.optimal_levels(blue, open),
        f.set(&["supervised", "unsupervised"])
    );
    assert_eq!(chi.level(blue, open), Some(f.level("unsupervised")));
    // A plan using supervised there is level-optimal too.
    let mut plan = hand_plan(&f, "supervised");
    let mut only = vec![false; plan.n_states()];
    only[blue.index()] = true;
    assert_eq!(level_optimality(&plan, &chi, &only), (Some(1.0), 1));
    plan.policy[blue.index()] = Some((open, f.level("verified")));
    assert_eq!(level_optimality(&plan, &chi, &only), (Some(0.0), 1));
}

/// A plan by hand: `go`/`open` everywhere at unsupervised, except `open` at both doors at
/// `door_level`; s̄₀ = (s0, unsupervised).
fn hand_plan(f: &Fixture, door_level: &str) -> Plan {
    let index = CasIndex::new(f.levels.len());
    let n = f.dm.n_states() * f.levels.len();
    let mut policy = vec![None; n];
    for (i, slot) in policy.iter_mut().enumerate() {
        let (s, _) = index.split_state(StateId::new(i));
        let name = f.dm.state_name(s);
        *slot = match name {
            "s0" | "s2" => Some((f.action("go"), f.level("unsupervised"))),
            "blue" | "red" => Some((f.action("open"), f.level(door_level))),
            _ => None,
        };
    }
    Plan {
        policy,
        values: vec![0.0; n],
        kappa: AutonomyProfile::uniform(&f.dm, &f.levels, f.levels.all()).unwrap(),
        initial_state: s_bar(f, "s0", "unsupervised"),
        n_levels: f.levels.len(),
        precision_bound: 0.0,
    }
}

#[test]
fn level_optimality_counts_the_subset_states_with_a_plan_action() {
    let f = two_doors();
    let chi = Competence::compute(&f.world(), &truth(&f, 0.05), &solver()).unwrap();
    let plan = hand_plan(&f, "unsupervised");
    let all = vec![true; plan.n_states()];
    // 4 non-goal states × 4 levels = 16 states with an action; the 4 red ones are wrong.
    assert_eq!(level_optimality(&plan, &chi, &all), (Some(0.75), 16));
    let none = vec![false; plan.n_states()];
    assert_eq!(level_optimality(&plan, &chi, &none), (None, 0));
    // Goals only: nothing to count.
    let goals = cas_states(
        &(0..5)
            .map(|i| f.dm.state_name(StateId::new(i)) == "g")
            .collect::<Vec<_>>(),
        4,
    );
    assert_eq!(level_optimality(&plan, &chi, &goals), (None, 0));
    let manual = hand_plan(&f, "none");
    assert_eq!(level_optimality(&manual, &chi, &all), (Some(0.75), 16));
}

#[test]
fn reachable_states_follow_the_plan_and_its_levels() {
    let f = two_doors();
    let name = |s: StateId| {
        let (d, l) = CasIndex::new(4).split_state(s);
        format!("({},{})", f.dm.state_name(d), f.levels.name(l))
    };
    let listed = |mask: Vec<bool>| -> Vec<String> {
        mask.iter()
            .enumerate()
            .filter(|&(_, &on)| on)
            .map(|(i, _)| name(StateId::new(i)))
            .collect()
    };
    // Unsupervised doors: one path at level unsupervised.
    assert_eq!(
        listed(reachable_under(&hand_plan(&f, "unsupervised"), &f.world())),
        [
            "(s0,unsupervised)",
            "(blue,unsupervised)",
            "(s2,unsupervised)",
            "(red,unsupervised)",
            "(g,unsupervised)"
        ]
    );
    // Verified doors: a ⊖ keeps the agent at the door, now at level verified, and the plan
    // there asks again; the floors after a door are entered at level verified.
    assert_eq!(
        listed(reachable_under(&hand_plan(&f, "verified"), &f.world())),
        [
            "(s0,unsupervised)",
            "(blue,verified)",
            "(blue,unsupervised)",
            "(s2,verified)",
            "(red,verified)",
            "(red,unsupervised)",
            "(g,verified)"
        ]
    );
}

#[test]
fn obstacle_states_are_where_a_kappa_rule_matched() {
    let f = two_doors();
    let rules = KappaRules::load(
        &SourceFile::new(
            "kappa.ron",
            r#"(default: ["unsupervised"], rules: [
                (when: {"kind": ["door"]}, actions: Only(["open"]), allow: ["none", "verified"])])"#,
        ),
        &f.dm,
        &f.levels,
    )
    .unwrap();
    let mask = obstacle_states(&f.dm, &rules);
    let names: Vec<&str> = (0..5)
        .filter(|&i| mask[i])
        .map(|i| f.dm.state_name(StateId::new(i)))
        .collect();
    assert_eq!(names, ["blue", "red"]);
    let lifted = cas_states(&mask, 4);
    assert_eq!(lifted.iter().filter(|&&on| on).count(), 8);
    assert!(lifted[4..8].iter().all(|&on| on) && !lifted[0]);
    let reach = reachable_under(&hand_plan(&f, "unsupervised"), &f.world());
    assert_eq!(both(&reach, &lifted).iter().filter(|&&on| on).count(), 2);
}

#[test]
fn visited_states_are_marked_from_the_steps() {
    use crate::episode::{EpisodeLog, Step};
    use crate::plan::Compilation;
    let f = two_doors();
    let plan = hand_plan(&f, "unsupervised");
    let l3 = Level::new(3);
    let step = |from: &str, action: &str, level_before: Level, to: &str| Step {
        state: f.state(from),
        level_before,
        action: f.action(action),
        level: l3,
        planned_level: l3,
        signal: None,
        permission: None,
        withdrawn: false,
        takeover: None,
        cost: 1.0,
        next_state: f.state(to),
    };
    let log = EpisodeLog {
        expected_cost: 0.0,
        realised_cost: 0.0,
        steps: vec![step("s0", "go", l3, "blue"), step("blue", "open", l3, "s2")],
        truncated: true,
        plan,
        solves: 1,
        compilation: Compilation::Compiled,
        kappa_changes: Vec::new(),
        permission_requests: Vec::new(),
    };
    let mut visited = vec![false; 20];
    mark_visited(&log, 4, &mut visited);
    let on: Vec<usize> = (0..20).filter(|&i| visited[i]).collect();
    assert_eq!(
        on,
        [
            s_bar(&f, "s0", "unsupervised").index(),
            s_bar(&f, "blue", "unsupervised").index(),
            s_bar(&f, "s2", "unsupervised").index()
        ]
    );
}
