//! The command line's help texts and error messages: the bundled names from one list,
//! "did you mean", one error chain without repeats, no made-up file location.

mod common;
use common::{cas, fails};

/// Every line is printed once (no cause repeats the line before it).
fn assert_no_repeated_line(e: &str) {
    let lines: Vec<&str> = e.lines().collect();
    for pair in lines.windows(2) {
        let strip = |l: &str| {
            l.trim_start_matches("error: ")
                .trim_start()
                .trim_start_matches("caused by: ")
                .to_string()
        };
        assert!(
            !strip(pair[0]).contains(&strip(pair[1])),
            "a line repeats the one before it:\n{e}"
        );
    }
}

#[test]
fn every_help_names_every_bundled_experiment() {
    let names = [
        "campus-single",
        "campus-random",
        "av-passing",
        "campus-sweep",
    ];
    for args in [
        &["--help"][..],
        &["experiment", "--help"],
        &["plan", "--help"],
    ] {
        let o = cas(args);
        assert!(o.status.success());
        let help = String::from_utf8(o.stdout).unwrap();
        for name in names {
            assert!(help.contains(name), "cas {args:?} lacks {name}:\n{help}");
        }
    }
    let e = fails(&["experiment", "nothing-like-it"]);
    assert!(e.contains(&names.join(", ")), "{e}");
    assert!(!e.contains("did you mean"), "{e}");
}

#[test]
fn a_misspelt_experiment_gets_a_suggestion() {
    let e = fails(&["experiment", "campus-singel", "--quiet"]);
    assert!(e.contains("(did you mean `campus-single`?)"), "{e}");
    let e = fails(&["plan", "av-pasing", "--out", "/nonexistent/plan"]);
    assert!(e.contains("(did you mean `av-passing`?)"), "{e}");
    // A spec path: a sibling file, or the bundled spec its stem names.
    let e = fails(&["experiment", "domains/experiments/campus-singel.ron"]);
    assert!(
        e.contains("(did you mean `domains/experiments/campus-single.ron`?)"),
        "{e}"
    );
    let e = fails(&["experiment", "/nonexistent/campus-random.ron"]);
    assert!(e.contains("(did you mean `campus-random`?)"), "{e}");
}

#[test]
fn a_misspelt_domain_directory_gets_a_suggestion() {
    let e = fails(&["inspect", "domains/campsu"]);
    assert_eq!(
        e,
        "error: cannot read domains/campsu: no such directory (did you mean \
         `domains/campus`?)\n"
    );
    let e = fails(&["inspect", "/nonexistent/domain"]);
    assert_eq!(
        e,
        "error: cannot read /nonexistent/domain: no such directory\n"
    );
}

#[test]
fn a_missing_kappa_file_is_reported_once() {
    let e = fails(&[
        "experiment",
        "campus-single",
        "--kappa",
        "nope.ron",
        "--quiet",
        "--out",
        "/nonexistent/run",
    ]);
    assert_no_repeated_line(&e);
    assert_eq!(e.matches("nope.ron").count(), 1, "{e}");
    assert!(
        e.contains("caused by: cannot read domains/campus/nope.ron: not a bundled file"),
        "{e}"
    );
}

#[test]
fn override_errors_name_the_command_line_not_a_file_position() {
    let e = fails(&[
        "experiment",
        "campus-single",
        "--human-epsilon",
        "2",
        "--quiet",
    ]);
    assert!(!e.contains(":?:") && !e.contains("(bundled)"), "{e}");
    assert_eq!(
        e,
        "error: experiment `campus-single` failed\n  caused by: after the command-line \
         overrides: human_epsilon must be in [0, 1], got 2\n"
    );
    let e = fails(&[
        "plan",
        "campus-single",
        "--trials",
        "0",
        "--out",
        "/nonexistent/plan",
    ]);
    assert!(!e.contains(":?:"), "{e}");
    assert!(e.contains("after the command-line overrides: "), "{e}");
}
