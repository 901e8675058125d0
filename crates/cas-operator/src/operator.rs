//! [`OperatorHuman`]: a person at the terminal as the human authority.

use std::time::{Duration, Instant};

use cas_agent::{EpisodeStart, Observer, Step, StepStart};
use cas_autonomy::{Level, LevelSet, Mode};
use cas_domain::{ActionId, StateId};
use cas_feedback::{Human, Signal, Takeover};
use ratatui::DefaultTerminal;
use ratatui::crossterm::event::{self, Event, KeyCode, KeyEventKind, KeyModifiers};

use crate::session::{Deferred, ReviewHuman};
use crate::view::{Prompt, Scene, Screen, render};
use crate::words;

/// The terminal in raw mode on the alternate screen; restored when dropped (and by ratatui's
/// panic hook on a panic), so every way out of a session leaves a usable terminal.
pub struct TerminalGuard {
    terminal: DefaultTerminal,
}

impl TerminalGuard {
    /// Enters raw mode and the alternate screen.
    ///
    /// # Errors
    /// The terminal cannot be set up (e.g. stdout is not a terminal).
    pub fn enter() -> std::io::Result<TerminalGuard> {
        Ok(TerminalGuard {
            terminal: ratatui::try_init()?,
        })
    }
}

impl Drop for TerminalGuard {
    fn drop(&mut self) {
        ratatui::restore();
    }
}

/// A batched review in progress: the list shown, and an answer for all the rest once the
/// person gave one.
struct Review {
    items: Vec<Deferred>,
    next: usize,
    rest: Option<bool>,
}

/// A person at the terminal, answering through the keyboard.
///
/// Implements [`Human`] by drawing the screen and waiting for a key inside `feedback`,
/// `permit`, `withdraw` and `take_over`, and [`Observer`] to know what to draw. At a manual
/// level, and after an override that hands the step over, the person chooses what to do: one
/// of the state's actions, or handling it their own way (τ).
pub struct OperatorHuman<'a> {
    guard: TerminalGuard,
    scene: Scene<'a>,
    screen: Screen,
    questions: usize,
    halt: Option<String>,
    started: bool,
    supervise_timeout: Option<Duration>,
    timed_out: bool,
    /// V̄ of the episode-start plan, for the cost of a permission.
    values: Vec<f64>,
    review: Option<Review>,
}

/// How often the countdown is redrawn while a supervision timeout runs.
const TICK: Duration = Duration::from_millis(100);

impl<'a> OperatorHuman<'a> {
    /// An operator for `episodes` episodes of `scene`, drawing on `guard`'s terminal.
    pub fn new(guard: TerminalGuard, scene: Scene<'a>, episodes: u32) -> OperatorHuman<'a> {
        OperatorHuman {
            guard,
            scene,
            screen: Screen {
                episodes,
                ..Screen::default()
            },
            questions: 0,
            halt: None,
            started: false,
            supervise_timeout: None,
            timed_out: false,
            values: Vec::new(),
            review: None,
        }
    }

    /// The same operator, with silence at a supervised level taken as ∅ ("let it run") after
    /// `timeout`: supervision that does not block. The countdown is on screen.
    pub fn with_supervise_timeout(mut self, timeout: Option<Duration>) -> OperatorHuman<'a> {
        self.supervise_timeout = timeout;
        self
    }

    /// Questions asked so far (answered or quit).
    pub fn questions(&self) -> usize {
        self.questions
    }

    fn draw(&mut self) {
        if self.halt.is_some() {
            return;
        }
        let (scene, screen) = (&self.scene, &self.screen);
        if let Err(e) = self.guard.terminal.draw(|f| render(f, scene, screen)) {
            self.halt = Some(format!("cannot draw on the terminal: {e}"));
        }
    }

