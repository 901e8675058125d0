//! `DomainBundle::load_dir`: both bundled domains load; every problem is reported with its
//! file and line.

use std::fs;
use std::path::Path;

use cas_bundle::DomainBundle;
use cas_bundle::bundle::DOMAIN_FILES;
use cas_bundle::domain::{AvPassing, Campus};
use cas_feedback::HumanTransition;

use crate::root;

/// A copy of `domains/NAME` in a temporary directory, with `edit` applied to each file's text.
fn copy_domain(name: &str, edit: impl Fn(&str, String) -> Option<String>) -> tempfile::TempDir {
    let tmp = tempfile::tempdir().unwrap();
    for file in DOMAIN_FILES {
        let text = fs::read_to_string(root().join("domains").join(name).join(file)).unwrap();
        if let Some(text) = edit(file, text) {
            fs::write(tmp.path().join(file), text).unwrap();
        }
    }
    tmp
}

fn load_err(dir: &Path) -> String {
    DomainBundle::load_dir(dir).unwrap_err().to_string()
}

#[test]
fn both_bundled_domains_load_from_disk_and_from_the_binary() {
    let campus = DomainBundle::load_dir(root().join("domains/campus")).unwrap();
    assert_eq!(campus.domain.kind(), "campus");
    assert!(campus.domain_as::<Campus>().is_some());
    assert_eq!(campus.base_model().n_states(), 875);
    assert_eq!(
        campus.feedback.human_transition,
        HumanTransition::MostLikely
    );
    let av = DomainBundle::load_dir(root().join("domains/av-passing")).unwrap();
    assert_eq!(av.domain.kind(), "av-passing");
    assert!(av.domain_as::<AvPassing>().is_some() && av.domain_as::<Campus>().is_none());
    assert_eq!(av.base_model().n_states(), 136);
    assert_eq!(campus.sources.len(), 6);
    for (from_disk, bundled) in [
        (&campus, DomainBundle::bundled_campus().unwrap()),
        (&av, DomainBundle::bundled_av().unwrap()),
    ] {
        assert_eq!(from_disk.sources, bundled.sources);
        assert_eq!(from_disk.feedback, bundled.feedback);
    }
}

#[test]
fn the_av_takeover_is_the_domains_configured_takeover() {
    let bundle = DomainBundle::bundled_av().unwrap();
    let av: &AvPassing = bundle.domain_as().expect("the AV domain");
    assert!(
        bundle.sources["feedback.ron"].contains("human_transition: DomainTakeover"),
        "feedback.ron chooses the domain's takeover"
    );
    assert!(
        bundle.sources["domain.ron"].contains("takeover: SafeStep"),
        "domain.ron chooses the paper's safe step"
    );
    let dm = av.domain_model();
    let mut acc = Vec::new();
    let mut stochastic = 0;
    for s in (0..dm.n_states()).map(cas_domain::StateId::new) {
        for r in dm.rows(s) {
            acc.clear();
            bundle.feedback.human_transition.successors(dm, r, &mut acc);
            let got: Vec<_> = acc.iter().map(|t| (t.state, t.prob)).collect();
            let mut want = av.takeover(s, dm.row_action(r));
            want.sort_by_key(|x| x.0);
            let mut got = got;
            got.sort_by_key(|x| x.0);
            assert_eq!(got.len(), want.len(), "{}", dm.state_name(s));
            for (g, w) in got.iter().zip(&want) {
                assert_eq!(g.0, w.0, "{}", dm.state_name(s));
                assert!((g.1 - w.1).abs() < 1e-12, "{}", dm.state_name(s));
            }
            stochastic += usize::from(got.len() > 1);
        }
    }
    // The safe step keeps T's randomness (the whole-pass takeover was deterministic).
    assert!(stochastic > 0);
}

#[test]
fn missing_files_are_all_named() {
    let tmp = copy_domain("campus", |f, t| {
        (f != "kappa.ron" && f != "human.ron").then_some(t)
    });
    let e = load_err(tmp.path());
    let lines: Vec<&str> = e.lines().collect();
    assert_eq!(lines.len(), 2, "{e}");
    assert!(
        lines[0].starts_with("cannot read ") && lines[0].contains("kappa.ron"),
        "{e}"
    );
    assert!(lines[1].contains("human.ron"), "{e}");
}

