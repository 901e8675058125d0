//! Architecture invariants of docs/ARCHITECTURE.md, checked on cargo's view of the workspace
//! (`cargo metadata`) and on the sources.

use std::fs;

use crate::workspace;

/// The allowed internal edges, one line per workspace member: the code map of
/// docs/ARCHITECTURE.md. A member may depend on the members on its line (`*`: on any); a member
/// missing here fails the test.
#[rustfmt::skip]
const LAYERING: &[(&str, &[&str])] = &[
    ("cas-ssp", &[]),
    ("cas-solver", &["cas-ssp"]),
    ("cas-explicit", &["cas-ssp"]),
    ("cas-domain", &["cas-ssp"]),
    // Through cas-domain's re-exports of cas-ssp's vocabulary.
    ("cas-autonomy", &["cas-domain"]),
    ("cas-feedback", &["cas-domain", "cas-autonomy"]),
    ("cas-compose", &["cas-domain", "cas-autonomy", "cas-feedback"]),
    ("cas-campus", &["cas-ssp", "cas-domain"]),
    ("cas-av", &["cas-ssp", "cas-domain"]),
    ("cas-generic", &["cas-domain", "cas-explicit"]),
    ("cas-agent", &["cas-domain", "cas-autonomy", "cas-feedback", "cas-compose", "cas-solver"]),
    // The façade: every layer up to the agent re-exported, and the CAS builder; not the
    // experiments or the command line, so that it stays light.
    ("cas", &["cas-ssp", "cas-solver", "cas-domain", "cas-autonomy", "cas-feedback", "cas-compose", "cas-agent"]),
    // The CSV and plot layer: its feedback events are the model's signals (cas-feedback, a
    // pure crate) plus the answers about κ; its atomic write is cas-domain's, the workspace's
    // one.
    ("cas-report", &["cas-domain", "cas-feedback"]),
    // The domain directory's owner: the kinds' loaders, the agent's vocabulary for specs;
    // nothing that runs, plots or writes run directories.
    ("cas-bundle", &["cas-domain", "cas-autonomy", "cas-feedback", "cas-compose", "cas-solver", "cas-campus", "cas-av", "cas-generic", "cas-agent"]),
    ("cas-experiment", &["cas-ssp", "cas-domain", "cas-autonomy", "cas-feedback", "cas-compose", "cas-solver", "cas-agent", "cas-bundle", "cas-report"]),
    // The operator's UI loads domains and specs through their owner (not the experiment
    // runner) and drives the agent.
    ("cas-operator", &["cas-domain", "cas-autonomy", "cas-feedback", "cas-solver", "cas-agent", "cas-bundle"]),
    ("cas-cli", &["*"]),
    // Automation: it builds and runs the `cas` binary and links none of the crates, so
    // `cargo xtask` compiles in seconds.
    ("xtask", &[]),
    // The example downstream crate: its own kind against the public API of the domain layer
    // and of the domain directory's owner, run through cas-cli's library (docs/own-kind.md).
    ("cas-example-downstream", &["cas-domain", "cas-bundle", "cas-cli"]),
    // Tests only: every crate is a dev-dependency.
    ("cas-tests", &[]),
];

/// The members `krate` may depend on (`None`: not in [`LAYERING`]).
fn allowed_internal(krate: &str) -> Option<&'static [&'static str]> {
    LAYERING
        .iter()
        .find(|(name, _)| *name == krate)
        .map(|(_, allowed)| *allowed)
}

#[test]
fn internal_edges_follow_the_layering() {
    let all = workspace::normal_dependencies();
    let mut violations = Vec::new();
    for (krate, deps) in &all {
        let allowed = allowed_internal(krate)
            .unwrap_or_else(|| panic!("crate `{krate}` is missing from the layering allow-list"));
        for dep in deps.iter().filter(|d| all.contains_key(*d)) {
            if !allowed.contains(dep) && allowed != ["*"] {
                violations.push(format!("{krate} -> {dep}"));
            }
        }
    }
    assert!(
        violations.is_empty(),
        "edges not in docs/ARCHITECTURE.md: {violations:?}"
    );
}

#[test]
fn every_allow_listed_crate_is_a_member() {
    let all = workspace::normal_dependencies();
    let stale: Vec<&str> = LAYERING
        .iter()
        .map(|(name, _)| *name)
        .filter(|name| !all.contains_key(name))
        .collect();
    assert!(stale.is_empty(), "not workspace members: {stale:?}");
}

/// Checked on everything a model crate compiles with, not only on what it declares: a
/// dependency that pulls rand in would defeat the point as surely as rand itself.
#[test]
fn model_crates_depend_on_no_numerics_or_randomness() {
    for krate in [
        "cas-ssp",
        "cas-domain",
        "cas-autonomy",
        "cas-feedback",
        "cas-compose",
        "cas-campus",
        "cas-av",
        "cas-generic",
    ] {
        let closure = workspace::normal_closure(krate);
        for forbidden in ["faer", "rayon", "rand", "rand_distr", "rand_chacha"] {
            assert!(
                !closure.contains(forbidden),
                "{krate} depends on {forbidden}"
            );
        }
    }
}

#[test]
fn no_faer_type_in_a_public_signature() {
    let mut offenders = Vec::new();
    let src = workspace::root().join("crates/cas-solver/src");
    let mut stack = vec![src];
    while let Some(dir) = stack.pop() {
        for entry in fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            let text = fs::read_to_string(&path).unwrap();
            for (i, line) in text.lines().enumerate() {
                let code = line.split("//").next().unwrap_or("").trim_start();
                let public = code.starts_with("pub ")
                    && !code.starts_with("pub(crate)")
                    && !code.starts_with("pub(super)");
                if public && (code.contains("faer::") || code.contains("Par::")) {
                    offenders.push(format!("{}:{}: {}", path.display(), i + 1, line.trim()));
                }
            }
        }
    }
    assert!(
        offenders.is_empty(),
        "faer types in public items: {offenders:#?}"
    );
}

#[test]
fn the_graph_holds_normal_dependencies_only_and_their_closure() {
    let all = workspace::normal_dependencies();
    // cas-feedback declares cas-autonomy normally and proptest for its tests only.
    assert!(all["cas-feedback"].contains(&"cas-autonomy"));
    assert!(!all["cas-feedback"].contains(&"proptest"));
    // cas-agent reaches cas-ssp only through cas-domain, and rand directly.
    assert!(!all["cas-agent"].contains(&"cas-ssp"));
    let closure = workspace::normal_closure("cas-agent");
    assert!(closure.contains("cas-ssp") && closure.contains("rand"));
    assert!(!closure.contains("proptest"));
}
