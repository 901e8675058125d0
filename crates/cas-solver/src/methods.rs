//! The algorithms, on the quotient model ([`crate::reduction::quotient::Quotient`]), one file
//! per method; `shared` holds what they all use.
//!
//! The quotient satisfies the standard SSP assumptions (Bertsekas & Tsitsiklis): every
//! state has a proper policy (qualitative precomputation) and every end component contains a
//! positive-cost row (zero-cost ones are collapsed). Hence the Bellman operator B has the
//! unique fixed point V*, value iteration converges to it from any start, and
//!
//! * B is monotone and V* = B·V*, so any U ≥ V* stays ≥ V* under (Jacobi or Gauss–Seidel)
//!   sweeps, and any L ≤ V* stays ≤ V* — this alone makes interval iteration sound, whether
//!   or not the upper start is a super-solution;
//! * any U with B·U ≤ U is ≥ V*, and any L with B·L ≥ L is ≤ V* (iterate to the fixed point),
//!   which is how bounds are proven a posteriori for the other methods and for warm starts.
//!
//! Inside this layer: `shared` ← `proper`, `certify` ← `bounds`, `interval`, `value`;
//! `policy_rows` ← `policy`, `warm_policy`.

pub(crate) mod bounds;
pub(crate) mod certify;
pub(crate) mod interval;
pub(crate) mod policy;
pub(crate) mod policy_rows;
pub(crate) mod proper;
pub(crate) mod shared;
pub(crate) mod value;
pub(crate) mod warm_policy;
