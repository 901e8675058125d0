//! [`TrialWriter`]: how the runner writes one trial's CSV files.

use std::fs;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::ReportError;
use crate::fsio;
use crate::rows::{
    ActionsPerLevelRow, DONE_FILE, EpisodeRow, FeedbackRow, LevelOptimalityRow, PolicyRow,
};

/// One CSV file being written: header first, then rows.
struct CsvFile {
    path: PathBuf,
    writer: csv::Writer<BufWriter<fs::File>>,
}

impl CsvFile {
    fn create(dir: &Path, name: &str, header: &[&str]) -> Result<CsvFile, ReportError> {
        let path = dir.join(name);
        let file = fs::File::create(&path).map_err(|e| ReportError::io(&path, e))?;
        let mut writer = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(BufWriter::new(file));
        writer
            .write_record(header)
            .map_err(|e| ReportError::row(&path, None, e.to_string()))?;
        Ok(CsvFile { path, writer })
    }

    fn write<T: Serialize>(&mut self, row: &T) -> Result<(), ReportError> {
        self.writer
            .serialize(row)
            .map_err(|e| ReportError::row(&self.path, None, e.to_string()))
    }

    fn finish(self) -> Result<(), ReportError> {
        let CsvFile { path, writer } = self;
        let buf = writer
            .into_inner()
            .map_err(|e| ReportError::row(&path, None, e.to_string()))?;
        let file = buf
            .into_inner()
            .map_err(|e| ReportError::io(&path, e.into_error()))?;
        file.sync_all().map_err(|e| ReportError::io(&path, e))
    }
}

/// Writes the five per-trial CSV files of one trial directory (`episodes.csv`,
/// `level_optimality.csv`, `actions_per_level.csv`, `feedback.csv`, `policy.csv`), each with its
/// documented header, even when no row follows.
///
/// Rows are written in the order given; [`aggregate`](crate::aggregate) expects the orders that
/// `docs/output-format.md` documents (episodes in order; per episode, levels in level order). Each
/// row's `trial` must equal the writer's trial index. [`TrialWriter::finish`] flushes and syncs
/// the files; [`TrialWriter::finish_done`] also writes `done.json`, which marks the trial
/// complete, last.
///
/// The writer does not make the directory appear atomically: write into a temporary directory
/// (e.g. `trials/trial-007.tmp/`) and rename it to `trials/trial-007/` afterwards.
///
/// ```
/// use cas_report::{EpisodeRow, TrialWriter};
/// let dir = std::env::temp_dir().join(format!("cas-report-doc-{}", std::process::id()));
/// let mut w = TrialWriter::create(&dir, 0)?;
/// w.episode(&EpisodeRow {
///     trial: 0, episode: 0, start: "a".into(), goal: "b".into(),
///     expected_cost: 3.5, realised_cost: 4.0, steps: 4, truncated: false,
///     signals_approve: 1, signals_disapprove: 0, signals_override: 0, signals_none: 0,
///     competence_cost: Some(3.0), steps_at_competence: Some(4),
/// })?;
/// w.finish_done("{}\n")?;
/// assert!(dir.join("done.json").exists());
/// # std::fs::remove_dir_all(&dir).unwrap();
/// # Ok::<(), cas_report::ReportError>(())
/// ```
pub struct TrialWriter {
    dir: PathBuf,
    trial: u32,
    episodes: CsvFile,
    level_optimality: CsvFile,
    actions_per_level: CsvFile,
    feedback: CsvFile,
    policy: CsvFile,
}

