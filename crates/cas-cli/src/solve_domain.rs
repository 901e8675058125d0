//! `cas solve DIR`: compose a domain's CAS and solve it.
//!
//! The explicit-file solve (`cas solve MODEL.tra --labels … --costs …`) lives in `solve.rs`;
//! this module is the domain half, called for a path that is a directory, a bundled
//! experiment's name or a spec file.

use std::path::Path;

use cas_experiment::Lambda;
use cas_solver::{Envelope, Method, SolverConfig};

/// λ for a domain-directory solve, as a command-line value.
#[derive(clap::ValueEnum, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LambdaArg {
    /// λ = ½ everywhere, with κ₀ (the agent before learning).
    #[default]
    Uniform,
    /// λᴴ with κᴴ (the simulated human's truth).
    Truth,
}

/// How to solve a domain directory.
#[derive(Clone, Debug, PartialEq)]
pub struct DomainSolve {
    /// λ (and κ).
    pub lambda: LambdaArg,
    /// The method.
    pub method: Method,
    /// The precision.
    pub precision: f64,
    /// Which states to solve.
    pub envelope: Envelope,
    /// Threads of the solver's pool (default: one per core).
    pub threads: Option<usize>,
}

/// Composes the CAS of the domain `dir` names (a directory, or an experiment's domain) and
/// solves it; prints one JSON object
/// (initial_value, n_states, n_choices, n_transitions, method, iterations, precision_bound,
/// build_seconds, solve_seconds, envelope, solved_states, work_states).
pub fn run(dir: &Path, opts: &DomainSolve) -> anyhow::Result<()> {
    let bundle = cas_experiment::domain_of(&dir.to_string_lossy())?;
    let lambda = match opts.lambda {
        LambdaArg::Uniform => Lambda::Uniform,
        LambdaArg::Truth => Lambda::Truth,
    };
    let cfg = SolverConfig {
        envelope: opts.envelope,
        ..SolverConfig::new(opts.method, opts.precision)
    };
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = opts.threads {
        anyhow::ensure!(n >= 1, "--threads must be at least 1");
        pool = pool.num_threads(n);
    }
    let pool = pool.build()?;
    let report = pool.install(|| cas_experiment::solve_domain(&bundle, lambda, &cfg))?;
    println!("{}", serde_json::to_string(&report)?);
    Ok(())
}
