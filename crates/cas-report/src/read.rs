//! Finding the completed trials of a run directory and reading their CSV files strictly.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::fs;
use std::path::{Path, PathBuf};

use crate::ReportError;
use crate::fsio::read_csv;
use crate::rows::{
    ActionsPerLevelRow, DONE_FILE, EpisodeRow, FeedbackEvent, FeedbackRow, LevelOptimalityRow,
    PolicyRow, Subset, TRIAL_FILES, trial_dir_name,
};

/// Why a trial index is not counted.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum MissingReason {
    /// `trials/trial-K/` does not exist (nor anything else named after trial K).
    NoDirectory,
    /// `trials/trial-K/` exists but has no `done.json`: the trial did not finish.
    NotDone,
    /// Only an unfinished directory such as `trials/trial-K.tmp/` exists.
    Partial(String),
}

impl fmt::Display for MissingReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MissingReason::NoDirectory => f.write_str("no directory"),
            MissingReason::NotDone => write!(f, "no {DONE_FILE}"),
            MissingReason::Partial(name) => write!(f, "only {name}"),
        }
    }
}

/// A trial index below the expected number of trials that is not counted.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MissingTrial {
    /// The trial index.
    pub index: u32,
    /// Why it is not counted.
    pub reason: MissingReason,
}

/// At most this many missing trials are listed (the rest are counted): a stray
/// `trials/trial-4000000000/` must not make a list of four billion.
pub const MAX_MISSING_LISTED: usize = 100;

/// The completed trials (index and directory, ascending) and the missing ones (the first
/// [`MAX_MISSING_LISTED`], and how many in all).
pub(crate) struct Discovery {
    pub complete: Vec<(u32, PathBuf)>,
    pub missing: Vec<MissingTrial>,
    pub missing_count: u64,
}

