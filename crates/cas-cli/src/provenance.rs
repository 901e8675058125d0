//! Where this binary comes from, as `build.rs` recorded it at build time: `cas --version` prints
//! it and every run's `manifest.json` records it ([`provenance`]). For a downstream binary
//! ([`crate::main_with`]) that is the cas-cli build it links, plus the kinds it registered.

use std::sync::LazyLock;

use cas_experiment::{GitInfo, Provenance};

/// [`short_version`], for clap (which takes `&'static str`).
pub static SHORT_VERSION: LazyLock<String> = LazyLock::new(short_version);
/// [`long_version`], for clap.
pub static LONG_VERSION: LazyLock<String> = LazyLock::new(long_version);

const REVISION: &str = env!("CAS_BUILD_REVISION");
const DIRTY: &str = env!("CAS_BUILD_DIRTY");
const RUSTC: &str = env!("CAS_BUILD_RUSTC");
const TARGET: &str = env!("CAS_BUILD_TARGET");
const PROFILE: &str = env!("CAS_BUILD_PROFILE");
const FEATURES: &str = env!("CAS_BUILD_FEATURES");

fn known(s: &'static str) -> Option<String> {
    (!s.is_empty()).then(|| s.to_string())
}

/// The provenance for the run options (and so for `manifest.json`).
pub fn provenance() -> Provenance {
    Provenance {
        version: Some(env!("CARGO_PKG_VERSION").to_string()),
        git: known(REVISION).map(|revision| GitInfo {
            revision,
            dirty: DIRTY == "true",
        }),
        rustc: known(RUSTC),
        target: known(TARGET),
        profile: known(PROFILE),
        features: FEATURES
            .split(',')
            .filter(|f| !f.is_empty())
            .map(str::to_string)
            .collect(),
        registered_kinds: registered_kinds(),
    }
}

/// The domain kinds registered at run time (a downstream binary's), in registration order.
fn registered_kinds() -> Vec<String> {
    cas_experiment::domain::kinds()
        .into_iter()
        .filter(|k| !cas_experiment::domain::is_built_in(k.name))
        .map(|k| k.name.to_string())
        .collect()
}

/// The line `--version` of a downstream binary ends with, naming the kinds it registered and
/// what the lines above it describe; `None` for plain `cas`.
pub fn registered_line() -> Option<String> {
    let kinds = registered_kinds();
    (!kinds.is_empty()).then(|| {
        format!(
            "registered kinds: {} (added by this binary; the lines above describe the cas-cli \
             build it links, not the crate that registered them)",
            kinds.join(", ")
        )
    })
}

/// `cas -V`: the version and the revision.
fn short_version() -> String {
    let p = provenance();
    match &p.git {
        Some(g) => format!(
            "{} ({}{})",
            env!("CARGO_PKG_VERSION"),
            &g.revision[..g.revision.len().min(12)],
            if g.dirty { ", dirty" } else { "" }
        ),
        None => format!("{} (revision unknown)", env!("CARGO_PKG_VERSION")),
    }
}

/// `cas --version`: the version, then one `key: value` line per item of the provenance.
fn long_version() -> String {
    let p = provenance();
    let or_unknown = |s: &Option<String>| s.clone().unwrap_or_else(|| "unknown".to_string());
    let revision = match &p.git {
        Some(g) if g.dirty => format!("{} (dirty: uncommitted changes to the sources)", g.revision),
        Some(g) => g.revision.clone(),
        None => "unknown (not built in a git checkout)".to_string(),
    };
    let features = if p.features.is_empty() {
        "none".to_string()
    } else {
        p.features.join(", ")
    };
    format!(
        "{}\nrevision: {revision}\nrustc: {}\ntarget: {}\nprofile: {}\nfeatures: {features}",
        env!("CARGO_PKG_VERSION"),
        or_unknown(&p.rustc),
        or_unknown(&p.target),
        or_unknown(&p.profile),
    )
}
