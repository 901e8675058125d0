//! The settings of a run as its caller knows them ([`RunSettings`]): cas-report reads no spec
//! or domain file, so the runner passes them in for `summary.md` and the plots' titles.

/// The settings that decided a run's results, as the runner knows them (the spec in
/// `config.ron`, the domain files in `inputs/domain/`): `summary.md` lists them, and the plots'
/// titles name the experiment and [`RunSettings::brief`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RunSettings {
    /// The experiment's name.
    pub experiment: String,
    /// The key settings in one short line for plot titles (e.g. `κ₀ kappa.ron, gated
    /// (stationary), ε 0.05`); empty when unknown.
    pub brief: String,
    /// Every setting that decides the results, as (name, value), in display order.
    pub settings: Vec<(String, String)>,
    /// `docs/experiments.md` relative to the run directory, when the run directory lies inside
    /// the repository; the notes on differences link to it.
    pub experiments_doc: Option<String>,
    /// Whether the expected cost is also shown per episode start (the AV, whose location is
    /// redrawn every episode, so the mean over trials mixes locations of different costs).
    pub cost_by_start: bool,
}

impl RunSettings {
    /// No settings known beyond the experiment's name.
    pub fn named(experiment: impl Into<String>) -> RunSettings {
        RunSettings {
            experiment: experiment.into(),
            ..RunSettings::default()
        }
    }
}
