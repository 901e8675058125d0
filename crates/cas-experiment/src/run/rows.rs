//! An episode's log as the report's rows, and where a trial's rows go ([`TrialSink`]: the
//! trial's CSV files, or memory).

use cas_agent::{EpisodeLog, Plan};
use cas_autonomy::{Level, Levels};
use cas_domain::{DomainModel, StateId};
use cas_feedback::Signal;
use cas_report::{
    ActionsPerLevelRow, EpisodeRow, FeedbackEvent, FeedbackRow, LevelOptimalityRow, PolicyRow,
    ReportError, TrialWriter,
};

use super::judge::EpisodeVerdict;
use cas_bundle::bundle::DomainBundle;
use cas_bundle::domain::Task;

/// Where the trial loop puts its rows, in each file's order: a [`TrialWriter`] (the trial's
/// CSV files) or [`TrialRows`] (memory).
pub trait TrialSink {
    /// A row of `episodes.csv`.
    ///
    /// # Errors
    /// A row that cannot be written.
    fn episode(&mut self, row: &EpisodeRow) -> Result<(), ReportError>;
    /// A row of `level_optimality.csv`.
    ///
    /// # Errors
    /// A row that cannot be written.
    fn level_optimality(&mut self, row: &LevelOptimalityRow) -> Result<(), ReportError>;
    /// A row of `actions_per_level.csv`.
    ///
    /// # Errors
    /// A row that cannot be written.
    fn actions_per_level(&mut self, row: &ActionsPerLevelRow) -> Result<(), ReportError>;
    /// A row of `feedback.csv`.
    ///
    /// # Errors
    /// A row that cannot be written.
    fn feedback(&mut self, row: &FeedbackRow) -> Result<(), ReportError>;
    /// A row of `policy.csv`.
    ///
    /// # Errors
    /// A row that cannot be written.
    fn policy(&mut self, row: &PolicyRow) -> Result<(), ReportError>;
}

impl TrialSink for TrialWriter {
    fn episode(&mut self, row: &EpisodeRow) -> Result<(), ReportError> {
        TrialWriter::episode(self, row)
    }
    fn level_optimality(&mut self, row: &LevelOptimalityRow) -> Result<(), ReportError> {
        TrialWriter::level_optimality(self, row)
    }
    fn actions_per_level(&mut self, row: &ActionsPerLevelRow) -> Result<(), ReportError> {
        TrialWriter::actions_per_level(self, row)
    }
    fn feedback(&mut self, row: &FeedbackRow) -> Result<(), ReportError> {
        TrialWriter::feedback(self, row)
    }
    fn policy(&mut self, row: &PolicyRow) -> Result<(), ReportError> {
        TrialWriter::policy(self, row)
    }
}

/// A trial's rows in memory, file by file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrialRows {
    /// `episodes.csv`.
    pub episodes: Vec<EpisodeRow>,
    /// `level_optimality.csv`.
    pub level_optimality: Vec<LevelOptimalityRow>,
    /// `actions_per_level.csv`.
    pub actions_per_level: Vec<ActionsPerLevelRow>,
    /// `feedback.csv`.
    pub feedback: Vec<FeedbackRow>,
    /// `policy.csv`.
    pub policy: Vec<PolicyRow>,
}

impl TrialSink for TrialRows {
    fn episode(&mut self, row: &EpisodeRow) -> Result<(), ReportError> {
        self.episodes.push(row.clone());
        Ok(())
    }
    fn level_optimality(&mut self, row: &LevelOptimalityRow) -> Result<(), ReportError> {
        self.level_optimality.push(row.clone());
        Ok(())
    }
    fn actions_per_level(&mut self, row: &ActionsPerLevelRow) -> Result<(), ReportError> {
        self.actions_per_level.push(row.clone());
        Ok(())
    }
    fn feedback(&mut self, row: &FeedbackRow) -> Result<(), ReportError> {
        self.feedback.push(row.clone());
        Ok(())
    }
    fn policy(&mut self, row: &PolicyRow) -> Result<(), ReportError> {
        self.policy.push(row.clone());
        Ok(())
    }
}