#[test]
fn malformed_ron_is_located() {
    let tmp = copy_domain("campus", |f, t| {
        Some(if f == "levels.ron" {
            t.replace("adjacency: Ordered,", "adjacency: Ordered")
        } else {
            t
        })
    });
    let e = load_err(tmp.path());
    let levels = tmp.path().join("levels.ron").display().to_string();
    // Every other file needs ℒ, so the one problem is the missing comma.
    assert_eq!(e.lines().count(), 1, "{e}");
    let (line, col) = position(&e, &levels);
    let text = fs::read_to_string(tmp.path().join("levels.ron")).unwrap();
    // ron reports the token after the missing comma: the next field, past the comments.
    let want = text
        .lines()
        .position(|l| l.trim_start().starts_with("switch_cost:"))
        .unwrap()
        + 1;
    assert_eq!((line, col), (want, 5), "{e}");
    assert!(e.ends_with("Expected comma"), "{e}");
}

#[test]
fn a_broken_domain_file_does_not_hide_the_other_files_problems() {
    let tmp = copy_domain("campus", |f, t| {
        Some(match f {
            "domain.ron" => t.replacen("map: [", "map: [[", 1),
            "cas.ron" => t.replace("start_level: \"unsupervised\"", "start_level: \"full\""),
            _ => t,
        })
    });
    let e = load_err(tmp.path());
    let lines: Vec<&str> = e.lines().collect();
    assert_eq!(lines.len(), 2, "{e}");
    let name = |f: &str| tmp.path().join(f).display().to_string();
    assert!(
        lines[0].starts_with(&format!("{}:", name("domain.ron"))),
        "{e}"
    );
    assert!(
        lines[1].starts_with(&format!("{}:", name("cas.ron"))),
        "{e}"
    );
    assert!(lines[1].contains("full"), "{e}");
    for (line, file) in lines.iter().zip(["domain.ron", "cas.ron"]) {
        let (l, c) = position(line, &name(file));
        assert!(l > 1 && c > 0, "{line}");
    }
}

#[test]
fn problems_in_several_files_are_reported_together() {
    let tmp = copy_domain("campus", |f, t| {
        Some(match f {
            "kappa.ron" => t.replace(
                "default: UpTo(\"unsupervised\")",
                "default: [\"autonomous\"]",
            ),
            "human.ron" => t.replace("epsilon: 0.05", "epsilon: 1.5"),
            "feedback.ron" => t.replace("human_transition: MostLikely", "human_transition: Guess"),
            _ => t,
        })
    });
    let e = load_err(tmp.path());
    let lines: Vec<&str> = e.lines().collect();
    assert_eq!(lines.len(), 3, "{e}");
    let name = |f: &str| tmp.path().join(f).display().to_string();
    assert!(lines[0].starts_with(&name("kappa.ron")), "{e}");
    assert!(lines[0].contains("unknown level `autonomous`"), "{e}");
    assert!(lines[1].starts_with(&name("feedback.ron")), "{e}");
    assert!(
        lines[1].contains("Guess") && lines[1].contains("DomainTakeover"),
        "{e}"
    );
    assert!(lines[2].starts_with(&name("human.ron")), "{e}");
    assert!(lines[2].contains("1.5"), "{e}");
    for (line, file) in lines.iter().zip(["kappa.ron", "feedback.ron", "human.ron"]) {
        let (l, c) = position(line, &name(file));
        assert!(l > 0 && c > 0, "{line}");
    }
}

#[test]
fn domain_takeover_is_refused_for_the_campus_at_its_position() {
    let tmp = copy_domain("campus", |f, t| {
        Some(if f == "feedback.ron" {
            t.replace(
                "human_transition: MostLikely",
                "human_transition: DomainTakeover",
            )
        } else {
            t
        })
    });
    let e = load_err(tmp.path());
    let feedback = tmp.path().join("feedback.ron").display().to_string();
    let text = fs::read_to_string(tmp.path().join("feedback.ron")).unwrap();
    let (want_line, want_col) = text
        .lines()
        .enumerate()
        .find_map(|(i, l)| {
            l.find("DomainTakeover")
                .filter(|_| !l.trim_start().starts_with("//"))
                .map(|c| (i + 1, c + 1))
        })
        .unwrap();
    assert_eq!(
        e,
        format!(
            "{feedback}:{want_line}:{want_col}: human_transition: this domain defines no takeover \
             of its own; use `MostLikely` or `SameAsDomain`"
        )
    );
}

