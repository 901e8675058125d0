//! The bundled `domains/av-passing/domain.ron`: it loads, the model is sound, its numbers are
//! the file's, and its takeover τ is what docs/domains.md says. The other five files are read
//! by their own crates' loaders; cas-bundle's `contracts` tests check them against this model.

use cas_av::{ACTIONS, AvPassing, Position, Takeover, bundled};
use cas_ssp::{Ssp, StateId, Tolerance, can_reach_goal, check, reachable_from};

fn av() -> AvPassing {
    AvPassing::bundled().unwrap_or_else(|e| panic!("{e}"))
}

fn id(av: &AvPassing, name: &str) -> StateId {
    av.domain_model()
        .state_id(name)
        .unwrap_or_else(|| panic!("no state `{name}`"))
}

/// T(from, action, ·) by successor name, sorted by name.
fn row(av: &AvPassing, from: &str, action: &str) -> Vec<(String, f64)> {
    let dm = av.domain_model();
    let a = dm.action_id(action).unwrap();
    let r = dm
        .row_of(id(av, from), a)
        .unwrap_or_else(|| panic!("`{action}` is not offered in `{from}`"));
    let mut out: Vec<(String, f64)> = dm
        .row_successors(r)
        .iter()
        .map(|t| (dm.state_name(t.state).to_string(), t.prob))
        .collect();
    out.sort_by(|x, y| x.0.cmp(&y.0));
    out
}

/// Asserts T(from, action, ·) equals `expected` (any order) to 1e-12.
fn assert_row(av: &AvPassing, from: &str, action: &str, expected: &[(&str, f64)]) {
    let got = row(av, from, action);
    let mut want: Vec<(String, f64)> = expected.iter().map(|(n, p)| (n.to_string(), *p)).collect();
    want.sort_by(|x, y| x.0.cmp(&y.0));
    assert_eq!(
        got.iter().map(|x| &x.0).collect::<Vec<_>>(),
        want.iter().map(|x| &x.0).collect::<Vec<_>>(),
        "successors of ({from}, {action})"
    );
    for ((n, p), (_, q)) in got.iter().zip(&want) {
        assert!(
            (p - q).abs() < 1e-12,
            "T({from}, {action}, {n}) = {p}, expected {q}"
        );
    }
}

#[test]
fn the_bundled_domain_loads_and_every_model_passes_the_check() {
    let av = av();
    let dm = av.domain_model();
    assert_eq!(check(dm, Tolerance::default()), vec![]);
    assert_eq!(dm.initial_state(), av.locations()[0].start());
    // Every state, not only the starts, can reach a goal (the crash ends at the goal too).
    assert!(can_reach_goal(dm).iter().all(|&ok| ok));
    for loc in av.locations() {
        let m = av.model_for(loc.name()).unwrap();
        assert_eq!(m.initial_state(), loc.start());
        assert_eq!(check(&m, Tolerance::default()), vec![]);
        // From a start, only that location's states are reachable, its goal among them.
        let reach = reachable_from(&m, loc.start());
        assert!(reach[loc.passed().index()]);
        for (i, &r) in reach.iter().enumerate() {
            if r {
                let st = av.road_state(StateId::new(i)).unwrap();
                assert_eq!(av.locations()[st.location].name(), loc.name());
            }
        }
    }
}

#[test]
fn model_sizes() {
    let av = av();
    let dm = av.domain_model();
    let mut text = format!(
        "whole model: |S| = {}, |A| = {}, rows = {}, transitions = {}, goals = {}\n",
        dm.n_states(),
        dm.n_actions(),
        dm.n_rows(),
        dm.n_transitions(),
        dm.goals().len()
    );
    for loc in av.locations() {
        let reach = reachable_from(dm, loc.start());
        let states: Vec<StateId> = (0..dm.n_states())
            .map(StateId::new)
            .filter(|&s| av.locations()[av.road_state(s).unwrap().location].name() == loc.name())
            .collect();
        let rows: usize = states.iter().map(|&s| dm.rows(s).len()).sum();
        let transitions: usize = states
            .iter()
            .flat_map(|&s| dm.rows(s))
            .map(|r| dm.row_successors(r).len())
            .sum();
        text.push_str(&format!(
            "{} ({}): |S| = {}, rows = {}, transitions = {}, reachable from start = {}\n",
            loc.name(),
            loc.obstacle(),
            states.len(),
            rows,
            transitions,
            reach.iter().filter(|&&r| r).count()
        ));
    }
    insta::assert_snapshot!("sizes", text);
}

