//! An example downstream crate: a domain kind of its own, `lift` (a freight lift in a
//! warehouse), written against the public API of `cas` only and registered at run time, so the
//! whole `cas` command line (run directories, plots, summary, `operate`, `inspect`, `list`,
//! `new`) works on it without a change to the `cas` workspace. See `docs/own-kind.md`.
//!
//! - [`Lift`]: the domain, loaded from its own `domain.ron` ([`Lift::from_source`]; every
//!   problem located at `file:line:col` and its field, never a panic) and built with
//!   [`cas_domain::DomainBuilder`].
//! - `impl TaskDomain for Lift`: what the runner, the report and the operator ask of it.
//! - [`KIND`]: the [`DomainKind`] to register: its name, loader and bundled files (this
//!   crate's `domain/` directory, for `cas-lift new DIR --from lift`).
//! - The binary `cas-lift` (`src/main.rs`): `cas_cli::main_with(&[KIND])`.
//!
//! `lift` holds the domain and its model, `loader` the loader of `domain.ron`, `task_domain` the
//! `TaskDomain` impl.
//!
//! # The domain
//! Floors, bottom up; on each a bay, a landing before the lift door, and the lift car. The
//! robot drives a pallet from a start floor's bay to the goal floor's bay: through the lift
//! (`drive` to the landing, `open` the door into the car, which jams with some chance,
//! `up`/`down` a floor, `exit` to the bay) or up the long `ramp` from a bay to the bay one
//! floor up. Features: `place` (bay, landing, car), `door` (the floor's: plain or fire),
//! `floor` (its name) and the hidden `busy` (people on the floor), which only the human sees.

use std::sync::Arc;

use cas_bundle::{DomainKind, TaskDomain};
use cas_domain::{FileError, SourceFile};

mod lift;
mod loader;
mod task_domain;

pub use lift::{Door, Floor, Lift};

/// The kind's name, as `domain.ron`'s `kind` gives it.
pub const NAME: &str = "lift";

/// The kind's domain directory, compiled in: `cas-lift new DIR --from lift` writes it, and
/// `DomainBundle::bundled("lift", …)` loads it.
pub const FILES: [(&str, &str); 7] = [
    ("domain.ron", include_str!("../domain/domain.ron")),
    ("levels.ron", include_str!("../domain/levels.ron")),
    ("kappa.ron", include_str!("../domain/kappa.ron")),
    ("feedback.ron", include_str!("../domain/feedback.ron")),
    ("cas.ron", include_str!("../domain/cas.ron")),
    ("human.ron", include_str!("../domain/human.ron")),
    ("experiment.ron", include_str!("../domain/experiment.ron")),
];

/// The `lift` kind, to register ([`cas_bundle::domain::register`], or
/// `cas_cli::main_with(&[KIND])`).
pub const KIND: DomainKind = DomainKind {
    name: NAME,
    description: "a freight lift in a warehouse: floors with bays, landings and doors, a lift and ramps (example downstream kind)",
    tasks: &["DomainTask", "Fixed"],
    load,
    bundled: Some(("examples/downstream-kind/domain", &FILES)),
};

/// The loader of [`KIND`].
fn load(src: &SourceFile) -> Result<Arc<dyn TaskDomain>, Vec<FileError>> {
    Lift::from_source(src).map(|lift| Arc::new(lift) as Arc<dyn TaskDomain>)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn registering_the_kind_twice_is_refused_naming_it() {
        cas_bundle::domain::register(KIND).unwrap();
        assert_eq!(
            cas_bundle::domain::register(KIND),
            Err(cas_bundle::RegisterError::AlreadyRegistered(NAME.into()))
        );
        let bundle = cas_bundle::DomainBundle::bundled(NAME, "kappa.ron").unwrap();
        assert_eq!(bundle.domain.kind(), NAME);
        assert!(bundle.domain_as::<Lift>().is_some());
    }
}
