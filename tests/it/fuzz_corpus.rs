//! The fuzz corpus (`fuzz/corpus/<target>/`, docs/reliability.md) replayed through the fuzz
//! targets' own checks, so every input libFuzzer kept (each crash found included) stays free of
//! panics and unlocated errors in every `cargo test`, without libFuzzer or nightly. This also
//! keeps `fuzz/src/lib.rs` compiling with the workspace.

use std::fs;
use std::path::Path;

#[path = "../../fuzz/src/lib.rs"]
#[allow(dead_code)]
mod checks;

/// Runs `check` on every file of `fuzz/corpus/<target>/`; returns how many there were.
fn replay(target: &str, check: impl Fn(&[u8])) -> usize {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fuzz/corpus")
        .join(target);
    let mut n = 0;
    for entry in fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.unwrap().path();
        let data = fs::read(&path).unwrap();
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| check(&data)));
        assert!(outcome.is_ok(), "{} fails its check", path.display());
        n += 1;
    }
    n
}

#[test]
fn the_explicit_corpus_passes() {
    assert!(replay("explicit", checks::explicit) > 0);
}

#[test]
fn the_spec_corpus_passes() {
    assert!(replay("spec", checks::spec) > 0);
}

#[test]
fn the_per_file_corpora_pass() {
    for file in ["kappa", "feedback", "human", "cas"] {
        let name = format!("{file}.ron");
        assert!(replay(file, |d| checks::loader(&name, d)) > 0, "{file}");
    }
}

#[test]
fn the_domain_and_levels_corpora_pass() {
    use checks::Companions::{Av, Campus};
    assert!(
        replay("campus_domain", |d| checks::bundle_with(
            Campus,
            "domain.ron",
            d
        )) > 0
    );
    assert!(replay("av_domain", |d| checks::bundle_with(Av, "domain.ron", d)) > 0);
    assert!(
        replay("generic_domain", |d| checks::bundle_with(
            checks::Companions::Generic,
            "domain.ron",
            d
        )) > 0
    );
    assert!(
        replay("levels", |d| {
            checks::bundle_with(Campus, "levels.ron", d);
            checks::bundle_with(Av, "levels.ron", d);
        }) > 0
    );
}
