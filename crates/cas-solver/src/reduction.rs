//! From the compiled model to the quotient the methods iterate: the qualitative analysis
//! (Prob1E, allowed rows, a backward BFS order), the zero-cost end components, and the
//! quotient by them.
//!
//! Inside this layer: `qualitative` ← `end_components` ← `quotient`.

pub(crate) mod end_components;
pub(crate) mod qualitative;
pub(crate) mod quotient;
