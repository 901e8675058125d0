//! Typed dense ids and the successor record.

use std::fmt;

/// A dense state index into `0..Ssp::n_states()`.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct StateId(u32);

/// A model-local action id (for a CAS, an encoded (action, level) pair).
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ActionId(u32);

macro_rules! dense_id {
    ($name:ident, $prefix:literal) => {
        impl $name {
            /// Wraps a dense index.
            ///
            /// # Panics
            /// If `index` does not fit in a `u32` (models are limited to 2³² − 1 ids).
            #[inline]
            pub fn new(index: usize) -> Self {
                match u32::try_from(index) {
                    Ok(raw) => Self(raw),
                    Err(_) => panic!("{} index {index} exceeds u32::MAX", stringify!($name)),
                }
            }
            /// The dense index.
            #[inline]
            pub fn index(self) -> usize {
                self.0 as usize
            }
            /// The raw `u32`.
            #[inline]
            pub fn raw(self) -> u32 {
                self.0
            }
        }
        impl fmt::Debug for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, concat!($prefix, "{}"), self.0)
            }
        }
        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "{}", self.0)
            }
        }
    };
}

dense_id!(StateId, "s");
dense_id!(ActionId, "a");

/// One outcome of T(s, a, ·): the successor state and its probability.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Successor {
    /// The successor state s′.
    pub state: StateId,
    /// T(s, a, s′), in (0, 1].
    pub prob: f64,
}

impl Successor {
    /// A successor `state` reached with probability `prob`.
    #[inline]
    pub fn new(state: StateId, prob: f64) -> Self {
        Successor { state, prob }
    }
}

/// Sorts `succ[from..]` by state and sums the probabilities of repeated successors, so each
/// state appears once. The sort is stable, so repeated entries are summed in input order and
/// the sum is reproducible.
///
/// ```
/// use cas_ssp::{StateId, Successor, coalesce};
///
/// let s = |i| StateId::new(i);
/// let mut row = vec![Successor::new(s(9), 1.0), Successor::new(s(2), 0.25), Successor::new(s(1), 0.5), Successor::new(s(2), 0.25)];
/// coalesce(&mut row, 1);
/// assert_eq!(row, [Successor::new(s(9), 1.0), Successor::new(s(1), 0.5), Successor::new(s(2), 0.5)]);
/// ```
pub fn coalesce(succ: &mut Vec<Successor>, from: usize) {
    succ[from..].sort_by_key(|x| x.state);
    let mut w = from;
    for k in from..succ.len() {
        if w > from && succ[w - 1].state == succ[k].state {
            succ[w - 1].prob += succ[k].prob;
        } else {
            succ[w] = succ[k];
            w += 1;
        }
    }
    succ.truncate(w);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_round_trip_and_print() {
        let s = StateId::new(7);
        assert_eq!(s.index(), 7);
        assert_eq!(format!("{s:?} {s}"), "s7 7");
        assert_eq!(format!("{:?}", ActionId::new(3)), "a3");
    }

    #[test]
    #[should_panic(expected = "exceeds u32::MAX")]
    fn oversized_index_panics_as_documented() {
        let _ = StateId::new(u32::MAX as usize + 1);
    }
}