#[test]
fn transitions_are_the_numbers_of_domain_ron() {
    let av = av();
    // county-road: CAS-jl's numbers (reveal .2/.4/.3/.1, rear fill .2, parked car).
    assert_row(
        &av,
        "county-road/behind",
        "edge",
        &[
            ("county-road/edged/none", 0.2 * 0.8),
            ("county-road/edged/none+trailing", 0.2 * 0.2),
            ("county-road/edged/far", 0.4 * 0.8),
            ("county-road/edged/far+trailing", 0.4 * 0.2),
            ("county-road/edged/near", 0.3 * 0.8),
            ("county-road/edged/near+trailing", 0.3 * 0.2),
            ("county-road/edged/close", 0.1 * 0.8),
            ("county-road/edged/close+trailing", 0.1 * 0.2),
        ],
    );
    // Stopping behind the obstacle sees nothing new; only the rear vehicle may arrive.
    assert_row(
        &av,
        "county-road/behind",
        "stop",
        &[
            ("county-road/behind", 0.8),
            ("county-road/behind+trailing", 0.2),
        ],
    );
    assert_row(
        &av,
        "county-road/behind+trailing",
        "stop",
        &[("county-road/behind+trailing", 1.0)],
    );
    // Going blind drives straight into the lane and reveals the traffic there.
    assert_row(
        &av,
        "county-road/behind+trailing",
        "go",
        &[
            ("county-road/alongside/none+trailing", 0.2),
            ("county-road/alongside/far+trailing", 0.4),
            ("county-road/alongside/near+trailing", 0.3),
            ("county-road/alongside/close+trailing", 0.1),
        ],
    );
    // A far vehicle comes near w.p. 0.9.
    assert_row(
        &av,
        "county-road/edged/far",
        "go",
        &[
            ("county-road/alongside/far", 0.1 * 0.8),
            ("county-road/alongside/far+trailing", 0.1 * 0.2),
            ("county-road/alongside/near", 0.9 * 0.8),
            ("county-road/alongside/near+trailing", 0.9 * 0.2),
        ],
    );
    // A near vehicle waits w.p. 0.5, else comes close; `edge` advances w.p. creep = 0.5.
    assert_row(
        &av,
        "county-road/alongside/near+trailing",
        "edge",
        &[
            ("county-road/alongside/near+waiting+trailing", 0.5 * 0.5),
            ("county-road/alongside/close+trailing", 0.5 * 0.5),
            ("county-road/clearing/near+waiting+trailing", 0.5 * 0.5),
            ("county-road/clearing/close+trailing", 0.5 * 0.5),
        ],
    );
    // Waiting is absorbing; a close vehicle after the AV entered the lane hits it.
    assert_row(
        &av,
        "county-road/edged/near+waiting+trailing",
        "stop",
        &[("county-road/edged/near+waiting+trailing", 1.0)],
    );
    for action in ["stop", "edge", "go", "back"] {
        assert_row(
            &av,
            "county-road/clearing/close",
            action,
            &[("county-road/crashed", 1.0)],
        );
    }
    // A close vehicle beside an edged AV drives on: CAS-jl's .1/.1/.7/.1.
    assert_row(
        &av,
        "county-road/edged/close+trailing",
        "stop",
        &[
            ("county-road/edged/none+trailing", 0.1),
            ("county-road/edged/far+trailing", 0.1),
            ("county-road/edged/near+trailing", 0.7),
            ("county-road/edged/close+trailing", 0.1),
        ],
    );
    assert_row(
        &av,
        "county-road/crashed",
        "stop",
        &[("county-road/passed", 1.0)],
    );
    assert_row(
        &av,
        "county-road/clearing/none",
        "go",
        &[("county-road/passed", 1.0)],
    );
    // Backing out of the edged position loses sight of the lane.
    assert_row(
        &av,
        "county-road/edged/near",
        "back",
        &[
            ("county-road/behind", 0.8),
            ("county-road/behind+trailing", 0.2),
        ],
    );
    assert_row(
        &av,
        "county-road/clearing/none",
        "back",
        &[
            ("county-road/alongside/none", 0.8 * 0.8),
            ("county-road/alongside/none+trailing", 0.8 * 0.2),
            ("county-road/alongside/far", 0.2 * 0.8),
            ("county-road/alongside/far+trailing", 0.2 * 0.2),
        ],
    );
    // farm-lane: tractor (advance .75), quiet traffic override (none → far .1), rear fill .1.
    assert_row(
        &av,
        "farm-lane/clearing/none",
        "go",
        &[
            ("farm-lane/passed", 0.75),
            ("farm-lane/clearing/none", 0.25 * 0.9 * 0.9),
            ("farm-lane/clearing/none+trailing", 0.25 * 0.9 * 0.1),
            ("farm-lane/clearing/far", 0.25 * 0.1 * 0.9),
            ("farm-lane/clearing/far+trailing", 0.25 * 0.1 * 0.1),
        ],
    );
    assert_row(
        &av,
        "farm-lane/edged/none+trailing",
        "edge",
        &[
            ("farm-lane/alongside/none+trailing", 0.4 * 0.9),
            ("farm-lane/alongside/far+trailing", 0.4 * 0.1),
            ("farm-lane/edged/none+trailing", 0.6 * 0.9),
            ("farm-lane/edged/far+trailing", 0.6 * 0.1),
        ],
    );
    // main-street: busier (none → far .3, rear fill .3); other rows are the global table.
    assert_row(
        &av,
        "main-street/edged/none",
        "stop",
        &[
            ("main-street/edged/none", 0.7 * 0.7),
            ("main-street/edged/none+trailing", 0.7 * 0.3),
            ("main-street/edged/far", 0.3 * 0.7),
            ("main-street/edged/far+trailing", 0.3 * 0.3),
        ],
    );
    assert_row(
        &av,
        "main-street/edged/far+trailing",
        "stop",
        &[
            ("main-street/edged/far+trailing", 0.1),
            ("main-street/edged/near+trailing", 0.9),
        ],
    );
    // Costs: 1 per step, 100 for the crash.
    let dm = av.domain_model();
    let stop = dm.action_id("stop").unwrap();
    assert_eq!(dm.cost(id(&av, "river-road/edged/far"), stop), 1.0);
    assert_eq!(dm.cost(id(&av, "river-road/crashed"), stop), 100.0);
}