/// The plan's action and level in every state at the start level, as `policy.csv` rows (with
/// the state's grid cell where the domain has one).
pub(super) fn policy_rows(
    bundle: &DomainBundle,
    dm: &DomainModel,
    plan: &Plan,
    trial: u32,
    episode: u32,
    out: &mut Vec<PolicyRow>,
) {
    let levels = bundle.levels();
    let n_levels = levels.len();
    let start_level = bundle.cas.start_level;
    for i in 0..dm.n_states() {
        let s = StateId::new(i);
        let s_bar = StateId::new(i * n_levels + start_level.index());
        let Some((a, l)) = plan.action(s_bar) else {
            continue;
        };
        let cell = bundle.domain.cell_of(s);
        out.push(PolicyRow {
            trial,
            episode,
            state: dm.state_name(s).to_string(),
            row: cell.map(|c| c.0),
            col: cell.map(|c| c.1),
            action: dm.action_name(a).to_string(),
            level: levels.name(l).to_string(),
        });
    }
}

/// Episode `episode`'s rows into `sink`: every answer (`feedback.csv`), the episode
/// (`episodes.csv`) and its actions per level; returns its number of feedback signals.
pub(super) fn episode_rows(
    levels: &Levels,
    dm: &DomainModel,
    task: &Task,
    log: &EpisodeLog,
    verdict: EpisodeVerdict,
    (trial, episode): (u32, u32),
    sink: &mut dyn TrialSink,
) -> Result<u64, ReportError> {
    let mut counts = [0u64; 4];
    let mut per_level = vec![0u64; levels.len()];
    let mut perms = 0usize;
    for (k, step) in log.steps.iter().enumerate() {
        per_level[step.level.index()] += 1;
        let row = |level: Level, signal| FeedbackRow {
            trial,
            episode,
            step: k as u64,
            state: dm.state_name(step.state).to_string(),
            action: dm.action_name(step.action).to_string(),
            level: levels.name(level).to_string(),
            signal,
        };
        if let Some((level, granted)) = step.permission {
            perms += 1;
            let signal = if granted {
                FeedbackEvent::Grant
            } else {
                FeedbackEvent::Refuse
            };
            sink.feedback(&row(level, signal))?;
        }
        if let Some(sigma) = step.signal {
            let signal = FeedbackEvent::Signal(sigma);
            counts[signal.index()] += 1;
            sink.feedback(&row(step.level, signal))?;
        }
        if step.withdrawn {
            sink.feedback(&row(step.level, FeedbackEvent::Withdraw))?;
        }
    }
    // Requests made after execution (the authors' update) are logged at step = steps.
    for req in log.permission_requests.iter().skip(perms) {
        sink.feedback(&FeedbackRow {
            trial,
            episode,
            step: log.steps.len() as u64,
            state: dm.state_name(req.state).to_string(),
            action: dm.action_name(req.action).to_string(),
            level: levels.name(req.level).to_string(),
            signal: if req.granted {
                FeedbackEvent::Grant
            } else {
                FeedbackEvent::Refuse
            },
        })?;
    }
    let row = EpisodeRow {
        trial,
        episode,
        start: task.start.clone(),
        goal: task.goal.clone(),
        expected_cost: log.expected_cost,
        realised_cost: log.realised_cost,
        steps: log.steps.len() as u64,
        truncated: log.truncated,
        signals_approve: counts[FeedbackEvent::Signal(Signal::Approve).index()],
        signals_disapprove: counts[FeedbackEvent::Signal(Signal::Disapprove).index()],
        signals_override: counts[FeedbackEvent::Signal(Signal::Override).index()],
        signals_none: counts[FeedbackEvent::Signal(Signal::None).index()],
        competence_cost: Some(verdict.competence_cost),
        steps_at_competence: Some(verdict.steps_at_competence),
    };
    sink.episode(&row)?;
    for l in levels.iter() {
        sink.actions_per_level(&ActionsPerLevelRow {
            trial,
            episode,
            level: levels.name(l).to_string(),
            count: per_level[l.index()],
        })?;
    }
    Ok(row.feedback_signals())
}