#[test]
fn a_domain_file_of_neither_kind_is_refused() {
    let tmp = copy_domain("av-passing", |f, t| {
        Some(if f == "domain.ron" {
            "(name: \"x\", costs: (step: 1.0, crash: 100.0))".to_string()
        } else {
            t
        })
    });
    let e = load_err(tmp.path());
    assert!(
        e.ends_with(
            "domain.ron:1:1: cannot tell which domain this is: say `kind: \"campus\"`, \
             `kind: \"av-passing\"` or `kind: \"generic\"` (a file without `kind` is a campus \
             file if it has a `map` field, an AV file if it has `locations`; this one has \
             neither)"
        ),
        "{e}"
    );
}

#[test]
fn errors_inside_domain_ron_keep_the_owner_crates_locations() {
    let tmp = copy_domain("av-passing", |f, t| {
        Some(if f == "domain.ron" {
            t.replacen("step: 1.0", "step: -1.0", 1)
        } else {
            t
        })
    });
    let e = load_err(tmp.path());
    let domain = tmp.path().join("domain.ron").display().to_string();
    assert!(e.starts_with(&format!("{domain}:")), "{e}");
    let (l, c) = position(e.lines().next().unwrap(), &domain);
    assert!(l > 1 && c > 0, "{e}");
}

/// (line, column) of `file:line:col: …`.
fn position(line: &str, file: &str) -> (usize, usize) {
    let rest = line.strip_prefix(file).unwrap().strip_prefix(':').unwrap();
    let mut parts = rest.splitn(3, ':');
    let l = parts.next().unwrap().parse().unwrap();
    let c = parts.next().unwrap().parse().unwrap();
    (l, c)
}

#[test]
fn a_misspelt_bundled_domain_gets_a_suggestion() {
    let e = DomainBundle::bundled("campsu", "kappa.ron")
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "cannot read campsu: not a bundled domain (bundled: campus, av-passing, generic) (did \
         you mean `campus`?)"
    );
    let e = DomainBundle::bundled("grid", "kappa.ron")
        .unwrap_err()
        .to_string();
    assert!(e.ends_with("(bundled: campus, av-passing, generic)"), "{e}");
}

#[test]
fn domain_ron_names_its_kind_and_older_files_without_it_still_load() {
    for (name, kind) in [("campus", "campus"), ("av-passing", "av-passing")] {
        let bundled = DomainBundle::bundled(name, "kappa.ron").unwrap();
        assert!(
            bundled.sources["domain.ron"].contains(&format!("kind: \"{kind}\"")),
            "the bundled {name} says its kind"
        );
        let older = copy_domain(name, |f, t| {
            Some(if f == "domain.ron" {
                t.lines()
                    .filter(|l| !l.trim_start().starts_with("kind:"))
                    .collect::<Vec<_>>()
                    .join("\n")
            } else {
                t
            })
        });
        let loaded = DomainBundle::load_dir(older.path()).unwrap();
        assert_eq!(loaded.domain.kind(), kind);
        assert_eq!(loaded.base_model(), bundled.base_model());
    }
}

#[test]
fn an_unknown_kind_is_refused_at_its_line_with_the_known_ones() {
    let tmp = copy_domain("campus", |f, t| {
        Some(if f == "domain.ron" {
            t.replacen("kind: \"campus\"", "kind: \"campsu\"", 1)
        } else {
            t
        })
    });
    let e = load_err(tmp.path());
    let line = fs::read_to_string(tmp.path().join("domain.ron"))
        .unwrap()
        .lines()
        .position(|l| l.contains("kind:"))
        .unwrap()
        + 1;
    assert!(
        e.contains(&format!("domain.ron:{line}:")),
        "located at the kind: {e}"
    );
    assert!(
        e.contains("unknown domain kind `campsu` (known: campus, av-passing, generic)"),
        "{e}"
    );
    assert!(e.contains("campus"), "did you mean: {e}");
}

#[test]
fn a_kind_that_is_not_the_files_is_the_loaders_located_error() {
    // The bundle reads an AV file with the campus loader when it says so: its fields are the
    // campus schema's unknown fields.
    let tmp = copy_domain("av-passing", |f, t| {
        Some(if f == "domain.ron" {
            t.replacen("kind: \"av-passing\"", "kind: \"campus\"", 1)
        } else {
            t
        })
    });
    let e = load_err(tmp.path());
    assert!(e.contains("domain.ron:"), "{e}");
    // Each loader refuses another kind's name itself.
    let text = fs::read_to_string(root().join("domains/av-passing/domain.ron"))
        .unwrap()
        .replacen("kind: \"av-passing\"", "kind: \"campus\"", 1);
    let e = AvPassing::from_ron(&text).unwrap_err().to_string();
    assert!(
        e.contains("kind `campus`: this file is read as an AV domain"),
        "{e}"
    );
}
