//! What the runner, the report and the operator ask of the lift: `impl TaskDomain for Lift`
//! (its tasks and their models, its takeover τ, a `Scene` picture).

use std::any::Any;

use cas_bundle::domain::Takeover;
use cas_bundle::{Picture, Task, TaskChoice, TaskDomain, TaskSpec};
use cas_domain::{DomainModel, StateId};
use rand::RngExt;
use rand::rngs::ChaCha8Rng;

use crate::lift::{Door, Lift, PLACES};
use crate::{KIND, NAME};

impl TaskDomain for Lift {
    fn kind(&self) -> &'static str {
        NAME
    }

    fn base_model(&self) -> &DomainModel {
        &self.model
    }

    fn tasks(&self) -> &'static [&'static str] {
        KIND.tasks
    }

    fn check_task(&self, task: &TaskSpec) -> Result<(), String> {
        match task {
            TaskSpec::DomainTask => Ok(()),
            TaskSpec::Fixed { start, goal } => self.fixed(start, goal).map(|_| ()),
            other => Err(format!(
                "the lift takes no {} task (it takes DomainTask: a start floor of domain.ron's \
                 `start` to its `goal`; or Fixed(start: FLOOR, goal: FLOOR))",
                other.name()
            )),
        }
    }

    fn draw_task(&self, task: &TaskSpec, rng: &mut ChaCha8Rng) -> Result<Task, String> {
        self.check_task(task)?;
        match task {
            TaskSpec::Fixed { start, goal } => {
                let (s, g) = self.fixed(start, goal)?;
                Ok(self.task(s, g))
            }
            _ => {
                let n = self.starts.len();
                // One start needs no draw, so the task stream is untouched.
                let k = if n > 1 { rng.random_range(0..n) } else { 0 };
                Ok(self.task(self.starts[k], self.goal))
            }
        }
    }

    fn task_model(&self, task: &Task) -> Result<DomainModel, String> {
        let (s, g) = self.fixed(&task.start, &task.goal)?;
        self.model
            .with_task(self.state(s, "bay"), [self.state(g, "bay")])
            .map_err(|e| e.to_string())
    }

    fn session_task(
        &self,
        spec_task: Option<&TaskSpec>,
        choice: &TaskChoice<'_>,
    ) -> Result<(DomainModel, String), String> {
        if choice.location.is_some() {
            return Err(
                "--location is for the AV; the lift takes --start FLOOR and --goal FLOOR".into(),
            );
        }
        if let Some(task) = spec_task {
            self.check_task(task)?;
        }
        let (spec_start, spec_goal) = match spec_task {
            Some(TaskSpec::Fixed { start, goal }) => (Some(start.as_str()), Some(goal.as_str())),
            _ => (None, None),
        };
        let start = choice
            .start
            .or(spec_start)
            .unwrap_or(&self.floors[self.starts[0]].name);
        let goal = choice
            .goal
            .or(spec_goal)
            .unwrap_or(&self.floors[self.goal].name);
        let (s, g) = self.fixed(start, goal)?;
        let task = self.task(s, g);
        let dm = self.task_model(&task)?;
        Ok((dm, format!("{} → {}", task.start, task.goal)))
    }

    fn takeover(&self) -> Option<Takeover<'_>> {
        Some(Box::new(move |s, a| Lift::takeover(self, s, a)))
    }

    fn picture(&self) -> Picture {
        Picture::Scene {
            title: " freight lift ",
            width: self.width,
        }
    }

    /// The floors top down, each `floor  bay  landing  door  car` with the robot (`R`) in
    /// its place and the goal bay marked `G`.
    fn scene(&self, s: StateId) -> Option<String> {
        if s.index() >= self.model.n_states() {
            return None;
        }
        let w = self.floors.iter().map(|f| f.name.len()).max().unwrap_or(0);
        let mut lines = vec![format!("{:<w$}  bay  landing  door   car", "floor")];
        for (k, f) in self.floors.iter().enumerate().rev() {
            let mark = |p: usize| {
                if self.state(k, PLACES[p]) == s {
                    "[R]"
                } else if p == 0 && k == self.goal {
                    "[G]"
                } else {
                    "[ ]"
                }
            };
            let door = match f.door {
                Door::Plain => "plain",
                Door::Fire => "FIRE ",
            };
            lines.push(format!(
                "{:<w$}  {}  {}      {door}  {}",
                f.name,
                mark(0),
                mark(1),
                mark(2)
            ));
        }
        Some(lines.join("\n"))
    }

    fn legend(&self) -> Vec<(&'static str, &'static str)> {
        vec![
            ("R", "the robot"),
            ("G", "the dispatch bay (domain.ron's goal)"),
            ("FIRE", "a fire door (jams more often)"),
        ]
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cas_domain::{SourceFile, Ssp};

    use crate::FILES;

    fn bundled() -> Lift {
        Lift::from_source(&SourceFile::new("domain/domain.ron", FILES[0].1)).unwrap()
    }

    #[test]
    fn the_bundled_lift_has_three_states_per_floor_and_reaches_its_goal() {
        let lift = bundled();
        let dm = lift.model();
        assert_eq!(dm.n_states(), 9);
        assert_eq!(dm.state_name(dm.initial_state()), "ground:bay");
        assert_eq!(dm.goals(), [lift.state(2, "bay")]);
        assert_eq!(dm.feature(lift.state(1, "landing"), "door"), Some("fire"));
        assert!(dm.schema().is_hidden(dm.schema().index("busy").unwrap()));
        let task = lift
            .draw_task(
                &TaskSpec::Fixed {
                    start: "first".into(),
                    goal: "ground".into(),
                },
                &mut rand::SeedableRng::seed_from_u64(1),
            )
            .unwrap();
        let down = lift.task_model(&task).unwrap();
        assert_eq!(down.state_name(down.initial_state()), "first:bay");
        assert_eq!(down.goals(), [lift.state(0, "bay")]);
        let open = dm.action_id("open").unwrap();
        assert_eq!(
            lift.takeover(lift.state(1, "landing"), open),
            [(lift.state(1, "car"), 1.0)]
        );
        let scene = lift.scene(dm.initial_state()).unwrap();
        assert!(
            scene.lines().last().unwrap().starts_with("ground  [R]"),
            "{scene}"
        );
        assert!(scene.contains("second  [G]"), "{scene}");
        assert!(lift.check_task(&TaskSpec::RandomRooms).is_err());
    }
}
