//! [`OperatorHuman`]: a person at the terminal as the human authority.

use cas_agent::{EpisodeStart, Observer, Step, StepStart};
use cas_autonomy::{Level, Mode};
use cas_domain::{ActionId, StateId};
use cas_feedback::{Human, Signal};
use ratatui::DefaultTerminal;
use ratatui::crossterm::event::{self, Event, KeyCode, KeyEventKind, KeyModifiers};

use crate::view::{Prompt, Scene, Screen, render};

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

/// A person at the terminal, answering through the keyboard.
///
/// Implements [`Human`] by drawing the screen and waiting for a key inside `feedback` and
/// `permit`, and [`Observer`] to know what to draw. At a manual level it also waits for the
/// person to take over (the agent asks nothing there, but the person does the action).
pub struct OperatorHuman<'a> {
    guard: TerminalGuard,
    scene: Scene<'a>,
    screen: Screen,
    questions: usize,
    halt: Option<String>,
    started: bool,
}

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
        }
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

    /// Shows `question` and waits for one of `keys` (or `q`, which halts: `None`).
    fn ask(&mut self, question: String, keys: &[(char, &str)]) -> Option<char> {
        if self.halt.is_some() {
            return None;
        }
        self.questions += 1;
        self.screen.prompt = Some(Prompt {
            number: self.questions,
            question,
            keys: keys.iter().map(|&(k, w)| (k, w.to_string())).collect(),
        });
        self.draw();
        let answer = loop {
            if self.halt.is_some() {
                break None;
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
}

impl Human for OperatorHuman<'_> {
    fn feedback(&mut self, s: StateId, a: ActionId, level: Level, _draw: f64) -> Signal {
        let levels = self.scene.levels;
        let action = self.scene.dm.action_name(a).to_string();
        let state = self.scene.dm.state_name(s).to_string();
        let (question, keys, signals) = match levels.mode(level) {
            Mode::Verified => (
                format!("may the agent do `{action}` here itself? (verified)"),
                [('a', "approve ⊕"), ('d', "disapprove ⊖")],
                [Signal::Approve, Signal::Disapprove],
            ),
            Mode::Supervised => (
                format!("the agent does `{action}` while you watch (supervised)"),
                [('l', "let it run ∅"), ('o', "override ⊘")],
                [Signal::None, Signal::Override],
            ),
            // The agent asks only at verified and supervised levels.
            Mode::Manual | Mode::Unsupervised => return Signal::None,
        };
        let answer = self.ask(question, &keys);
        let signal = match answer {
            Some(k) if k == keys[0].0 => signals[0],
            Some(_) => signals[1],
            None => signals[0],
        };
        if answer.is_some() {
            let line = format!(
                "step {}: {} {} for `{action}` in {state} at {}",
                self.step_label(),
                signal.symbol(),
                keys[usize::from(answer != Some(keys[0].0))].1,
                levels.name(level)
            );
            self.screen.note(line);
        }
        signal
    }

    fn permit(&mut self, s: StateId, a: ActionId, level: Level) -> bool {
        let levels = self.scene.levels;
        let action = self.scene.dm.action_name(a).to_string();
        let state = self.scene.dm.state_name(s).to_string();
        let answer = self.ask(
            format!(
                "the agent asks to do `{action}` here at level {} from now on",
                levels.name(level)
            ),
            &[('y', "grant"), ('n', "refuse")],
        );
        let granted = answer == Some('y');
        if answer.is_some() {
            self.screen.note(format!(
                "step {}: {} level {} for `{action}` in {state}",
                self.step_label(),
                if granted { "granted" } else { "refused" },
                levels.name(level)
            ));
            if granted && let Some(kappa) = &mut self.screen.kappa {
                // Only for display: the agent keeps its own κ.
                let _ = kappa.grant(s, a, level);
            }
        }
        granted
    }

    fn withdraw(&mut self, s: StateId, a: ActionId, level: Level, signal: Signal) -> bool {
        let levels = self.scene.levels;
        let action = self.scene.dm.action_name(a).to_string();
        let state = self.scene.dm.state_name(s).to_string();
        let answer = self.ask(
            format!(
                "you stopped `{action}` ({}) at level {}: may the agent still plan it here at \
                 that level?",
                signal.symbol(),
                levels.name(level)
            ),
            &[('k', "keep the level"), ('w', "withdraw it")],
        );
        let withdrawn = answer == Some('w');
        if answer.is_some() {
            self.screen.note(format!(
                "step {}: {} level {} for `{action}` in {state}",
                self.step_label(),
                if withdrawn { "withdrew" } else { "kept" },
                levels.name(level)
            ));
            if withdrawn && let Some(kappa) = &mut self.screen.kappa {
                // Only for display: the agent keeps its own κ.
                let left = kappa.allowed(s, a).without(level);
                if !left.is_empty() {
                    let _ = kappa.set(s, a, left);
                }
            }
        }
        withdrawn
    }
}

impl Observer for OperatorHuman<'_> {
    fn episode_started(&mut self, start: &EpisodeStart<'_>) {
        // Episodes are counted here, so the operator needs no call from the session.
        if self.started {
            self.screen.episode += 1;
        }
        self.started = true;
        self.screen.lambda = Some(start.lambda.clone());
        self.screen.kappa = Some(start.kappa.clone());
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

    fn acting(&mut self, at: &StepStart, level: Level) {
        self.screen.level = Some(level);
        if self.scene.levels.mode(level) == Mode::Manual {
            let action = self.scene.dm.action_name(at.action).to_string();
            if self.ask(
                format!("no autonomy: you do `{action}` for the agent"),
                &[('t', "take over")],
            ) == Some('t')
            {
                self.screen
                    .note(format!("step {}: you did `{action}`", at.step + 1));
            }
        } else {
            self.draw();
        }
    }

    fn step_finished(&mut self, step: &Step) {
        self.screen.trail.push(step.state);
    }

    fn halt(&mut self) -> Option<String> {
        self.halt.clone()
    }
}
