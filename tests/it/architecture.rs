//! Architecture invariants of docs/ARCHITECTURE.md, checked on the manifests and sources.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ sits in the workspace root")
        .to_path_buf()
}

/// The names in a manifest's `[dependencies]` table (not dev- or build-dependencies).
fn normal_dependencies(manifest: &str) -> Vec<String> {
    let mut deps = Vec::new();
    let mut in_deps = false;
    for line in manifest.lines() {
        let line = line.trim();
        if line.starts_with('[') {
            in_deps = line == "[dependencies]";
            continue;
        }
        if in_deps && !line.is_empty() && !line.starts_with('#') {
            let name = line.split(['=', '.', ' ']).next().unwrap_or("").trim();
            if !name.is_empty() {
                deps.push(name.to_string());
            }
        }
    }
    deps
}

/// The example crates outside crates/: (directory, package name).
const EXAMPLES: [(&str, &str); 1] = [("examples/downstream-kind", "cas-example-downstream")];

/// Every crate under crates/, xtask and the example crates, with its normal dependencies.
fn crates() -> BTreeMap<String, Vec<String>> {
    let mut out = BTreeMap::new();
    let dirs = fs::read_dir(workspace_root().join("crates"))
        .unwrap()
        .map(|e| {
            let dir = e.unwrap().path();
            let name = dir.file_name().unwrap().to_string_lossy().into_owned();
            (dir, name)
        })
        .chain([(workspace_root().join("xtask"), "xtask".to_string())])
        .chain(
            EXAMPLES
                .iter()
                .map(|(dir, name)| (workspace_root().join(dir), name.to_string())),
        );
    for (dir, name) in dirs {
        let manifest = fs::read_to_string(dir.join("Cargo.toml")).unwrap();
        assert!(
            manifest.contains(&format!("name = \"{name}\"")),
            "{} is not the package {name}",
            dir.display()
        );
        out.insert(name, normal_dependencies(&manifest));
    }
    out
}

/// The allowed internal edges: the code map of docs/ARCHITECTURE.md.
fn allowed_internal(krate: &str) -> Option<&'static [&'static str]> {
    Some(match krate {
        "cas-ssp" => &[],
        "cas-solver" | "cas-explicit" | "cas-domain" => &["cas-ssp"],
        // Through cas-domain's re-exports of cas-ssp's vocabulary.
        "cas-autonomy" => &["cas-domain"],
        "cas-feedback" => &["cas-domain", "cas-autonomy"],
        "cas-compose" => &["cas-domain", "cas-autonomy", "cas-feedback"],
        "cas-campus" | "cas-av" => &["cas-ssp", "cas-domain"],
        "cas-generic" => &["cas-domain"],
        "cas-agent" => &[
            "cas-domain",
            "cas-autonomy",
            "cas-feedback",
            "cas-compose",
            "cas-solver",
        ],
        // The façade: every layer up to the agent re-exported, and the CAS builder; not the
        // experiments or the command line, so that it stays light.
        "cas" => &[
            "cas-ssp",
            "cas-solver",
            "cas-domain",
            "cas-autonomy",
            "cas-feedback",
            "cas-compose",
            "cas-agent",
        ],
        // Its atomic write is cas-domain's, the workspace's one.
        "cas-report" => &["cas-domain"],
        // The domain directory's owner: the kinds' loaders, the agent's vocabulary for specs;
        // nothing that runs, plots or writes run directories.
        "cas-bundle" => &[
            "cas-domain",
            "cas-autonomy",
            "cas-feedback",
            "cas-compose",
            "cas-solver",
            "cas-campus",
            "cas-av",
            "cas-generic",
            "cas-agent",
        ],
        "cas-experiment" => &[
            "cas-ssp",
            "cas-domain",
            "cas-autonomy",
            "cas-feedback",
            "cas-compose",
            "cas-solver",
            "cas-agent",
            "cas-bundle",
            "cas-report",
        ],
        // The operator's UI loads domains and specs through their owner (not the experiment
        // runner) and drives the agent.
        "cas-operator" => &[
            "cas-domain",
            "cas-autonomy",
            "cas-feedback",
            "cas-solver",
            "cas-agent",
            "cas-bundle",
        ],
        // Automation: it builds and runs the `cas` binary and links none of the crates, so
        // `cargo xtask` compiles in seconds.
        "xtask" => &[],
        // The example downstream crate: its own kind against the public API of the domain
        // layer and of the domain directory's owner, run through cas-cli's library
        // (docs/own-kind.md).
        "cas-example-downstream" => &["cas-domain", "cas-bundle", "cas-cli"],
        "cas-cli" => return None,
        _ => return None,
    })
}

#[test]
fn internal_edges_follow_the_layering() {
    let all = crates();
    let mut violations = Vec::new();
    for (krate, deps) in &all {
        let Some(allowed) = allowed_internal(krate) else {
            assert!(
                krate == "cas-cli",
                "crate `{krate}` is missing from the layering allow-list"
            );
            continue;
        };
        for dep in deps.iter().filter(|d| all.contains_key(*d)) {
            if !allowed.contains(&dep.as_str()) {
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
fn model_crates_depend_on_no_numerics_or_randomness() {
    let all = crates();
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
        let deps = &all[krate];
        for forbidden in ["faer", "rayon", "rand", "rand_distr", "rand_chacha"] {
            assert!(
                !deps.iter().any(|d| d == forbidden),
                "{krate} depends on {forbidden}"
            );
        }
    }
}

#[test]
fn no_faer_type_in_a_public_signature() {
    let mut offenders = Vec::new();
    let src = workspace_root().join("crates/cas-solver/src");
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
fn the_manifest_parser_sees_dependencies() {
    let deps = normal_dependencies(
        "[package]\nname = \"x\"\n[dependencies]\na.workspace = true\nb = { workspace = true }\n# c\n[dev-dependencies]\nd = \"1\"\n",
    );
    assert_eq!(deps, vec!["a", "b"]);
}
