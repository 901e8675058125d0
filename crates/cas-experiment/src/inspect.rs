//! `cas inspect DIR` and `cas solve DIR`: one CAS composed from a domain directory.

use std::fmt::{self, Write as _};
use std::time::Instant;

use cas_autonomy::AutonomyProfile;
use cas_compose::{Cas, CasSizes};
use cas_feedback::FeedbackProfile;
use cas_solver::{SolverConfig, SparseSsp, solve};
use cas_ssp::Ssp;
use serde::Serialize;

use cas_bundle::bundle::DomainBundle;

/// Which λ (and κ) a one-off composition uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lambda {
    /// λ = ½ everywhere with κ₀: the agent before it has learnt anything.
    Uniform,
    /// λᴴ with κᴴ: the simulated human's truth (the competence's CAS).
    Truth,
}

impl Lambda {
    /// `uniform` or `truth`.
    pub fn name(self) -> &'static str {
        match self {
            Lambda::Uniform => "uniform",
            Lambda::Truth => "truth",
        }
    }
}

/// Why a composition or solve failed.
#[derive(Debug, thiserror::Error)]
pub enum ComposeSolveError {
    /// The parts do not fit (a bug if the bundle loaded).
    #[error("cannot compose the CAS: {0}")]
    Compose(#[from] cas_compose::ComposeError),
    /// λᴴ or κᴴ could not be built for the model.
    #[error("cannot build the human's truth for the model: {0}")]
    Truth(#[from] cas_feedback::FeedbackError),
    /// The composed model is not a valid SSP.
    #[error("cannot compile the CAS: {0}")]
    Compile(#[from] cas_solver::CompileError),
    /// The solver failed.
    #[error("cannot solve the CAS: {0}")]
    Solve(#[from] cas_solver::SolveError),
}

/// The profiles a composition uses.
struct Profiles {
    kappa: AutonomyProfile,
    feedback: FeedbackProfile,
}

fn profiles(bundle: &DomainBundle, lambda: Lambda) -> Result<Profiles, ComposeSolveError> {
    let dm = bundle.base_model();
    let levels = bundle.levels();
    Ok(match lambda {
        Lambda::Uniform => Profiles {
            kappa: bundle.kappa0(dm),
            feedback: FeedbackProfile::uniform(dm, levels),
        },
        Lambda::Truth => Profiles {
            kappa: bundle.truth.kappa_profile(dm, levels)?,
            feedback: bundle.truth.profile(dm, levels)?,
        },
    })
}

fn compose<'a>(bundle: &'a DomainBundle, p: &'a Profiles) -> Result<Cas<'a>, ComposeSolveError> {
    Ok(Cas::new(
        bundle.world(bundle.base_model()),
        &p.kappa,
        &p.feedback,
    )?)
}

/// What `cas inspect` prints.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Inspection {
    /// `campus` or `av-passing`.
    pub kind: &'static str,
    /// The domain model's name.
    pub name: String,
    /// The start state's name (the file's default task).
    pub start: String,
    /// The goal states' names.
    pub goals: Vec<String>,
    /// The level names, in order, with their modes.
    pub levels: Vec<(String, String)>,
    /// The sizes of the CAS composed with κ₀ and uniform λ.
    pub sizes: CasSizes,
    /// κ₀: (level set, number of (s, a) pairs), by level set.
    pub kappa0: Vec<(String, usize)>,
}

/// Composes the CAS of `bundle` with κ₀ and uniform λ, and measures it.
///
/// # Errors
/// Only if the parts do not fit (they do for any loaded bundle).
pub fn inspect(bundle: &DomainBundle) -> Result<Inspection, ComposeSolveError> {
    let p = profiles(bundle, Lambda::Uniform)?;
    let cas = compose(bundle, &p)?;
    let dm = bundle.base_model();
    let levels = bundle.levels();
    Ok(Inspection {
        kind: bundle.domain.kind(),
        name: dm.name().to_string(),
        start: dm.state_name(dm.initial_state()).to_string(),
        goals: dm
            .goals()
            .into_iter()
            .map(|g| dm.state_name(g).to_string())
            .collect(),
        levels: levels
            .iter()
            .map(|l| (levels.name(l).to_string(), levels.mode(l).to_string()))
            .collect(),
        sizes: cas.sizes(),
        kappa0: p
            .kappa
            .histogram()
            .into_iter()
            .map(|(set, n)| (levels.display_set(set), n))
            .collect(),
    })
}

impl fmt::Display for Inspection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = &self.sizes;
        let mut out = String::new();
        let _ = writeln!(out, "domain: {} ({})", self.name, self.kind);
        let _ = writeln!(out, "start: {}", self.start);
        let _ = writeln!(out, "goals: {}", self.goals.join(", "));
        let levels: Vec<String> = self
            .levels
            .iter()
            .enumerate()
            .map(|(i, (n, m))| format!("{i}: {n} ({m})"))
            .collect();
        let _ = writeln!(out, "levels: {}", levels.join(", "));
        let _ = writeln!(out, "CAS with κ₀ and uniform λ:");
        let _ = writeln!(out, "  |S| = {}", s.n_domain_states);
        let _ = writeln!(out, "  |A| = {}", s.n_domain_actions);
        let _ = writeln!(out, "  |L| = {}", s.n_levels);
        let _ = writeln!(out, "  |S̄| = {}", s.n_states);
        let _ = writeln!(out, "  rows = {}", s.n_rows);
        let _ = writeln!(out, "  non-zeros = {}", s.n_transitions);
        let total: usize = self.kappa0.iter().map(|x| x.1).sum();
        let _ = writeln!(out, "κ₀ histogram ({total} (s, a) pairs):");
        let width = self.kappa0.iter().map(|x| x.0.len()).max().unwrap_or(0);
        for (set, n) in &self.kappa0 {
            let _ = writeln!(out, "  {set:<width$}  {n}");
        }
        f.write_str(&out)
    }
}

/// What `cas solve DIR` prints (the same object as the explicit-file solve).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SolveReport {
    /// V̄(s̄₀).
    pub initial_value: f64,
    /// |S̄|.
    pub n_states: usize,
    /// Allowed (s̄, ā) rows.
    pub n_choices: usize,
    /// Stored transitions.
    pub n_transitions: usize,
    /// The method's name.
    pub method: String,
    /// Sweeps or improvement steps.
    pub iterations: u64,
    /// The proven bound on the error of the values.
    pub precision_bound: f64,
    /// Seconds to compose and compile the model.
    pub build_seconds: f64,
    /// Seconds to solve it.
    pub solve_seconds: f64,
    /// The envelope (`all`, `reachable` or `greedy`).
    pub envelope: String,
    /// States with a solved value: every state, or those `Solution::envelope` marks.
    pub solved_states: usize,
    /// States of the reduced model the method iterated (under `greedy`: the expanded ones).
    pub work_states: usize,
}

/// Composes the CAS of `bundle` with `lambda` and solves it with `cfg` on the current rayon
/// pool.
///
/// # Errors
/// [`ComposeSolveError`].
pub fn solve_domain(
    bundle: &DomainBundle,
    lambda: Lambda,
    cfg: &SolverConfig,
) -> Result<SolveReport, ComposeSolveError> {
    let t0 = Instant::now();
    let p = profiles(bundle, lambda)?;
    let cas = compose(bundle, &p)?;
    let model = SparseSsp::compile(&cas)?;
    let build_seconds = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let sol = solve(&model, cfg)?;
    let solve_seconds = t1.elapsed().as_secs_f64();
    Ok(SolveReport {
        initial_value: sol.value(model.initial_state()),
        n_states: model.n_states(),
        n_choices: model.n_rows(),
        n_transitions: model.n_transitions(),
        method: sol.method.name().to_string(),
        iterations: sol.iterations,
        precision_bound: sol.precision_bound,
        build_seconds,
        solve_seconds,
        envelope: cfg.envelope.name().to_string(),
        solved_states: sol
            .envelope
            .as_ref()
            .map_or(model.n_states(), |e| e.iter().filter(|&&b| b).count()),
        work_states: sol.stats.quotient_states,
    })
}
