//! First-match rule lists over [`Pattern`]s, and locating their problems in rule files.
//!
//! κ₀ (kappa.ron) and the simulated human (human.ron) are both "the first rule whose pattern
//! matches (s, a) decides, else the default". Their files share the rule-list loop
//! ([`compile_rules`]), the level lists ([`LevelList`]) and [`pattern_errors`]: a rule's
//! position is found by its `k`-th `when` key, and an offending token is then searched from
//! there ([`SourceFile::error_after`]), so the reported line is the rule's, not the token's
//! first appearance anywhere in the file.

use std::collections::BTreeMap;

use cas_domain::{
    ActionFilter, ActionId, CompiledPattern, DomainModel, FileError, Pattern, PatternError,
    Problems, SourceFile, StateId, just_after, quoted,
};
use serde::Deserialize;

use crate::{LevelSet, Levels, UnknownLevel};

/// A first-match decision list: the outcome of the first rule whose pattern matches, else the
/// default.
#[derive(Clone, Debug, PartialEq)]
pub struct FirstMatch<T> {
    rules: Vec<(CompiledPattern, T)>,
    default: T,
}

impl<T> FirstMatch<T> {
    /// A list of `(pattern, outcome)` rules, tried in order, and the outcome when none matches.
    pub fn new(rules: Vec<(CompiledPattern, T)>, default: T) -> FirstMatch<T> {
        FirstMatch { rules, default }
    }

    /// The outcome for (s, a) and the index of the rule that decided (`None`: the default).
    ///
    /// `dm` must be the model the patterns were compiled for, or one with the same feature
    /// schema and actions (a retargeted copy).
    pub fn decide(&self, dm: &DomainModel, s: StateId, a: ActionId) -> (&T, Option<usize>) {
        self.rules
            .iter()
            .position(|(p, _)| p.matches(dm, s, a))
            .map_or((&self.default, None), |k| (&self.rules[k].1, Some(k)))
    }

    /// The number of rules (without the default).
    pub fn len(&self) -> usize {
        self.rules.len()
    }

    /// Whether there is no rule (only the default).
    pub fn is_empty(&self) -> bool {
        self.rules.is_empty()
    }

    /// The outcomes of the rules, in order.
    pub fn outcomes(&self) -> impl Iterator<Item = &T> {
        self.rules.iter().map(|(_, t)| t)
    }

    /// The default outcome.
    pub fn default_outcome(&self) -> &T {
        &self.default
    }
}

/// Every problem of the pattern of the rule anchored at `from` (its `when`: [`compile_rules`]), each located
/// at the offending name and prefixed with `context` (e.g. `"rule 2"`).
///
/// An unknown value is searched after its feature's key and an unknown action after the rule's
/// `actions`, each after the previous one of its kind, so two bad values of one feature (or
/// two bad actions) get their own positions.
pub fn pattern_errors(
    src: &SourceFile,
    from: Option<(usize, usize)>,
    context: &str,
    errors: &[PatternError],
) -> Vec<FileError> {
    let mut last_value: BTreeMap<&str, (usize, usize)> = BTreeMap::new();
    let mut last_action: Option<(usize, usize)> = None;
    let mut out = Vec::with_capacity(errors.len());
    for err in errors {
        let message = format!("{context}: {err}");
        let located = match err {
            PatternError::UnknownFeature { feature, .. }
            | PatternError::HiddenFeature { feature }
            | PatternError::NoValues { feature } => {
                src.error_after(from, &quoted(feature), message)
            }
            PatternError::UnknownValue { feature, value, .. } => {
                let start = match last_value.get(feature.as_str()) {
                    Some(&pos) => Some(just_after(pos)),
                    None => from.map(|f| src.locate_after(f, &quoted(feature)).unwrap_or(f)),
                };
                let e = src.error_after(start, &quoted(value), message);
                if let Some(pos) = e.position() {
                    last_value.insert(feature, pos);
                }
                e
            }
            PatternError::UnknownAction { action, .. } => {
                let start = match last_action {
                    Some(pos) => Some(just_after(pos)),
                    None => from.map(|f| src.locate_after(f, "actions").unwrap_or(f)),
                };
                let e = src.error_after(start, &quoted(action), message);
                last_action = e.position().or(last_action);
                e
            }
            PatternError::NoActions => src.error_after(from, "Only", message),
            _ => src.error_after(from, "when", message),
        };
        out.push(located);
    }
    out
}

/// A set of levels as a rule file writes it: the level names, or `UpTo("name")`, that level
/// and every level before it in ℒ's order (a downward-closed set: "allowed to operate at level
/// 3" allows every level up to 3).
#[derive(Clone, Debug, PartialEq, Eq, Deserialize)]
#[serde(untagged, expecting = "a list of level names, or UpTo(\"level\")")]
pub enum LevelList {
    /// Exactly these levels.
    Names(Vec<String>),
    /// A level and every level before it.
    Range(LevelRange),
}

/// The ranges a [`LevelList`] may name.
#[derive(Clone, Debug, PartialEq, Eq, Deserialize)]
pub enum LevelRange {
    /// `UpTo("name")`: the level `name` and every level before it in ℒ's order.
    UpTo(String),
}