/// Lists `run_dir/trials/`. A trial is complete when `trials/trial-K/done.json` exists; indices
/// below `expected` (or, without it, below the largest index seen + 1) that are not complete are
/// missing.
pub(crate) fn discover(run_dir: &Path, expected: Option<u32>) -> Result<Discovery, ReportError> {
    let trials_dir = run_dir.join("trials");
    let entries = fs::read_dir(&trials_dir).map_err(|e| ReportError::io(&trials_dir, e))?;
    let mut complete = BTreeMap::new();
    let mut not_done = BTreeSet::new();
    let mut partial: BTreeMap<u32, String> = BTreeMap::new();
    for entry in entries {
        let entry = entry.map_err(|e| ReportError::io(&trials_dir, e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(rest) = name.strip_prefix("trial-") else {
            continue;
        };
        let digits_len = rest.bytes().take_while(u8::is_ascii_digit).count();
        if digits_len == 0 {
            continue;
        }
        let (digits, suffix) = rest.split_at(digits_len);
        let index: u32 = digits.parse().map_err(|_| {
            ReportError::row(&entry.path(), None, "trial index does not fit in 32 bits")
        })?;
        if format!("trial-{digits}") != trial_dir_name(index) {
            return Err(ReportError::row(
                &entry.path(),
                None,
                format!(
                    "not a canonical trial directory name (trial {index} is `{}`)",
                    trial_dir_name(index)
                ),
            ));
        }
        let path = entry.path();
        if !suffix.is_empty() {
            partial.entry(index).or_insert(name);
        } else if path.is_dir() {
            if path.join(DONE_FILE).is_file() {
                complete.insert(index, path);
            } else {
                not_done.insert(index);
            }
        }
    }
    // In u64: the largest index seen may be u32::MAX, and then the range ends past it.
    let seen_max = complete
        .keys()
        .chain(not_done.iter())
        .chain(partial.keys())
        .max()
        .map(|&m| u64::from(m) + 1);
    let upper = expected.map(u64::from).or(seen_max).unwrap_or(0);
    let complete_below = complete.keys().filter(|&&k| u64::from(k) < upper).count();
    let missing_count = upper - complete_below as u64;
    let mut missing = Vec::new();
    for index in (0..upper).filter_map(|k| u32::try_from(k).ok()) {
        if missing.len() == MAX_MISSING_LISTED {
            break;
        }
        if complete.contains_key(&index) {
            continue;
        }
        let reason = if not_done.contains(&index) {
            MissingReason::NotDone
        } else if let Some(name) = partial.get(&index) {
            MissingReason::Partial(name.clone())
        } else {
            MissingReason::NoDirectory
        };
        missing.push(MissingTrial { index, reason });
    }
    if complete.is_empty() {
        return Err(ReportError::NoTrials {
            dir: run_dir.to_path_buf(),
        });
    }
    Ok(Discovery {
        complete: complete.into_iter().collect(),
        missing,
        missing_count,
    })
}

/// Every per-trial file that a completed trial lacks, over all completed trials.
pub(crate) fn missing_files(complete: &[(u32, PathBuf)]) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for (_, dir) in complete {
        for file in TRIAL_FILES {
            let path = dir.join(file);
            if !path.is_file() {
                out.push(path);
            }
        }
    }
    out
}

/// One completed trial, read and checked.
pub(crate) struct TrialData {
    pub index: u32,
    pub episodes: Vec<EpisodeRow>,
    /// Per episode, per [`Subset`] (in [`Subset::ALL`] order): the fraction (`None` when the
    /// subset is empty).
    pub level_optimality: Vec<[Option<f64>; 6]>,
    /// Per episode, per level (in level order): the action count.
    pub actions: Vec<Vec<u64>>,
    /// Per episode, per [`FeedbackEvent`] (in [`FeedbackEvent::ALL`] order): the count of events in
    /// `feedback.csv`.
    pub events: Vec<[u64; FeedbackEvent::ALL.len()]>,
    /// The policy rows, when asked for.
    pub policy: Option<Vec<PolicyRow>>,
}

fn check_trial(path: &Path, line: u64, found: u32, expected: u32) -> Result<(), ReportError> {
    if found == expected {
        Ok(())
    } else {
        Err(ReportError::row(
            path,
            Some(line),
            format!("trial is {found}, but the directory is trial {expected}"),
        ))
    }
}

fn check_episode(path: &Path, line: u64, episode: u32, count: usize) -> Result<(), ReportError> {
    if (episode as usize) < count {
        Ok(())
    } else {
        Err(ReportError::row(
            path,
            Some(line),
            format!(
                "episode {episode} is not in {} (episodes 0..={})",
                EpisodeRow::FILE,
                count - 1
            ),
        ))
    }
}

fn level_index(
    path: &Path,
    line: u64,
    levels: &[String],
    level: &str,
) -> Result<usize, ReportError> {
    levels.iter().position(|l| l == level).ok_or_else(|| {
        ReportError::row(
            path,
            Some(line),
            format!(
                "unknown level `{level}` (the levels are {})",
                levels.join(", ")
            ),
        )
    })
}

/// Reads trial `index` from `dir`. `levels` is the level order: when `None`, it is taken from
/// this trial's `actions_per_level.csv` (the rows of episode 0, in file order) and stored.
pub(crate) fn load_trial(
    index: u32,
    dir: &Path,
    levels: &mut Option<Vec<String>>,
    keep_policy: bool,
) -> Result<TrialData, ReportError> {
    let episodes = load_episodes(index, &dir.join(EpisodeRow::FILE))?;
    let n = episodes.len();
    let level_optimality = load_level_optimality(index, &dir.join(LevelOptimalityRow::FILE), n)?;
    let actions = load_actions(index, &dir.join(ActionsPerLevelRow::FILE), n, levels)?;
    let levels = levels.as_deref().unwrap_or_default();
    let events = load_feedback(index, dir, &episodes, levels)?;
    let policy = load_policy(
        index,
        &dir.join(PolicyRow::FILE),
        Some(n as u32 - 1),
        levels,
    )?;
    Ok(TrialData {
        index,
        episodes,
        level_optimality,
        actions,
        events,
        policy: keep_policy.then_some(policy),
    })
}

pub(crate) fn load_episodes(index: u32, path: &Path) -> Result<Vec<EpisodeRow>, ReportError> {
    let rows = crate::fsio::read_csv_optional_tail::<EpisodeRow>(
        path,
        EpisodeRow::HEADER,
        EpisodeRow::OPTIONAL_TRAILING,
    )?;
    if rows.is_empty() {
        return Err(ReportError::row(path, None, "no episodes"));
    }
    let mut out = Vec::with_capacity(rows.len());
    for (i, (line, row)) in rows.into_iter().enumerate() {
        check_trial(path, line, row.trial, index)?;
        if row.episode as usize != i {
            return Err(ReportError::row(
                path,
                Some(line),
                format!(
                    "episode {} where episode {i} was expected (episodes are 0, 1, 2, … in order)",
                    row.episode
                ),
            ));
        }
        for (name, value) in [
            ("expected_cost", Some(row.expected_cost)),
            ("realised_cost", Some(row.realised_cost)),
            ("competence_cost", row.competence_cost),
        ] {
            if let Some(value) = value
                && !value.is_finite()
            {
                return Err(ReportError::row(
                    path,
                    Some(line),
                    format!("column `{name}`: {value} is not finite"),
                ));
            }
        }
        if let Some(k) = row.steps_at_competence
            && k > row.steps
        {
            return Err(ReportError::row(
                path,
                Some(line),
                format!(
                    "column `steps_at_competence`: {k} is more than the episode's {} steps",
                    row.steps
                ),
            ));
        }
        out.push(row);
    }
    Ok(out)
}

fn load_level_optimality(
    index: u32,
    path: &Path,
    n_episodes: usize,
) -> Result<Vec<[Option<f64>; 6]>, ReportError> {
    let rows = read_csv::<LevelOptimalityRow>(path, LevelOptimalityRow::HEADER)?;
    let mut seen = vec![[false; 6]; n_episodes];
    let mut out = vec![[None; 6]; n_episodes];
    for (line, row) in rows {
        check_trial(path, line, row.trial, index)?;
        check_episode(path, line, row.episode, n_episodes)?;
        let (e, s) = (row.episode as usize, row.subset.index());
        if seen[e][s] {
            return Err(ReportError::row(
                path,
                Some(line),
                format!(
                    "second row for episode {} and subset {}",
                    row.episode, row.subset
                ),
            ));
        }
        seen[e][s] = true;
        match (row.fraction, row.n_states) {
            (None, 0) => {}
            (Some(_), 0) => {
                return Err(ReportError::row(
                    path,
                    Some(line),
                    "column `fraction` must be empty when n_states is 0",
                ));
            }
            (None, _) => {
                return Err(ReportError::row(
                    path,
                    Some(line),
                    "column `fraction` is empty but n_states is not 0",
                ));
            }
            (Some(f), _) if !(0.0..=1.0).contains(&f) => {
                return Err(ReportError::row(
                    path,
                    Some(line),
                    format!("column `fraction`: {f} is not in [0, 1]"),
                ));
            }
            (Some(f), _) => out[e][s] = Some(f),
        }
    }
    for (e, seen) in seen.iter().enumerate() {
        if let Some(s) = seen.iter().position(|&x| !x) {
            return Err(ReportError::row(
                path,
                None,
                format!(
                    "episode {e} has no row for subset {} (every episode needs one row per subset: {})",
                    Subset::ALL[s],
                    Subset::ALL.map(Subset::name).join(", ")
                ),
            ));
        }
    }
    Ok(out)
}

fn load_actions(
    index: u32,
    path: &Path,
    n_episodes: usize,
    levels: &mut Option<Vec<String>>,
) -> Result<Vec<Vec<u64>>, ReportError> {
    let rows = read_csv::<ActionsPerLevelRow>(path, ActionsPerLevelRow::HEADER)?;
    let mut by_episode: Vec<Vec<(u64, String, u64)>> = vec![Vec::new(); n_episodes];
    for (line, row) in rows {
        check_trial(path, line, row.trial, index)?;
        check_episode(path, line, row.episode, n_episodes)?;
        by_episode[row.episode as usize].push((line, row.level, row.count));
    }
    let reference: Vec<String> = match levels {
        Some(levels) => levels.clone(),
        None => {
            let first: Vec<String> = by_episode[0].iter().map(|(_, l, _)| l.clone()).collect();
            if first.is_empty() {
                return Err(ReportError::row(path, None, "episode 0 has no rows"));
            }
            let unique: BTreeSet<&String> = first.iter().collect();
            if unique.len() != first.len() {
                return Err(ReportError::row(
                    path,
                    None,
                    format!("episode 0 lists a level twice: {}", first.join(", ")),
                ));
            }
            *levels = Some(first.clone());
            first
        }
    };
    let mut out = Vec::with_capacity(n_episodes);
    for (e, rows) in by_episode.into_iter().enumerate() {
        let names: Vec<&str> = rows.iter().map(|(_, l, _)| l.as_str()).collect();
        if names.iter().ne(reference.iter()) {
            // The first row that differs; else the first extra row; else (a row is missing) the
            // episode's last row; no line when the episode has no row at all.
            let line = rows
                .iter()
                .zip(&reference)
                .find(|((_, l, _), r)| l != *r)
                .map(|((line, _, _), _)| *line)
                .or_else(|| rows.get(reference.len()).map(|r| r.0))
                .or_else(|| rows.last().map(|r| r.0));
            return Err(ReportError::row(
                path,
                line,
                format!(
                    "episode {e} lists levels [{}], expected [{}] (one row per level, in level order)",
                    names.join(", "),
                    reference.join(", ")
                ),
            ));
        }
        out.push(rows.into_iter().map(|(_, _, c)| c).collect());
    }
    Ok(out)
}

fn load_feedback(
    index: u32,
    dir: &Path,
    episodes: &[EpisodeRow],
    levels: &[String],
) -> Result<Vec<[u64; FeedbackEvent::ALL.len()]>, ReportError> {
    let path = dir.join(FeedbackRow::FILE);
    let rows = read_csv::<FeedbackRow>(&path, FeedbackRow::HEADER)?;
    let mut counts = vec![[0u64; FeedbackEvent::ALL.len()]; episodes.len()];
    for (line, row) in rows {
        check_trial(&path, line, row.trial, index)?;
        check_episode(&path, line, row.episode, episodes.len())?;
        level_index(&path, line, levels, &row.level)?;
        counts[row.episode as usize][row.signal.index()] += 1;
    }
    for (row, count) in episodes.iter().zip(&counts) {
        for signal in FeedbackEvent::ALL {
            if let Some(expected) = row.signal_count(signal)
                && count[signal.index()] != expected
            {
                return Err(ReportError::row(
                    &path,
                    None,
                    format!(
                        "episode {}: {} `{signal}` events, but {} says signals_{signal} = {expected}",
                        row.episode,
                        count[signal.index()],
                        dir.join(EpisodeRow::FILE).display()
                    ),
                ));
            }
        }
    }
    Ok(counts)
}

/// Reads and checks `policy.csv`: known levels, `row`/`col` both present or both empty in every
/// row (and the same for all rows), one row per (episode, state), and episodes 0 and `last`
/// only (when `last` is given; both must be present).
pub(crate) fn load_policy(
    index: u32,
    path: &Path,
    last: Option<u32>,
    levels: &[String],
) -> Result<Vec<PolicyRow>, ReportError> {
    let rows = read_csv::<PolicyRow>(path, PolicyRow::HEADER)?;
    let mut seen = BTreeSet::new();
    let mut episodes = BTreeSet::new();
    let mut with_coords = None;
    let mut out = Vec::with_capacity(rows.len());
    for (line, row) in rows {
        check_trial(path, line, row.trial, index)?;
        if let Some(last) = last
            && row.episode != 0
            && row.episode != last
        {
            return Err(ReportError::row(
                path,
                Some(line),
                format!(
                    "episode {} is neither the first (0) nor the last ({last})",
                    row.episode
                ),
            ));
        }
        level_index(path, line, levels, &row.level)?;
        let has = match (row.row, row.col) {
            (Some(_), Some(_)) => true,
            (None, None) => false,
            _ => {
                return Err(ReportError::row(
                    path,
                    Some(line),
                    "columns `row` and `col` must be both given or both empty",
                ));
            }
        };
        match with_coords {
            None => with_coords = Some(has),
            Some(prev) if prev != has => {
                return Err(ReportError::row(
                    path,
                    Some(line),
                    "some rows have row/col and some do not (all or none must)",
                ));
            }
            Some(_) => {}
        }
        if !seen.insert((row.episode, row.state.clone())) {
            return Err(ReportError::row(
                path,
                Some(line),
                format!(
                    "second row for state `{}` in episode {}",
                    row.state, row.episode
                ),
            ));
        }
        episodes.insert(row.episode);
        out.push(row);
    }
    if let Some(last) = last {
        for e in [0, last] {
            if !episodes.contains(&e) {
                return Err(ReportError::row(
                    path,
                    None,
                    format!(
                        "no rows for episode {e} (the policy is written at the first and the last episode)"
                    ),
                ));
            }
        }
    } else if out.is_empty() {
        return Err(ReportError::row(path, None, "no rows"));
    }
    Ok(out)
}
