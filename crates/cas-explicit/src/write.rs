//! Writing an [`Ssp`] in Storm's explicit format.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use cas_ssp::{ActionId, Ssp, StateId, Successor};

use crate::error::{Problem, Sink};
use crate::{ExplicitError, FileNames};
use cas_ssp::ROW_SUM_TOLERANCE;

/// Sizes of a written model, as counted in the files (goal states count one self-loop choice).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WriteSummary {
    /// States.
    pub n_states: usize,
    /// Choices (lines groups `src choice`), including one per goal state.
    pub n_choices: usize,
    /// Transition lines.
    pub n_transitions: usize,
}

/// Whether `label` can be written as the goal label.
fn valid_label(label: &str) -> bool {
    !label.is_empty()
        && label != "init"
        && !label.starts_with('#')
        && !label.chars().any(char::is_whitespace)
}

/// An error from a writer: I/O on `file`, or a model problem at `line` of `file`.
enum Failure {
    Io(&'static str, io::Error),
    Model(Sink),
}

impl From<io::Error> for Failure {
    fn from(e: io::Error) -> Self {
        Failure::Io("write", e)
    }
}

/// Writes `m` as `.tra`, `.lab` and `.trew` text into three writers; see the crate docs for the
/// format and the cost mapping. `names` are used in error messages.
///
/// Goal states are written with one zero-reward self-loop (their actions, if any, are not
/// written); the choices of a non-goal state are its actions in ascending order, renumbered
/// 0, 1, 2, …. Successors are sorted by state, and repeated successors are merged (their
/// probabilities added). Floats are printed with Rust's shortest round-trip formatting, so
/// reading the files back gives bit-identical probabilities and costs.
///
/// The model is checked while it is written; the first problem (a non-goal state without
/// actions, a probability outside (0, 1], a successor out of range, a row that does not sum to 1
/// within [`cas_ssp::ROW_SUM_TOLERANCE`], a negative or non-finite cost, an initial state out of range, an invalid goal
/// label) stops the writing and is reported with the line it would have had.
pub fn write_to(
    m: &dyn Ssp,
    tra: &mut dyn Write,
    lab: &mut dyn Write,
    trew: &mut dyn Write,
    goal_label: &str,
    names: &FileNames,
) -> Result<WriteSummary, ExplicitError> {
    match write_inner(m, tra, lab, trew, goal_label, names) {
        Ok(summary) => Ok(summary),
        Err((file, Failure::Io(action, source))) => Err(ExplicitError::Io {
            file,
            action,
            source,
        }),
        Err((_, Failure::Model(sink))) => Err(sink.into_error()),
    }
}

fn model_error(file: &str, line: usize, problem: Problem) -> (String, Failure) {
    let mut sink = Sink::default();
    sink.push(file, line, problem);
    (file.to_owned(), Failure::Model(sink))
}

/// Appends the decimal digits of `v` (faster than `write!` in unoptimised builds).
#[inline]
fn push_uint(buf: &mut Vec<u8>, mut v: usize) {
    let mut tmp = [0u8; 20];
    let mut i = tmp.len();
    loop {
        i -= 1;
        tmp[i] = b'0' + (v % 10) as u8;
        v /= 10;
        if v == 0 {
            break;
        }
    }
    buf.extend_from_slice(&tmp[i..]);
}

fn write_inner(
    m: &dyn Ssp,
    tra: &mut dyn Write,
    lab: &mut dyn Write,
    trew: &mut dyn Write,
    goal_label: &str,
    names: &FileNames,
) -> Result<WriteSummary, (String, Failure)> {
    let io_tra = |e: io::Error| (names.tra.clone(), Failure::from(e));
    let io_lab = |e: io::Error| (names.lab.clone(), Failure::from(e));
    let io_trew = |e: io::Error| (names.trew.clone(), Failure::from(e));
    if !valid_label(goal_label) {
        return Err(model_error(
            &names.lab,
            2,
            Problem::InvalidLabelName {
                label: goal_label.to_owned(),
            },
        ));
    }
    let n = m.n_states();
    let s0 = m.initial_state();
    if s0.index() >= n {
        return Err(model_error(
            &names.lab,
            4,
            Problem::StateOutOfRange {
                field: "initial state",
                state: s0.index() as u64,
                n_states: n,
            },
        ));
    }
    lab.write_all(format!("#DECLARATION\ninit {goal_label}\n#END\n").as_bytes())
        .map_err(io_lab)?;
    tra.write_all(b"mdp\n").map_err(io_tra)?;
    let mut tra_line = 1usize;
    let mut trew_line = 0usize;
    let mut summary = WriteSummary {
        n_states: n,
        n_choices: 0,
        n_transitions: 0,
    };
    let mut actions: Vec<ActionId> = Vec::new();
    let mut succ: Vec<Successor> = Vec::new();
    let mut buf: Vec<u8> = Vec::with_capacity(1 << 16);
    let mut rbuf: Vec<u8> = Vec::with_capacity(1 << 16);
    let mut lbuf: Vec<u8> = Vec::new();
    let mut any_goal = false;
    for i in 0..n {
        let s = StateId::new(i);
        let goal = m.is_goal(s);
        any_goal |= goal;
        if goal || i == s0.index() {
            lbuf.clear();
            push_uint(&mut lbuf, i);
            if i == s0.index() {
                lbuf.extend_from_slice(b" init");
            }
            if goal {
                lbuf.push(b' ');
                lbuf.extend_from_slice(goal_label.as_bytes());
            }
            lbuf.push(b'\n');
            lab.write_all(&lbuf).map_err(io_lab)?;
        }
        if goal {
            push_uint(&mut buf, i);
            buf.extend_from_slice(b" 0 ");
            push_uint(&mut buf, i);
            buf.extend_from_slice(b" 1\n");
            tra_line += 1;
            summary.n_choices += 1;
            summary.n_transitions += 1;
        } else {
            actions.clear();
            m.actions(s, &mut actions);
            if actions.is_empty() {
                return Err(model_error(
                    &names.tra,
                    tra_line + 1,
                    Problem::NoActions { state: i as u32 },
                ));
            }
            for (k, &a) in actions.iter().enumerate() {
                succ.clear();
                m.successors(s, a, &mut succ);
                let first_line = tra_line + 1;
                let mut sum = 0.0;
                for (j, t) in succ.iter().enumerate() {
                    if !(t.prob > 0.0 && t.prob <= 1.0) {
                        return Err(model_error(
                            &names.tra,
                            first_line + j,
                            Problem::BadProbability { value: t.prob },
                        ));
                    }
                    if t.state.index() >= n {
                        return Err(model_error(
                            &names.tra,
                            first_line + j,
                            Problem::StateOutOfRange {
                                field: "successor",
                                state: t.state.index() as u64,
                                n_states: n,
                            },
                        ));
                    }
                    sum += t.prob;
                }
                if !succ.windows(2).all(|w| w[0].state < w[1].state) {
                    succ.sort_by_key(|t| t.state);
                    succ.dedup_by(|later, kept| {
                        let same = later.state == kept.state;
                        if same {
                            kept.prob += later.prob;
                        }
                        same
                    });
                    if let Some(t) = succ.iter().find(|t| t.prob > 1.0) {
                        return Err(model_error(
                            &names.tra,
                            first_line,
                            Problem::BadProbability { value: t.prob },
                        ));
                    }
                }
                if succ.is_empty() || (sum - 1.0).abs() > ROW_SUM_TOLERANCE {
                    return Err(model_error(
                        &names.tra,
                        first_line,
                        Problem::RowSum {
                            state: i as u32,
                            choice: k as u32,
                            sum,
                        },
                    ));
                }
                let c = m.cost(s, a);
                if !(c.is_finite() && c >= 0.0) {
                    return Err(model_error(
                        &names.trew,
                        trew_line + 1,
                        Problem::BadReward { value: c },
                    ));
                }
                let c_text = format!("{c}");
                for t in &succ {
                    let start = buf.len();
                    push_uint(&mut buf, i);
                    buf.push(b' ');
                    push_uint(&mut buf, k);
                    buf.push(b' ');
                    push_uint(&mut buf, t.state.index());
                    buf.push(b' ');
                    let prefix_end = buf.len();
                    rbuf.extend_from_slice(&buf[start..prefix_end]);
                    rbuf.extend_from_slice(c_text.as_bytes());
                    rbuf.push(b'\n');
                    write!(buf, "{}", t.prob).map_err(io_tra)?;
                    buf.push(b'\n');
                    tra_line += 1;
                    trew_line += 1;
                }
                summary.n_choices += 1;
                summary.n_transitions += succ.len();
            }
        }
        if buf.len() >= 1 << 16 {
            tra.write_all(&buf).map_err(io_tra)?;
            buf.clear();
        }
        if rbuf.len() >= 1 << 16 {
            trew.write_all(&rbuf).map_err(io_trew)?;
            rbuf.clear();
        }
    }
    if !any_goal {
        return Err(model_error(
            &names.lab,
            4,
            Problem::NoGoalState {
                label: goal_label.to_owned(),
            },
        ));
    }
    tra.write_all(&buf).map_err(io_tra)?;
    trew.write_all(&rbuf).map_err(io_trew)?;
    tra.flush().map_err(io_tra)?;
    lab.flush().map_err(io_lab)?;
    trew.flush().map_err(io_trew)?;
    Ok(summary)
}

/// A temporary sibling of `path`, removed on drop unless [`Temp::commit`] renamed it.
struct Temp {
    tmp: PathBuf,
    committed: bool,
}

impl Temp {
    fn create(path: &Path) -> Result<(Temp, BufWriter<File>), ExplicitError> {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let tmp = path.with_file_name(format!(".{name}.tmp{}", std::process::id()));
        let file = File::create(&tmp).map_err(|source| ExplicitError::Io {
            file: tmp.display().to_string(),
            action: "create",
            source,
        })?;
        Ok((
            Temp {
                tmp,
                committed: false,
            },
            BufWriter::with_capacity(1 << 20, file),
        ))
    }