impl LevelList {
    /// The names as written (for a range, its one name).
    pub(crate) fn names(&self) -> &[String] {
        match self {
            LevelList::Names(names) => names,
            LevelList::Range(LevelRange::UpTo(name)) => std::slice::from_ref(name),
        }
    }
}

impl From<Vec<String>> for LevelList {
    fn from(names: Vec<String>) -> LevelList {
        LevelList::Names(names)
    }
}

/// The non-empty level set named by `list`, or the number of its problems (each unknown name;
/// one for an empty list), without locating them: see [`level_set`].
pub fn resolve_levels(levels: &Levels, list: &LevelList) -> Result<LevelSet, usize> {
    let mut set = LevelSet::EMPTY;
    let mut unknown = 0;
    for name in list.names() {
        match (levels.level(name), list) {
            (Some(l), LevelList::Names(_)) => {
                set.insert(l);
            }
            (Some(l), LevelList::Range(LevelRange::UpTo(_))) => {
                set = LevelSet::first(l.index() + 1)
            }
            (None, _) => unknown += 1,
        }
    }
    match (unknown, set.is_empty()) {
        (0, false) => Ok(set),
        (0, true) => Err(1),
        (n, _) => Err(n),
    }
}

/// Resolves a [`LevelList`] into a non-empty set; errors are located at each bad name
/// (searched in order from `from`, which is computed only if there is a problem) or, for an
/// empty list, at the first `[` after `from`.
///
/// # Errors
/// Every unknown level name, or an empty list ("`context` lists no level").
pub fn level_set(
    src: &SourceFile,
    from: impl FnOnce() -> Option<(usize, usize)>,
    context: &str,
    levels: &Levels,
    list: &LevelList,
) -> Result<LevelSet, Vec<FileError>> {
    let names = list.names();
    let mut set = LevelSet::EMPTY;
    let mut unknown: Vec<&str> = Vec::new();
    for name in names {
        match levels.level(name) {
            Some(l) => match list {
                LevelList::Names(_) => {
                    set.insert(l);
                }
                LevelList::Range(LevelRange::UpTo(_)) => set = LevelSet::first(l.index() + 1),
            },
            None => unknown.push(name),
        }
    }
    if unknown.is_empty() && !set.is_empty() {
        return Ok(set);
    }
    let from = from();
    if names.is_empty() {
        return Err(vec![src.error_after(
            from,
            "[",
            format!("{context} lists no level; an allowed set may never be empty"),
        )]);
    }
    Err(src.names_in_order(from, unknown, |name| {
        let e = UnknownLevel {
            name: name.to_string(),
            known: levels.names().join(", "),
        };
        format!("{context}: {e}")
    }))
}

/// A rule's pattern as a rule file writes it: its `when` (feature → values) and `actions`.
pub type RuleWhen = (BTreeMap<String, Vec<String>>, ActionFilter);

/// A rule list compiled in file order: each rule is its pattern ([`RuleWhen`]), its `allow`
/// levels and what else it decides (`extra`); `compile` compiles a pattern (for the agent, or with hidden
/// features for the human), and `outcome` makes a rule's outcome from its `extra` and levels.
///
/// Returns the rules whose pattern and levels are all known. The problems of the others go
/// into `errors`, each located from its rule's anchor (the `k`-th `when`, found only on a
/// problem) and prefixed `rule k+1`, or only counted when they cannot be reported
/// ([`Problems::beyond_cap`]).
pub fn compile_rules<X, T>(
    src: &SourceFile,
    levels: &Levels,
    rules: impl IntoIterator<Item = (RuleWhen, LevelList, X)>,
    compile: impl Fn(&Pattern) -> Result<CompiledPattern, Vec<PatternError>>,
    outcome: impl Fn(X, LevelSet) -> T,
    errors: &mut Problems,
) -> Vec<(CompiledPattern, T)> {
    let rules = rules.into_iter();
    let mut out = Vec::with_capacity(rules.size_hint().0);
    for (k, ((when, actions), allow, extra)) in rules.enumerate() {
        let pattern = Pattern { when, actions };
        // Located only on a problem: the k-th `when` is found once for all rules.
        let from = || src.locate("when", k);
        let context = format!("rule {}", k + 1);
        let compiled = compile(&pattern);
        let set = resolve_levels(levels, &allow);
        match (compiled, set) {
            (Ok(compiled), Ok(set)) => out.push((compiled, outcome(extra, set))),
            (compiled, set) if from().is_some_and(|pos| errors.beyond_cap(pos)) => {
                errors.count(compiled.err().map_or(0, |e| e.len()));
                errors.count(set.err().unwrap_or(0));
            }
            (compiled, set) => {
                if let Err(e) = compiled {
                    errors.extend(pattern_errors(src, from(), &context, &e));
                }
                if set.is_err() {
                    let at = || from().and_then(|pos| src.locate_after(pos, "allow"));
                    let context = format!("{context}: allow");
                    let e = level_set(src, at, &context, levels, &allow);
                    errors.extend(e.err().into_iter().flatten());
                }
            }
        }
    }
    out
}