#[test]
fn the_numbers_come_from_the_file() {
    let text = bundled::DOMAIN
        .replacen("rear_fill: 0.2,", "rear_fill: 0.5,", 1)
        .replace("crash: 100.0", "crash: 250.0")
        .replace("wait: 0.5,", "wait: 0.25,");
    let av = AvPassing::from_ron(&text).unwrap();
    assert_row(
        &av,
        "county-road/behind",
        "stop",
        &[
            ("county-road/behind", 0.5),
            ("county-road/behind+trailing", 0.5),
        ],
    );
    // river-road keeps its own rear fill.
    assert_row(
        &av,
        "river-road/behind",
        "stop",
        &[
            ("river-road/behind", 0.8),
            ("river-road/behind+trailing", 0.2),
        ],
    );
    assert_row(
        &av,
        "river-road/clearing/near+trailing",
        "stop",
        &[
            ("river-road/clearing/near+waiting+trailing", 0.25),
            ("river-road/clearing/close+trailing", 0.75),
        ],
    );
    let dm = av.domain_model();
    let stop = dm.action_id("stop").unwrap();
    assert_eq!(dm.cost(id(&av, "county-road/crashed"), stop), 250.0);
    // A longer lane and more distances give a bigger model of the same shape.
    let bigger = bundled::DOMAIN
        .replace(
            "lane: [\"alongside\", \"clearing\"]",
            "lane: [\"alongside\", \"middle\", \"clearing\"]",
        )
        .replace(
            "vehicles: [\"far\", \"near\", \"close\"]",
            "vehicles: [\"distant\", \"far\", \"near\", \"close\"]",
        )
        .replace(
            "\"none\":  {\"none\": 0.8, \"far\": 0.2},",
            "\"none\":  {\"none\": 0.8, \"distant\": 0.2}, \"distant\": {\"far\": 1.0},",
        );
    let big = AvPassing::from_ron(&bigger).unwrap();
    // Per location: 2 behind + (1 + 3) positions × 6 situations × 2 + passed + crashed.
    assert_eq!(big.domain_model().n_states(), 4 * (2 + 4 * 6 * 2 + 2));
    assert_eq!(check(big.domain_model(), Tolerance::default()), vec![]);
}

