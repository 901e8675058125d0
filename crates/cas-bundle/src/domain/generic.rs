//! The generic domain written out in RON ([`cas_generic::Generic`]) as a [`TaskDomain`].

use std::any::Any;
use std::sync::Arc;

use cas_domain::{DomainModel, FileError, SourceFile};
use cas_generic::Generic;
use rand::RngExt;
use rand::rngs::ChaCha8Rng;

use super::{DomainKind, Picture, Takeover, Task, TaskChoice, TaskDomain, TaskSpec};

/// The generic kind: `kind: "generic"` (a file without `kind` is never taken for one).
pub(super) const KIND: DomainKind = DomainKind {
    name: cas_generic::KIND,
    description: "any finite SSP written out in RON: named states with features, actions, transitions, costs, start and goal sets",
    tasks: &["DomainTask"],
    load,
    bundled: Some((cas_generic::bundled::DIR, &cas_generic::bundled::FILES)),
};

fn load(src: &SourceFile) -> Result<Arc<dyn TaskDomain>, Vec<FileError>> {
    Generic::from_sources(src)
        .map(|g| Arc::new(g) as Arc<dyn TaskDomain>)
        .map_err(|e| e.problems)
}

/// The message for a task of another kind.
fn not_taken(task: &TaskSpec) -> String {
    format!(
        "the generic domain takes no {} task (it takes DomainTask: its own start and goal sets)",
        task.name()
    )
}

/// The goal set's names, as `episodes.csv` and labels give them (`a|b`).
fn goal_names(g: &Generic) -> String {
    let dm = g.model();
    g.goals()
        .iter()
        .map(|&s| dm.state_name(s))
        .collect::<Vec<_>>()
        .join("|")
}

/// The task from start `k` of the start set.
fn from_start(g: &Generic, k: usize) -> Task {
    Task {
        start: g.model().state_name(g.starts()[k]).to_string(),
        goal: goal_names(g),
        name: None,
        key: (k, 0),
    }
}

/// The position of the start called `name` in the start set.
fn start_index(g: &Generic, name: &str) -> Result<usize, String> {
    let dm = g.model();
    g.starts()
        .iter()
        .position(|&s| dm.state_name(s) == name)
        .ok_or_else(|| {
            let names: Vec<&str> = g.starts().iter().map(|&s| dm.state_name(s)).collect();
            format!(
                "`{name}` is not in the start set (start: {})",
                names.join(", ")
            )
        })
}

impl TaskDomain for Generic {
    fn kind(&self) -> &'static str {
        KIND.name
    }

    fn base_model(&self) -> &DomainModel {
        self.model()
    }

    fn tasks(&self) -> &'static [&'static str] {
        KIND.tasks
    }

    fn input_files(&self) -> Vec<(std::path::PathBuf, Vec<u8>)> {
        self.model_files().to_vec()
    }

    fn check_task(&self, task: &TaskSpec) -> Result<(), String> {
        match task {
            TaskSpec::DomainTask => Ok(()),
            other => Err(not_taken(other)),
        }
    }

    fn draw_task(&self, task: &TaskSpec, rng: &mut ChaCha8Rng) -> Result<Task, String> {
        match task {
            TaskSpec::DomainTask => {
                let n = self.starts().len();
                // One start needs no draw, so the task stream is untouched.
                let k = if n > 1 { rng.random_range(0..n) } else { 0 };
                Ok(from_start(self, k))
            }
            other => Err(not_taken(other)),
        }
    }

    fn task_model(&self, task: &Task) -> Result<DomainModel, String> {
        let k = start_index(self, &task.start)?;
        self.model_from(self.starts()[k]).map_err(|e| e.to_string())
    }

    fn session_task(
        &self,
        spec_task: Option<&TaskSpec>,
        choice: &TaskChoice<'_>,
    ) -> Result<(DomainModel, String), String> {
        if choice.goal.is_some() || choice.location.is_some() {
            return Err(
                "--goal and --location are for the campus and the AV; a generic domain's goal \
                 set is its own (--start picks a state of its start set)"
                    .into(),
            );
        }
        if let Some(task) = spec_task {
            self.check_task(task)?;
        }
        let k = match choice.start {
            Some(name) => start_index(self, name)?,
            None => 0,
        };
        let task = from_start(self, k);
        let dm = self.task_model(&task)?;
        Ok((dm, format!("{} → {}", task.start, task.goal)))
    }

    fn takeover(&self) -> Option<Takeover<'_>> {
        self.has_takeover()
            .then(|| Box::new(move |s, a| Generic::takeover(self, s, a)) as Takeover<'_>)
    }

    fn picture(&self) -> Picture {
        Picture::Text
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;

    use super::*;
    use crate::DomainBundle;

    #[test]
    fn the_toy_takes_its_own_task_and_refuses_the_others() {
        let bundle = DomainBundle::bundled("generic", "kappa.ron").unwrap();
        let d = &bundle.domain;
        assert_eq!(d.kind(), "generic");
        assert!(d.check_task(&TaskSpec::DomainTask).is_ok());
        let e = d.check_task(&TaskSpec::RandomRooms).unwrap_err();
        assert_eq!(
            e,
            "the generic domain takes no RandomRooms task (it takes DomainTask: its own start and goal sets)"
        );
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        assert!(d.draw_task(&TaskSpec::RandomLocation, &mut rng).is_err());
        let task = d.draw_task(&TaskSpec::DomainTask, &mut rng).unwrap();
        assert_eq!(
            (task.start.as_str(), task.goal.as_str()),
            ("dock", "office")
        );
        let dm = d.task_model(&task).unwrap();
        assert_eq!(dm.n_states(), 5);
        let (_, label) = d
            .session_task(Some(&TaskSpec::DomainTask), &TaskChoice::default())
            .unwrap();
        assert_eq!(label, "dock → office");
        let wrong = TaskChoice {
            start: Some("office"),
            ..TaskChoice::default()
        };
        let e = d.session_task(None, &wrong).unwrap_err();
        assert!(
            e.contains("`office` is not in the start set (start: dock)"),
            "{e}"
        );
        assert_eq!(d.picture(), Picture::Text);
        assert!(
            d.takeover().is_some(),
            "the toy's domain.ron has takeover rules"
        );
    }
}
