//! [`NamedPolicy`]: a CAS policy and its values with state, action and level names instead of
//! encoded ids.

use std::collections::BTreeMap;
use std::fmt;

use cas_compose::Cas;
use cas_domain::{ActionId, Ssp, StateId, Successor};

/// What the policy does in one CAS state: domain action `action` at level `level`.
///
/// Displayed as `action@level`, the composer's notation.
///
/// ```
/// let d = cas::Decision { action: "open".into(), level: "verified".into() };
/// assert_eq!(d.to_string(), "open@verified");
/// ```
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Decision {
    /// The domain action's name.
    pub action: String,
    /// The name of the level it is done at.
    pub level: String,
}

impl fmt::Display for Decision {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}@{}", self.action, self.level)
    }
}

/// One CAS state s̄ = (s, l) of a [`NamedPolicy`]: its names, what the policy does there and
/// its value.
///
/// Displayed as `(state,level) -> action@level, V = value` (`goal` for a goal,
/// `no action` where the policy has none), values rounded to 6 decimals.
///
/// ```
/// let e = cas::PolicyEntry {
///     state: "door".into(),
///     level: "unsupervised".into(),
///     decision: Some(cas::Decision { action: "open".into(), level: "verified".into() }),
///     value: 6.0,
///     goal: false,
///     reachable: true,
/// };
/// assert_eq!(e.to_string(), "(door,unsupervised) -> open@verified, V = 6");
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct PolicyEntry {
    /// The domain state's name.
    pub state: String,
    /// The level component of s̄: the level of the previous step (the start level at s̄₀).
    pub level: String,
    /// π(s̄); `None` at goals and at states the solver did not solve or that cannot reach a
    /// goal.
    pub decision: Option<Decision>,
    /// V̄(s̄): the expected cost to a goal (0 at goals, +∞ where no goal can be reached,
    /// NaN outside a restricted envelope).
    pub value: f64,
    /// Whether s̄ is a goal.
    pub goal: bool,
    /// Whether s̄ is reached from s̄₀ with positive probability when following the policy.
    pub reachable: bool,
}

impl fmt::Display for PolicyEntry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({},{}) -> ", self.state, self.level)?;
        match &self.decision {
            Some(d) => write!(f, "{d}")?,
            None if self.goal => f.write_str("goal")?,
            None => f.write_str("no action")?,
        }
        write!(f, ", V = {}", number(self.value))
    }
}

/// A policy of a CAS and its values, by name: for every CAS state (state name, level name)
/// the decision (action name, level name) and the value. Made by
/// [`BuiltCas::solve`](crate::BuiltCas::solve) and
/// [`BuiltCas::name_plan`](crate::BuiltCas::name_plan).
///
/// Entries are in CAS state order: by domain state, then level. `Display` prints the entries
/// reachable from s̄₀ under the policy, one per line.
///
/// ```
/// use cas::prelude::*;
///
/// let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
/// let mut b = DomainBuilder::new("line", ["go"], schema);
/// let a = b.add_state("a", [("kind", "floor")]).unwrap();
/// let z = b.add_state("z", [("kind", "floor")]).unwrap();
/// b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
/// let dm = b.build(a, [z]).unwrap();
/// let policy = CasBuilder::new(&dm).build().unwrap().solve(&SolverConfig::default()).unwrap();
/// assert_eq!(policy.len(), 8);
/// assert_eq!(
///     policy.to_string(),
///     "(a,unsupervised) -> go@unsupervised, V = 1\n(z,unsupervised) -> goal, V = 0\n"
/// );
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct NamedPolicy {
    entries: Vec<PolicyEntry>,
    /// Domain state name → its index.
    states: BTreeMap<String, usize>,
    /// ℒ's names, in level order.
    levels: Vec<String>,
    initial: usize,
    precision_bound: f64,
}

impl NamedPolicy {
    /// Names `policy` (one CAS action or none per CAS state) and `values` of `cas`.
    pub(crate) fn from_values(
        cas: &Cas<'_>,
        policy: &[Option<ActionId>],
        values: &[f64],
        precision_bound: f64,
    ) -> NamedPolicy {
        let world = cas.world();
        let (dm, levels) = (world.domain, world.levels);
        let index = cas.index();
        let reachable = reached(cas, policy);
        let entries = (0..cas.n_states())
            .map(|i| {
                let s_bar = StateId::new(i);
                let (s, l) = index.split_state(s_bar);
                PolicyEntry {
                    state: dm.state_name(s).to_string(),
                    level: levels.name(l).to_string(),
                    decision: policy[i].map(|a_bar| {
                        let (a, l) = index.split_action(a_bar);
                        Decision {
                            action: dm.action_name(a).to_string(),
                            level: levels.name(l).to_string(),
                        }
                    }),
                    value: values[i],
                    goal: cas.is_goal(s_bar),
                    reachable: reachable[i],
                }
            })
            .collect();
        NamedPolicy {
            entries,
            states: (0..dm.n_states())
                .map(|s| (dm.state_name(StateId::new(s)).to_string(), s))
                .collect(),
            levels: levels.names().to_vec(),
            initial: cas.initial_state().index(),
            precision_bound,
        }
    }

    /// The entry of CAS state (`state`, `level`); `None` for an unknown name.
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// let policy = CasBuilder::new(&dm).build().unwrap().solve(&SolverConfig::default()).unwrap();
    /// assert!(policy.get("z", "none").unwrap().goal);
    /// assert!(policy.get("y", "none").is_none());
    /// ```
    pub fn get(&self, state: &str, level: &str) -> Option<&PolicyEntry> {
        let s = *self.states.get(state)?;
        let l = self.levels.iter().position(|n| n == level)?;
        self.entries.get(s * self.levels.len() + l)
    }

