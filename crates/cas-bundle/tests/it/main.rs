//! Integration tests of cas-bundle: the loader's problems, each with its file and line
//! (`loader`), and the contract of docs/domain-files.md checked on every bundled domain
//! directory as the real loaders read it (`contracts`).

mod contracts;
mod loader;

use std::path::{Path, PathBuf};

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .nth(2)
        .expect("crates/cas-bundle sits two levels below the root")
        .to_path_buf()
}
