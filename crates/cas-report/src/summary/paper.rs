//! What the paper (Basich et al., AAMAS 2020, §6) reports for each experiment, and the short
//! notes on why a run's values can differ: the data `summary.md` prints beside a run's.

use std::fmt;

use crate::rows::Subset;

/// How a paper's number is stated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Relation {
    /// "∼x" in the paper; written `≈x`.
    About,
    /// "fewer than x"; written `<x`.
    Below,
}

/// A number the paper reports, with how it is stated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Claim {
    /// How the number is stated.
    pub relation: Relation,
    /// The number (percent for level-optimality, a count for signals).
    pub value: f64,
}

impl Claim {
    /// `≈value`.
    pub fn about(value: f64) -> Claim {
        Claim {
            relation: Relation::About,
            value,
        }
    }

    /// `<value`.
    pub fn below(value: f64) -> Claim {
        Claim {
            relation: Relation::Below,
            value,
        }
    }
}

impl fmt::Display for Claim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.relation {
            Relation::About => write!(f, "≈{}", self.value),
            Relation::Below => write!(f, "<{}", self.value),
        }
    }
}

/// One row of the paper's Table 1: percent of actions at levels 0–3 at one episode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperLevelRow {
    /// The episode.
    pub episode: u32,
    /// Percent at levels 0, 1, 2, 3.
    pub percent: [f64; 4],
}

/// A level-optimality value the paper reports for one subset.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperLevelOptimality {
    /// The subset.
    pub subset: Subset,
    /// The episode the value is stated for; `None` for a plateau with no stated episode.
    pub episode: Option<u32>,
    /// The value, in percent.
    pub claim: Claim,
}

/// What the paper (Basich et al., AAMAS 2020, §6) reports for one experiment; the runner picks
/// it, and [`render_summary`](super::render_summary) prints the values beside the run's.
#[derive(Clone, Debug, PartialEq)]
pub struct PaperReference {
    /// The experiment's name, used as the summary's title (e.g. `campus-single`).
    pub experiment: String,
    /// Table 1 rows (percent of actions per level), if the paper has them for this experiment.
    pub actions_per_level: Vec<PaperLevelRow>,
    /// Level-optimality values (Figure 2).
    pub level_optimality: Vec<PaperLevelOptimality>,
    /// The total number of feedback signals received (Figure 2, §6).
    pub total_signals: Option<Claim>,
    /// The paper's expected-cost figure (Figures 3 and 4 give a curve, no numbers).
    pub expected_cost: Option<PaperCurve>,
    /// Why this implementation's values can differ from the paper's, one short note per part.
    pub notes: PaperNotes,
}

/// A figure the paper gives as a curve only: its name and what the text says of it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PaperCurve {
    /// The figure (e.g. `Fig. 3`).
    pub figure: String,
    /// The paper's words about the curve, quoted.
    pub words: String,
}

/// Short notes on why a run's values can differ from the paper's; each is printed under its
/// section with a link to `docs/experiments.md`'s "Differences from the paper".
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PaperNotes {
    /// On Table 1 (percent of actions per level).
    pub actions_per_level: Option<String>,
    /// On the level-optimality values.
    pub level_optimality: Option<String>,
    /// On the signal count.
    pub signals: Option<String>,
    /// On the expected-cost curve.
    pub expected_cost: Option<String>,
}

impl PaperReference {
    /// An experiment the paper reports nothing for.
    pub fn none(experiment: impl Into<String>) -> PaperReference {
        PaperReference {
            experiment: experiment.into(),
            actions_per_level: Vec::new(),
            level_optimality: Vec::new(),
            total_signals: None,
            expected_cost: None,
            notes: PaperNotes::default(),
        }
    }

    /// The campus delivery robot with a single task: Table 1; ≈90% level-optimality over all and
    /// visited states and ≈100% over reachable states by episode 150 (Figure 2a); ≈275 signals.
    pub fn campus_single() -> PaperReference {
        let row = |episode, percent| PaperLevelRow { episode, percent };
        let at = |subset, value| PaperLevelOptimality {
            subset,
            episode: Some(150),
            claim: Claim::about(value),
        };
        PaperReference {
            experiment: "campus-single".into(),
            actions_per_level: vec![
                row(0, [12.5, 45.8, 0.0, 41.7]),
                row(25, [25.0, 12.5, 50.0, 12.5]),
                row(100, [18.2, 0.0, 0.0, 81.8]),
                row(150, [12.5, 0.0, 0.0, 87.5]),
            ],
            level_optimality: vec![
                at(Subset::All, 90.0),
                at(Subset::Visited, 90.0),
                at(Subset::Reachable, 100.0),
            ],
            total_signals: Some(Claim::about(275.0)),
            expected_cost: Some(PaperCurve {
                figure: "Fig. 3".into(),
                words: "after an initial spike in the early episodes, the expected cost \
                        steadily decreases towards a steady state"
                    .into(),
            }),
            notes: PaperNotes {
                actions_per_level: Some(
                    "Here κ₀ lets every action of a state without an obstacle run at every \
                     level up to unsupervised from episode 0, and gated exploration grants \
                     levels within the first episodes rather than one level per episode, so \
                     level 3 dominates from the start."
                        .into(),
                ),
                level_optimality: Some(
                    "Level-optimality compares the plan with the competence χ of the agent's \
                     own κ under λᴴ (Definition 4.3); the paper leaves open which κ χ is \
                     taken under."
                        .into(),
                ),
                signals: Some(signals_note()),
                expected_cost: Some(
                    "Gated exploration asks at the step and a grant applies at once, so κ \
                     settles within the first episodes: the cost under λᴴ falls then, and the \
                     plan's own prediction first dips below it, the Beta(1, 1) prior's λ̂ = 0.5 \
                     expecting approvals where the human mostly refuses."
                        .into(),
                ),
            },
        }
    }

