//! The `.trew` parser: per-choice costs from transition rewards (see the crate docs for the
//! mapping).

use super::lines::{Lines, parse_index, parse_number, parse_transition_ids, shown};
use super::tra::Tra;
use crate::error::{Problem, Sink};

const TREW_LINE: &str = "src choice dst reward";

/// Per-choice costs from a `.trew` file (see the crate docs for the mapping).
///
/// With `tra_clean` false (the `.tra` file had problems), rewards for transitions it lacks are
/// not reported: the transition may be on a line that could not be read.
pub(super) fn parse_trew(
    data: &[u8],
    file: &str,
    tra_file: &str,
    tra: &Tra,
    tra_clean: bool,
    sink: &mut Sink,
) -> Vec<f64> {
    let n_choices = tra.succ_start.len() - 1;
    let mut cost = vec![0.0; n_choices];
    let mut lines = Lines::new(data);
    let mut f: [&[u8]; 5] = [&[]; 5];
    let Some((first_ln, _, n)) = lines.next_fields(&mut f) else {
        sink.push(
            file,
            1,
            Problem::EmptyFile {
                expected: "lines `src choice dst reward`",
            },
        );
        return cost;
    };
    // Optional PRISM header `states choices entries`.
    let mut prism: Option<(usize, [u32; 3])> = None;
    let mut pending = None;
    if let (3, Some(a), Some(b), Some(c)) =
        (n, parse_index(f[0]), parse_index(f[1]), parse_index(f[2]))
    {
        prism = Some((first_ln, [a, b, c]));
    } else {
        pending = Some((first_ln, n));
    }
    let max_fields = if prism.is_some() { 5 } else { 4 };
    let mut group: Option<RewardGroup> = None;
    let mut entries: u64 = 0;
    loop {
        let (ln, n) = match pending.take() {
            Some(p) => p,
            None => match lines.next_fields(&mut f) {
                Some((ln, _, n)) => (ln, n),
                None => break,
            },
        };
        entries += 1;
        if n != 4 && n != max_fields {
            sink.push(
                file,
                ln,
                Problem::FieldCount {
                    expected: TREW_LINE,
                    found: n,
                },
            );
            continue;
        }
        let [src, choice, dst] = parse_transition_ids(&f, file, ln, sink);
        let reward = parse_number(f[3]);
        if reward.is_none() {
            sink.push(
                file,
                ln,
                Problem::BadNumber {
                    field: "reward",
                    found: shown(f[3]),
                },
            );
        }
        let (Some(src), Some(choice), Some(dst), Some(reward)) = (src, choice, dst, reward) else {
            continue;
        };
        let reward_ok = reward.is_finite() && reward >= 0.0;
        if !reward_ok {
            sink.push(file, ln, Problem::BadReward { value: reward });
        }
        if let Some(g) = &group
            && (src, choice) < (g.state, g.choice)
        {
            sink.push(
                file,
                ln,
                Problem::NotSorted {
                    state: src,
                    choice,
                    prev_state: g.state,
                    prev_choice: g.choice,
                },
            );
            continue;
        }
        if group
            .as_ref()
            .is_none_or(|g| (g.state, g.choice) != (src, choice))
        {
            if let Some(g) = group.take() {
                g.close(&mut cost);
            }
            let s = src as usize;
            let rows = tra.rows(s);
            let row = ((choice as usize) < rows.len()).then_some(rows.start + choice as usize);
            group = Some(RewardGroup::open(src, choice, row, tra));
        }
        let g = group.as_mut().expect("a group is open");
        let Some(pos) = g.find(dst, tra) else {
            if !tra_clean {
                continue;
            }
            sink.push(
                file,
                ln,
                Problem::NoSuchTransition {
                    state: src,
                    choice,
                    dst,
                    tra: tra_file.to_owned(),
                },
            );
            continue;
        };
        if g.seen[pos] != 0 {
            sink.push(
                file,
                ln,
                Problem::DuplicateReward {
                    state: src,
                    choice,
                    dst,
                    first_line: g.seen[pos],
                },
            );
            continue;
        }
        g.seen[pos] = ln;
        if reward_ok {
            g.add(pos, reward, tra);
        }
    }
    if let Some(g) = group.take() {
        g.close(&mut cost);
    }
    if let Some((ln, [n_states, n_ch, n_entries])) = prism
        && sink.is_empty()
    {
        for (what, declared, found) in [
            ("states", u64::from(n_states), tra.n_states as u64),
            ("choices", u64::from(n_ch), n_choices as u64),
            ("reward entries", u64::from(n_entries), entries),
        ] {
            if declared != found {
                sink.push(
                    file,
                    ln,
                    Problem::HeaderMismatch {
                        what,
                        declared,
                        found,
                    },
                );
            }
        }
    }
    cost
}

/// The reward lines of one (state, choice).
struct RewardGroup {
    state: u32,
    choice: u32,
    /// The choice's row in the CSR, if the `.tra` file has it.
    row: Option<usize>,
    /// The line that gave each transition of the row its reward (0: none yet).
    seen: Vec<usize>,
    /// For wide rows: (dst, position) sorted by dst.
    index: Vec<(u32, usize)>,
    listed: usize,
    first: f64,
    all_same: bool,
    weighted: f64,
}

impl RewardGroup {
    const LINEAR_SCAN: usize = 16;

    fn open(state: u32, choice: u32, row: Option<usize>, tra: &Tra) -> Self {
        let (k, index) = match row {
            Some(r) => {
                let range = tra.succ_start[r]..tra.succ_start[r + 1];
                let k = range.len();
                let mut index = Vec::new();
                if k > Self::LINEAR_SCAN {
                    index = range
                        .clone()
                        .map(|i| (tra.succ_state[i].raw(), i - range.start))
                        .collect();
                    index.sort_unstable();
                }
                (k, index)
            }
            None => (0, Vec::new()),
        };
        RewardGroup {
            state,
            choice,
            row,
            seen: vec![0; k],
            index,
            listed: 0,
            first: 0.0,
            all_same: true,
            weighted: 0.0,
        }
    }

    /// The position of `dst` within the row.
    fn find(&self, dst: u32, tra: &Tra) -> Option<usize> {
        let r = self.row?;
        let start = tra.succ_start[r];
        if self.index.is_empty() {
            tra.succ_state[start..tra.succ_start[r + 1]]
                .iter()
                .position(|s| s.raw() == dst)
        } else {
            let i = self.index.partition_point(|&(d, _)| d < dst);
            self.index
                .get(i)
                .filter(|&&(d, _)| d == dst)
                .map(|&(_, p)| p)
        }
    }

    fn add(&mut self, pos: usize, reward: f64, tra: &Tra) {
        let r = self.row.expect("found transitions have a row");
        if self.listed == 0 {
            self.first = reward;
        } else if reward != self.first {
            self.all_same = false;
        }
        self.listed += 1;
        self.weighted += tra.succ_prob[tra.succ_start[r] + pos] * reward;
    }

    fn close(self, cost: &mut [f64]) {
        if let Some(r) = self.row {
            cost[r] = if self.listed == self.seen.len() && self.all_same {
                self.first
            } else {
                self.weighted
            };
        }
    }
}
