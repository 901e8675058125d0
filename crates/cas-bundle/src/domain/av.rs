//! AV obstacle passing ([`cas_av::AvPassing`]) as a [`TaskDomain`].

use std::any::Any;
use std::sync::Arc;

use cas_av::AvPassing;
use cas_domain::{DomainModel, FileError, SourceFile, StateId};
use rand::RngExt;
use rand::rngs::ChaCha8Rng;

use super::{DomainKind, Picture, Takeover, Task, TaskChoice, TaskDomain, TaskSpec, unlocated};

/// The AV kind: `kind: "av-passing"` (or, in a file without `kind`, a `locations` field).
pub(super) const KIND: DomainKind = DomainKind {
    name: "av-passing",
    description: "AV obstacle passing of AAMAS 2020 §6: a blocked lane, oncoming and rear traffic, several locations",
    tasks: &["Location", "RandomLocation"],
    load,
    bundled: Some(("domains/av-passing", &cas_av::bundled::FILES)),
};

fn load(src: &SourceFile) -> Result<Arc<dyn TaskDomain>, Vec<FileError>> {
    match AvPassing::from_sources(src) {
        Ok(av) => Ok(Arc::new(av)),
        Err(e) => Err(unlocated(src, e.problems(), e.to_string())),
    }
}

/// The task at location `k`: from its start to its passed state.
fn at(av: &AvPassing, k: usize) -> Task {
    let loc = &av.locations()[k];
    let dm = av.domain_model();
    Task {
        start: dm.state_name(loc.start()).to_string(),
        goal: dm.state_name(loc.passed()).to_string(),
        name: Some(loc.name().to_string()),
        key: (k, 0),
    }
}

impl TaskDomain for AvPassing {
    fn kind(&self) -> &'static str {
        KIND.name
    }

    fn base_model(&self) -> &DomainModel {
        self.domain_model()
    }

    fn tasks(&self) -> &'static [&'static str] {
        KIND.tasks
    }

    fn check_task(&self, task: &TaskSpec) -> Result<(), String> {
        match task {
            TaskSpec::Location(name) => {
                self.location(name).map_err(|e| e.to_string())?;
                Ok(())
            }
            TaskSpec::RandomLocation => Ok(()),
            other => Err(format!("the AV takes no {} task", other.name())),
        }
    }

    fn draw_task(&self, task: &TaskSpec, rng: &mut ChaCha8Rng) -> Result<Task, String> {
        match task {
            TaskSpec::Location(name) => {
                let k = self
                    .locations()
                    .iter()
                    .position(|l| l.name() == name)
                    .ok_or_else(|| format!("no location `{name}`"))?;
                Ok(at(self, k))
            }
            TaskSpec::RandomLocation => {
                let k = rng.random_range(0..self.locations().len());
                Ok(at(self, k))
            }
            other => Err(format!("the AV takes no {} task", other.name())),
        }
    }

    fn task_model(&self, task: &Task) -> Result<DomainModel, String> {
        match &task.name {
            Some(loc) => self.model_for(loc).map_err(|e| e.to_string()),
            None => Err("an AV task needs a location".into()),
        }
    }

    fn session_task(
        &self,
        spec_task: Option<&TaskSpec>,
        choice: &TaskChoice<'_>,
    ) -> Result<(DomainModel, String), String> {
        if choice.start.is_some() || choice.goal.is_some() {
            return Err(
                "--start and --goal are for the campus domain; the AV takes --location".into(),
            );
        }
        let location = match (choice.location, spec_task) {
            (Some(l), _) => l.to_string(),
            (None, Some(TaskSpec::Location(l))) => l.clone(),
            _ => self.locations()[0].name().to_string(),
        };
        let dm = self.model_for(&location).map_err(|e| e.to_string())?;
        Ok((dm, location))
    }

    fn takeover(&self) -> Option<Takeover<'_>> {
        Some(Box::new(move |s, a| AvPassing::takeover(self, s, a)))
    }

    fn picture(&self) -> Picture {
        Picture::Scene {
            title: " road ",
            width: 44,
        }
    }

    fn scene(&self, s: StateId) -> Option<String> {
        Some(AvPassing::scene(self, s))
    }

    /// The symbols of [`AvPassing::scene`]: the top row is the oncoming lane, the bottom row
    /// the AV's own lane.
    fn legend(&self) -> Vec<(&'static str, &'static str)> {
        vec![
            ("top row", "the oncoming lane"),
            ("bottom row", "the AV's lane"),
            ("A", "the AV"),
            ("a", "the AV, edged out"),
            ("X", "a crash"),
            ("r", "a vehicle behind"),
            ("P T …", "the obstacle (its initial)"),
            ("<", "an oncoming vehicle"),
            ("W", "one that waits for the AV"),
            ("?", "the lane unseen"),
            (".", "empty road"),
        ]
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}
