//! Which (s, a) rows a κ update applies to together: the generalisation of grants and
//! withdrawals across features (AAMAS 2020, §6).

use std::collections::BTreeMap;

use cas_domain::DomainModel;

use crate::RowIndex;

/// A partition of the (s, a) rows of a domain into classes that κ updates treat as one: a level
/// granted or withdrawn at one row of a class is granted or withdrawn at every row of it.
///
/// [`KappaClasses::by_features`] puts two rows in one class when they have the same action and
/// their states agree on every visible feature except the generalised ones, i.e. when the agent
/// cannot tell them apart once those features are ignored. The paper's AV "is allowed to
/// generalize what it learns across certain features such as specific map location so it can
/// apply what it learns to other single-lane locations", while "the AV being approved to edge
/// into the oncoming lane when there is an oncoming vehicle far away has no impact on [...]
/// some other distance away" (§6): so the AV generalises over `location` and nothing else.
///
/// ```
/// use cas_autonomy::KappaClasses;
/// use cas_domain::{DomainBuilder, FeatureSchema};
///
/// let schema = FeatureSchema::new([("place", ["a", "b"]), ("light", ["red", "green"])]).unwrap();
/// let mut b = DomainBuilder::new("toy", ["go"], schema);
/// let a_red = b.add_state("a-red", [("place", "a"), ("light", "red")]).unwrap();
/// let b_red = b.add_state("b-red", [("place", "b"), ("light", "red")]).unwrap();
/// let goal = b.add_state("goal", [("place", "a"), ("light", "green")]).unwrap();
/// b.add_action(a_red, "go", 1.0, [(goal, 1.0)]).unwrap();
/// b.add_action(b_red, "go", 1.0, [(goal, 1.0)]).unwrap();
/// b.add_action(goal, "go", 0.0, [(goal, 1.0)]).unwrap();
/// let dm = b.build(a_red, [goal]).unwrap();
/// // Over `place` (feature 0), the two red states share their κ updates; without it they do not.
/// let over_place = KappaClasses::by_features(&dm, &[0]);
/// assert_eq!(over_place.rows_like(0), &[0, 1]);
/// assert_eq!(KappaClasses::by_features(&dm, &[]).rows_like(0), &[0]);
/// assert_eq!(KappaClasses::singletons(dm.n_rows()).rows_like(0), &[0]);
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KappaClasses {
    class_of: Vec<u32>,
    members: Vec<Vec<usize>>,
}

impl KappaClasses {
    /// Every row its own class: updates apply to their (s, a) alone.
    pub fn singletons(n_rows: usize) -> KappaClasses {
        KappaClasses {
            class_of: (0..n_rows as u32).collect(),
            members: (0..n_rows).map(|r| vec![r]).collect(),
        }
    }

    /// Rows with the same action whose states agree on every visible feature of `dm` that is
    /// not in `generalized` (schema indices) form one class. Hidden features are ignored: the
    /// agent cannot see them.
    pub fn by_features(dm: &DomainModel, generalized: &[usize]) -> KappaClasses {
        let schema = dm.schema();
        let kept: Vec<usize> = (0..schema.len())
            .filter(|f| !schema.is_hidden(*f) && !generalized.contains(f))
            .collect();
        let index = RowIndex::of(dm);
        let mut ids: BTreeMap<(cas_domain::ActionId, Vec<u16>), u32> = BTreeMap::new();
        let mut class_of = Vec::with_capacity(index.n_rows());
        let mut members: Vec<Vec<usize>> = Vec::new();
        for r in 0..index.n_rows() {
            let codes = dm.feature_codes(index.row_state(r));
            let key = (
                index.row_action(r),
                kept.iter().map(|&f| codes[f]).collect(),
            );
            let next = members.len() as u32;
            let id = *ids.entry(key).or_insert(next);
            if id == next {
                members.push(Vec::new());
            }
            members[id as usize].push(r);
            class_of.push(id);
        }
        KappaClasses { class_of, members }
    }

    /// The number of rows.
    pub fn n_rows(&self) -> usize {
        self.class_of.len()
    }

    /// The number of classes.
    pub fn n_classes(&self) -> usize {
        self.members.len()
    }

    /// The class of row `r`.
    ///
    /// # Panics
    /// If `r` is out of range.
    pub fn class(&self, r: usize) -> usize {
        self.class_of[r] as usize
    }

    /// Every row of the class of `r` (`r` included), ascending.
    ///
    /// # Panics
    /// If `r` is out of range.
    pub fn rows_like(&self, r: usize) -> &[usize] {
        &self.members[self.class(r)]
    }
}
