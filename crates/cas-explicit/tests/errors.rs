//! Every message a user can meet when reading, one test each (exact text, file and line).

use cas_explicit::{ExplicitError, ExplicitMdp, FileNames, MAX_DIAGNOSTICS, Problem};

const TRA: &str = "mdp\n0 0 0 0.5\n0 0 1 0.5\n0 1 2 1\n1 0 0 0.1\n1 0 2 0.9\n1 1 0 1\n2 0 2 1\n";
const LAB: &str = "#DECLARATION\ninit goal\n#END\n0 init\n2 goal\n";
const TREW: &str = "0 0 0 1\n0 0 1 1\n0 1 2 5\n1 0 0 1\n1 0 2 1\n1 1 0 1\n";

fn names() -> FileNames {
    FileNames {
        tra: "m.tra".into(),
        lab: "m.lab".into(),
        trew: "m.trew".into(),
    }
}

/// The error's message, one entry per line.
fn errors(tra: &str, lab: &str, trew: Option<&str>, goal: &str) -> Vec<String> {
    let err = ExplicitMdp::parse(tra, lab, trew, goal, &names()).unwrap_err();
    let lines: Vec<String> = err.to_string().lines().map(str::to_owned).collect();
    assert_eq!(lines.len(), err.diagnostics().len(), "{err}");
    lines
}

fn tra_errors(tra: &str) -> Vec<String> {
    errors(tra, LAB, Some(TREW), "goal")
}

fn lab_errors(lab: &str) -> Vec<String> {
    errors(TRA, lab, Some(TREW), "goal")
}

fn trew_errors(trew: &str) -> Vec<String> {
    errors(TRA, LAB, Some(trew), "goal")
}

#[test]
fn the_valid_files_have_no_problem() {
    ExplicitMdp::parse(TRA, LAB, Some(TREW), "goal", &names()).unwrap();
}

// ---- .tra ----

#[test]
fn empty_tra() {
    assert_eq!(
        tra_errors(""),
        vec!["m.tra:1: the file is empty, expected the model hint `mdp`"]
    );
    assert_eq!(
        tra_errors("\n  \n"),
        vec!["m.tra:1: the file is empty, expected the model hint `mdp`"]
    );
}

#[test]
fn missing_header_still_checks_the_lines() {
    let tra = TRA
        .strip_prefix("mdp\n")
        .unwrap()
        .replace("1 0 2 0.9", "1 0 2 0.8");
    assert_eq!(
        tra_errors(&tra),
        vec![
            "m.tra:1: expected the model hint `mdp` or a PRISM header `states choices \
             transitions`, found `0 0 0 0.5`",
            "m.tra:4: the probabilities of state 1 choice 0 sum to 0.9, expected 1 (within 1e-9)",
        ]
    );
    assert_eq!(
        tra_errors("states\n0 0 0 1\n"),
        vec![
            "m.tra:1: expected the model hint `mdp` or a PRISM header `states choices \
             transitions`, found `states`"
        ]
    );
}

#[test]
fn other_model_types() {
    assert_eq!(
        tra_errors("dtmc\n0 1 1\n"),
        vec!["m.tra:1: model type `dtmc` is not supported, expected `mdp`"]
    );
}

#[test]
fn wrong_field_count() {
    assert_eq!(
        tra_errors(&TRA.replace("0 1 2 1\n", "0 1 2\n")),
        vec!["m.tra:4: expected `src choice dst prob`, found 3 fields"]
    );
    assert_eq!(
        tra_errors(&TRA.replace("0 1 2 1\n", "0 1 2 1 x\n")),
        vec!["m.tra:4: expected `src choice dst prob`, found 5 fields"]
    );
    assert_eq!(
        tra_errors(&TRA.replace("0 1 2 1\n", "0\n")),
        vec!["m.tra:4: expected `src choice dst prob`, found 1 field"]
    );
}

