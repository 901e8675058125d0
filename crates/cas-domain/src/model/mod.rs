//! The explicit domain model, its feature schema and its builder.

mod builder;
mod domain;
mod error;
mod schema;

pub use builder::DomainBuilder;
pub use domain::DomainModel;
pub use error::DomainError;
pub use schema::FeatureSchema;

#[cfg(test)]
mod tests;
