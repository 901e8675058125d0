//! write → read gives back the same model, bit for bit; the writer's own errors.

mod common;

use cas_explicit::{ExplicitMdp, FileNames, WriteSummary, write, write_summary, write_to};
use cas_ssp::generate::{GridWorld, RandomMdp};
use cas_ssp::{ActionId, Ssp, StateId, Successor};
use common::snapshot;
use proptest::prelude::*;

fn to_strings(m: &dyn Ssp, goal: &str) -> (String, String, String, WriteSummary) {
    let (mut tra, mut lab, mut trew) = (Vec::new(), Vec::new(), Vec::new());
    let summary = write_to(
        m,
        &mut tra,
        &mut lab,
        &mut trew,
        goal,
        &FileNames::default(),
    )
    .unwrap();
    (
        String::from_utf8(tra).unwrap(),
        String::from_utf8(lab).unwrap(),
        String::from_utf8(trew).unwrap(),
        summary,
    )
}

fn round_trip(m: &dyn Ssp) -> ExplicitMdp {
    let (tra, lab, trew, _) = to_strings(m, "goal");
    ExplicitMdp::parse(&tra, &lab, Some(&trew), "goal", &FileNames::default()).unwrap()
}

#[test]
fn grid_world_round_trips_bit_identically() {
    let g = GridWorld::square(400);
    assert_eq!(snapshot(&round_trip(&g)), snapshot(&g));
    let thin = GridWorld {
        width: 1,
        height: 5,
        slip: 0.3,
    };
    assert_eq!(snapshot(&round_trip(&thin)), snapshot(&thin));
}

#[test]
fn random_mdps_round_trip_bit_identically() {
    for seed in 0..10 {
        let m = RandomMdp::generate(300, 4, 4, seed);
        assert_eq!(snapshot(&round_trip(&m)), snapshot(&m), "seed {seed}");
    }
}

#[test]
fn the_written_text_is_what_storm_reads() {
    let g = GridWorld {
        width: 2,
        height: 1,
        slip: 0.1,
    };
    let (tra, lab, trew, summary) = to_strings(&g, "goal");
    assert_eq!(
        tra,
        "mdp\n\
         0 0 0 0.9500000000000001\n0 0 1 0.05\n\
         0 1 0 0.1\n0 1 1 0.9\n\
         0 2 0 0.9500000000000001\n0 2 1 0.05\n\
         0 3 0 1\n\
         1 0 1 1\n"
    );
    assert_eq!(lab, "#DECLARATION\ninit goal\n#END\n0 init\n1 goal\n");
    assert_eq!(
        trew,
        "0 0 0 1\n0 0 1 1\n0 1 0 1\n0 1 1 1\n0 2 0 1\n0 2 1 1\n0 3 0 1\n"
    );
    assert_eq!(
        summary,
        WriteSummary {
            n_states: 2,
            n_choices: 5,
            n_transitions: 8
        }
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn any_random_mdp_round_trips(
        n in 2usize..60,
        actions in 1usize..5,
        succ in 1usize..6,
        seed in any::<u64>(),
    ) {
        // RandomMdp::generate never returns when max_successors > n_states.
        let succ = succ.min(n);
        let m = RandomMdp::generate(n, actions, succ, seed);
        prop_assert_eq!(snapshot(&round_trip(&m)), snapshot(&m));
    }

    #[test]
    fn any_grid_round_trips(w in 1usize..8, h in 1usize..8, slip in 0.0f64..0.5) {
        prop_assume!(w * h >= 2);
        let g = GridWorld { width: w, height: h, slip };
        prop_assert_eq!(snapshot(&round_trip(&g)), snapshot(&g));
    }
}

#[test]
fn files_are_written_whole_and_no_temporary_file_is_left() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n);
    let m = RandomMdp::generate(1000, 4, 4, 3);
    let summary = write_summary(&m, &p("r.tra"), &p("r.lab"), &p("r.trew"), "goal").unwrap();
    let back = ExplicitMdp::read(&p("r.tra"), &p("r.lab"), Some(&p("r.trew")), "goal").unwrap();
    assert_eq!(snapshot(&back), snapshot(&m));
    assert_eq!(
        (summary.n_states, summary.n_choices, summary.n_transitions),
        (back.n_states(), back.n_choices(), back.n_transitions())
    );
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, vec!["r.lab", "r.tra", "r.trew"]);
}

/// A model with one deliberate defect, for the writer's checks.
struct Broken {
    defect: &'static str,
}

