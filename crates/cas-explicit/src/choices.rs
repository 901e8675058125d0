//! The choices of a `.tra` or `.trew` file as written: where each starts and the action label
//! PRISM's export writes in a fifth field. [`ExplicitMdp`](crate::ExplicitMdp) keeps neither
//! (its rows are numbers, and a label would cost memory per row no solver needs), so a caller
//! that names actions or reports a problem at a row's line reads them here.

use cas_ssp::StateId;

use crate::parse::lines::{Lines, parse_index};

/// One choice (a `src choice` pair) of a `.tra` or `.trew` file, in file order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ChoiceLine {
    /// The source state.
    pub state: StateId,
    /// The choice number within the state.
    pub choice: usize,
    /// The 1-based line of the choice's first transition.
    pub line: usize,
    /// The fifth field of that line (PRISM's action label), if it has one.
    pub label: Option<String>,
    /// The first later line of the same choice whose fifth field differs from `label` (a
    /// choice is one action: every transition of it should carry the same label).
    pub conflict: Option<usize>,
}

/// The choices of the `.tra` or `.trew` text `data`, each with its first line and label.
///
/// Meant for files [`ExplicitMdp::parse_bytes`](crate::ExplicitMdp::parse_bytes) has accepted:
/// lines that are not `src choice dst value [label]` (headers, malformed lines) are skipped,
/// not reported, and a choice is a run of consecutive lines with the same `src choice`.
pub fn choice_lines(data: &[u8]) -> Vec<ChoiceLine> {
    let mut out: Vec<ChoiceLine> = Vec::new();
    let mut lines = Lines::new(data);
    let mut f: [&[u8]; 5] = [&[]; 5];
    while let Some((ln, _, n)) = lines.next_fields(&mut f) {
        if !(4..=5).contains(&n) {
            continue;
        }
        let (Some(src), Some(choice)) = (parse_index(f[0]), parse_index(f[1])) else {
            continue;
        };
        let label = (n == 5).then(|| String::from_utf8_lossy(f[4]).into_owned());
        let (state, choice) = (StateId::new(src as usize), choice as usize);
        match out.last_mut() {
            Some(last) if last.state == state && last.choice == choice => {
                if last.conflict.is_none() && last.label != label {
                    last.conflict = Some(ln);
                }
            }
            _ => out.push(ChoiceLine {
                state,
                choice,
                line: ln,
                label,
                conflict: None,
            }),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn choices_come_with_their_first_line_label_and_conflicts() {
        let tra = "3 4 5\n0 0 1 0.5 go\n0 0 0 0.5 go\n\n0 1 2 1 stay\n1 0 2 0.5 a\n1 0 0 0.5 b\n2 0 2 1\n";
        let c = choice_lines(tra.as_bytes());
        let brief: Vec<_> = c
            .iter()
            .map(|c| {
                (
                    c.state.index(),
                    c.choice,
                    c.line,
                    c.label.as_deref(),
                    c.conflict,
                )
            })
            .collect();
        assert_eq!(
            brief,
            vec![
                (0, 0, 2, Some("go"), None),
                (0, 1, 5, Some("stay"), None),
                (1, 0, 6, Some("a"), Some(7)),
                (2, 0, 8, None, None),
            ]
        );
        // Storm's form: the hint line is skipped, no labels.
        let c = choice_lines(b"mdp\n0 0 0 1\n");
        assert_eq!((c.len(), c[0].line, c[0].label.clone()), (1, 2, None));
    }
}
