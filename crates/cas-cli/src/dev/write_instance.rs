//! `cas dev write-instance --model grid|random --states N --name NAME --out DIR`: one generated
//! instance of `cargo xtask bench-peers` as `DIR/NAME.{tra,lab,trew}` (goal label `goal`).

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context as _, bail};
use cas_ssp::Ssp;
use cas_ssp::generate::{GridWorld, RandomMdp};

/// The generated instance families.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum Model {
    /// `GridWorld::square(N)`: a square grid of about N cells, slip 0.1.
    Grid,
    /// `RandomMdp::generate(N, 4, 4, SEED)`.
    Random,
}

/// Arguments of `cas dev write-instance`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The instance family.
    #[arg(long, value_enum)]
    model: Model,
    /// The requested number of states.
    #[arg(long)]
    states: usize,
    /// The seed of a random MDP (ignored for a grid).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The file stem: writes NAME.tra, NAME.lab and NAME.trew.
    #[arg(long)]
    name: String,
    /// The directory to write into (created if needed).
    #[arg(long)]
    out: PathBuf,
    /// Keep the three files if they all exist (still reports the instance's initial state).
    #[arg(long)]
    reuse: bool,
}

/// Writes (or reuses) the files and prints `{"tra", "lab", "trew", "initial", "reused",
/// "n_states", "n_choices", "n_transitions", "seconds"}` (the counts and time only when written).
pub fn run(args: Args) -> anyhow::Result<()> {
    let model: Box<dyn Ssp> = match args.model {
        Model::Grid => Box::new(GridWorld::square(args.states)),
        Model::Random => {
            if args.states < 2 {
                bail!("--states must be at least 2 for a random MDP (a start and a goal)");
            }
            Box::new(RandomMdp::generate(args.states, 4, 4, args.seed))
        }
    };
    if args.name.is_empty() || args.name.contains(['/', '\\']) {
        bail!("--name {:?} must be a plain file stem", args.name);
    }
    let file = |ext: &str| args.out.join(format!("{}.{ext}", args.name));
    let (tra, lab, trew) = (file("tra"), file("lab"), file("trew"));
    let mut report = serde_json::json!({
        "tra": path_str(&tra)?,
        "lab": path_str(&lab)?,
        "trew": path_str(&trew)?,
        "initial": model.initial_state().index(),
    });
    if args.reuse && tra.is_file() && lab.is_file() && trew.is_file() {
        report["reused"] = true.into();
    } else {
        std::fs::create_dir_all(&args.out)
            .with_context(|| format!("cannot create {}", args.out.display()))?;
        let t = Instant::now();
        let summary = cas_explicit::write_summary(model.as_ref(), &tra, &lab, &trew, "goal")
            .with_context(|| format!("writing {}", args.name))?;
        report["reused"] = false.into();
        report["n_states"] = summary.n_states.into();
        report["n_choices"] = summary.n_choices.into();
        report["n_transitions"] = summary.n_transitions.into();
        report["seconds"] = t.elapsed().as_secs_f64().into();
    }
    println!("{report}");
    Ok(())
}

fn path_str(p: &Path) -> anyhow::Result<&str> {
    p.to_str()
        .with_context(|| format!("{} is not valid UTF-8", p.display()))
}
