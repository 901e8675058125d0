//! `cas inspect SOURCE`: the sizes of a domain's CAS and its κ₀.

/// Arguments of `cas inspect`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A domain directory (domain.ron, levels.ron, kappa.ron, feedback.ron, cas.ron,
    /// human.ron), or an experiment (a bundled name or a spec file) whose domain to inspect.
    pub source: String,
}

/// Prints the sizes and the κ₀ histogram.
pub fn run(args: Args) -> anyhow::Result<()> {
    let bundle = cas_experiment::domain_of(&args.source)?;
    print!("{}", cas_experiment::inspect(&bundle)?);
    Ok(())
}
