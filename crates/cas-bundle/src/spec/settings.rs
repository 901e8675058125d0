//! The parts of an experiment spec: sweep settings, the exploration rule, χ's basis, the
//! solver, the `--quick` budget and the paper reference.

use cas_solver::{Method, SolverConfig};
use serde::{Deserialize, Serialize};

/// One run of a parameter sweep: a name and the settings it changes in the base spec.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepVariant {
    /// The variant's name: its run directory, and the suffix of its experiment name.
    pub name: String,
    /// The changes, applied in order to the base spec (an empty list runs the base spec).
    pub set: Vec<Setting>,
}

/// One change a sweep variant makes to the base spec.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Setting {
    /// Another κ₀ rules file of the domain directory (`kappa`).
    Kappa(String),
    /// The simulated human's ε (`human_epsilon`), in [0, 1].
    HumanEpsilon(f64),
    /// Whether the simulated human withdraws levels outside κᴴ (`human_withdraws`).
    HumanWithdraws(bool),
    /// Another exploration rule (`exploration`).
    Exploration(ExplorationSpec),
    /// The Boltzmann temperature of a `Gated` exploration, > 0.
    Temperature(f64),
    /// The persistence of an `Authors` exploration, in [0, 1].
    Persistence(f64),
    /// The base seed (`seed`).
    Seed(u64),
    /// Which κ the competence χ follows (`competence`).
    Competence(CompetenceSpec),
}

impl Setting {
    pub(super) fn name(&self) -> &'static str {
        match self {
            Setting::Kappa(_) => "Kappa",
            Setting::HumanEpsilon(_) => "HumanEpsilon",
            Setting::HumanWithdraws(_) => "HumanWithdraws",
            Setting::Exploration(_) => "Exploration",
            Setting::Temperature(_) => "Temperature",
            Setting::Persistence(_) => "Persistence",
            Setting::Seed(_) => "Seed",
            Setting::Competence(_) => "Competence",
        }
    }
}

/// The exploration rule (mirrors `cas_agent::Exploration`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum ExplorationSpec {
    /// The paper's gated exploration (Boltzmann over the adjacent levels' Q-values, then the
    /// human's permission). Both fields are required: `Gated(temperature: 1.0, scope:
    /// Stationary)`.
    Gated {
        /// The Boltzmann temperature, > 0 (1 is the paper's plain softmax of −q).
        temperature: f64,
        /// Which adjacent levels are candidates.
        scope: GatedScopeSpec,
    },
    /// The authors' κ update (pycas-campus.md §6).
    Authors {
        /// The probability of keeping a pair's level set unchanged, in [0, 1].
        persistence: f64,
        /// λ̂(supervised) needed before asking for the top level, in [0, 1].
        enter_top_threshold: f64,
        /// λ̂(verified) below which the bottom level is asked for, in [0, 1].
        enter_bottom_threshold: f64,
        /// Whether the top and bottom levels, once entered, are never left.
        absorbing_ends: bool,
        /// Whether the descending potential accumulates over episodes.
        accumulate_potential: bool,
    },
    /// κ never changes.
    Off,
}

impl ExplorationSpec {
    /// The agent's exploration rule this spec describes (the authors' update values a
    /// disallowed level as if it were allowed, as the paper does).
    pub fn exploration(&self) -> cas_agent::Exploration {
        use cas_agent::{AuthorsKappaUpdate, DisallowedQ, Exploration, GatedScope};
        match self {
            ExplorationSpec::Gated { temperature, scope } => Exploration::Gated {
                temperature: *temperature,
                scope: match scope {
                    GatedScopeSpec::Stationary => GatedScope::Stationary,
                    GatedScopeSpec::OneSignal => GatedScope::OneSignal,
                    GatedScopeSpec::NewLevels => GatedScope::NewLevels,
                    GatedScopeSpec::AllAdjacent => GatedScope::AllAdjacent,
                },
            },
            ExplorationSpec::Authors {
                persistence,
                enter_top_threshold,
                enter_bottom_threshold,
                absorbing_ends,
                accumulate_potential,
            } => Exploration::Authors(AuthorsKappaUpdate {
                persistence: *persistence,
                enter_top_threshold: *enter_top_threshold,
                enter_bottom_threshold: *enter_bottom_threshold,
                absorbing_ends: *absorbing_ends,
                accumulate_potential: *accumulate_potential,
                disallowed_q: DisallowedQ::AsIfAllowed,
            }),
            ExplorationSpec::Off => Exploration::Off,
        }
    }
}

/// `cas_agent::GatedScope`, as a RON enum.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum GatedScopeSpec {
    /// The paper's rule: every adjacent level, allowed ones tried without asking with the
    /// probability the agent's belief gives to their being the best (λ-stationarity,
    /// Definition 4.4), disallowed ones through the human's gate until answered.
    Stationary,
    /// As `Stationary`, but an allowed level only while one more signal there could change
    /// the best level (the myopic one-signal EVSI).
    OneSignal,
    /// Only adjacent levels outside κ(s, a) that the human has not refused in the trial; the
    /// planner chooses among allowed levels. Exploration stops once every adjacent level of
    /// every planned (s, a) was granted or refused.
    NewLevels,
    /// Every adjacent level, allowed or not, at every step; refusals last one episode.
    AllAdjacent,
}

/// `cas_agent::metrics::CompetenceBasis`, as a RON enum.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum CompetenceSpec {
    /// The agent's κ at the episode start, with λ = λᴴ.
    #[default]
    AgentKappa,
    /// κᴴ, with λ = λᴴ: the same χ for every trial and episode of a task.
    HumanKappa,
}

/// The solver settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// The method (written as its variant name: `IntervalIteration`, …).
    pub method: Method,
    /// The requested precision, > 0.
    pub precision: f64,
}

impl SolverSpec {
    /// The solver configuration (defaults for everything the spec does not set).
    pub fn config(&self) -> SolverConfig {
        SolverConfig::new(self.method, self.precision)
    }
}

/// The `--quick` budget.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuickSpec {
    /// Trials.
    pub trials: u32,
    /// Episodes per trial.
    pub episodes: u32,
}

/// The paper reference `summary.md` compares with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PaperSpec {
    /// Figure 2a, Figure 3, Table 1.
    CampusSingle,
    /// Figure 2b.
    CampusRandom,
    /// Figure 2c, Figure 4.
    AvPassing,
    /// No published numbers.
    None,
}
