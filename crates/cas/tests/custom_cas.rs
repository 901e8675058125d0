//! The steps of `examples/custom_cas.rs` (its very functions), with the policies checked.

#[allow(dead_code)] // The example's `main` and printing helpers.
#[path = "../examples/custom_cas.rs"]
mod custom_cas;

use cas::prelude::*;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-5
}

#[test]
fn under_kappa0_the_robot_asks_at_the_door_and_takes_no_detour() {
    let dm = custom_cas::domain().unwrap();
    let built = custom_cas::builder(&dm).build().unwrap();
    let policy = built.solve(&SolverConfig::default()).unwrap();
    let decision = |s: &str, l: &str| policy.decision(s, l).map(ToString::to_string);
    // Asking costs C + ρ(verified) = 3 and is granted half the time: 6, against 11 by hand.
    assert_eq!(
        decision("door", "unsupervised").as_deref(),
        Some("open@verified")
    );
    assert_eq!(
        decision("door", "verified").as_deref(),
        Some("open@verified")
    );
    assert!(close(policy.value("door", "verified").unwrap(), 6.0));
    // Through the door 1 + 6, around it 5 + 2/0.8 = 7.5.
    assert_eq!(
        decision("hall", "unsupervised").as_deref(),
        Some("go@unsupervised")
    );
    assert!(close(policy.value("hall", "unsupervised").unwrap(), 7.0));
    assert_eq!(
        decision("ramp", "unsupervised").as_deref(),
        Some("go@unsupervised")
    );
    assert!(close(policy.value("ramp", "unsupervised").unwrap(), 2.5));
    assert_eq!(
        (
            policy.initial().state.as_str(),
            policy.initial().level.as_str()
        ),
        ("dock", "unsupervised")
    );
    assert!(close(policy.expected_cost(), 8.0));
    assert!(policy.get("lab", "none").unwrap().goal);
    assert_eq!(decision("lab", "none"), None);
    // The ramp is off the policy's path; a stop at the door keeps the robot at (door, verified).
    let reached: Vec<String> = policy
        .reachable()
        .map(|e| format!("({},{})", e.state, e.level))
        .collect();
    assert_eq!(
        reached,
        [
            "(dock,unsupervised)",
            "(hall,unsupervised)",
            "(door,verified)",
            "(door,unsupervised)",
            "(lab,verified)"
        ]
    );
}

#[test]
fn after_learning_from_an_approving_human_the_robot_opens_the_door_alone() {
    let dm = custom_cas::domain().unwrap();
    let built = custom_cas::builder(&dm).build().unwrap();
    let mut human = custom_cas::human(&built).unwrap();
    let (agent, logs) = custom_cas::learn(&built, &mut human, 10, 7).unwrap();
    assert_eq!(logs.len(), 10);
    let (door, open) = (dm.state_id("door").unwrap(), dm.action_id("open").unwrap());
    let unsupervised = built.levels().level("unsupervised").unwrap();
    assert!(agent.kappa().allowed(door, open).contains(unsupervised));
    // The last episode's own plan, by name.
    let plan = built.name_plan(&logs[9].plan).unwrap();
    assert_eq!(
        plan.decision("door", "unsupervised")
            .map(ToString::to_string)
            .as_deref(),
        Some("open@unsupervised")
    );
    assert!(close(logs[9].realised_cost, 3.0));
    // The same CAS re-solved under what the agent learned.
    let learned = custom_cas::learned(built, &agent).unwrap();
    let policy = learned.solve(&SolverConfig::default()).unwrap();
    for state in ["dock", "hall", "door"] {
        let d = policy.decision(state, "unsupervised").unwrap();
        assert_eq!(d.level, "unsupervised", "at {state}: {d}");
    }
    assert!(close(policy.expected_cost(), 3.0));
}

#[test]
fn a_plan_of_another_cas_is_refused() {
    let dm = custom_cas::domain().unwrap();
    let built = custom_cas::builder(&dm).build().unwrap();
    let mut human = custom_cas::human(&built).unwrap();
    let (_, logs) = custom_cas::learn(&built, &mut human, 1, 1).unwrap();
    let two = Levels::new(
        [("human", Mode::Manual), ("robot", Mode::Unsupervised)],
        Adjacency::Ordered,
    )
    .unwrap();
    let other = custom_cas::builder(&dm)
        .levels(two)
        .allow(|_, _| ["human", "robot"]);
    let other = other.build().unwrap();
    let err = other.name_plan(&logs[0].plan).unwrap_err();
    assert_eq!(
        err.to_string(),
        "the plan has 20 CAS states, this CAS has 10"
    );
}