#[test]
fn bad_indices_and_numbers() {
    assert_eq!(
        tra_errors(&TRA.replace("0 0 1 0.5", "0 x 1 0.5")),
        vec!["m.tra:3: expected a non-negative 32-bit integer for `choice`, found `x`"]
    );
    assert_eq!(
        tra_errors(&TRA.replace("0 0 1 0.5", "-1 0 4294967296 0.5")),
        vec![
            "m.tra:3: expected a non-negative 32-bit integer for `src`, found `-1`",
            "m.tra:3: expected a non-negative 32-bit integer for `dst`, found `4294967296`",
        ]
    );
    // A line that cannot be used does not also produce a row-sum error for its choice.
    assert_eq!(
        tra_errors(&TRA.replace("0 0 1 0.5", "0 0 1 half")),
        vec!["m.tra:3: expected a number for `prob`, found `half`"]
    );
    assert_eq!(
        tra_errors(&TRA.replace("0 0 1 0.5", "0 0 1")),
        vec!["m.tra:3: expected `src choice dst prob`, found 3 fields"]
    );
    // ... but the row sums of other choices are still checked.
    assert_eq!(
        tra_errors(
            &TRA.replace("0 0 1 0.5", "0 x 1 0.5")
                .replace("1 0 2 0.9", "1 0 2 0.8")
        ),
        vec![
            "m.tra:3: expected a non-negative 32-bit integer for `choice`, found `x`",
            "m.tra:5: the probabilities of state 1 choice 0 sum to 0.9, expected 1 (within 1e-9)",
        ]
    );
}

#[test]
fn probabilities_outside_the_unit_interval() {
    for (p, shown) in [
        ("1.5", "1.5"),
        ("0", "0"),
        ("-0.5", "-0.5"),
        ("nan", "NaN"),
        ("inf", "inf"),
    ] {
        assert_eq!(
            tra_errors(&TRA.replace("0 0 1 0.5", &format!("0 0 1 {p}"))),
            vec![format!("m.tra:3: probability {shown} is not in (0, 1]")]
        );
    }
}

#[test]
fn unsorted_lines() {
    let tra = TRA.replace("0 1 2 1\n1 0 0 0.1\n", "1 0 0 0.1\n0 1 2 1\n");
    assert_eq!(
        tra_errors(&tra),
        vec![
            "m.tra:5: state 0 choice 1 comes after state 1 choice 0; lines must be sorted by \
             source state, then choice"
        ]
    );
}

#[test]
fn choice_gaps() {
    assert_eq!(
        tra_errors(&TRA.replace("0 1 2 1", "0 2 2 1")),
        vec![
            "m.tra:4: state 0 has choice 2 where choice 1 was expected; the choices of a state \
             are numbered 0, 1, 2, … without gaps"
        ]
    );
    let tra = TRA.replace("1 0 0 0.1\n1 0 2 0.9\n1 1 0 1\n", "1 1 0 1\n");
    assert_eq!(
        errors(&tra, LAB, None, "goal"),
        vec![
            "m.tra:5: state 1 has choice 1 where choice 0 was expected; the choices of a state \
             are numbered 0, 1, 2, … without gaps"
        ]
    );
}

#[test]
fn duplicate_transitions() {
    let tra = TRA.replace("0 0 1 0.5", "0 0 0 0.5");
    assert_eq!(
        errors(&tra, LAB, None, "goal"),
        vec!["m.tra:3: transition `0 0 0` is given twice (first on line 2)"]
    );
}

#[test]
fn row_sums() {
    assert_eq!(
        tra_errors(&TRA.replace("0 0 1 0.5", "0 0 1 0.4")),
        vec!["m.tra:2: the probabilities of state 0 choice 0 sum to 0.9, expected 1 (within 1e-9)"]
    );
    // The solver's tolerance (cas_ssp::ROW_SUM_TOLERANCE, 1e-9): a row off by 5e-7 used to
    // parse (1e-6) and then fail to compile; it is now rejected here, at its line, with its sum.
    assert_eq!(
        tra_errors(&TRA.replace("0 0 1 0.5", "0 0 1 0.4999995")),
        vec![
            "m.tra:2: the probabilities of state 0 choice 0 sum to 0.9999994999999999, expected 1 \
             (within 1e-9)"
        ]
    );
    // Ten significant digits are within it: 3 × 0.3333333333 = 1 − 1e-10.
    let thirds = TRA.replace(
        "0 0 0 0.5\n0 0 1 0.5\n",
        "0 0 0 0.3333333333\n0 0 1 0.3333333333\n0 0 2 0.3333333334\n",
    );
    ExplicitMdp::parse(&thirds, LAB, Some(TREW), "goal", &names()).unwrap();
    let off = TRA.replace(
        "0 0 0 0.5\n0 0 1 0.5\n",
        "0 0 0 0.3333333333\n0 0 1 0.3333333333\n0 0 2 0.3333333333\n",
    );
    ExplicitMdp::parse(&off, LAB, Some(TREW), "goal", &names()).unwrap();
}

