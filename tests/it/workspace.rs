//! The workspace as cargo sees it: `cargo metadata`, read once per test run and shared by the
//! architecture and dependency checks, so that no test parses a manifest by hand.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use serde_json::Value;

/// The workspace root (the parent of `tests/`).
pub(crate) fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ sits in the workspace root")
        .to_path_buf()
}

/// `cargo metadata` with the resolved graph (offline and locked: the lock file is the graph
/// every build uses), run once.
pub(crate) fn metadata() -> &'static Value {
    static METADATA: OnceLock<Value> = OnceLock::new();
    METADATA.get_or_init(|| {
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
        let out = Command::new(cargo)
            .args(["metadata", "--format-version", "1", "--offline", "--locked"])
            .current_dir(root())
            .output()
            .expect("cargo metadata runs");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).expect("cargo metadata prints JSON")
    })
}

/// The packages of the workspace's members (not their dependencies), in cargo's order.
pub(crate) fn members() -> Vec<&'static Value> {
    let meta = metadata();
    let ids: BTreeSet<&str> = meta["workspace_members"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(Value::as_str)
        .collect();
    meta["packages"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| ids.contains(p["id"].as_str().unwrap()))
        .collect()
}

/// Every member by package name, with the package names of its normal dependencies (not dev-
/// or build-dependencies; target-specific ones included), as its manifest declares them.
pub(crate) fn normal_dependencies() -> BTreeMap<&'static str, Vec<&'static str>> {
    members()
        .into_iter()
        .map(|p| {
            let deps = p["dependencies"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|d| d["kind"].is_null())
                .map(|d| d["name"].as_str().unwrap())
                .collect();
            (p["name"].as_str().unwrap(), deps)
        })
        .collect()
}

/// The package names of everything member `name` compiles with as a library user would: its
/// normal dependencies, theirs, and so on, in the resolved graph (features unified as in a
/// workspace build, so this errs on the side of more).
pub(crate) fn normal_closure(name: &str) -> BTreeSet<&'static str> {
    let meta = metadata();
    let packages = meta["packages"].as_array().unwrap();
    let name_of: BTreeMap<&str, &str> = packages
        .iter()
        .map(|p| (p["id"].as_str().unwrap(), p["name"].as_str().unwrap()))
        .collect();
    let nodes: BTreeMap<&str, &Value> = meta["resolve"]["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| (n["id"].as_str().unwrap(), n))
        .collect();
    let start = members()
        .into_iter()
        .find(|p| p["name"] == name)
        .unwrap_or_else(|| panic!("`{name}` is not a workspace member"));
    let mut seen: BTreeSet<&str> = BTreeSet::new();
    let mut stack = vec![start["id"].as_str().unwrap()];
    while let Some(id) = stack.pop() {
        for dep in nodes[id]["deps"].as_array().unwrap() {
            let normal = dep["dep_kinds"]
                .as_array()
                .unwrap()
                .iter()
                .any(|k| k["kind"].is_null());
            let pkg = dep["pkg"].as_str().unwrap();
            if normal && seen.insert(pkg) {
                stack.push(pkg);
            }
        }
    }
    seen.into_iter().map(|id| name_of[id]).collect()
}