#[test]
fn actions_offered_follow_the_road() {
    let av = av();
    let dm = av.domain_model();
    let names = |s: &str| -> Vec<String> {
        dm.rows(id(&av, s))
            .map(|r| dm.action_name(dm.row_action(r)).to_string())
            .collect()
    };
    assert_eq!(names("county-road/behind"), ["stop", "edge", "go"]);
    assert_eq!(names("county-road/edged/far"), ACTIONS);
    // Once the rear vehicle has filled the space behind, the AV cannot reverse.
    assert_eq!(
        names("county-road/edged/far+trailing"),
        ["stop", "edge", "go"]
    );
    assert_eq!(names("county-road/alongside/near+waiting"), ACTIONS);
    assert_eq!(names("county-road/crashed"), ["stop"]);
    assert!(names("county-road/passed").is_empty());
}

#[test]
fn the_safe_takeover_passes_unless_the_crash_is_already_certain() {
    let av = av();
    for loc in av.locations() {
        let at = |n: &str| id(&av, &format!("{}/{n}", loc.name()));
        assert_eq!(av.safe_takeover(loc.start()), loc.passed());
        assert_eq!(
            av.safe_takeover(at("alongside/near+trailing")),
            loc.passed()
        );
        assert_eq!(av.safe_takeover(at("edged/close")), loc.passed());
        assert_eq!(av.safe_takeover(at("clearing/close")), loc.crashed());
        assert_eq!(av.safe_takeover(loc.crashed()), loc.passed());
    }
}

/// τ(s, a, ·) by successor name, sorted by name.
fn takeover_row(av: &AvPassing, from: &str, action: &str) -> Vec<(String, f64)> {
    let dm = av.domain_model();
    let a = dm.action_id(action).unwrap();
    let mut out: Vec<(String, f64)> = av
        .takeover(id(av, from), a)
        .into_iter()
        .map(|(t, p)| (dm.state_name(t).to_string(), p))
        .collect();
    out.sort_by(|x, y| x.0.cmp(&y.0));
    out
}

fn assert_same(got: &[(String, f64)], want: &[(&str, f64)]) {
    let mut want: Vec<(String, f64)> = want.iter().map(|(n, p)| (n.to_string(), *p)).collect();
    want.sort_by(|x, y| x.0.cmp(&y.0));
    assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
    for (g, w) in got.iter().zip(&want) {
        assert_eq!(g.0, w.0, "{got:?} vs {want:?}");
        assert!((g.1 - w.1).abs() < 1e-12, "{got:?} vs {want:?}");
    }
}

fn location_of(av: &AvPassing, s: StateId) -> &cas_av::Location {
    &av.locations()[av.road_state(s).unwrap().location]
}