#[test]
fn prism_header_ranges_and_counts() {
    let prism = TRA.replace("mdp\n", "3 5 7\n");
    ExplicitMdp::parse(&prism, LAB, Some(TREW), "goal", &names()).unwrap();
    assert_eq!(
        tra_errors(&prism.replace("0 1 2 1", "0 1 3 1")),
        vec!["m.tra:4: dst 3 is out of range: the model has 3 states"]
    );
    assert_eq!(
        tra_errors(&prism.replace("2 0 2 1", "7 0 2 1")),
        vec!["m.tra:8: src 7 is out of range: the model has 3 states"]
    );
    assert_eq!(
        tra_errors(&TRA.replace("mdp\n", "3 6 8\n")),
        vec![
            "m.tra:1: the header declares 6 choices, but the file has 5",
            "m.tra:1: the header declares 8 transitions, but the file has 7",
        ]
    );
    // A header with more states than lines: the extra state is a deadlock.
    assert_eq!(
        tra_errors(&TRA.replace("mdp\n", "4 5 7\n")),
        vec![
            "m.tra:8: state 3 has no choices and is not labelled `goal` (Storm would add a \
             self-loop; cas rejects deadlock states)"
        ]
    );
}

#[test]
fn deadlock_states() {
    let tra = TRA.replace("1 0 0 0.1\n1 0 2 0.9\n1 1 0 1\n", "");
    assert_eq!(
        errors(&tra, LAB, None, "goal"),
        vec![
            "m.tra:5: state 1 has no choices and is not labelled `goal` (Storm would add a \
             self-loop; cas rejects deadlock states)"
        ]
    );
    // Leading deadlocks are reported at the first line.
    let tra = "mdp\n2 0 0 1\n";
    let lab = "#DECLARATION\ninit goal\n#END\n2 init\n0 goal\n";
    assert_eq!(
        errors(tra, lab, None, "goal"),
        vec![
            "m.tra:2: state 1 has no choices and is not labelled `goal` (Storm would add a \
             self-loop; cas rejects deadlock states)"
        ]
    );
}

/// Found by `cargo fuzz run explicit` (docs/reliability.md): a source id far past the previous
/// one once filled a row index for every skipped state (32 GB for an id near 2³²) before any
/// problem was reported; the skipped states are now runs, and only a valid model gets rows.
#[test]
fn a_huge_gap_between_source_states_is_deadlocks_not_memory() {
    let tra = "mdp\n0 0 1 1\n1 0 2 1\n4000000000 0 0 1\n";
    let err = ExplicitMdp::parse(tra, LAB, None, "goal", &names()).unwrap_err();
    let shown = err.to_string();
    assert!(
        shown.starts_with(
            "m.tra:4: state 3 has no choices and is not labelled `goal` (Storm would add a \
             self-loop; cas rejects deadlock states)"
        ),
        "{shown}"
    );
    let ExplicitError::Invalid { omitted, .. } = err else {
        panic!("not Invalid: {err}")
    };
    assert_eq!(omitted, 4_000_000_000 - 3 - MAX_DIAGNOSTICS);
    // Skipped states that are goals are fine, and rows still belong to the right states.
    let tra = "mdp\n0 0 3 1\n0 1 1 1\n3 0 0 1\n";
    let lab = "#DECLARATION\ninit goal\n#END\n0 init\n1 goal\n2 goal\n";
    let m = ExplicitMdp::parse(tra, lab, None, "goal", &names()).unwrap();
    use cas_ssp::{Ssp, StateId};
    let mut acts = Vec::new();
    m.actions(StateId::new(0), &mut acts);
    assert_eq!(acts.len(), 2);
    acts.clear();
    m.actions(StateId::new(3), &mut acts);
    assert_eq!(acts.len(), 1);
    assert_eq!((m.n_states(), m.n_choices()), (4, 3));
}

