//! The rayon pool of a command: only the binary chooses its size (`--threads`); the libraries
//! run in whatever pool they are called in.

/// Runs `f` in a rayon pool of `threads` threads (`None`: rayon's default, one per core or
/// `RAYON_NUM_THREADS`).
///
/// # Errors
/// The pool cannot be started.
pub fn install<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> anyhow::Result<T> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        builder = builder.num_threads(n);
    }
    let pool = builder
        .build()
        .map_err(|e| anyhow::anyhow!("cannot start {} threads: {e}", threads.unwrap_or(0)))?;
    Ok(pool.install(f))
}
