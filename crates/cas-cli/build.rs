//! Records where the `cas` binary comes from, fixed at build time: the git revision and dirty
//! flag of the checkout (none outside one), the compiler (`$RUSTC -V`), the target triple, the
//! profile and the enabled features, as `CAS_BUILD_*` environment variables of the crate
//! (read by `src/provenance.rs`; `cas --version` and every `manifest.json` report them).

#[path = "build/git.rs"]
mod git;

use std::env;
use std::path::{Path, PathBuf};
use std::process::Command;

fn main() {
    let manifest_dir = PathBuf::from(env::var_os("CARGO_MANIFEST_DIR").expect("set by cargo"));
    // crates/cas-cli → the workspace root.
    let workspace = manifest_dir
        .parent()
        .and_then(Path::parent)
        .expect("cas-cli lives in crates/ of the workspace");
    let state = git::git_state(workspace);
    let (revision, dirty) = match &state {
        Some(s) => (s.revision.clone(), s.dirty.to_string()),
        None => (String::new(), String::new()),
    };
    // Rerun on a commit, checkout, `git add` (the watched git files) and on any change to the
    // sources (which can make the tree dirty or clean). Paths inside the workspace are given
    // relative to this package: cargo keys build-script runs by the package's path relative to
    // its workspace, so two checkouts sharing one target directory share this run, and only
    // relative paths make cargo compare the files of the checkout being built.
    let up = Path::new("../..");
    let relative = |p: &Path| match p.strip_prefix(workspace) {
        Ok(inside) => up.join(inside),
        Err(_) => p.to_path_buf(),
    };
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=build/git.rs");
    for src in git::SOURCES {
        if workspace.join(src).exists() {
            println!("cargo:rerun-if-changed={}", up.join(src).display());
        }
    }
    if let Some(s) = &state {
        for p in &s.watch {
            println!("cargo:rerun-if-changed={}", relative(p).display());
        }
    }
    let rustc = env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
    let rustc_version = Command::new(&rustc)
        .arg("-V")
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_default();
    let mut features: Vec<String> = env::vars()
        .filter_map(|(k, _)| k.strip_prefix("CARGO_FEATURE_").map(str::to_string))
        .map(|f| f.to_lowercase().replace('_', "-"))
        .collect();
    features.sort();
    let var = |k: &str| env::var(k).unwrap_or_default();
    for (key, value) in [
        ("CAS_BUILD_REVISION", revision),
        ("CAS_BUILD_DIRTY", dirty),
        ("CAS_BUILD_RUSTC", rustc_version),
        ("CAS_BUILD_TARGET", var("TARGET")),
        ("CAS_BUILD_PROFILE", var("PROFILE")),
        ("CAS_BUILD_FEATURES", features.join(",")),
    ] {
        // One line each (cargo's format); none of these contains a newline.
        println!("cargo:rustc-env={key}={}", value.replace('\n', " "));
    }
}