#[test]
fn header_without_transitions() {
    assert_eq!(
        errors("mdp\n", "#DECLARATION\ninit goal\n#END\n", None, "goal"),
        vec![
            "m.tra:1: the file has no transitions",
            "m.lab:2: label `init` must mark exactly one state, it marks none",
            "m.lab:2: the goal label `goal` marks no state",
        ]
    );
}

// ---- .lab ----

#[test]
fn empty_lab() {
    assert_eq!(
        lab_errors(""),
        vec!["m.lab:1: the file is empty, expected `#DECLARATION`"]
    );
}

#[test]
fn missing_declaration() {
    assert_eq!(
        lab_errors("init goal\n#END\n0 init\n2 goal\n"),
        vec![
            "m.lab:1: expected `#DECLARATION` (or a PRISM label line `0=\"init\" …`), found \
             `init goal`"
        ]
    );
}

#[test]
fn missing_end() {
    assert_eq!(
        lab_errors("#DECLARATION\ninit goal\n"),
        vec!["m.lab:2: the file ends before `#END`"]
    );
    // Before a state line: reported there, and the states are still read.
    assert_eq!(
        lab_errors("#DECLARATION\ninit goal\n0 init\n2 goal\n"),
        vec!["m.lab:3: expected `#END` to close the label declaration before this state line"]
    );
}

#[test]
fn duplicate_declaration() {
    assert_eq!(
        lab_errors("#DECLARATION\ninit goal init\n#END\n0 init\n2 goal\n"),
        vec!["m.lab:2: label `init` is declared twice"]
    );
}

#[test]
fn undeclared_label() {
    assert_eq!(
        lab_errors("#DECLARATION\ninit goal\n#END\n0 init\n2 gaol\n"),
        vec![
            "m.lab:2: the goal label `goal` marks no state",
            "m.lab:5: label `gaol` is not declared (declared: init goal)",
        ]
    );
}

#[test]
fn required_labels() {
    assert_eq!(
        lab_errors("#DECLARATION\ngoal\n#END\n2 goal\n"),
        vec!["m.lab:2: the initial state label `init` is not declared (declared: goal)"]
    );
    assert_eq!(
        errors(TRA, LAB, Some(TREW), "target"),
        vec!["m.lab:2: the goal label `target` is not declared (declared: init goal)"]
    );
    assert_eq!(
        lab_errors("#DECLARATION\n#END\n"),
        vec![
            "m.lab:1: the initial state label `init` is not declared (declared: none)",
            "m.lab:1: the goal label `goal` is not declared (declared: none)",
        ]
    );
}

#[test]
fn init_must_mark_exactly_one_state() {
    assert_eq!(
        lab_errors("#DECLARATION\ninit goal\n#END\n0 init\n1 init\n2 goal\n"),
        vec!["m.lab:5: label `init` must mark exactly one state, it marks 2: 0, 1"]
    );
    assert_eq!(
        lab_errors("#DECLARATION\ninit goal\n#END\n2 goal\n"),
        vec!["m.lab:2: label `init` must mark exactly one state, it marks none"]
    );
}

#[test]
fn goal_must_mark_a_state() {
    assert_eq!(
        lab_errors("#DECLARATION\ninit goal\n#END\n0 init\n"),
        vec!["m.lab:2: the goal label `goal` marks no state"]
    );
}

#[test]
fn bad_state_in_lab() {
    assert_eq!(
        lab_errors("#DECLARATION\ninit goal\n#END\n0 init\nx goal\n2 goal\n"),
        vec!["m.lab:5: expected a non-negative 32-bit integer for `state`, found `x`"]
    );
    assert_eq!(
        lab_errors("#DECLARATION\ninit goal\n#END\n0 init\n2 goal\n9 goal\n"),
        vec!["m.lab:6: state 9 is out of range: the model has 3 states"]
    );
}