    /// Shows the question and waits for one of `keys` (or `q`, which halts: `None`). With a
    /// `timeout`, silence answers `keys[0]` when it runs out, and the countdown is shown.
    fn ask(
        &mut self,
        (question, details): (String, Vec<String>),
        keys: &[(char, &str)],
        timeout: Option<(Duration, &str)>,
    ) -> Option<char> {
        self.timed_out = false;
        if self.halt.is_some() {
            return None;
        }
        self.questions += 1;
        let deadline = timeout.map(|(t, silence)| (Instant::now() + t, silence.to_string()));
        // Whole seconds left, rounded up, so the countdown never shows 0 before it ends.
        let secs_left = |left: Duration| left.as_secs() + u64::from(left.subsec_nanos() > 0);
        self.screen.prompt = Some(Prompt {
            number: self.questions,
            question,
            details,
            keys: keys.iter().map(|&(k, w)| (k, w.to_string())).collect(),
            // Shown with the question's first drawing, not a tick later.
            countdown: timeout.map(|(t, silence)| (secs_left(t), silence.to_string())),
        });
        self.draw();
        let answer = loop {
            if self.halt.is_some() {
                break None;
            }
            if let Some((at, silence)) = &deadline {
                let left = at.saturating_duration_since(Instant::now());
                if left.is_zero() {
                    self.timed_out = true;
                    break Some(keys[0].0);
                }
                let shown = Some((secs_left(left), silence.clone()));
                if let Some(p) = &mut self.screen.prompt
                    && p.countdown != shown
                {
                    p.countdown = shown;
                    self.draw();
                }
                match event::poll(left.min(TICK)) {
                    Ok(true) => {}
                    Ok(false) => continue,
                    Err(e) => {
                        self.halt = Some(format!("cannot read the keyboard: {e}"));
                        continue;
                    }
                }
            }
            match event::read() {
                Ok(Event::Key(k)) if k.kind == KeyEventKind::Press => match k.code {
                    KeyCode::Char('c') if k.modifiers.contains(KeyModifiers::CONTROL) => {
                        self.halt = Some("the operator quit (ctrl-c)".to_string());
                    }
                    KeyCode::Char('q') => self.halt = Some("the operator quit (q)".to_string()),
                    KeyCode::Char(c) if keys.iter().any(|&(k, _)| k == c) => break Some(c),
                    _ => {}
                },
                Ok(Event::Resize(..)) => self.draw(),
                Ok(_) => {}
                Err(e) => self.halt = Some(format!("cannot read the keyboard: {e}")),
            }
        };
        self.screen.prompt = None;
        answer
    }

    fn step_label(&self) -> String {
        self.screen
            .at
            .map_or_else(|| "-".to_string(), |at| (at.step + 1).to_string())
    }

    /// κ(s, a) as shown, before and after `change`.
    fn kappa_change(
        &self,
        s: StateId,
        a: ActionId,
        change: impl Fn(LevelSet) -> LevelSet,
    ) -> Option<(LevelSet, LevelSet)> {
        let before = self.screen.kappa.as_ref()?.get(s, a)?;
        Some((before, change(before)))
    }

    /// Whether an override hands the step to the person (the bundled domains' Eq. 1); without
    /// the session's world, as Eq. 1 says.
    fn takes_over(&self) -> bool {
        self.scene
            .world
            .as_ref()
            .is_none_or(cas_agent::explain::override_hands_over)
    }

    /// Q̄ of the asked and the current level at this step, under λ̂ and the episode-start plan.
    fn costs(&self, a: ActionId, asked: Level, current: Level) -> Option<words::CostComparison> {
        let world = self.scene.world.as_ref()?;
        let (at, lambda, kappa) = (
            self.screen.at?,
            self.screen.lambda.as_ref()?,
            self.screen.kappa.as_ref()?,
        );
        let q = cas_agent::explain::level_costs(
            world,
            kappa,
            lambda,
            &self.values,
            (at.state, at.level_before),
            a,
        )?;
        let finite = |l: Level| {
            q.get(l.index())
                .copied()
                .flatten()
                .filter(|x| x.is_finite())
        };
        Some(words::CostComparison {
            asked: finite(asked)?,
            current: finite(current)?,
        })
    }

    /// κ after a withdrawal, as the agent will apply it ([`cas_agent::after_withdrawal`]).
    fn after_withdrawal(&self, set: LevelSet, level: Level) -> LevelSet {
        cas_agent::after_withdrawal(self.scene.levels, set, level)
    }

