//! The loader of `domain.ron` ([`Lift::from_source`]): every problem located at
//! `file:line:col` and named by its field, never a panic.

use cas_domain::{FileError, Problems, SourceFile};
use serde::Deserialize;

use crate::NAME;
use crate::lift::{Costs, Door, Floor, Jam, Lift, build};

/// One floor of `domain.ron`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FloorFile {
    name: String,
    door: Door,
    #[serde(default)]
    busy: bool,
}

/// `domain.ron` as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LiftFile {
    kind: String,
    name: String,
    floors: Vec<FloorFile>,
    start: Vec<String>,
    goal: String,
    costs: Costs,
    jam: Jam,
}

/// Positions in `domain.ron`, for located messages: a top-level field, a floor's fields, an
/// entry of a list.
struct Locator<'a> {
    src: &'a SourceFile,
}

impl Locator<'_> {
    /// The top-level field `field`.
    fn field(&self, field: &str) -> Option<(usize, usize)> {
        self.src.locate(field, 0)
    }

    /// `inner` (a field or a quoted value) after the top-level field `field`.
    fn inside(&self, field: &str, inner: &str) -> Option<(usize, usize)> {
        let at = self.field(field)?;
        self.src.locate_after(at, inner).or(Some(at))
    }

    /// The `k`-th (0-based) floor's `name` field, or `floors` if not found.
    fn floor(&self, k: usize) -> Option<(usize, usize)> {
        let mut at = self.field("floors")?;
        for _ in 0..=k {
            // Past the previous `name` (a floor has exactly one).
            let next = self.src.locate_after((at.0, at.1 + 1), "name")?;
            at = next;
        }
        Some(at)
    }

    /// The `k`-th quoted entry `value` of the list field `field` (the `occurrence`-th such
    /// string after it), or the field.
    fn entry(&self, field: &str, value: &str, occurrence: usize) -> Option<(usize, usize)> {
        let mut at = self.field(field)?;
        let quoted = format!("\"{value}\"");
        for _ in 0..=occurrence {
            match self.src.locate_after((at.0, at.1 + 1), &quoted) {
                Some(next) => at = next,
                None => return self.field(field),
            }
        }
        Some(at)
    }
}

/// Whether `name` may name a floor: 1 or more of a-z, 0-9, `-` and `_` (state names are
/// `floor:place`).
fn floor_name_problem(name: &str) -> Option<&'static str> {
    if name.is_empty() {
        Some("is empty")
    } else if !name
        .chars()
        .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-' || c == '_')
    {
        Some("has a character other than a-z, 0-9, `-` and `_`")
    } else {
        None
    }
}

/// Every field name of `domain.ron`, at any depth.
const FIELDS: [&str; 15] = [
    "kind", "name", "floors", "start", "goal", "costs", "jam", "door", "busy", "drive", "open",
    "ride", "ramp", "plain", "fire",
];