#[test]
fn prism_label_files() {
    assert_eq!(
        lab_errors("0=\"init\" 1=\"goal\"\n0: 0\n2: 5\n"),
        vec![
            "m.lab:1: the goal label `goal` marks no state",
            "m.lab:3: label `5` is not declared (declared: init goal)",
        ]
    );
    assert_eq!(
        lab_errors("0=\"init\" 1=\"goal\"\n0: 0\n2 1\n2: 1\n"),
        vec!["m.lab:3: expected `state: label-index …`, found `2 1`"]
    );
    assert_eq!(
        lab_errors("0=\"init\" 1=goal\n0: 0\n"),
        vec![
            "m.lab:1: expected `#DECLARATION` (or a PRISM label line `0=\"init\" …`), found \
             `1=goal`",
            "m.lab:1: the goal label `goal` is not declared (declared: init)",
        ]
    );
}

// ---- .trew ----

#[test]
fn empty_trew() {
    assert_eq!(
        trew_errors(""),
        vec!["m.trew:1: the file is empty, expected lines `src choice dst reward`"]
    );
}

#[test]
fn trew_fields_and_numbers() {
    assert_eq!(
        trew_errors(&TREW.replace("0 0 1 1\n", "0 0 1\n")),
        vec!["m.trew:2: expected `src choice dst reward`, found 3 fields"]
    );
    assert_eq!(
        trew_errors(&TREW.replace("0 0 1 1\n", "0 0 y 1\n")),
        vec!["m.trew:2: expected a non-negative 32-bit integer for `dst`, found `y`"]
    );
    assert_eq!(
        trew_errors(&TREW.replace("0 0 1 1\n", "0 0 1 one\n")),
        vec!["m.trew:2: expected a number for `reward`, found `one`"]
    );
}

#[test]
fn negative_and_non_finite_rewards() {
    for (r, shown) in [("-1", "-1"), ("inf", "inf"), ("NaN", "NaN")] {
        assert_eq!(
            trew_errors(&TREW.replace("0 1 2 5", &format!("0 1 2 {r}"))),
            vec![format!(
                "m.trew:3: reward {shown} is not a finite non-negative number"
            )]
        );
    }
}

#[test]
fn unsorted_rewards() {
    let trew = TREW.replace("0 1 2 5\n1 0 0 1\n", "1 0 0 1\n0 1 2 5\n");
    assert_eq!(
        trew_errors(&trew),
        vec![
            "m.trew:4: state 0 choice 1 comes after state 1 choice 0; lines must be sorted by \
             source state, then choice"
        ]
    );
}

#[test]
fn rewards_for_missing_transitions() {
    for (after, line, at) in [
        ("0 0 1 1\n", "0 0 2 1", 3),
        ("0 1 2 5\n", "0 2 0 1", 4),
        ("1 1 0 1\n", "9 0 0 1", 7),
    ] {
        let trew = TREW.replace(after, &format!("{after}{line}\n"));
        let parts: Vec<&str> = line.split(' ').collect();
        assert_eq!(
            trew_errors(&trew),
            vec![format!(
                "m.trew:{at}: reward for transition `{} {} {}`, which m.tra does not have",
                parts[0], parts[1], parts[2]
            )]
        );
    }
}

#[test]
fn duplicate_rewards() {
    let trew = TREW.replace("0 0 1 1\n", "0 0 0 1\n");
    assert_eq!(
        trew_errors(&trew),
        vec!["m.trew:2: transition `0 0 0` gets a second reward (first on line 1)"]
    );
}

#[test]
fn prism_reward_header() {
    ExplicitMdp::parse(TRA, LAB, Some(&format!("3 5 6\n{TREW}")), "goal", &names()).unwrap();
    assert_eq!(
        trew_errors(&format!("3 4 5\n{TREW}")),
        vec![
            "m.trew:1: the header declares 4 choices, but the file has 5",
            "m.trew:1: the header declares 5 reward entries, but the file has 6",
        ]
    );
}

