//! The operator's screen as a pure function of what the operator knows ([`Screen`]), drawn
//! with ratatui: a title, the domain's map (campus), scene (AV road) or list of states (a
//! domain without a picture of its own), the state and the agent's intention, the question in
//! plain words with its keys (and the countdown of a supervision timeout), a legend of the
//! picture's glyphs, and the last answers.
//!
//! Everything that depends on the kind of [`Picture`] is in one function per concern
//! (`world_lines`, `world_width`, `world_title`, [`legend_lines`]), so a new kind of picture
//! is one more arm in each.

use std::collections::VecDeque;

use cas_agent::{StepStart, World};
use cas_autonomy::{AutonomyProfile, Level, Levels, Mode};
use cas_bundle::{Picture, TaskDomain};
use cas_domain::{DomainModel, StateId};
use cas_feedback::{FeedbackProfile, Signal};
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Paragraph, Wrap};

/// The world being drawn: the domain (for its map or road), the task's model and ℒ.
#[derive(Clone, Copy)]
pub struct Scene<'a> {
    /// The domain (its map or scene: [`TaskDomain::picture`]).
    pub domain: &'a dyn TaskDomain,
    /// The task's domain model (names, features, goal).
    pub dm: &'a DomainModel,
    /// ℒ.
    pub levels: &'a Levels,
    /// μ, ρ, τ and `cas.ron` of the session, to put a cost on a permission question
    /// ([`cas_agent::explain::level_costs`]); `None` shows no cost.
    pub world: Option<World<'a>>,
}

/// A question waiting for a key.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Prompt {
    /// The question's number in the session, from 1 (so a reader of the screen can tell one
    /// question from the next).
    pub number: usize,
    /// The question, in one line.
    pub question: String,
    /// What the answers mean for the person, in plain words, one line each.
    pub details: Vec<String>,
    /// The keys that answer it and what each means (`q` is always added).
    pub keys: Vec<(char, String)>,
    /// Seconds left before silence answers for the person (the supervision timeout), and
    /// what silence means.
    pub countdown: Option<(u64, String)>,
}

/// What the operator is shown.
#[derive(Clone, Debug, Default)]
pub struct Screen {
    /// The episode, from 0.
    pub episode: u32,
    /// The episodes of the session.
    pub episodes: u32,
    /// λ̂ at the episode start.
    pub lambda: Option<FeedbackProfile>,
    /// κ at the episode start, with the grants of this episode.
    pub kappa: Option<AutonomyProfile>,
    /// The current step (before exploration).
    pub at: Option<StepStart>,
    /// The level the step is executed at, once known.
    pub level: Option<Level>,
    /// The states visited in this episode.
    pub trail: Vec<StateId>,
    /// The last answers and events, newest last.
    pub history: VecDeque<String>,
    /// The question waiting for a key.
    pub prompt: Option<Prompt>,
}

/// How many lines of history are kept.
pub const HISTORY: usize = 6;

impl Screen {
    /// Appends a line to the history, dropping the oldest beyond [`HISTORY`].
    pub fn note(&mut self, line: String) {
        self.history.push_back(line);
        while self.history.len() > HISTORY {
            self.history.pop_front();
        }
    }
}

/// The map's characters: the domain's [`Picture::Map`] (campus: `#` blocked, `.` free, a
/// room's letter, `+` door, `=` crosswalk) with `*` visited this episode, `G` the goal, `@` the
/// agent; empty for a domain without a map.
pub fn campus_rows(scene: &Scene<'_>, screen: &Screen) -> Vec<String> {
    let Picture::Map(mut grid) = scene.domain.picture() else {
        return Vec::new();
    };
    let mut put = |s: StateId, ch: char| {
        if let Some((r, col)) = scene.domain.cell_of(s)
            && let Some(cell) = grid
                .get_mut(r as usize)
                .and_then(|line| line.get_mut(col as usize))
        {
            *cell = ch;
        }
    };
    for &s in &screen.trail {
        put(s, '*');
    }
    for g in scene.dm.goals() {
        put(g, 'G');
    }
    if let Some(at) = &screen.at {
        put(at.state, '@');
    }
    grid.into_iter().map(|r| r.into_iter().collect()).collect()
}

