//! `cas new DIR --from campus|av|generic`: a starting domain directory and an experiment spec.

use std::path::PathBuf;

/// Arguments of `cas new`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The directory to write (new, or empty).
    pub dir: PathBuf,
    /// The bundled domain to start from: campus, av (av-passing) or generic (the toy
    /// five-state domain).
    #[arg(long)]
    pub from: String,
}

/// Writes the directory and says what to run next.
pub fn run(args: Args) -> anyhow::Result<()> {
    let written = cas_experiment::scaffold(&args.dir, &args.from)?;
    for path in &written {
        println!("wrote {}", path.display());
    }
    println!(
        "next: cas inspect {dir}, then cas experiment {spec} --quick",
        dir = args.dir.display(),
        spec = args.dir.join(cas_experiment::scaffold::SPEC_FILE).display()
    );
    Ok(())
}