/// The bundled file, with `takeover: SafeStep` replaced by `takeover: NEW`.
fn av_with_takeover(new: &str) -> AvPassing {
    assert_eq!(bundled::DOMAIN.matches("takeover: SafeStep,").count(), 1);
    let text = bundled::DOMAIN.replace("takeover: SafeStep,", &format!("takeover: {new},"));
    AvPassing::from_ron(&text).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_bundled_takeover_is_the_papers_safe_step() {
    assert_eq!(av().spec().takeover, Takeover::SafeStep);
    assert_eq!(
        av_with_takeover("CompletesPass").spec().takeover,
        Takeover::CompletesPass
    );
    // Leaving the field out means the paper's reading too.
    let text = bundled::DOMAIN.replace("takeover: SafeStep,", "");
    assert_eq!(
        AvPassing::from_ron(&text).unwrap().spec().takeover,
        Takeover::SafeStep
    );
}

/// SafeStep: every row of τ is a distribution on T(s, a)'s support without its crash outcomes
/// and is T renormalised on it; it never reaches the crash except from a doomed state, where
/// the crash is already certain; with the bundled numbers no row needs the stay-put fallback.
#[test]
fn the_safe_step_takeover_is_t_without_its_crashes_renormalised() {
    let av = av();
    let dm = av.domain_model();
    let (mut rows, mut changed, mut from_doomed) = (0, 0, 0);
    for i in 0..dm.n_states() {
        let s = StateId::new(i);
        let doomed = av.road_state(s).unwrap().is_doomed(av.spec());
        for r in dm.rows(s) {
            rows += 1;
            let a = dm.row_action(r);
            let tau = av.takeover(s, a);
            let sum: f64 = tau.iter().map(|x| x.1).sum();
            assert!((sum - 1.0).abs() < 1e-12, "{} {sum}", dm.state_name(s));
            assert!(tau.iter().all(|x| x.1 > 0.0));
            let succ = dm.row_successors(r);
            if doomed {
                from_doomed += 1;
                assert_eq!(tau, [(location_of(&av, s).crashed(), 1.0)]);
                continue;
            }
            let safe: Vec<_> = succ.iter().filter(|t| !av.crashes(t.state)).collect();
            let total: f64 = safe.iter().map(|t| t.prob).sum();
            assert!(
                total > 0.0,
                "{}: the stay-put fallback is used",
                dm.state_name(s)
            );
            assert_eq!(tau.len(), safe.len());
            for ((t, p), x) in tau.iter().zip(&safe) {
                assert!(
                    !av.crashes(*t),
                    "{} → {}",
                    dm.state_name(s),
                    dm.state_name(*t)
                );
                assert_eq!(*t, x.state);
                assert!((p - x.prob / total).abs() < 1e-12);
            }
            changed += usize::from(safe.len() < succ.len());
        }
    }
    // 448 rows; 56 are in doomed states; the count of rows with a crash outcome removed pins
    // the traffic numbers' effect (it moves if they change).
    assert_eq!((rows, from_doomed, changed), (448, 56, 88));
}

#[test]
fn the_safe_step_takeover_on_hand_checked_rows() {
    let av = av();
    // Edged beside a near vehicle, the AV tries `go`: T enters the lane (certain) where the
    // vehicle waits (0.5) or comes close (0.5, doomed), a rear vehicle moves up w.p. 0.2.
    assert_row(
        &av,
        "county-road/edged/near",
        "go",
        &[
            ("county-road/alongside/near+waiting", 0.4),
            ("county-road/alongside/near+waiting+trailing", 0.1),
            ("county-road/alongside/close", 0.4),
            ("county-road/alongside/close+trailing", 0.1),
        ],
    );
    assert_same(
        &takeover_row(&av, "county-road/edged/near", "go"),
        &[
            ("county-road/alongside/near+waiting", 0.8),
            ("county-road/alongside/near+waiting+trailing", 0.2),
        ],
    );
    // The blind entry from behind: the reveal without `close` (0.1), over 0.9.
    assert_same(
        &takeover_row(&av, "county-road/behind", "go"),
        &[
            ("county-road/alongside/none", 0.2 * 0.8 / 0.9),
            ("county-road/alongside/none+trailing", 0.2 * 0.2 / 0.9),
            ("county-road/alongside/far", 0.4 * 0.8 / 0.9),
            ("county-road/alongside/far+trailing", 0.4 * 0.2 / 0.9),
            ("county-road/alongside/near", 0.3 * 0.8 / 0.9),
            ("county-road/alongside/near+trailing", 0.3 * 0.2 / 0.9),
        ],
    );
    // No crash outcome: τ = T. The crash state's `stop` leads to the goal, as T does.
    assert_same(
        &takeover_row(&av, "county-road/behind", "edge"),
        &row(&av, "county-road/behind", "edge")
            .iter()
            .map(|(n, p)| (n.as_str(), *p))
            .collect::<Vec<_>>(),
    );
    assert_same(
        &takeover_row(&av, "county-road/crashed", "stop"),
        &[("county-road/passed", 1.0)],
    );
    // Doomed: the crash is certain.
    assert_same(
        &takeover_row(&av, "county-road/clearing/close", "go"),
        &[("county-road/crashed", 1.0)],
    );
}

/// A row whose every outcome crashes (possible when a near vehicle never waits): the human
/// keeps the car where it is.
#[test]
fn the_safe_step_takeover_stays_put_when_every_outcome_crashes() {
    assert_eq!(bundled::DOMAIN.matches("wait: 0.5,").count(), 1);
    let text = bundled::DOMAIN.replace("wait: 0.5,", "wait: 0.0,");
    let av = AvPassing::from_ron(&text).unwrap();
    let dm = av.domain_model();
    let s = id(&av, "county-road/alongside/near+trailing");
    let stop = dm.action_id("stop").unwrap();
    let r = dm.row_of(s, stop).unwrap();
    assert!(dm.row_successors(r).iter().all(|t| av.crashes(t.state)));
    assert_eq!(av.takeover(s, stop), [(s, 1.0)]);
}

/// CompletesPass: every row reaches the location's goal at once, except from a doomed state.
#[test]
fn the_completes_pass_takeover_reaches_the_goal() {
    let av = av_with_takeover("CompletesPass");
    let dm = av.domain_model();
    for i in 0..dm.n_states() {
        let s = StateId::new(i);
        let loc = location_of(&av, s);
        let doomed = av.road_state(s).unwrap().is_doomed(av.spec());
        for r in dm.rows(s) {
            let tau = av.takeover(s, dm.row_action(r));
            assert_eq!(tau, [(av.safe_takeover(s), 1.0)]);
            let want = if doomed { loc.crashed() } else { loc.passed() };
            assert_eq!(tau[0].0, want, "{}", dm.state_name(s));
        }
    }
    // An action the state does not offer has no takeover.
    let passed = av.locations()[0].passed();
    assert!(av.takeover(passed, dm.action_id("go").unwrap()).is_empty());
}

/// What `human_transition: MostLikely` (the contract's τ) does in this domain, measured over
/// the rows of every non-goal, non-crash, not yet doomed state: the numbers quoted in
/// docs/domains.md. MostLikely is ambiguous in many rows (ties, often between a waiting and a
/// hitting vehicle) and completes the pass only from the last lane position, unlike the
/// authors' τ, which always does.
#[test]
fn most_likely_takeover_is_ambiguous_and_passes_only_from_the_last_lane_position() {
    let av = av();
    let dm = av.domain_model();
    let doomed = |t: StateId| {
        let x = av.road_state(t).unwrap();
        x.position == Position::Crashed || x.is_doomed(av.spec())
    };
    let (mut rows, mut ties, mut doomed_in_tie, mut to_goal, mut to_self, mut to_doom) =
        (0, 0, 0, 0, 0, 0);
    for i in 0..dm.n_states() {
        let s = StateId::new(i);
        let st = av.road_state(s).unwrap();
        if matches!(st.position, Position::Passed | Position::Crashed) || st.is_doomed(av.spec()) {
            continue;
        }
        for r in dm.rows(s) {
            rows += 1;
            let succ = dm.row_successors(r);
            let best = succ.iter().map(|t| t.prob).fold(0.0, f64::max);
            let top: Vec<StateId> = succ
                .iter()
                .filter(|t| (t.prob - best).abs() < 1e-12)
                .map(|t| t.state)
                .collect();
            match top.as_slice() {
                [only] if doomed(*only) => to_doom += 1,
                [only] if *only == s => to_self += 1,
                [only] if dm.is_goal(*only) => {
                    assert_eq!(st.position, Position::Lane(av.spec().lane.len() - 1));
                    to_goal += 1;
                }
                [_] => {}
                many => {
                    ties += 1;
                    doomed_in_tie += usize::from(many.iter().any(|&t| doomed(t)));
                }
            }
        }
    }
    assert_eq!(
        (rows, ties, doomed_in_tie, to_goal, to_self, to_doom),
        (388, 94, 48, 51, 79, 0)
    );
}

#[test]
fn scenes_draw_the_road() {
    let av = av();
    let scene = |n: &str| av.scene(id(&av, n));
    assert_eq!(
        scene("county-road/behind+trailing"),
        "county-road |..??????|\nparked      |rAPP....|"
    );
    assert_eq!(
        scene("county-road/edged/near+trailing"),
        "county-road |.a.<....|\nparked      |.rPP....|"
    );
    assert_eq!(
        scene("farm-lane/clearing/near+waiting"),
        "farm-lane |...A.W..|\ntractor   |..TT....|"
    );
    assert_eq!(
        scene("river-road/alongside/far"),
        "river-road |..A..<..|\ntractor    |..TT....|"
    );
    assert_eq!(
        scene("main-street/passed"),
        "main-street |........|\nparked      |..PPA...|"
    );
    assert_eq!(
        scene("main-street/crashed"),
        "main-street |..X.....|\nparked      |..PP....|"
    );
}

#[test]
fn state_names_and_decoding_round_trip() {
    let av = av();
    let dm = av.domain_model();
    for i in 0..dm.n_states() {
        let s = StateId::new(i);
        let st = av.road_state(s).unwrap();
        assert_eq!(av.state_id(&st), Some(s));
        let loc = &av.locations()[st.location];
        assert_eq!(dm.feature(s, "location"), Some(loc.name()));
        assert_eq!(dm.feature(s, "obstacle"), Some(loc.obstacle()));
        assert_eq!(
            dm.feature(s, "trailing"),
            Some(if st.trailing { "yes" } else { "no" })
        );
        assert_eq!(
            dm.feature(s, "priority"),
            Some(if st.priority { "yes" } else { "no" })
        );
    }
    let s = id(&av, "river-road/alongside/near+waiting+trailing");
    assert_eq!(dm.feature(s, "position"), Some("alongside"));
    assert_eq!(dm.feature(s, "oncoming"), Some("near"));
    assert_eq!(av.road_state(StateId::new(dm.n_states())), None);
}

/// Optimal expected cost of the domain alone (the AV fully autonomous, no human), by plain value
/// iteration: a reference number for solvers and a summary of what the traffic numbers imply.
#[test]
fn optimal_domain_values() {
    let av = av();
    let dm = av.domain_model();
    let n = dm.n_states();
    let mut v = vec![0.0f64; n];
    let q = |v: &[f64], r: usize| -> f64 {
        dm.row_cost(r)
            + dm.row_successors(r)
                .iter()
                .map(|t| t.prob * v[t.state.index()])
                .sum::<f64>()
    };
    for _ in 0..100_000 {
        let mut delta = 0.0f64;
        for i in 0..n {
            let s = StateId::new(i);
            if dm.is_goal(s) {
                continue;
            }
            let best = dm.rows(s).map(|r| q(&v, r)).fold(f64::INFINITY, f64::min);
            delta = delta.max((best - v[i]).abs());
            v[i] = best;
        }
        if delta < 1e-12 {
            break;
        }
    }
    let greedy = |name: &str| -> &str {
        let s = id(&av, name);
        let r = dm
            .rows(s)
            .min_by(|&x, &y| q(&v, x).partial_cmp(&q(&v, y)).unwrap())
            .unwrap();
        dm.action_name(dm.row_action(r))
    };
    let mut text = String::new();
    for loc in av.locations() {
        let l = loc.name();
        text.push_str(&format!(
            "{l}: V(start) = {:.6}; greedy: behind {}, edged/none {}, edged/far {}, edged/near {}, \
             edged/near+waiting {}, alongside/near {}, alongside/near+trailing {}\n",
            v[loc.start().index()],
            greedy(&format!("{l}/behind")),
            greedy(&format!("{l}/edged/none")),
            greedy(&format!("{l}/edged/far")),
            greedy(&format!("{l}/edged/near")),
            greedy(&format!("{l}/edged/near+waiting")),
            greedy(&format!("{l}/alongside/near")),
            greedy(&format!("{l}/alongside/near+trailing")),
        ));
    }
    insta::assert_snapshot!("optimal_domain_values", text);
}
