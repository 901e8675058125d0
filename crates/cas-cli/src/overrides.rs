//! The budget, seed and model overrides that `cas experiment` and `cas plan` share, so a
//! planned job line means exactly what the same flags mean to `cas experiment`.

/// `--quick`, `--seed`, `--trials`, `--episodes`, `--kappa`, `--human-epsilon`,
/// `--feedback-log`, `--variant`.
#[derive(clap::Args, Debug, Clone)]
pub struct Overrides {
    /// Use the spec's small `quick` budget (CI, smoke tests).
    #[arg(long)]
    pub quick: bool,
    /// Override the base seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Override the number of trials.
    #[arg(long)]
    pub trials: Option<u32>,
    /// Override the number of episodes per trial.
    #[arg(long)]
    pub episodes: Option<u32>,
    /// Use another κ₀ file of the domain directory (e.g. kappa-authors.ron for campus).
    #[arg(long, value_name = "FILE")]
    pub kappa: Option<String>,
    /// Override the simulated human's ε from human.ron (in [0, 1]).
    #[arg(long, value_name = "EPS")]
    pub human_epsilon: Option<f64>,
    /// Warm-start every trial's agent from this feedback log (JSON lines from `cas operate`,
    /// docs/operator.md): its signals train λ̂ and its grants widen κ₀ before the first
    /// episode. Copied into the run's inputs/.
    #[arg(long, value_name = "FILE")]
    pub feedback_log: Option<std::path::PathBuf>,
    /// Of a parameter-sweep spec, run only this variant (into `OUT/<variant>/`).
    #[arg(long, value_name = "NAME")]
    pub variant: Option<String>,
}

impl Overrides {
    /// The flags again, as command-line words (for job lines).
    pub fn words(&self) -> Vec<String> {
        let mut words = Vec::new();
        if self.quick {
            words.push("--quick".to_string());
        }
        for (flag, value) in [
            ("--seed", self.seed.map(|v| v.to_string())),
            ("--trials", self.trials.map(|v| v.to_string())),
            ("--episodes", self.episodes.map(|v| v.to_string())),
            ("--kappa", self.kappa.clone()),
            ("--human-epsilon", self.human_epsilon.map(|v| v.to_string())),
            (
                "--feedback-log",
                self.feedback_log.as_ref().map(|p| {
                    // Absolute, so a job line works from any directory.
                    std::path::absolute(p)
                        .unwrap_or_else(|_| p.clone())
                        .display()
                        .to_string()
                }),
            ),
            ("--variant", self.variant.clone()),
        ] {
            if let Some(v) = value {
                words.extend([flag.to_string(), v]);
            }
        }
        words
    }
}
