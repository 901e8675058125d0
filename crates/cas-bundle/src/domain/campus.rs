//! The campus delivery robot ([`cas_campus::Campus`]) as a [`TaskDomain`].

use std::any::Any;
use std::sync::Arc;

use cas_campus::Campus;
use cas_domain::{DomainModel, FileError, SourceFile, StateId};
use rand::RngExt;
use rand::rngs::ChaCha8Rng;

use super::{DomainKind, Picture, Task, TaskChoice, TaskDomain, TaskSpec, unlocated};

/// The campus kind: `kind: "campus"` (or, in a file without `kind`, a `map` field).
pub(super) const KIND: DomainKind = DomainKind {
    name: "campus",
    description: "the campus delivery robot of AAMAS 2020 §6: a grid map with rooms, doors and crosswalks",
    tasks: &["Fixed", "RandomRooms"],
    load,
    bundled: Some(("domains/campus", &cas_campus::bundled::FILES)),
};

fn load(src: &SourceFile) -> Result<Arc<dyn TaskDomain>, Vec<FileError>> {
    match Campus::from_sources(src) {
        Ok(c) => Ok(Arc::new(c)),
        Err(e) => Err(unlocated(src, e.problems(), e.to_string())),
    }
}

impl TaskDomain for Campus {
    fn kind(&self) -> &'static str {
        KIND.name
    }

    fn base_model(&self) -> &DomainModel {
        self.model()
    }

    fn tasks(&self) -> &'static [&'static str] {
        KIND.tasks
    }

    fn check_task(&self, task: &TaskSpec) -> Result<(), String> {
        match task {
            TaskSpec::Fixed { start, goal } => {
                self.domain_model(start, goal).map_err(|e| e.to_string())?;
                Ok(())
            }
            TaskSpec::RandomRooms => {
                if self.rooms().len() < 2 {
                    return Err("RandomRooms needs at least two rooms".into());
                }
                let bad = self.unreachable_pairs();
                match bad.first() {
                    None => Ok(()),
                    Some((s, g)) => Err(format!(
                        "RandomRooms needs every pair of rooms to be solvable; {} are not \
                         (first: `{s}` → `{g}`)",
                        bad.len()
                    )),
                }
            }
            other => Err(format!("the campus takes no {} task", other.name())),
        }
    }

    fn draw_task(&self, task: &TaskSpec, rng: &mut ChaCha8Rng) -> Result<Task, String> {
        match task {
            TaskSpec::Fixed { start, goal } => Ok(Task {
                start: start.clone(),
                goal: goal.clone(),
                name: None,
                key: (0, 0),
            }),
            TaskSpec::RandomRooms => {
                let n = self.rooms().len();
                if n < 2 {
                    return Err("RandomRooms needs at least two rooms".into());
                }
                let s = rng.random_range(0..n);
                let mut g = rng.random_range(0..n - 1);
                if g >= s {
                    g += 1;
                }
                Ok(Task {
                    start: self.rooms()[s].name.clone(),
                    goal: self.rooms()[g].name.clone(),
                    name: None,
                    key: (s, g),
                })
            }
            other => Err(format!("the campus takes no {} task", other.name())),
        }
    }

    fn task_model(&self, task: &Task) -> Result<DomainModel, String> {
        self.domain_model(&task.start, &task.goal)
            .map_err(|e| e.to_string())
    }

    fn session_task(
        &self,
        spec_task: Option<&TaskSpec>,
        choice: &TaskChoice<'_>,
    ) -> Result<(DomainModel, String), String> {
        if choice.location.is_some() {
            return Err("--location is for the AV domain, not campus".into());
        }
        let (spec_start, spec_goal) = match spec_task {
            Some(TaskSpec::Fixed { start, goal }) => (start.as_str(), goal.as_str()),
            _ => self.task(),
        };
        let start = choice.start.unwrap_or(spec_start);
        let goal = choice.goal.unwrap_or(spec_goal);
        let dm = self.domain_model(start, goal).map_err(|e| e.to_string())?;
        Ok((dm, format!("{start} → {goal}")))
    }

    fn cell_of(&self, s: StateId) -> Option<(u32, u32)> {
        Campus::cell_of(self, s).map(|(r, col)| (u32::try_from(r).unwrap_or(u32::MAX), col as u32))
    }

    /// The glyphs of [`TaskDomain::picture`].
    fn legend(&self) -> Vec<(&'static str, &'static str)> {
        vec![
            ("#", "blocked"),
            (".", "free"),
            ("a–z", "a room"),
            ("+", "a door"),
            ("=", "a crosswalk"),
        ]
    }

    /// `#` blocked, `.` free, a room's letter, `+` door, `=` crosswalk.
    fn picture(&self) -> Picture {
        let (rows, cols) = self.map_size();
        let mut grid = vec![vec!['#'; cols]; rows];
        for (r, line) in grid.iter_mut().enumerate() {
            for (col, ch) in line.iter_mut().enumerate() {
                if self.states_at(r, col).next().is_some() {
                    *ch = '.';
                }
            }
        }
        for d in self.doors() {
            grid[d.cell.0][d.cell.1] = '+';
        }
        for x in self.crosswalks() {
            grid[x.cell.0][x.cell.1] = '=';
        }
        for room in self.rooms() {
            grid[room.cell.0][room.cell.1] = room.name.chars().next().unwrap_or('?');
        }
        Picture::Map(grid)
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}