    /// One item of a batched review: asked with the whole list on screen, unless the person
    /// already answered for all the rest.
    fn review_item(&mut self, s: StateId, a: ActionId, level: Level) -> Option<bool> {
        let review = self.review.as_mut()?;
        let k = review.next;
        review.next += 1;
        if let Some(all) = review.rest {
            return Some(all);
        }
        let levels = self.scene.levels;
        let dm = self.scene.dm;
        let n = review.items.len();
        let item = review.items.get(k).copied();
        let mut details = vec![format!(
            "The agent wanted {n} new level(s) this episode and acted at its planned level \
             instead. A grant applies from the next episode: {}.",
            words::for_the_person(levels.mode(level))
        )];
        for (i, d) in review.items.iter().enumerate() {
            details.push(format!(
                "{} {}. `{}` in {}, step {}: {} (was {})",
                if i == k { '>' } else { ' ' },
                i + 1,
                dm.action_name(d.action),
                dm.state_name(d.state),
                d.step + 1,
                levels.name(d.level),
                levels.name(d.planned),
            ));
        }
        // The map and the state pane show where the agent asked.
        if let Some(d) = item {
            self.screen.at = Some(StepStart {
                step: d.step,
                state: d.state,
                level_before: d.level_before,
                action: d.action,
                planned_level: d.planned,
            });
            self.screen.level = None;
        }
        let question = format!(
            "review {} of {n}: may the agent do `{}` in {} at {} from now on?",
            k + 1,
            dm.action_name(a),
            dm.state_name(s),
            levels.name(level)
        );
        let answer = self.ask(
            (question, details),
            &[
                ('y', "grant"),
                ('n', "refuse"),
                ('a', "grant all left"),
                ('r', "refuse all left"),
            ],
            None,
        )?;
        let granted = matches!(answer, 'y' | 'a');
        if matches!(answer, 'a' | 'r')
            && let Some(review) = &mut self.review
        {
            review.rest = Some(granted);
        }
        Some(granted)
    }

    fn note_permission(&mut self, s: StateId, a: ActionId, level: Level, granted: bool) {
        let levels = self.scene.levels;
        let line = format!(
            "step {}: {} level {} for `{}` in {}",
            self.step_label(),
            if granted { "granted" } else { "refused" },
            levels.name(level),
            self.scene.dm.action_name(a),
            self.scene.dm.state_name(s)
        );
        self.screen.note(line);
        if granted && let Some(kappa) = &mut self.screen.kappa {
            // Only for display: the agent keeps its own κ.
            let _ = kappa.grant(s, a, level);
        }
    }
}

impl Human for OperatorHuman<'_> {
    fn feedback(&mut self, s: StateId, a: ActionId, level: Level, _draw: f64) -> Signal {
        let levels = self.scene.levels;
        let action = self.scene.dm.action_name(a).to_string();
        let state = self.scene.dm.state_name(s).to_string();
        let (question, keys, signals, timeout) = match levels.mode(level) {
            Mode::Verified => (
                words::verified(levels, &action, level),
                [('a', "approve ⊕"), ('d', "disapprove ⊖")],
                [Signal::Approve, Signal::Disapprove],
                None,
            ),
            Mode::Supervised => (
                words::supervised(levels, &action, level, self.takes_over()),
                [('l', "let it run ∅"), ('o', "override ⊘")],
                [Signal::None, Signal::Override],
                self.supervise_timeout
                    .map(|t| (t, "it goes on (∅, let it run)")),
            ),
            // The agent asks only at verified and supervised levels.
            Mode::Manual | Mode::Unsupervised => return Signal::None,
        };
        let answer = self.ask(question, &keys, timeout);
        let signal = match answer {
            Some(k) if k == keys[0].0 => signals[0],
            Some(_) => signals[1],
            None => signals[0],
        };
        if answer.is_some() {
            let line = format!(
                "step {}: {} {}{} for `{action}` in {state} at {}",
                self.step_label(),
                signal.symbol(),
                keys[usize::from(answer != Some(keys[0].0))].1,
                if self.timed_out { " (no key)" } else { "" },
                levels.name(level)
            );
            self.screen.note(line);
        }
        signal
    }

    fn permit(&mut self, s: StateId, a: ActionId, level: Level) -> bool {
        // A review answered for all the rest asks nothing, so no timeout can have answered.
        self.timed_out = false;
        if self.review.is_some() {
            let granted = self.review_item(s, a, level);
            if let Some(g) = granted {
                self.note_permission(s, a, level, g);
            }
            return granted.unwrap_or(false);
        }
        let levels = self.scene.levels;
        let action = self.scene.dm.action_name(a).to_string();
        let current = self.screen.at.map_or(level, |at| at.planned_level);
        let question = words::permission(
            levels,
            &action,
            level,
            current,
            self.kappa_change(s, a, |set| set.with(level)),
            self.costs(a, level, current),
        );
        let answer = self.ask(question, &[('y', "grant"), ('n', "refuse")], None);
        let granted = answer == Some('y');
        if answer.is_some() {
            self.note_permission(s, a, level, granted);
        }
        granted
    }

    fn withdraw(&mut self, s: StateId, a: ActionId, level: Level, signal: Signal) -> bool {
        let levels = self.scene.levels;
        let action = self.scene.dm.action_name(a).to_string();
        let state = self.scene.dm.state_name(s).to_string();
        let question = words::withdrawal(
            levels,
            &action,
            level,
            signal.symbol(),
            self.kappa_change(s, a, |set| self.after_withdrawal(set, level)),
        );
        let answer = self.ask(
            question,
            &[('k', "keep the level"), ('w', "withdraw it")],
            None,
        );
        let withdrawn = answer == Some('w');
        if answer.is_some() {
            self.screen.note(format!(
                "step {}: {} level {} for `{action}` in {state}",
                self.step_label(),
                if withdrawn { "withdrew" } else { "kept" },
                levels.name(level)
            ));
            if withdrawn
                && let Some((_, after)) =
                    self.kappa_change(s, a, |set| self.after_withdrawal(set, level))
                && let Some(kappa) = &mut self.screen.kappa
            {
                // Only for display: the agent keeps its own κ.
                let _ = kappa.set(s, a, after);
            }
        }
        withdrawn
    }

    /// The person picks one of the actions applicable in `s` (each with a key, the agent's
    /// plan marked) or handles it (`t`, τ). The AV's `behind`, say, offers its real actions,
    /// not only the agent's.
    fn take_over(
        &mut self,
        s: StateId,
        a: ActionId,
        level: Level,
        signal: Option<Signal>,
    ) -> Takeover {
        let dm = self.scene.dm;
        let action = dm.action_name(a).to_string();
        // A domain with more applicable actions than keys offers the first ones (in the
        // domain's order) and handling it; no bundled domain comes near that.
        let choices: Vec<(char, ActionId)> = words::ACTION_KEYS
            .chars()
            .zip(dm.rows(s).map(|r| dm.row_action(r)))
            .collect();
        let labels: Vec<(char, String)> = choices
            .iter()
            .map(|&(k, b)| (k, words::action_key(dm.action_name(b), b == a)))
            .chain(std::iter::once(('t', "handle it (τ)".to_string())))
            .collect();
        let keys: Vec<(char, &str)> = labels.iter().map(|(k, w)| (*k, w.as_str())).collect();
        let question = words::take_over(self.scene.levels, &action, level, signal.is_some());
        let answer = self.ask(question, &keys, None);
        let choice = match answer {
            Some(k) => choices
                .iter()
                .find(|&&(key, _)| key == k)
                .map_or(Takeover::HandleIt, |&(_, b)| Takeover::Act(b)),
            // Quit: discarded by the agent, which halts.
            None => Takeover::HandleIt,
        };
        if answer.is_some() {
            let line = match choice {
                Takeover::HandleIt => format!("step {}: you handled it (τ)", self.step_label()),
                Takeover::Act(b) => {
                    format!(
                        "step {}: you did `{}`",
                        self.step_label(),
                        dm.action_name(b)
                    )
                }
            };
            self.screen.note(line);
        }
        choice
    }
}