impl TrialWriter {
    /// Creates `dir` (and its parents) and the five CSV files in it, overwriting existing ones,
    /// for trial `trial`.
    pub fn create(dir: impl AsRef<Path>, trial: u32) -> Result<TrialWriter, ReportError> {
        let dir = dir.as_ref().to_path_buf();
        fsio::create_dir(&dir)?;
        Ok(TrialWriter {
            episodes: CsvFile::create(&dir, EpisodeRow::FILE, EpisodeRow::HEADER)?,
            level_optimality: CsvFile::create(
                &dir,
                LevelOptimalityRow::FILE,
                LevelOptimalityRow::HEADER,
            )?,
            actions_per_level: CsvFile::create(
                &dir,
                ActionsPerLevelRow::FILE,
                ActionsPerLevelRow::HEADER,
            )?,
            feedback: CsvFile::create(&dir, FeedbackRow::FILE, FeedbackRow::HEADER)?,
            policy: CsvFile::create(&dir, PolicyRow::FILE, PolicyRow::HEADER)?,
            dir,
            trial,
        })
    }

    /// The trial directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn check_trial(&self, file: &str, trial: u32) -> Result<(), ReportError> {
        if trial == self.trial {
            Ok(())
        } else {
            Err(ReportError::row(
                &self.dir.join(file),
                None,
                format!(
                    "row for trial {trial} given to the writer of trial {}",
                    self.trial
                ),
            ))
        }
    }

    /// Appends a row to `episodes.csv`.
    pub fn episode(&mut self, row: &EpisodeRow) -> Result<(), ReportError> {
        self.check_trial(EpisodeRow::FILE, row.trial)?;
        self.episodes.write(row)
    }

    /// Appends a row to `level_optimality.csv`.
    pub fn level_optimality(&mut self, row: &LevelOptimalityRow) -> Result<(), ReportError> {
        self.check_trial(LevelOptimalityRow::FILE, row.trial)?;
        self.level_optimality.write(row)
    }

    /// Appends a row to `actions_per_level.csv`.
    pub fn actions_per_level(&mut self, row: &ActionsPerLevelRow) -> Result<(), ReportError> {
        self.check_trial(ActionsPerLevelRow::FILE, row.trial)?;
        self.actions_per_level.write(row)
    }

    /// Appends a row to `feedback.csv`.
    pub fn feedback(&mut self, row: &FeedbackRow) -> Result<(), ReportError> {
        self.check_trial(FeedbackRow::FILE, row.trial)?;
        self.feedback.write(row)
    }

    /// Appends a row to `policy.csv`.
    pub fn policy(&mut self, row: &PolicyRow) -> Result<(), ReportError> {
        self.check_trial(PolicyRow::FILE, row.trial)?;
        self.policy.write(row)
    }

    /// Flushes and syncs the five files. The trial is not yet complete: `done.json` is missing.
    pub fn finish(self) -> Result<PathBuf, ReportError> {
        self.episodes.finish()?;
        self.level_optimality.finish()?;
        self.actions_per_level.finish()?;
        self.feedback.finish()?;
        self.policy.finish()?;
        Ok(self.dir)
    }

    /// [`finish`](Self::finish), then writes `done_json` (the runner's choice of content, e.g. the
    /// trial's seed and wall time) to `done.json` atomically, last. Returns the trial directory.
    pub fn finish_done(self, done_json: &str) -> Result<PathBuf, ReportError> {
        let dir = self.finish()?;
        let path = dir.join(DONE_FILE);
        fsio::write_file(&path, done_json.as_bytes())?;
        let _ = fs::File::open(&dir).and_then(|d| d.sync_all());
        Ok(dir)
    }
}

impl std::fmt::Debug for TrialWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TrialWriter")
            .field("dir", &self.dir)
            .field("trial", &self.trial)
            .finish_non_exhaustive()
    }
}

/// Writes `rows` to `path` as a complete CSV file with `header` (used by tests and by callers
/// that hold all rows in memory); atomic like every other write of this crate.
pub fn write_rows<T: Serialize>(
    path: &Path,
    header: &[&str],
    rows: &[T],
) -> Result<(), ReportError> {
    let bytes = fsio::csv_bytes(header, rows).map_err(|m| ReportError::row(path, None, m))?;
    fsio::write_file(path, &bytes)
}