    /// π(`state`, `level`): `None` for an unknown name, a goal, or a state without an action.
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// let policy = CasBuilder::new(&dm).build().unwrap().solve(&SolverConfig::default()).unwrap();
    /// let d = policy.decision("a", "none").unwrap();
    /// assert_eq!((d.action.as_str(), d.level.as_str()), ("go", "unsupervised"));
    /// ```
    pub fn decision(&self, state: &str, level: &str) -> Option<&Decision> {
        self.get(state, level)?.decision.as_ref()
    }

    /// V̄(`state`, `level`); `None` for an unknown name.
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// let policy = CasBuilder::new(&dm).build().unwrap().solve(&SolverConfig::default()).unwrap();
    /// assert_eq!(policy.value("z", "verified"), Some(0.0));
    /// ```
    pub fn value(&self, state: &str, level: &str) -> Option<f64> {
        Some(self.get(state, level)?.value)
    }

    /// The entry of s̄₀ = (s₀, start level).
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// let policy = CasBuilder::new(&dm).build().unwrap().solve(&SolverConfig::default()).unwrap();
    /// assert_eq!(policy.initial().to_string(), "(a,unsupervised) -> go@unsupervised, V = 1");
    /// ```
    pub fn initial(&self) -> &PolicyEntry {
        &self.entries[self.initial]
    }

    /// V̄(s̄₀): the expected cost of the policy from the start.
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// let policy = CasBuilder::new(&dm).build().unwrap().solve(&SolverConfig::default()).unwrap();
    /// assert!((policy.expected_cost() - 1.0).abs() <= policy.precision_bound());
    /// ```
    pub fn expected_cost(&self) -> f64 {
        self.initial().value
    }

    /// The solver's proven bound on the error of every value.
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// let policy = CasBuilder::new(&dm).build().unwrap().solve(&SolverConfig::default()).unwrap();
    /// assert!(policy.precision_bound() <= 1e-6);
    /// ```
    pub fn precision_bound(&self) -> f64 {
        self.precision_bound
    }

    /// Every entry, in CAS state order (by domain state, then level).
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// let policy = CasBuilder::new(&dm).build().unwrap().solve(&SolverConfig::default()).unwrap();
    /// let goals = policy.iter().filter(|e| e.goal).count();
    /// assert_eq!(goals, 4);
    /// ```
    pub fn iter(&self) -> std::slice::Iter<'_, PolicyEntry> {
        self.entries.iter()
    }

    /// The entries reached from s̄₀ under the policy ([`PolicyEntry::reachable`]), in CAS
    /// state order.
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// let policy = CasBuilder::new(&dm).build().unwrap().solve(&SolverConfig::default()).unwrap();
    /// let reached: Vec<_> = policy.reachable().map(|e| e.state.as_str()).collect();
    /// assert_eq!(reached, ["a", "z"]);
    /// ```
    pub fn reachable(&self) -> impl Iterator<Item = &PolicyEntry> + '_ {
        self.entries.iter().filter(|e| e.reachable)
    }

    /// |S̄|, the number of entries.
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// let policy = CasBuilder::new(&dm).build().unwrap().solve(&SolverConfig::default()).unwrap();
    /// assert_eq!(policy.len(), dm.n_states() * 4);
    /// ```
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether there is no entry (never, for a policy of a CAS: S̄ is not empty).
    ///
    /// ```
    /// # use cas::prelude::*;
    /// # let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    /// # let mut b = DomainBuilder::new("line", ["go"], schema);
    /// # let a = b.add_state("a", [("kind", "floor")]).unwrap();
    /// # let z = b.add_state("z", [("kind", "floor")]).unwrap();
    /// # b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    /// # let dm = b.build(a, [z]).unwrap();
    /// let policy = CasBuilder::new(&dm).build().unwrap().solve(&SolverConfig::default()).unwrap();
    /// assert!(!policy.is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

impl<'a> IntoIterator for &'a NamedPolicy {
    type Item = &'a PolicyEntry;
    type IntoIter = std::slice::Iter<'a, PolicyEntry>;

    fn into_iter(self) -> Self::IntoIter {
        self.entries.iter()
    }
}

impl fmt::Display for NamedPolicy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for e in self.reachable() {
            writeln!(f, "{e}")?;
        }
        Ok(())
    }
}

/// Which CAS states the policy reaches from s̄₀ with positive probability.
fn reached(cas: &Cas<'_>, policy: &[Option<ActionId>]) -> Vec<bool> {
    let mut seen = vec![false; cas.n_states()];
    let start = cas.initial_state();
    seen[start.index()] = true;
    let mut stack = vec![start];
    let mut succ: Vec<Successor> = Vec::new();
    while let Some(s) = stack.pop() {
        let Some(a) = policy[s.index()] else {
            continue;
        };
        succ.clear();
        cas.successors(s, a, &mut succ);
        for x in &succ {
            if !seen[x.state.index()] {
                seen[x.state.index()] = true;
                stack.push(x.state);
            }
        }
    }
    seen
}

/// A number rounded to 6 decimals, without trailing zeros (`inf`, `NaN` as they are).
fn number(x: f64) -> String {
    if !x.is_finite() {
        return x.to_string();
    }
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}
