//! The operator's questions in plain words: what the agent wants to do, at which level, what
//! that means for the person, what it is expected to cost and how κ would change.
//!
//! Pure functions of names, modes and numbers, so every sentence is tested without a terminal.

use cas_autonomy::{LevelSet, Levels, Mode};

/// What a level of this mode means for the person, completing "… from now on, …".
pub fn for_the_person(mode: Mode) -> &'static str {
    match mode {
        Mode::Manual => "you will do it for the agent",
        Mode::Verified => "it will ask you first, every time",
        Mode::Supervised => "it will act while you watch, and you can override it",
        Mode::Unsupervised => "it will do this alone, without asking you",
    }
}

/// The autonomy rank of a mode: manual < verified < supervised < unsupervised.
fn rank(mode: Mode) -> u8 {
    match mode {
        Mode::Manual => 0,
        Mode::Verified => 1,
        Mode::Supervised => 2,
        Mode::Unsupervised => 3,
    }
}

/// Expected costs to the goal (under λ̂ and the episode-start plan) of the asked level and of
/// the level the agent would use otherwise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CostComparison {
    /// Q̄ at the level asked for.
    pub asked: f64,
    /// Q̄ at the level the agent would use otherwise.
    pub current: f64,
}

/// The sentence on a cost comparison: both values and their difference.
pub fn cost_line(asked: &str, current: &str, c: CostComparison) -> String {
    let diff = c.asked - c.current;
    let verdict = if diff.abs() < 5e-3 {
        "about the same".to_string()
    } else if diff < 0.0 {
        format!("{:.2} less", -diff)
    } else {
        format!("{diff:.2} more")
    };
    format!(
        "Expected cost to the goal (λ̂): {:.2} at {asked}, {:.2} at {current}: {verdict}.",
        c.asked, c.current
    )
}

/// The permission question: the headline and the lines explaining it.
///
/// `current` is the level the agent would act at without the grant (the plan's), `before`
/// and `after` κ(s, a) without and with the grant.
pub fn permission(
    levels: &Levels,
    action: &str,
    asked: cas_autonomy::Level,
    current: cas_autonomy::Level,
    kappa: Option<(LevelSet, LevelSet)>,
    cost: Option<CostComparison>,
) -> (String, Vec<String>) {
    let (an, cn) = (levels.name(asked), levels.name(current));
    let (am, cm) = (levels.mode(asked), levels.mode(current));
    let direction = match rank(am).cmp(&rank(cm)) {
        std::cmp::Ordering::Greater => "more autonomy",
        std::cmp::Ordering::Less => "less autonomy",
        std::cmp::Ordering::Equal => "another level",
    };
    let headline =
        format!("the agent asks for {direction} for `{action}` here: {an} instead of {cn}");
    let mut details = vec![
        format!("Grant: from now on {} ({an}).", for_the_person(am)),
        format!(
            "Refuse: it does `{action}` at {cn} ({}).",
            for_the_person(cm)
        ),
    ];
    if let Some(c) = cost {
        details.push(cost_line(an, cn, c));
    }
    if let Some((before, after)) = kappa {
        details.push(format!(
            "κ(s, a) {} → {} if you grant (here and where kappa.ron generalizes).",
            levels.display_set(before),
            levels.display_set(after)
        ));
    }
    (headline, details)
}

/// The verified question.
pub fn verified(
    levels: &Levels,
    action: &str,
    level: cas_autonomy::Level,
) -> (String, Vec<String>) {
    (
        format!(
            "the agent wants to do `{action}` now; at {} it asks you first",
            levels.name(level)
        ),
        vec![
            format!("Approve: it does `{action}` now."),
            "Disapprove: it stays where it is and plans another way.".to_string(),
        ],
    )
}

/// The supervised question; `takes_over` is whether an override hands the step to the person
/// (Eq. 1, `HumanTakesOver`) rather than stopping the agent in place.
pub fn supervised(
    levels: &Levels,
    action: &str,
    level: cas_autonomy::Level,
    takes_over: bool,
) -> (String, Vec<String>) {
    (
        format!(
            "the agent is doing `{action}` now while you watch ({})",
            levels.name(level)
        ),
        vec![
            "Let it run: it goes on.".to_string(),
            if takes_over {
                "Override: you stop it and take over, choosing what to do.".to_string()
            } else {
                "Override: you stop it where it is; it plans another way.".to_string()
            },
        ],
    )
}

