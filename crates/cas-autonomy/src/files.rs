//! `levels.ron` (ℒ, adjacency, μ) and `kappa.ron` (κ₀): schemas and loaders.
//!
//! Both are parsed through [`SourceFile`], so syntax and schema errors read
//! `file:line:col: message`; semantic errors (an unknown level name, an empty allow list) are
//! located at the offending token.

use std::collections::BTreeMap;

use cas_domain::{
    ActionFilter, ActionId, DomainModel, FileError, Problems, SourceFile, StateId, cost_too_large,
    in_file_order, just_after, quoted,
};
use serde::Deserialize;

use crate::rules::{FirstMatch, LevelList, compile_rules, level_set};
use crate::{
    Adjacency, AutonomyProfile, KappaClasses, Level, LevelSet, Levels, LevelsError, Mode,
    SwitchCost,
};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LevelsFile {
    levels: Vec<LevelEntry>,
    adjacency: AdjacencyFile,
    switch_cost: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LevelEntry {
    name: String,
    mode: Mode,
}

#[derive(Deserialize)]
enum AdjacencyFile {
    Ordered,
    Edges(Vec<(String, String)>),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct KappaFile {
    default: LevelList,
    rules: Vec<KappaRule>,
    /// Written as a plain list; absent means no generalisation.
    #[serde(default, deserialize_with = "cas_domain::present")]
    generalize: Option<Vec<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct KappaRule {
    when: BTreeMap<String, Vec<String>>,
    actions: ActionFilter,
    allow: LevelList,
}

/// The contents of `levels.ron`: the levels ℒ with their adjacency, and μ.
#[derive(Clone, Debug, PartialEq)]
pub struct LevelsConfig {
    /// ℒ.
    pub levels: Levels,
    /// μ(s, l, a, l′) = switch_cost · [l ≠ l′].
    pub autonomy_cost: SwitchCost,
}

impl LevelsConfig {
    /// Parses and validates `levels.ron`.
    ///
    /// # Errors
    /// Every problem found, in file order, each naming the file and line: a RON syntax or
    /// schema error (alone: parsing stops there), no level, more than 16, a duplicate or empty
    /// name, an edge naming an unknown level or a level and itself, a negative or non-finite
    /// `switch_cost`.
    pub fn load(src: &SourceFile) -> Result<LevelsConfig, Vec<FileError>> {
        let file: LevelsFile = src.parse_all()?;
        let mut errors = Vec::new();
        let levels_at = || src.locate("levels", 0);
        let n = file.levels.len();
        if n == 0 {
            errors.push(src.error_after(None, "levels", LevelsError::Empty.to_string()));
        } else if n > LevelSet::CAPACITY {
            errors.push(src.error_after(None, "levels", LevelsError::TooMany(n).to_string()));
        }
        // The k-th entry named N is the next occurrence of `"N"` after the previous entry
        // named N (the first: after `levels:`), which tells repeated names apart; each name's
        // search resumes where its previous one stopped, so the file is read once per name.
        let mut count: BTreeMap<&str, usize> = BTreeMap::new();
        for entry in &file.levels {
            *count.entry(entry.name.as_str()).or_insert(0) += 1;
        }
        let mut previous: BTreeMap<&str, Option<(usize, usize)>> = BTreeMap::new();
        for entry in &file.levels {
            let name = entry.name.as_str();
            let problem = if name.is_empty() {
                Some(LevelsError::EmptyName)
            } else if previous.contains_key(name) {
                Some(LevelsError::DuplicateName(name.to_string()))
            } else {
                None
            };
            if problem.is_none() && count[name] == 1 {
                continue;
            }
            let needle = quoted(name);
            let at = match previous.get(name) {
                Some(&prev) => prev
                    .and_then(|p| src.locate_after(just_after(p), &needle))
                    .or(prev),
                None => match levels_at() {
                    Some(from) => src.locate_after(from, &needle).or(Some(from)),
                    None => src.locate(&needle, 0),
                },
            };
            previous.insert(name, at);
            if let Some(problem) = problem {
                errors.push(src.error_at_pos(at, problem.to_string()));
            }
        }
        let adjacency = match &file.adjacency {
            AdjacencyFile::Ordered => Some(Adjacency::Ordered),
            AdjacencyFile::Edges(edges) => {
                let from = src.locate("Edges", 0);
                let known = || {
                    let mut known: Vec<&str> = Vec::new();
                    for l in &file.levels {
                        if !l.name.is_empty() && !known.contains(&l.name.as_str()) {
                            known.push(&l.name);
                        }
                    }
                    known.join(", ")
                };
                let level = |name: &str| {
                    file.levels
                        .iter()
                        .position(|l| l.name == name)
                        .map(Level::new)
                };
                let mut resolved = Vec::with_capacity(edges.len());
                let mut unknown: Vec<&str> = Vec::new();
                for (a, b) in edges {
                    for name in [a, b] {
                        if level(name).is_none() {
                            unknown.push(name);
                        }
                    }
                    if a == b {
                        errors.push(src.error_after(
                            None,
                            "Edges",
                            LevelsError::SelfEdge(a.clone()).to_string(),
                        ));
                    }
                    if let (Some(la), Some(lb)) = (level(a), level(b)) {
                        resolved.push((la, lb));
                    }
                }
                errors.extend(src.names_in_order(from, unknown, |name| {
                    format!(
                        "adjacency edge names unknown level `{name}` (known: {})",
                        known()
                    )
                }));
                Some(Adjacency::Edges(resolved))
            }
        };
        if !(file.switch_cost.is_finite() && file.switch_cost >= 0.0) {
            errors.push(src.error_at(
                "switch_cost",
                0,
                format!(
                    "switch_cost must be finite and non-negative, got {}",
                    file.switch_cost
                ),
            ));
        } else if let Some(message) = cost_too_large("switch_cost", file.switch_cost) {
            errors.push(src.error_at("switch_cost", 0, message));
        }
        let levels = match adjacency {
            Some(adjacency) if errors.is_empty() => Levels::new(
                file.levels.iter().map(|l| (l.name.clone(), l.mode)),
                adjacency,
            )
            // Every problem `Levels::new` can find was checked above; should it find another,
            // it is still reported, at the list of levels.
            .map_err(|e| vec![src.error_after(None, "levels", e.to_string())])?,
            _ => return Err(in_file_order(errors)),
        };
        Ok(LevelsConfig {
            levels,
            autonomy_cost: SwitchCost {
                switch_cost: file.switch_cost,
            },
        })
    }
}

/// The compiled κ₀ rules of `kappa.ron`: the first rule whose pattern matches (s, a) gives
/// κ₀(s, a), else `default` does.
#[derive(Clone, Debug, PartialEq)]
pub struct KappaRules {
    rules: FirstMatch<LevelSet>,
    /// The schema indices of `generalize`, or `None` without the field.
    generalize: Option<Vec<usize>>,
}

impl KappaRules {
    /// Parses `kappa.ron` and compiles its rules against `dm` (agent side: hidden features are
    /// refused) with level names from `levels`.
    ///
    /// # Errors
    /// Every problem found, in file order, each naming the file and line: a RON syntax or
    /// schema error (alone: parsing stops there), an unknown or hidden feature, an unknown value
    /// or action, an empty value or action list, an unknown level name, an empty `allow` or
    /// `default` list.
    pub fn load(
        src: &SourceFile,
        dm: &DomainModel,
        levels: &Levels,
    ) -> Result<KappaRules, Vec<FileError>> {
        let file: KappaFile = src.parse_all()?;
        let mut errors = Problems::new();
        let default = level_set(
            src,
            || src.locate("default", 0),
            "default",
            levels,
            &file.default,
        )
        .map_err(|e| errors.extend(e))
        .ok();
        let generalize = file
            .generalize
            .map(|names| generalized_features(src, dm, &names).map_err(|e| errors.extend(e)))
            .transpose()
            .ok()
            .flatten();
        let rules = compile_rules(
            src,
            levels,
            file.rules
                .into_iter()
                .map(|rule| ((rule.when, rule.actions), rule.allow, ())),
            |pattern| pattern.compile_for_agent_all(dm),
            |(), set| set,
            &mut errors,
        );
        match default {
            Some(default) if errors.is_empty() => Ok(KappaRules {
                rules: FirstMatch::new(rules, default),
                generalize,
            }),
            _ => Err(errors.into_sorted()),
        }
    }

    /// Which rows κ updates apply to together: with `generalize: [f, …]`, every row whose
    /// state agrees with the updated one on all visible features but f, … (same action); without
    /// the field, each (s, a) alone.
    pub fn classes(&self, dm: &DomainModel) -> KappaClasses {
        match &self.generalize {
            Some(features) => KappaClasses::by_features(dm, features),
            None => KappaClasses::singletons(dm.n_rows()),
        }
    }

    /// The names of the features κ updates generalise over (`None`: no `generalize` field).
    pub fn generalized<'d>(&self, dm: &'d DomainModel) -> Option<Vec<&'d str>> {
        self.generalize.as_ref().map(|features| {
            features
                .iter()
                .map(|&f| dm.schema().names()[f].as_str())
                .collect()
        })
    }

    /// κ₀ for every row of `dm` (the model the rules were compiled for, or a retargeted copy).
    pub fn profile(&self, dm: &DomainModel, levels: &Levels) -> AutonomyProfile {
        AutonomyProfile::from_fn(dm, levels, |s, a| *self.rules.decide(dm, s, a).0)
            .expect("κ₀ rules were validated non-empty and within ℒ when loaded")
    }

    /// κ₀(s, a) and the index of the rule that decided it (`None`: the default).
    pub fn decide(&self, dm: &DomainModel, s: StateId, a: ActionId) -> (LevelSet, Option<usize>) {
        let (set, k) = self.rules.decide(dm, s, a);
        (*set, k)
    }

    /// The number of rules (without the default).
    pub fn len(&self) -> usize {
        self.rules.len()
    }

    /// Whether the file has no rule.
    pub fn is_empty(&self) -> bool {
        self.rules.is_empty()
    }
}

/// Resolves the feature names of `generalize` into schema indices.
///
/// # Errors
/// Every unknown, hidden or repeated name, located at the name after `generalize`.
fn generalized_features(
    src: &SourceFile,
    dm: &DomainModel,
    names: &[String],
) -> Result<Vec<usize>, Vec<FileError>> {
    let schema = dm.schema();
    let mut out = Vec::with_capacity(names.len());
    let problems: Vec<Option<String>> = names
        .iter()
        .map(|name| match schema.index(name) {
            None => Some(format!(
                "generalize: unknown feature `{name}` (known: {})",
                schema.names().join(", ")
            )),
            Some(f) if schema.is_hidden(f) => Some(format!(
                "generalize: feature `{name}` is hidden from the agent, which never tells \
                 states apart by it; leave it out"
            )),
            Some(f) if out.contains(&f) => {
                Some(format!("generalize: feature `{name}` is listed twice"))
            }
            Some(f) => {
                out.push(f);
                None
            }
        })
        .collect();
    if problems.iter().all(Option::is_none) {
        return Ok(out);
    }
    // Every name is located, each after the previous one, so a repeat is reported at itself.
    let mut cursor = src.locate("generalize", 0);
    let mut errors = Vec::new();
    for (name, problem) in names.iter().zip(problems) {
        let e = src.error_after(cursor, &quoted(name), problem.clone().unwrap_or_default());
        if e.line > 0 {
            cursor = Some(just_after((e.line, e.column)));
        }
        if problem.is_some() {
            errors.push(e);
        }
    }
    Err(errors)
}

#[cfg(test)]
mod tests;