/// The widest line of the state list ([`state_rows`]) the left pane shows in full.
const MAX_TEXT_WIDTH: usize = 60;

/// The state list of a domain drawn as [`Picture::Text`]: one line per state of the task model,
/// in id order, `@` the agent, `G` a goal, `*` visited this episode, then the state's name and
/// its feature values (`feature=value`; the operator, as the human, sees hidden ones too).
pub fn state_rows(scene: &Scene<'_>, screen: &Screen) -> Vec<String> {
    let dm = scene.dm;
    let schema = dm.schema();
    let names: Vec<StateId> = (0..dm.n_states()).map(StateId::new).collect();
    let width = names
        .iter()
        .map(|&s| dm.state_name(s).chars().count())
        .max()
        .unwrap_or(0);
    let goals = dm.goals();
    names
        .iter()
        .map(|&s| {
            let mark = if screen.at.is_some_and(|at| at.state == s) {
                '@'
            } else if goals.contains(&s) {
                'G'
            } else if screen.trail.contains(&s) {
                '*'
            } else {
                ' '
            };
            let values: Vec<String> = dm
                .feature_codes(s)
                .iter()
                .enumerate()
                .map(|(f, &code)| {
                    format!(
                        "{}={}",
                        schema.names()[f],
                        schema.values(f)[usize::from(code)]
                    )
                })
                .collect();
            format!("{mark} {:<width$}  {}", dm.state_name(s), values.join(" "))
                .trim_end()
                .to_string()
        })
        .collect()
}

