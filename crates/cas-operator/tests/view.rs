//! The operator's screen, drawn on ratatui's test backend: the campus map with the agent, the
//! goal and the trail; the AV road scene; a generic domain's state list; the state, plan, λ̂,
//! κ and the question's keys.

use cas_agent::StepStart;
use cas_autonomy::Level;
use cas_bundle::DomainBundle;
use cas_bundle::domain::{AvPassing, Campus};
use cas_domain::Ssp;
use cas_feedback::FeedbackProfile;
use cas_operator::view::{Prompt, Scene, Screen, campus_rows, render, state_rows};
use ratatui::Terminal;
use ratatui::backend::TestBackend;

fn draw(scene: &Scene<'_>, screen: &Screen, w: u16, h: u16) -> String {
    let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
    t.draw(|f| render(f, scene, screen)).unwrap();
    let buf = t.backend().buffer().clone();
    (0..h)
        .map(|y| (0..w).map(|x| buf[(x, y)].symbol()).collect::<String>())
        .collect::<Vec<_>>()
        .join("\n")
}

fn step_at(dm: &cas_domain::DomainModel, s: cas_domain::StateId, level: Level) -> StepStart {
    StepStart {
        step: 4,
        state: s,
        level_before: level,
        action: dm.row_action(dm.rows(s).start),
        planned_level: level,
    }
}

#[test]
fn the_campus_map_shows_the_agent_the_goal_and_the_trail() {
    let bundle = DomainBundle::bundled_campus().unwrap();
    let c: &Campus = bundle.domain_as().unwrap();
    let dm = c.domain_model("d", "a").unwrap();
    let scene = Scene {
        domain: bundle.domain.as_ref(),
        dm: &dm,
        levels: bundle.levels(),
        world: None,
    };
    let d = c.room_state("d").unwrap();
    let west = c.states_at(6, 4).next().unwrap();
    let screen = Screen {
        at: Some(step_at(&dm, d, Level::new(1))),
        trail: vec![west],
        ..Screen::default()
    };
    let rows = campus_rows(&scene, &screen);
    // Row 6 of the map is ". X X X . L d X a L . X …": d is the agent, a the goal, (6,4) the
    // trail, the door at (6,5) a `+`.
    assert_eq!(&rows[6][..11], ".###*+@#G+.");
    assert_eq!(rows.len(), 34);
    assert!(rows.iter().all(|r| r.len() == 26));
    // Crosswalks on row 15.
    assert_eq!(rows[15].matches('=').count(), 2);
}

#[test]
fn the_screen_shows_the_state_the_plan_lambda_kappa_and_the_keys() {
    let bundle = DomainBundle::bundled_campus().unwrap();
    let c: &Campus = bundle.domain_as().unwrap();
    let dm = c.model().clone();
    let levels = bundle.levels();
    let door = c.states_at(6, 5).next().unwrap();
    let verified = levels.level("verified").unwrap();
    let mut lambda = FeedbackProfile::uniform(&dm, levels);
    let a = dm.row_action(dm.rows(door).start);
    lambda.set(door, a, verified, 0.8).unwrap();
    let mut screen = Screen {
        episode: 1,
        episodes: 3,
        lambda: Some(lambda),
        kappa: Some(bundle.kappa0(&dm)),
        at: Some(step_at(&dm, door, verified)),
        level: Some(verified),
        prompt: Some(Prompt {
            number: 7,
            question: "may the agent do it?".into(),
            details: vec!["Approve: it does it now.".into()],
            keys: vec![('a', "approve ⊕".into()), ('d', "disapprove ⊖".into())],
            countdown: Some((4, "it goes on".into())),
        }),
        ..Screen::default()
    };
    screen.note("step 4: granted".into());
    let scene = Scene {
        domain: bundle.domain.as_ref(),
        dm: &dm,
        levels,
        world: None,
    };
    let text = draw(&scene, &screen, 110, 46);
    for expected in [
        "cas operate · campus · episode 2/3 · step 5",
        &format!("State      {}", dm.state_name(door)),
        "  obstacle: door",
        "  visibility: na (hidden from the agent)",
        "Acting at  verified (Verified)",
        "λ̂          ⊕ 0.80  ⊖ 0.20",
        "Question 7: may the agent do it?",
        "Approve: it does it now.",
        "[a] approve ⊕   [d] disapprove ⊖   [q] quit",
        "No key in 4 s: it goes on",
        "step 4: granted",
        " legend ",
        "@    the agent",
        "+    a door",
    ] {
        assert!(text.contains(expected), "no {expected:?} in\n{text}");
    }
    // A small terminal scrolls the map to keep the agent in view.
    let small = draw(&scene, &screen, 80, 24);
    assert!(small.contains('@'), "{small}");
}

#[test]
fn the_av_pane_is_the_road_scene() {
    let bundle = DomainBundle::bundled_av().unwrap();
    let av: &AvPassing = bundle.domain_as().unwrap();
    let dm = av.domain_model().clone();
    let s = dm.initial_state();
    let screen = Screen {
        at: Some(step_at(&dm, s, Level::new(2))),
        episodes: 1,
        ..Screen::default()
    };
    let scene = Scene {
        domain: bundle.domain.as_ref(),
        dm: &dm,
        levels: bundle.levels(),
        world: None,
    };
    let text = draw(&scene, &screen, 110, 30);
    assert!(text.contains(" road "), "{text}");
    for line in av.scene(s).lines() {
        assert!(text.contains(line.trim_end()), "no {line:?} in\n{text}");
    }
    // The legend explains the road's symbols; a scene has no map marks.
    for expected in [
        "?           the lane unseen",
        "W           one that waits for the AV",
    ] {
        assert!(text.contains(expected), "no {expected:?} in\n{text}");
    }
    assert!(!text.contains("visited this episode"), "{text}");
}

#[test]
fn a_generic_domain_is_drawn_as_its_state_list() {
    let bundle = DomainBundle::bundled("generic", "kappa.ron").unwrap();
    let dm = bundle.base_model().clone();
    let scene = Scene {
        domain: bundle.domain.as_ref(),
        dm: &dm,
        levels: bundle.levels(),
        world: None,
    };
    let id = |name: &str| dm.state_id(name).unwrap();
    let screen = Screen {
        at: Some(step_at(&dm, id("door"), Level::new(1))),
        trail: vec![id("dock"), id("corridor")],
        ..Screen::default()
    };
    let rows = state_rows(&scene, &screen);
    assert_eq!(
        rows,
        [
            "* dock      area=dock hazard=none crowded=no",
            "* corridor  area=corridor hazard=none crowded=no",
            "@ door      area=corridor hazard=door crowded=yes",
            "  ramp      area=yard hazard=ramp crowded=no",
            "G office    area=office hazard=none crowded=no",
        ]
    );
    let text = draw(&scene, &screen, 110, 24);
    assert!(text.contains(" states "), "{text}");
    assert!(
        text.contains("@ door      area=corridor hazard=door crowded=yes"),
        "{text}"
    );
    assert!(text.contains("State      door"), "{text}");
}
