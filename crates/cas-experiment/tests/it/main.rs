//! Integration tests of cas-experiment: quick-budget runs into temporary
//! directories (every file, determinism across thread counts, summaries).

mod runs;
mod sweep;
mod warm;

use std::path::{Path, PathBuf};

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .nth(2)
        .expect("crates/cas-experiment sits two levels below the root")
        .to_path_buf()
}
