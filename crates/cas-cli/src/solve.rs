//! `cas solve MODEL.tra --labels MODEL.lab [--costs MODEL.trew]`: solve an explicit model
//! (Storm's / PRISM's `.tra`/`.lab`/`.trew` files) and print one JSON object.
//!
//! The directory half of `cas solve` is `solve_domain.rs`; `main` picks this one for a path
//! that is not a directory.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, ensure};
use cas_explicit::ExplicitMdp;
use cas_solver::{Envelope, Method, SolveError, SolverConfig, SparseSsp, Unreachable};

/// How to solve an explicit model.
#[derive(Clone, Debug, PartialEq)]
pub struct ExplicitSolve {
    /// The `.lab` file.
    pub labels: PathBuf,
    /// The `.trew` file; without it every choice costs 1 (expected steps).
    pub costs: Option<PathBuf>,
    /// The label of the goal states.
    pub goal_label: String,
    /// The method.
    pub method: Method,
    /// The requested absolute precision.
    pub precision: f64,
    /// Which states to solve.
    pub envelope: Envelope,
    /// Threads of the solver's pool (default: one per core).
    pub threads: Option<usize>,
    /// Where to write one value per state, one per line, in state order.
    pub values_out: Option<PathBuf>,
    /// What to do with states that cannot reach the goal with probability 1.
    pub unreachable: Unreachable,
}

/// Reads, compiles and solves `tra` with `opts`; prints one JSON object with initial_value,
/// n_states, n_choices, n_transitions (of the compiled model: goal states have no rows),
/// file_choices, file_transitions (as in the `.tra` file, Storm's statistics), method,
/// iterations, precision_bound, build_seconds (parse + compile), solve_seconds, envelope,
/// solved_states (states with a value; the others are NaN, written as `NaN` by
/// `--values-out`) and work_states (states the method iterated). Infinite
/// numbers (an unreachable goal under `--unreachable infinite`, an unprovable bound) are
/// printed as `null`.
pub fn run(tra: &Path, opts: &ExplicitSolve) -> anyhow::Result<()> {
    ensure!(
        opts.precision.is_finite() && opts.precision > 0.0,
        "--precision must be a positive number, got {}",
        opts.precision
    );
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = opts.threads {
        ensure!(n >= 1, "--threads must be at least 1");
        pool = pool.num_threads(n);
    }
    let pool = pool
        .build()
        .context("cannot start the solver's thread pool")?;
    let threads = pool.current_num_threads();

    let (report, values) = pool.install(|| -> anyhow::Result<_> {
        let t0 = Instant::now();
        let mdp = ExplicitMdp::read(tra, &opts.labels, opts.costs.as_deref(), &opts.goal_label)
            .context("cannot read the model")?;
        let model = SparseSsp::compile(&mdp).context("the model is not a valid SSP")?;
        let build_seconds = t0.elapsed().as_secs_f64();
        let cfg = SolverConfig {
            unreachable: opts.unreachable,
            envelope: opts.envelope,
            ..SolverConfig::new(opts.method, opts.precision)
        };
        let t1 = Instant::now();
        let sol = match cas_solver::solve(&model, &cfg) {
            Ok(sol) => sol,
            Err(e @ SolveError::GoalUnreachable { .. }) => {
                return Err(anyhow::Error::new(e)
                    .context("the model cannot be solved (or pass --unreachable infinite)"));
            }
            Err(e) => return Err(anyhow::Error::new(e).context("the solve failed")),
        };
        let solve_seconds = t1.elapsed().as_secs_f64();
        let report = serde_json::json!({
            "model": tra.display().to_string(),
            "initial_state": model.initial_state().index(),
            "initial_value": sol.value(model.initial_state()),
            "n_states": model.n_states(),
            "n_choices": model.n_rows(),
            "n_transitions": model.n_transitions(),
            "file_choices": mdp.n_choices(),
            "file_transitions": mdp.n_transitions(),
            "method": sol.method.name(),
            "iterations": sol.iterations,
            "precision_bound": sol.precision_bound,
            "threads": threads,
            "build_seconds": build_seconds,
            "solve_seconds": solve_seconds,
            "envelope": opts.envelope.name(),
            "solved_states": sol.envelope.as_ref().map_or(model.n_states(), |e| {
                e.iter().filter(|&&b| b).count()
            }),
            "work_states": sol.stats.quotient_states,
        });
        Ok((report, sol.values))
    })?;
    if let Some(path) = &opts.values_out {
        write_values(path, &values)
            .with_context(|| format!("cannot write the values to {}", path.display()))?;
    }
    println!("{}", serde_json::to_string(&report)?);
    Ok(())
}

/// Writes one value per line (Rust's shortest round-trip form; `inf` for +∞) atomically
/// ([`cas_report::write_atomic_with`]), so readers never see half a file.
fn write_values(path: &Path, values: &[f64]) -> anyhow::Result<()> {
    cas_report::write_atomic_with(path, |out| {
        for v in values {
            writeln!(out, "{v}")?;
        }
        Ok(())
    })
    .map_err(|(p, e)| anyhow::anyhow!("{}: {e}", p.display()))
}
