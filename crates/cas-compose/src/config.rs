//! `cas.ron`: the cost aggregation g, the Eq. 1 variant, and the start level.

use cas_autonomy::{Level, Levels, UnknownLevel};
use cas_domain::{FileError, SourceFile, cost_too_large, in_file_order, quoted};
use serde::Deserialize;

/// C̄ = w_C·C + w_μ·μ + w_ρ·ρ: the weights of the weighted-sum aggregation g.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CostWeights {
    /// w_C, the weight of the domain cost C(s, a).
    pub domain: f64,
    /// w_μ, the weight of the cost of autonomy μ(s, l, a, l′).
    pub autonomy: f64,
    /// w_ρ, the weight of the human cost ρ(l′).
    pub human: f64,
}

/// What an override (⊘ at a supervised level) does to the agent.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
pub enum OverrideEffect {
    /// Eq. 1: the human takes over and completes the action, λ(⊘)·τ(s, a, s′).
    HumanTakesOver,
    /// The authors' code: the human stops the agent where it is, λ(⊘)·[s′ = s].
    StopInPlace,
}

/// The contents of `cas.ron`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CasConfig {
    /// The weights of C̄.
    pub weights: CostWeights,
    /// The override semantics of supervised levels.
    pub override_effect: OverrideEffect,
    /// The level component of s̄₀ = (s₀, start_level): the "previous level" of the first step.
    pub start_level: Level,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CasFile {
    weights: WeightsFile,
    override_effect: OverrideEffect,
    start_level: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct WeightsFile {
    domain: f64,
    autonomy: f64,
    human: f64,
}

impl CasConfig {
    /// Parses and validates `cas.ron` with level names from `levels`.
    ///
    /// # Errors
    /// Every problem found, in file order, each naming the file and line: a RON syntax or
    /// schema error (alone: parsing stops there), a negative or non-finite weight, an unknown
    /// start level.
    pub fn load(src: &SourceFile, levels: &Levels) -> Result<CasConfig, Vec<FileError>> {
        let file: CasFile = src.parse_all()?;
        let mut errors = Vec::new();
        let w = &file.weights;
        for (name, value) in [
            ("domain", w.domain),
            ("autonomy", w.autonomy),
            ("human", w.human),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                errors.push(src.error_after(
                    src.locate("weights", 0),
                    name,
                    format!("weight `{name}` must be finite and non-negative, got {value}"),
                ));
            } else if let Some(message) = cost_too_large(&format!("weight `{name}`"), value) {
                errors.push(src.error_after(src.locate("weights", 0), name, message));
            }
        }
        let start_level = levels.level(&file.start_level);
        if start_level.is_none() {
            let e = UnknownLevel {
                name: file.start_level.clone(),
                known: levels.names().join(", "),
            };
            let at = src.locate("start_level", 0);
            let message = format!("start_level: {e}");
            errors.push(src.error_after(at, &quoted(&file.start_level), message));
        }
        match start_level {
            Some(start_level) if errors.is_empty() => Ok(CasConfig {
                weights: CostWeights {
                    domain: w.domain,
                    autonomy: w.autonomy,
                    human: w.human,
                },
                override_effect: file.override_effect,
                start_level,
            }),
            _ => Err(in_file_order(errors)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CAS: &str = r#"(
    weights: (domain: 1.0, autonomy: 1.0, human: 1.0),
    override_effect: HumanTakesOver,
    start_level: "unsupervised",
)"#;

    fn load(text: &str) -> Result<CasConfig, Vec<FileError>> {
        CasConfig::load(&SourceFile::new("cas.ron", text), &Levels::paper())
    }

    /// Every reported problem, one per line.
    fn lines(errors: &[FileError]) -> String {
        errors
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join("\n")
    }

    #[test]
    fn cas_file_reports_every_problem_at_once() {
        let text = r#"(
    weights: (human: NaN, domain: -1.0, autonomy: inf),
    override_effect: StopInPlace,
    start_level: "autopilot",
)"#;
        assert_eq!(
            lines(&load(text).unwrap_err()),
            "cas.ron:2:15: weight `human` must be finite and non-negative, got NaN
cas.ron:2:27: weight `domain` must be finite and non-negative, got -1
cas.ron:2:41: weight `autonomy` must be finite and non-negative, got inf
cas.ron:4:18: start_level: unknown level `autopilot` (known: none, verified, supervised, unsupervised)"
        );
    }

    #[test]
    fn cas_file_loads() {
        let cfg = load(CAS).unwrap();
        assert_eq!(
            cfg,
            CasConfig {
                weights: CostWeights {
                    domain: 1.0,
                    autonomy: 1.0,
                    human: 1.0
                },
                override_effect: OverrideEffect::HumanTakesOver,
                start_level: Level::new(3),
            }
        );
        let stop = load(&CAS.replace("HumanTakesOver", "StopInPlace")).unwrap();
        assert_eq!(stop.override_effect, OverrideEffect::StopInPlace);
    }

    #[test]
    fn cas_file_errors_name_file_and_line() {
        let err = |text: &str| lines(&load(text).unwrap_err());
        assert_eq!(
            err(&CAS.replace("\"unsupervised\"", "\"autopilot\"")),
            "cas.ron:4:18: start_level: unknown level `autopilot` \
             (known: none, verified, supervised, unsupervised)"
        );
        assert_eq!(
            err(&CAS.replace("human: 1.0", "human: -1.0")),
            "cas.ron:2:43: weight `human` must be finite and non-negative, got -1"
        );
        assert_eq!(
            err(&CAS.replace("domain: 1.0", "domain: 1e101")),
            "cas.ron:2:15: weight `domain` is 1e101, more than the largest accepted cost 1e100: \
             larger costs can overflow the sums of costs the solver computes"
        );
        assert!(err(&CAS.replace("HumanTakesOver", "Takeover")).starts_with("cas.ron:3:"));
        assert!(err(&CAS.replace("autonomy", "mu")).starts_with("cas.ron:2:"));
    }
}