/// The question after a stop (⊖ or ⊘): keep or withdraw the level.
pub fn withdrawal(
    levels: &Levels,
    action: &str,
    level: cas_autonomy::Level,
    symbol: &str,
    kappa: Option<(LevelSet, LevelSet)>,
) -> (String, Vec<String>) {
    let name = levels.name(level);
    let mut details = vec![
        format!("Keep: it may plan `{action}` here at {name} again."),
        format!("Withdraw: it will no longer do `{action}` here at {name}, nor ask for it again."),
    ];
    if let Some((before, after)) = kappa {
        details.push(format!(
            "κ(s, a) {} → {} if you withdraw (here and where kappa.ron generalizes).",
            levels.display_set(before),
            levels.display_set(after)
        ));
    }
    (
        format!("you stopped `{action}` ({symbol}) at {name}: keep that level for it here?"),
        details,
    )
}

/// The question when the person acts instead of the agent, which had planned `action` at
/// `level`: at a manual level (`overrode` false) and after an override that hands the step to
/// the person (`overrode` true). The person picks one of the domain's actions (by its key) or
/// handles it their own way (`t`, the takeover transition τ).
pub fn take_over(
    levels: &Levels,
    action: &str,
    level: cas_autonomy::Level,
    overrode: bool,
) -> (String, Vec<String>) {
    let name = levels.name(level);
    let headline = if overrode {
        format!("you overrode `{action}` at {name}: what do you do instead?")
    } else {
        format!("no autonomy ({name}) for `{action}` here: you act for the agent. What do you do?")
    };
    (
        headline,
        vec![
            format!(
                "The agent planned `{action}`. Press an action's key to do that action yourself: \
                 the world moves as that action moves it."
            ),
            "Handle it [t]: you deal with it your own way; the agent ends up where the \
             domain's takeover τ says a person takes it."
                .to_string(),
            "Either way the agent continues from there, and your choice is logged, so a \
             replay of this session does the same."
                .to_string(),
        ],
    )
}

/// The keys of a takeover's actions, in order: digits first, then letters that answer no other
/// question of a takeover (`t` handles it, `q` quits).
pub const ACTION_KEYS: &str = "1234567890abcdefghijklmnoprsuvwxyz";

/// What an action's key says: its name, and whether it is the agent's plan.
pub fn action_key(name: &str, planned: bool) -> String {
    if planned {
        format!("{name} (the agent's plan)")
    } else {
        name.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cas_autonomy::Level;

    #[test]
    fn a_permission_question_says_the_direction_the_meaning_the_cost_and_kappa() {
        let levels = Levels::paper();
        let (v, s) = (Level::new(1), Level::new(2));
        let (headline, details) = permission(
            &levels,
            "west",
            s,
            v,
            Some((LevelSet::first(2), LevelSet::first(3))),
            Some(CostComparison {
                asked: 10.0,
                current: 12.5,
            }),
        );
        assert!(
            headline.contains("more autonomy for `west` here"),
            "{headline}"
        );
        assert!(
            details[0].contains("it will act while you watch"),
            "{details:?}"
        );
        assert!(details[1].contains("it will ask you first"), "{details:?}");
        assert!(details[2].ends_with(": 2.50 less."), "{details:?}");
        assert!(details[3].starts_with("κ(s, a) {"), "{details:?}");
        let (down, _) = permission(&levels, "west", Level::new(0), v, None, None);
        assert!(down.contains("less autonomy"), "{down}");
    }

    #[test]
    fn an_override_says_whether_the_person_takes_over() {
        let levels = Levels::paper();
        let (_, eq1) = supervised(&levels, "west", Level::new(2), true);
        let (_, stop) = supervised(&levels, "west", Level::new(2), false);
        assert_eq!(
            eq1[1],
            "Override: you stop it and take over, choosing what to do."
        );
        assert!(stop[1].contains("where it is"), "{stop:?}");
    }

    #[test]
    fn a_takeover_says_what_the_agent_planned_and_how_to_choose() {
        let levels = Levels::paper();
        let (manual, details) = take_over(&levels, "go", Level::new(0), false);
        assert!(
            manual.contains("you act for the agent. What do you do?"),
            "{manual}"
        );
        assert!(
            details[0].starts_with("The agent planned `go`."),
            "{details:?}"
        );
        assert!(details[1].starts_with("Handle it [t]"), "{details:?}");
        let (overrode, _) = take_over(&levels, "go", Level::new(2), true);
        assert!(overrode.starts_with("you overrode `go` at "), "{overrode}");
        assert!(!ACTION_KEYS.contains(['t', 'q']));
        assert_eq!(action_key("go", true), "go (the agent's plan)");
        assert_eq!(action_key("wait", false), "wait");
    }

    #[test]
    fn a_cost_difference_below_a_cent_is_about_the_same() {
        let c = CostComparison {
            asked: 3.001,
            current: 3.0,
        };
        assert!(cost_line("a", "b", c).ends_with("about the same."));
        let c = CostComparison {
            asked: 4.0,
            current: 3.0,
        };
        assert!(cost_line("a", "b", c).ends_with("1.00 more."));
    }
}