    /// The campus delivery robot with random tasks: ≈95% level-optimality over all states at
    /// episode 150 and ≈100% by episode 450 (Figure 2b); ≈375 signals.
    pub fn campus_random() -> PaperReference {
        let all = |episode, value| PaperLevelOptimality {
            subset: Subset::All,
            episode: Some(episode),
            claim: Claim::about(value),
        };
        PaperReference {
            experiment: "campus-random".into(),
            actions_per_level: Vec::new(),
            level_optimality: vec![all(150, 95.0), all(450, 100.0)],
            total_signals: Some(Claim::about(375.0)),
            expected_cost: None,
            notes: PaperNotes {
                level_optimality: Some(
                    "κ₀ is {none, verified} for every action of an obstacle state (§6's \
                     text) and κ is widened only where the agent acts or across states that \
                     look alike, so obstacle states whose planned action is never executed \
                     there stay below their competence; the authors' κ₀ (`kappa-authors.ron`, \
                     only `cross` and `open` restricted) reaches 100 %."
                        .into(),
                ),
                signals: Some(signals_note()),
                ..PaperNotes::default()
            },
        }
    }

    /// The AV obstacle-passing experiment: a plateau of ≈90% level-optimality over all and
    /// visited states (Figure 2c); fewer than 60 signals.
    pub fn av_passing() -> PaperReference {
        let plateau = |subset| PaperLevelOptimality {
            subset,
            episode: None,
            claim: Claim::about(90.0),
        };
        PaperReference {
            experiment: "av-passing".into(),
            actions_per_level: Vec::new(),
            level_optimality: vec![plateau(Subset::All), plateau(Subset::Visited)],
            total_signals: Some(Claim::below(60.0)),
            expected_cost: Some(PaperCurve {
                figure: "Fig. 4".into(),
                words: "the expected cost decreases consistently with each episode".into(),
            }),
            notes: PaperNotes {
                level_optimality: Some(
                    "Only the location is generalised (§6), and many of the AV's situations \
                     are rare, so part of the state space is never visited in a situation \
                     the agent can generalise from."
                        .into(),
                ),
                signals: Some(signals_note()),
                expected_cost: Some(
                    "The location is redrawn every episode, so the per-episode mean mixes \
                     locations of different costs; the window means and the per-location \
                     table smooth that out."
                        .into(),
                ),
                ..PaperNotes::default()
            },
        }
    }

    /// The reference for a known experiment name (`campus-single`, `campus-random`,
    /// `av-passing`), or [`PaperReference::none`] for any other name.
    pub fn for_experiment(name: &str) -> PaperReference {
        match name {
            "campus-single" => PaperReference::campus_single(),
            "campus-random" => PaperReference::campus_random(),
            "av-passing" => PaperReference::av_passing(),
            other => PaperReference::none(other),
        }
    }

    pub(super) fn has_values(&self) -> bool {
        !self.actions_per_level.is_empty()
            || !self.level_optimality.is_empty()
            || self.total_signals.is_some()
            || self.expected_cost.is_some()
    }
}

/// The note on the signal count, shared by the three experiments.
fn signals_note() -> String {
    "The paper does not say which signals it counts; both counts are shown. Gated exploration \
     here stops at λ-stationarity (Definition 4.4), a stopping rule the paper does not give."
        .into()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn claims_print_like_the_paper() {
        assert_eq!(Claim::about(275.0).to_string(), "≈275");
        assert_eq!(Claim::below(60.0).to_string(), "<60");
        assert_eq!(Claim::about(12.5).to_string(), "≈12.5");
    }

    #[test]
    fn known_experiments_have_their_references() {
        assert_eq!(
            PaperReference::for_experiment("campus-single"),
            PaperReference::campus_single()
        );
        assert_eq!(
            PaperReference::for_experiment("campus-random").total_signals,
            Some(Claim::about(375.0))
        );
        assert_eq!(
            PaperReference::for_experiment("av-passing").total_signals,
            Some(Claim::below(60.0))
        );
        let other = PaperReference::for_experiment("toy");
        assert_eq!(other.experiment, "toy");
        assert!(!other.has_values());
        // Table 1 rows each sum to 100 (up to the paper's rounding).
        for r in PaperReference::campus_single().actions_per_level {
            let sum: f64 = r.percent.iter().sum();
            assert!((sum - 100.0).abs() < 0.05, "episode {}: {sum}", r.episode);
        }
    }
}