    fn commit(&mut self, path: &Path) -> Result<(), ExplicitError> {
        fs::rename(&self.tmp, path).map_err(|source| ExplicitError::Io {
            file: path.display().to_string(),
            action: "rename into place",
            source,
        })?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for Temp {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_file(&self.tmp);
        }
    }
}

/// Writes `m` to the files `tra`, `lab` and `trew` (see [`write_to`] for what is written).
///
/// Each file is first written to a temporary file beside it (`.NAME.tmpPID`); only when all
/// three are complete are they renamed over the targets, so a failure never leaves a
/// half-written file under a target name. (The files are not fsynced.)
pub fn write(
    m: &dyn Ssp,
    tra: &Path,
    lab: &Path,
    trew: &Path,
    goal_label: &str,
) -> Result<(), ExplicitError> {
    write_summary(m, tra, lab, trew, goal_label).map(|_| ())
}

/// [`write()`], returning the sizes of what was written.
pub fn write_summary(
    m: &dyn Ssp,
    tra: &Path,
    lab: &Path,
    trew: &Path,
    goal_label: &str,
) -> Result<WriteSummary, ExplicitError> {
    let names = FileNames::from_paths(tra, lab, Some(trew));
    let (mut t_tmp, mut t_w) = Temp::create(tra)?;
    let (mut l_tmp, mut l_w) = Temp::create(lab)?;
    let (mut r_tmp, mut r_w) = Temp::create(trew)?;
    let summary = write_to(m, &mut t_w, &mut l_w, &mut r_w, goal_label, &names)?;
    for (w, name) in [(t_w, &names.tra), (l_w, &names.lab), (r_w, &names.trew)] {
        w.into_inner().map_err(|e| ExplicitError::Io {
            file: name.clone(),
            action: "write",
            source: e.into_error(),
        })?;
    }
    t_tmp.commit(tra)?;
    l_tmp.commit(lab)?;
    r_tmp.commit(trew)?;
    Ok(summary)
}
