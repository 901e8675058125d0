//! Cross-crate integration tests.
mod architecture;
mod compose;
mod corpus;
mod dependencies;
mod explicit;
mod fuzz_corpus;
mod mutations;
mod ron_files;
mod solver;
mod solver_layers;
mod storm_example;
mod workspace;