/// A parse error with the field it is in named first (`busy: Expected boolean`), where ron's
/// message does not name it: the last `field:` before the error's column on its line.
fn name_the_field(src: &SourceFile, mut e: FileError) -> FileError {
    let Some(line) = e
        .line
        .checked_sub(1)
        .and_then(|l| src.text().lines().nth(l))
    else {
        return e;
    };
    let before: String = line.chars().take(e.column.saturating_sub(1)).collect();
    let field = before.rsplit_once(':').and_then(|(head, _)| {
        let word = head
            .trim_end()
            .rsplit(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .next()?;
        FIELDS.contains(&word).then_some(word)
    });
    if let Some(field) = field
        && !e.message.contains(&format!("`{field}`"))
    {
        e.message = format!("{field}: {}", e.message);
    }
    e
}

impl Lift {
    /// Loads `domain.ron` of kind `lift`.
    ///
    /// # Errors
    /// Every problem of the file, each at its `file:line:col` and naming its field: a syntax
    /// or schema error (an unknown or missing field, a wrong type), another `kind`, an empty
    /// `name`, fewer than two floors, a malformed or repeated floor name, a start or goal that
    /// is no floor, a start that is the goal, a negative, infinite or too large cost, a jam
    /// probability outside [0, 1).
    pub fn from_source(src: &SourceFile) -> Result<Lift, Vec<FileError>> {
        let file: LiftFile = src.parse_all().map_err(|errors: Vec<FileError>| {
            errors
                .into_iter()
                .map(|e| name_the_field(src, e))
                .collect::<Vec<_>>()
        })?;
        let at = Locator { src };
        let mut problems = Problems::new();
        let mut error = |pos: Option<(usize, usize)>, message: String| {
            problems.push(src.error_at_pos(pos, message));
        };
        if file.kind != NAME {
            error(
                at.field("kind"),
                format!("kind: `{}`, but this loader reads `{NAME}`", file.kind),
            );
        }
        if file.name.trim().is_empty() {
            error(at.field("name"), "name: the domain needs a name".into());
        }
        if file.floors.len() < 2 {
            error(
                at.field("floors"),
                format!(
                    "floors: a lift needs at least two floors (this file has {})",
                    file.floors.len()
                ),
            );
        }
        for (k, floor) in file.floors.iter().enumerate() {
            if let Some(why) = floor_name_problem(&floor.name) {
                error(
                    at.floor(k),
                    format!("floors[{k}].name: `{}` {why}", floor.name),
                );
            } else if let Some(first) = file.floors[..k].iter().position(|f| f.name == floor.name) {
                error(
                    at.floor(k),
                    format!(
                        "floors[{k}].name: floor `{}` is given twice (first as floors[{first}])",
                        floor.name
                    ),
                );
            }
        }
        let names: Vec<&str> = file.floors.iter().map(|f| f.name.as_str()).collect();
        let floor_of = |name: &str| names.iter().position(|n| *n == name);
        let goal = floor_of(&file.goal);
        if goal.is_none() {
            error(
                at.inside("goal", &format!("\"{}\"", file.goal)),
                format!(
                    "goal: `{}` is not a floor (floors: {})",
                    file.goal,
                    names.join(", ")
                ),
            );
        }
        if file.start.is_empty() {
            error(at.field("start"), "start: name at least one floor".into());
        }
        let mut starts = Vec::new();
        for (k, name) in file.start.iter().enumerate() {
            let occurrence = file.start[..k].iter().filter(|n| *n == name).count();
            let pos = at.entry("start", name, occurrence);
            match floor_of(name) {
                None => error(
                    pos,
                    format!(
                        "start[{k}]: `{name}` is not a floor (floors: {})",
                        names.join(", ")
                    ),
                ),
                Some(_) if occurrence > 0 => {
                    error(pos, format!("start[{k}]: floor `{name}` is given twice"));
                }
                Some(f) if Some(f) == goal => error(
                    pos,
                    format!("start[{k}]: `{name}` is the goal floor; a start must be another"),
                ),
                Some(f) => starts.push(f),
            }
        }
        let c = &file.costs;
        for (field, value) in [
            ("drive", c.drive),
            ("open", c.open),
            ("ride", c.ride),
            ("ramp", c.ramp),
        ] {
            let what = format!("costs.{field}");
            let message = if !value.is_finite() || value < 0.0 {
                Some(format!("{what}: {value} is not a finite cost ≥ 0"))
            } else {
                cas_domain::cost_too_large(&what, value)
            };
            if let Some(m) = message {
                error(at.inside("costs", field), m);
            }
        }
        for (field, value) in [("plain", file.jam.plain), ("fire", file.jam.fire)] {
            if !(0.0..1.0).contains(&value) {
                error(
                    at.inside("jam", field),
                    format!(
                        "jam.{field}: {value} is not a probability in [0, 1) (at 1 the door never opens)"
                    ),
                );
            }
        }
        if !problems.is_empty() {
            return Err(problems.into_sorted());
        }
        let goal = goal.expect("checked above");
        let floors: Vec<Floor> = file
            .floors
            .iter()
            .map(|f| Floor {
                name: f.name.clone(),
                door: f.door,
                busy: f.busy,
            })
            .collect();
        let model = build(&file.name, &floors, &file.costs, &file.jam, starts[0], goal)
            .map_err(|e| vec![src.error_at_start(format!("the model does not build: {e}"))])?;
        let widest = floors.iter().map(|f| f.name.len()).max().unwrap_or(0);
        Ok(Lift {
            width: u16::try_from(widest + 32).unwrap_or(u16::MAX),
            floors,
            starts,
            goal,
            model,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::FILES;

    /// `domain.ron` with `from` replaced by `to` (once), loaded.
    fn broken(from: &str, to: &str) -> Vec<FileError> {
        let text = FILES[0].1;
        assert!(text.contains(from), "{from}");
        Lift::from_source(&SourceFile::new("domain.ron", text.replacen(from, to, 1))).unwrap_err()
    }

    #[test]
    fn every_problem_of_domain_ron_is_located_at_its_field() {
        let cases: [(&str, &str, &str); 11] = [
            ("kind: \"lift\"", "kind: \"lifts\"", "kind: `lifts`"),
            (
                "name: \"ground\"",
                "name: \"Ground\"",
                "floors[0].name: `Ground` has",
            ),
            (
                "name: \"second\"",
                "name: \"first\"",
                "floors[2].name: floor `first` is given twice (first as floors[1])",
            ),
            (
                "goal: \"second\"",
                "goal: \"roof\"",
                "goal: `roof` is not a floor",
            ),
            (
                "start: [\"ground\", \"first\"]",
                "start: [\"ground\", \"attic\"]",
                "start[1]: `attic` is not a floor",
            ),
            (
                "start: [\"ground\", \"first\"]",
                "start: [\"second\"]",
                "start[0]: `second` is the goal floor",
            ),
            (
                "ramp: 20.0",
                "ramp: -20.0",
                "costs.ramp: -20 is not a finite cost",
            ),
            ("fire: 0.3", "fire: 1.0", "jam.fire: 1 is not a probability"),
            ("busy: true", "busy: 1", "busy: Expected boolean"),
            ("door: Fire", "door: Wood", "door: "),
            ("jam: (", "jams: (", "jams"),
        ];
        for (from, to, message) in cases {
            let errors = broken(from, to);
            let offset = FILES[0].1.find(from).unwrap();
            let line = FILES[0].1[..offset].matches('\n').count() + 1;
            assert!(
                errors
                    .iter()
                    .any(|e| e.message.contains(message) && e.line == line && e.column > 0),
                "{to}: expected `{message}` at line {line}: {errors:?}"
            );
        }
        // Fewer than two floors, and every problem at once in file order.
        let one = FILES[0].1.replacen(
            "        (name: \"first\", door: Fire, busy: true),\n        (name: \"second\", door: Plain),\n",
            "",
            1,
        );
        let errors = Lift::from_source(&SourceFile::new("d.ron", one)).unwrap_err();
        let messages: Vec<&str> = errors.iter().map(|e| e.message.as_str()).collect();
        assert!(
            messages[0].starts_with("floors: a lift needs at least two floors (this file has 1)"),
            "{messages:?}"
        );
        assert!(errors.iter().all(|e| e.line > 0), "{errors:?}");
        assert_eq!(
            errors.len(),
            3,
            "floors, the goal, the start `first`: {errors:?}"
        );
    }

    #[test]
    fn a_truncated_file_is_a_located_error_not_a_panic() {
        let text = FILES[0].1;
        let end = text.rfind(')').unwrap();
        for at in (0..end).step_by(7).filter(|&i| text.is_char_boundary(i)) {
            match Lift::from_source(&SourceFile::new("d.ron", &text[..at])) {
                Ok(_) => panic!("a cut file loads at {at}"),
                Err(errors) => assert!(
                    errors.iter().all(|e| e.line > 0),
                    "unlocated at {at}: {errors:?}"
                ),
            }
        }
    }
}