impl Observer for OperatorHuman<'_> {
    fn episode_started(&mut self, start: &EpisodeStart<'_>) {
        // Episodes are counted here, so the operator needs no call from the session.
        if self.started {
            self.screen.episode += 1;
        }
        self.started = true;
        self.review = None;
        self.screen.lambda = Some(start.lambda.clone());
        self.screen.kappa = Some(start.kappa.clone());
        self.values.clone_from(&start.plan.values);
        self.screen.trail.clear();
        self.screen.at = None;
        self.screen.level = None;
        self.draw();
    }

    fn step_started(&mut self, at: &StepStart) {
        if self.screen.at.is_none() && at.step == 0 {
            self.screen
                .note(format!("episode {} starts", self.screen.episode + 1));
        }
        self.screen.at = Some(*at);
        self.screen.level = None;
        self.draw();
    }

    fn acting(&mut self, _at: &StepStart, level: Level) {
        self.screen.level = Some(level);
        // At a manual level the person is asked what they do in `take_over`, next.
        self.draw();
    }

    fn step_finished(&mut self, step: &Step) {
        if step.takeover.is_some() {
            self.screen.note(format!(
                "step {}: that led to {}",
                self.step_label(),
                self.scene.dm.state_name(step.next_state)
            ));
        }
        self.screen.trail.push(step.state);
    }

    fn halt(&mut self) -> Option<String> {
        self.halt.clone()
    }

    fn answered_by_timeout(&mut self) -> bool {
        self.timed_out
    }
}

impl ReviewHuman for OperatorHuman<'_> {
    fn review_started(&mut self, items: &[Deferred]) {
        self.review = Some(Review {
            items: items.to_vec(),
            next: 0,
            rest: None,
        });
        self.screen.note(format!(
            "episode {} ends: review of {} request(s)",
            self.screen.episode + 1,
            items.len()
        ));
    }

    fn review_finished(&mut self) {
        self.review = None;
    }
}