// ---- several problems, several files, limits, I/O ----

#[test]
fn all_problems_of_all_files_are_reported_in_file_order() {
    let tra = TRA
        .replace("0 0 1 0.5", "0 0 1 0.4")
        .replace("1 1 0 1", "1 1 0 2");
    let lab = "#DECLARATION\ninit goal\n#END\n0 init\n2 goal\n1 gaol\n";
    let trew = TREW.replace("1 0 2 1", "1 0 2 -3");
    assert_eq!(
        errors(&tra, lab, Some(&trew), "goal"),
        vec![
            "m.tra:2: the probabilities of state 0 choice 0 sum to 0.9, expected 1 (within 1e-9)",
            "m.tra:7: probability 2 is not in (0, 1]",
            "m.lab:6: label `gaol` is not declared (declared: init goal)",
            "m.trew:5: reward -3 is not a finite non-negative number",
        ]
    );
}

#[test]
fn problems_beyond_the_limit_are_counted() {
    let mut tra = String::from("mdp\n");
    for s in 0..150 {
        tra.push_str(&format!("{s} 0 {s} 2\n"));
    }
    let lab = "#DECLARATION\ninit goal\n#END\n0 init goal\n";
    let err = ExplicitMdp::parse(&tra, lab, None, "goal", &names()).unwrap_err();
    let ExplicitError::Invalid {
        diagnostics,
        omitted,
    } = &err
    else {
        panic!("{err}");
    };
    assert_eq!((diagnostics.len(), *omitted), (MAX_DIAGNOSTICS, 50));
    assert_eq!(diagnostics[0].line, 2);
    assert_eq!(
        diagnostics[0].problem,
        Problem::BadProbability { value: 2.0 }
    );
    let text = err.to_string();
    assert!(text.ends_with("\n… and 50 more problems"), "{text}");
    assert_eq!(text.lines().count(), MAX_DIAGNOSTICS + 1);
}

#[test]
fn unreadable_files_name_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.tra");
    let lab = dir.path().join("m.lab");
    std::fs::write(&lab, LAB).unwrap();
    let err = ExplicitMdp::read(&missing, &lab, None, "goal").unwrap_err();
    let text = err.to_string();
    assert!(
        text.starts_with(&format!("{}: cannot read: ", missing.display())),
        "{text}"
    );
    assert!(matches!(err, ExplicitError::Io { action: "read", .. }));
    assert!(err.diagnostics().is_empty());
}

#[test]
fn read_names_files_by_their_paths() {
    let dir = tempfile::tempdir().unwrap();
    let (tra, lab) = (dir.path().join("x.tra"), dir.path().join("x.lab"));
    std::fs::write(&tra, TRA.replace("0 1 2 1\n", "0 1 2\n")).unwrap();
    std::fs::write(&lab, LAB).unwrap();
    let err = ExplicitMdp::read(&tra, &lab, None, "goal").unwrap_err();
    assert_eq!(
        err.to_string(),
        format!(
            "{}:4: expected `src choice dst prob`, found 3 fields",
            tra.display()
        )
    );
}

#[test]
fn a_mistyped_huge_state_id_is_reported_without_allocating_per_state() {
    // State 4000000000 makes the model that large; every state but 0 would be a deadlock.
    let tra = "mdp\n0 0 4000000000 1\n";
    let lab = "#DECLARATION\ninit goal\n#END\n0 init\n4000000000 goal\n";
    let err = ExplicitMdp::parse(tra, lab, None, "goal", &names()).unwrap_err();
    let ExplicitError::Invalid {
        diagnostics,
        omitted,
    } = &err
    else {
        panic!("{err}");
    };
    assert_eq!(
        diagnostics[0].to_string(),
        "m.tra:2: state 1 has no choices and is not labelled `goal` (Storm would add a \
         self-loop; cas rejects deadlock states)"
    );
    // States 1 ..= 3999999999 are deadlocks (4000000000 is a goal): 100 shown, the rest counted.
    assert_eq!(diagnostics.len() + omitted, 3_999_999_999);
}