/// The lines of the left pane: the map (scrolled to keep the agent in `area`), the state's
/// scene, or the state list (scrolled to keep the agent's line in `area`).
fn world_lines(scene: &Scene<'_>, screen: &Screen, area: Rect) -> Vec<Line<'static>> {
    match scene.domain.picture() {
        Picture::Map(_) => {
            let rows = campus_rows(scene, screen);
            let height = usize::from(area.height.saturating_sub(2)).max(1);
            let width = usize::from(area.width.saturating_sub(2)).max(1);
            let (ar, ac) = screen
                .at
                .and_then(|at| scene.domain.cell_of(at.state))
                .map_or((0, 0), |(r, c)| (r as usize, c as usize));
            let top = ar
                .saturating_sub(height / 2)
                .min(rows.len().saturating_sub(height));
            let left = ac
                .saturating_sub(width / 2)
                .min(rows.first().map_or(0, String::len).saturating_sub(width));
            rows.iter()
                .skip(top)
                .take(height)
                .map(|r| {
                    let spans: Vec<Span<'static>> = r
                        .chars()
                        .skip(left)
                        .take(width)
                        .map(|ch| match ch {
                            '@' => Span::styled(
                                "@",
                                Style::default()
                                    .fg(Color::Yellow)
                                    .add_modifier(Modifier::BOLD),
                            ),
                            'G' => Span::styled(
                                "G",
                                Style::default()
                                    .fg(Color::Green)
                                    .add_modifier(Modifier::BOLD),
                            ),
                            '*' => Span::styled("*", Style::default().fg(Color::Cyan)),
                            '#' => Span::styled("#", Style::default().fg(Color::DarkGray)),
                            other => Span::raw(other.to_string()),
                        })
                        .collect();
                    Line::from(spans)
                })
                .collect()
        }
        Picture::Text => {
            let rows = state_rows(scene, screen);
            let height = usize::from(area.height.saturating_sub(2)).max(1);
            let at = screen.at.map_or(0, |at| at.state.index());
            let top = at
                .saturating_sub(height / 2)
                .min(rows.len().saturating_sub(height));
            rows.into_iter()
                .skip(top)
                .take(height)
                .map(|r| match r.strip_prefix('@') {
                    Some(rest) => Line::from(vec![
                        Span::styled(
                            "@",
                            Style::default()
                                .fg(Color::Yellow)
                                .add_modifier(Modifier::BOLD),
                        ),
                        Span::styled(
                            rest.to_string(),
                            Style::default().add_modifier(Modifier::BOLD),
                        ),
                    ]),
                    None => match r.strip_prefix('G') {
                        Some(rest) => Line::from(vec![
                            Span::styled(
                                "G",
                                Style::default()
                                    .fg(Color::Green)
                                    .add_modifier(Modifier::BOLD),
                            ),
                            Span::raw(rest.to_string()),
                        ]),
                        None => Line::from(r),
                    },
                })
                .collect()
        }
        Picture::Scene { .. } => match &screen.at {
            Some(at) => scene
                .domain
                .scene(at.state)
                .unwrap_or_default()
                .lines()
                .map(|l| Line::from(l.to_string()))
                .collect(),
            None => vec![Line::from("(the episode has not started)")],
        },
    }
}

/// The left pane's title.
fn world_title(scene: &Scene<'_>) -> &'static str {
    match scene.domain.picture() {
        Picture::Map(_) => " map ",
        Picture::Scene { title, .. } => title,
        Picture::Text => " states ",
    }
}

/// The legend of the left pane: the marks the operator draws over a map (the agent, the goal,
/// the trail), then the domain's own glyphs ([`TaskDomain::legend`]).
pub fn legend_lines(scene: &Scene<'_>) -> Vec<String> {
    let overlay: &[(&str, &str)] = match scene.domain.picture() {
        Picture::Map(_) => &[
            ("@", "the agent"),
            ("G", "the goal"),
            ("*", "visited this episode"),
        ],
        Picture::Text => &[
            ("@", "the agent's state"),
            ("G", "a goal"),
            ("*", "visited this episode"),
        ],
        Picture::Scene { .. } => &[],
    };
    let entries: Vec<(&str, &str)> = overlay
        .iter()
        .copied()
        .chain(scene.domain.legend())
        .collect();
    let width = entries
        .iter()
        .map(|(g, _)| g.chars().count())
        .max()
        .unwrap_or(0);
    entries
        .iter()
        .map(|(glyph, meaning)| {
            let pad = width - glyph.chars().count();
            format!("{glyph}{}  {meaning}", " ".repeat(pad))
        })
        .collect()
}

/// The width the left pane needs (with its border).
fn world_width(scene: &Scene<'_>) -> u16 {
    match scene.domain.picture() {
        Picture::Map(grid) => {
            u16::try_from(grid.first().map_or(0, Vec::len) + 2).unwrap_or(u16::MAX)
        }
        Picture::Scene { width, .. } => width.saturating_add(2),
        Picture::Text => {
            let widest = state_rows(scene, &Screen::default())
                .iter()
                .map(|r| r.chars().count())
                .max()
                .unwrap_or(0);
            u16::try_from(widest.min(MAX_TEXT_WIDTH) + 2).unwrap_or(u16::MAX)
        }
    }
}

/// The right pane: the state, its features, the agent's intention, λ̂ and κ, the question.
fn info_lines(scene: &Scene<'_>, screen: &Screen) -> Vec<Line<'static>> {
    let dm = scene.dm;
    let levels = scene.levels;
    let bold = Style::default().add_modifier(Modifier::BOLD);
    let mut out = Vec::new();
    let Some(at) = &screen.at else {
        out.push(Line::from("Planning…"));
        return out;
    };
    let (s, a) = (at.state, at.action);
    out.push(Line::from(vec![
        Span::styled("State      ", bold),
        Span::raw(dm.state_name(s).to_string()),
    ]));
    let schema = dm.schema();
    for (f, &code) in dm.feature_codes(s).iter().enumerate() {
        let hidden = if schema.is_hidden(f) {
            " (hidden from the agent)"
        } else {
            ""
        };
        out.push(Line::from(format!(
            "  {}: {}{hidden}",
            schema.names()[f],
            schema.values(f)[usize::from(code)]
        )));
    }
    out.push(Line::from(vec![
        Span::styled("Action     ", bold),
        Span::raw(format!(
            "{} (planned at {})",
            dm.action_name(a),
            levels.name(at.planned_level)
        )),
    ]));
    let level = screen.level.unwrap_or(at.planned_level);
    if let Some(l) = screen.level {
        out.push(Line::from(vec![
            Span::styled("Acting at  ", bold),
            Span::raw(format!("{} ({:?})", levels.name(l), levels.mode(l))),
        ]));
    }
    if let Some(lambda) = &screen.lambda {
        let dist = lambda.get(s, a, level);
        let mode = levels.mode(level);
        let text = match Signal::of_mode(mode) {
            [] => format!("no signal at {}", levels.name(level)),
            signals => {
                let probs: Vec<String> = signals
                    .iter()
                    .map(|&sig| format!("{} {:.2}", sig.symbol(), dist.prob(sig)))
                    .collect();
                format!("{}  (at {})", probs.join("  "), levels.name(level))
            }
        };
        out.push(Line::from(vec![
            Span::styled("λ̂          ", bold),
            Span::raw(text),
        ]));
    }
    if let Some(kappa) = &screen.kappa
        && let Some(set) = kappa.get(s, a)
    {
        out.push(Line::from(vec![
            Span::styled("κ(s, a)    ", bold),
            Span::raw(levels.display_set(set)),
        ]));
    }
    out.push(Line::from(""));
    match &screen.prompt {
        Some(p) => {
            out.push(Line::from(Span::styled(
                format!("Question {}: {}", p.number, p.question),
                Style::default()
                    .fg(Color::Yellow)
                    .add_modifier(Modifier::BOLD),
            )));
            // The keys first, so they stay in view when the explanation is long.
            let keys: Vec<String> = p
                .keys
                .iter()
                .map(|(k, what)| format!("[{k}] {what}"))
                .chain(std::iter::once("[q] quit".to_string()))
                .collect();
            out.push(Line::from(Span::styled(keys.join("   "), bold)));
            if let Some((secs, silence)) = &p.countdown {
                out.push(Line::from(Span::styled(
                    format!("No key in {secs} s: {silence}"),
                    Style::default().fg(Color::Cyan),
                )));
            }
            out.extend(p.details.iter().map(|d| Line::from(d.clone())));
        }
        None => out.push(Line::from(match levels.mode(level) {
            Mode::Unsupervised => "The agent acts on its own.",
            _ => "…",
        })),
    }
    out
}

/// Draws the whole screen.
pub fn render(frame: &mut Frame<'_>, scene: &Scene<'_>, screen: &Screen) {
    let [title, body, history] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Min(8),
        Constraint::Length(u16::try_from(HISTORY + 2).unwrap_or(8)),
    ])
    .areas(frame.area());
    let step = screen
        .at
        .map_or_else(|| "-".to_string(), |at| (at.step + 1).to_string());
    frame.render_widget(
        Paragraph::new(Line::from(Span::styled(
            format!(
                "cas operate · {} · episode {}/{} · step {step}",
                scene.dm.name(),
                screen.episode + 1,
                screen.episodes,
            ),
            Style::default().add_modifier(Modifier::BOLD),
        ))),
        title,
    );
    let [left, right] =
        Layout::horizontal([Constraint::Length(world_width(scene)), Constraint::Min(30)])
            .areas(body);
    frame.render_widget(
        Paragraph::new(world_lines(scene, screen, left)).block(
            Block::default()
                .borders(Borders::ALL)
                .title(world_title(scene)),
        ),
        left,
    );
    let legend = legend_lines(scene);
    let [info, legend_area] = Layout::vertical([
        Constraint::Min(8),
        Constraint::Length(u16::try_from(legend.len() + 2).unwrap_or(u16::MAX)),
    ])
    .areas(right);
    frame.render_widget(
        Paragraph::new(info_lines(scene, screen))
            .wrap(Wrap { trim: false })
            .block(Block::default().borders(Borders::ALL).title(" agent ")),
        info,
    );
    frame.render_widget(
        Paragraph::new(legend.into_iter().map(Line::from).collect::<Vec<_>>())
            .block(Block::default().borders(Borders::ALL).title(" legend ")),
        legend_area,
    );
    let lines: Vec<Line<'static>> = screen
        .history
        .iter()
        .map(|h| Line::from(h.clone()))
        .collect();
    frame.render_widget(
        Paragraph::new(lines).block(Block::default().borders(Borders::ALL).title(" log ")),
        history,
    );
}
