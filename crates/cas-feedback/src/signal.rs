//! Feedback signals Σ = {∅, ⊕, ⊖, ⊘} and distributions over the signals of one level.

use std::fmt;

use cas_autonomy::Mode;
use serde::{Deserialize, Serialize};

/// A feedback signal σ ∈ Σ.
///
/// Exhaustive on purpose: adding a signal must fail to compile wherever signals are given
/// meaning.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum Signal {
    /// ∅, no feedback: at a supervised level the human let the agent act.
    None,
    /// ⊕, approval: at a verified level the human allowed the agent to act.
    Approve,
    /// ⊖, disapproval: at a verified level the human refused; the agent stays where it is.
    Disapprove,
    /// ⊘, override: at a supervised level the human intervened.
    Override,
}

impl Signal {
    /// All signals, in the paper's order ∅, ⊕, ⊖, ⊘.
    pub const ALL: [Signal; 4] = [
        Signal::None,
        Signal::Approve,
        Signal::Disapprove,
        Signal::Override,
    ];

    /// The paper's symbol.
    pub fn symbol(self) -> &'static str {
        match self {
            Signal::None => "∅",
            Signal::Approve => "⊕",
            Signal::Disapprove => "⊖",
            Signal::Override => "⊘",
        }
    }

    /// The signals a level of mode `mode` can produce: first the one that lets the agent's own
    /// action proceed (⊕ or ∅), then the one that stops it (⊖ or ⊘). Manual and unsupervised
    /// levels produce none.
    pub fn of_mode(mode: Mode) -> &'static [Signal] {
        match mode {
            Mode::Manual | Mode::Unsupervised => &[],
            Mode::Verified => &[Signal::Approve, Signal::Disapprove],
            Mode::Supervised => &[Signal::None, Signal::Override],
        }
    }

    /// Whether a level of mode `mode` can produce this signal.
    pub fn possible_at(self, mode: Mode) -> bool {
        Signal::of_mode(mode).contains(&self)
    }

    /// Whether the signal lets the agent's own action proceed (⊕ or ∅).
    pub fn proceeds(self) -> bool {
        match self {
            Signal::None | Signal::Approve => true,
            Signal::Disapprove | Signal::Override => false,
        }
    }

    /// The signal's name in files and CSVs: `none`, `approve`, `disapprove`, `override`.
    pub fn name(self) -> &'static str {
        match self {
            Signal::None => "none",
            Signal::Approve => "approve",
            Signal::Disapprove => "disapprove",
            Signal::Override => "override",
        }
    }

    /// The signal called `name` (see [`Signal::name`]).
    pub fn from_name(name: &str) -> Option<Signal> {
        Signal::ALL.into_iter().find(|s| s.name() == name)
    }

    pub(crate) fn slot(self) -> usize {
        match self {
            Signal::None => 0,
            Signal::Approve => 1,
            Signal::Disapprove => 2,
            Signal::Override => 3,
        }
    }
}

impl fmt::Display for Signal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.symbol())
    }
}

/// λ(· | s, a, l): a distribution over the signals of one level's mode.
///
/// Every mode has at most two signals, so the distribution is the probability that the human
/// lets the action proceed (⊕ at a verified level, ∅ at a supervised one); the other signal has
/// the rest. At manual and unsupervised levels the distribution is empty (no signal).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SignalDist {
    probs: [f64; 4],
}

impl SignalDist {
    /// The empty distribution of a level without signals.
    pub const EMPTY: SignalDist = SignalDist { probs: [0.0; 4] };

    /// The distribution of a level of mode `mode` whose action proceeds with probability
    /// `proceed` (ignored, giving [`SignalDist::EMPTY`], for modes without signals).
    pub fn of_mode(mode: Mode, proceed: f64) -> SignalDist {
        let mut probs = [0.0; 4];
        if let [yes, no] = Signal::of_mode(mode) {
            probs[yes.slot()] = proceed;
            probs[no.slot()] = 1.0 - proceed;
        }
        SignalDist { probs }
    }

    /// λ(σ).
    pub fn prob(&self, signal: Signal) -> f64 {
        self.probs[signal.slot()]
    }

    /// The probability of a signal that lets the action proceed (⊕ or ∅).
    pub fn proceed(&self) -> f64 {
        self.prob(Signal::Approve) + self.prob(Signal::None)
    }

    /// Whether the distribution has no signal (a manual or unsupervised level).
    pub fn is_empty(&self) -> bool {
        self.probs.iter().all(|&p| p == 0.0)
    }

    /// (σ, λ(σ)) for every signal, in the order of [`Signal::ALL`].
    pub fn iter(&self) -> impl Iterator<Item = (Signal, f64)> + '_ {
        Signal::ALL.into_iter().map(|s| (s, self.prob(s)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_mode_has_its_signals() {
        assert_eq!(Signal::of_mode(Mode::Manual), &[]);
        assert_eq!(Signal::of_mode(Mode::Unsupervised), &[]);
        assert!(Signal::Approve.possible_at(Mode::Verified));
        assert!(Signal::Disapprove.possible_at(Mode::Verified));
        assert!(!Signal::Override.possible_at(Mode::Verified));
        assert!(Signal::None.possible_at(Mode::Supervised));
        assert!(!Signal::Approve.possible_at(Mode::Supervised));
        assert!(!Signal::None.possible_at(Mode::Unsupervised));
        let symbols: Vec<String> = Signal::ALL.iter().map(ToString::to_string).collect();
        assert_eq!(symbols, ["∅", "⊕", "⊖", "⊘"]);
        assert!(Signal::None.proceeds() && !Signal::Override.proceeds());
    }

    #[test]
    fn distributions_follow_the_mode() {
        let v = SignalDist::of_mode(Mode::Verified, 0.75);
        assert_eq!(
            (
                v.prob(Signal::Approve),
                v.prob(Signal::Disapprove),
                v.prob(Signal::None)
            ),
            (0.75, 0.25, 0.0)
        );
        let s = SignalDist::of_mode(Mode::Supervised, 0.25);
        assert_eq!(
            (s.prob(Signal::None), s.prob(Signal::Override)),
            (0.25, 0.75)
        );
        assert_eq!(s.proceed(), 0.25);
        assert!(SignalDist::of_mode(Mode::Manual, 0.5).is_empty());
        assert!(!v.is_empty());
        assert_eq!(v.iter().map(|(_, p)| p).sum::<f64>(), 1.0);
    }
}