impl Ssp for Broken {
    fn n_states(&self) -> usize {
        3
    }
    fn initial_state(&self) -> StateId {
        StateId::new(if self.defect == "initial" { 7 } else { 0 })
    }
    fn is_goal(&self, s: StateId) -> bool {
        self.defect != "no goal" && s.index() == 2
    }
    fn actions(&self, s: StateId, acc: &mut Vec<ActionId>) {
        if !(self.defect == "no actions" && s.index() == 1) {
            acc.push(ActionId::new(0));
        }
    }
    fn successors(&self, s: StateId, _a: ActionId, acc: &mut Vec<Successor>) {
        let next = StateId::new(s.index() + 1);
        match (self.defect, s.index()) {
            ("probability", 1) => acc.push(Successor::new(next, 1.5)),
            ("range", 1) => acc.push(Successor::new(StateId::new(9), 1.0)),
            ("row sum", 1) => {
                acc.push(Successor::new(s, 0.5));
                acc.push(Successor::new(next, 0.25));
            }
            (_, 2) => acc.push(Successor::new(s, 1.0)),
            _ => acc.push(Successor::new(next, 1.0)),
        }
    }
    fn cost(&self, s: StateId, _a: ActionId) -> f64 {
        if self.defect == "cost" && s.index() == 1 {
            -2.0
        } else {
            1.0
        }
    }
}

fn write_error(m: &dyn Ssp, goal: &str) -> String {
    let names = FileNames {
        tra: "w.tra".into(),
        lab: "w.lab".into(),
        trew: "w.trew".into(),
    };
    let (mut a, mut b, mut c) = (Vec::new(), Vec::new(), Vec::new());
    write_to(m, &mut a, &mut b, &mut c, goal, &names)
        .unwrap_err()
        .to_string()
}

#[test]
fn writer_errors_name_file_and_line() {
    let cases = [
        (
            "no actions",
            "w.tra:3: state 1 is not a goal and has no action, so it cannot be written",
        ),
        ("probability", "w.tra:3: probability 1.5 is not in (0, 1]"),
        (
            "range",
            "w.tra:3: successor 9 is out of range: the model has 3 states",
        ),
        (
            "row sum",
            "w.tra:3: the probabilities of state 1 choice 0 sum to 0.75, expected 1 (within 1e-9)",
        ),
        (
            "cost",
            "w.trew:2: reward -2 is not a finite non-negative number",
        ),
        (
            "initial",
            "w.lab:4: initial state 7 is out of range: the model has 3 states",
        ),
        ("no goal", "w.lab:4: the goal label `goal` marks no state"),
    ];
    for (defect, message) in cases {
        assert_eq!(write_error(&Broken { defect }, "goal"), message, "{defect}");
    }
    for bad in ["", "init", "two words", "#x"] {
        assert_eq!(
            write_error(&Broken { defect: "none" }, bad),
            format!(
                "w.lab:2: `{bad}` cannot be the goal label: a label is non-empty, has no \
                 whitespace, does not start with `#` and is not `init`"
            )
        );
    }
}

#[test]
fn a_failed_write_leaves_existing_files_alone() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n);
    for n in ["b.tra", "b.lab", "b.trew"] {
        std::fs::write(p(n), "old").unwrap();
    }
    let err = write(
        &Broken { defect: "cost" },
        &p("b.tra"),
        &p("b.lab"),
        &p("b.trew"),
        "goal",
    )
    .unwrap_err();
    assert!(err.to_string().contains("reward -2"), "{err}");
    for n in ["b.tra", "b.lab", "b.trew"] {
        assert_eq!(std::fs::read_to_string(p(n)).unwrap(), "old");
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 3);
}

#[test]
fn repeated_and_unsorted_successors_are_merged() {
    struct Dup;
    impl Ssp for Dup {
        fn n_states(&self) -> usize {
            2
        }
        fn initial_state(&self) -> StateId {
            StateId::new(0)
        }
        fn is_goal(&self, s: StateId) -> bool {
            s.index() == 1
        }
        fn actions(&self, s: StateId, acc: &mut Vec<ActionId>) {
            if s.index() == 0 {
                acc.push(ActionId::new(5));
            }
        }
        fn successors(&self, _s: StateId, _a: ActionId, acc: &mut Vec<Successor>) {
            acc.push(Successor::new(StateId::new(1), 0.25));
            acc.push(Successor::new(StateId::new(0), 0.5));
            acc.push(Successor::new(StateId::new(1), 0.25));
        }
        fn cost(&self, _s: StateId, _a: ActionId) -> f64 {
            2.5
        }
    }
    let (tra, _, trew, _) = to_strings(&Dup, "goal");
    // Action 5 becomes choice 0.
    assert_eq!(tra, "mdp\n0 0 0 0.5\n0 0 1 0.5\n1 0 1 1\n");
    assert_eq!(trew, "0 0 0 2.5\n0 0 1 2.5\n");
}
