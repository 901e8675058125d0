//! The feedback log on the bundled campus: logging any human, replaying a log to the same
//! trajectory and κ, warm starts, fallbacks, and every reader error with its file:line.

use cas_agent::feedback_log::{AnswerKind, FeedbackRecord, LoggedTakeover};
use cas_agent::{
    AgentError, EpisodeLog, Exploration, Fallback, FeedbackLog, FeedbackLogWriter, GatedScope,
    HumanKind, LoggingHuman, ReplayHuman,
};
use cas_feedback::{Human, HumanTruth, Signal, Takeover};
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;

use crate::campus::Setup;

const GATED: Exploration = Exploration::Gated {
    temperature: 1.0,
    scope: GatedScope::NewLevels,
};

/// Runs `episodes` episodes of `human` with seed 7, every answer logged to `path`.
fn logged_run<H: cas_agent::ObservedHuman>(
    setup: &Setup,
    human: H,
    kind: HumanKind,
    path: &std::path::Path,
    episodes: u32,
) -> (Vec<EpisodeLog>, cas_autonomy::AutonomyProfile) {
    let mut agent = setup.agent(GATED);
    let writer = FeedbackLogWriter::append(path).unwrap();
    let mut human = LoggingHuman::new(human, &setup.dm, &setup.levels.levels, kind, writer);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let world = setup.world();
    let logs = (0..episodes)
        .map(|e| {
            human.set_episode(0, e);
            agent
                .run_episode_observed(&world, &mut human, &mut rng)
                .unwrap()
        })
        .collect();
    (logs, agent.kappa().clone())
}

#[test]
fn a_logged_simulated_run_replays_to_the_same_trajectory_and_kappa() {
    let setup = Setup::new();
    let dir = tempfile::tempdir().unwrap();
    let first = dir.path().join("first.jsonl");
    let (logs, kappa) = logged_run(&setup, setup.truth.clone(), HumanKind::Simulated, &first, 3);

    // One record per signal, per permission and per withdrawal question (asked after every
    // stop), each at the step it was given.
    let log = FeedbackLog::read(&first).unwrap();
    let signals: usize = logs.iter().map(|l| l.signals().count()).sum();
    let permissions: usize = logs.iter().map(|l| l.permission_requests.len()).sum();
    let stops: usize = logs
        .iter()
        .flat_map(|l| l.signals())
        .filter(|s| !s.proceeds())
        .count();
    let takeovers: usize = logs
        .iter()
        .flat_map(|l| &l.steps)
        .filter(|s| s.takeover.is_some())
        .count();
    assert!(signals > 0 && permissions > 0, "{signals} {permissions}");
    let answers = signals + permissions + stops + takeovers;
    assert_eq!(log.records.len(), answers);
    for r in &log.records {
        let rec: &FeedbackRecord = &r.record;
        let step = &logs[rec.episode as usize].steps[rec.step.unwrap()];
        assert_eq!(rec.state, setup.dm.state_name(step.state));
        assert_eq!(rec.action, setup.dm.action_name(step.action));
        assert_eq!(rec.human, HumanKind::Simulated);
        match rec.kind {
            AnswerKind::Signal => {
                assert_eq!(rec.level, setup.levels.levels.name(step.level));
                assert_eq!(rec.signal.map(Into::into), step.signal);
            }
            AnswerKind::Permission => {
                let (level, granted) = step.permission.unwrap();
                assert_eq!(rec.level, setup.levels.levels.name(level));
                assert_eq!(rec.granted, Some(granted));
            }
            AnswerKind::Withdrawal => {
                assert_eq!(rec.level, setup.levels.levels.name(step.level));
                assert!(step.signal.is_some_and(|s| !s.proceeds()));
                assert_eq!(rec.withdrawn, Some(step.withdrawn));
            }
            AnswerKind::Takeover => {
                // The simulated human always hands the step to τ.
                assert_eq!(rec.takeover, Some(LoggedTakeover::HandleIt));
                assert_eq!(step.takeover, Some(Takeover::HandleIt));
                let led_to = setup.dm.state_name(step.next_state);
                assert_eq!(rec.led_to.as_deref(), Some(led_to));
            }
        }
        // The visible features are recorded; the hidden visibility only at crosswalks.
        assert!(rec.features.contains_key("region"), "{:?}", rec.features);
        // The question's time comes before the answer's; the simulated human never times out.
        assert!(rec.asked.is_some_and(|asked| asked <= rec.time), "{rec:?}");
        assert!(!rec.timeout);
    }

    // The replay, logged again, asks exactly the logged questions and ends where the run did.
    let second = dir.path().join("second.jsonl");
    let replay = ReplayHuman::new(&log, &setup.dm, &setup.levels.levels, Fallback::Stop).unwrap();
    let mut agent = setup.agent(GATED);
    let writer = FeedbackLogWriter::append(&second).unwrap();
    let mut human = LoggingHuman::new(
        replay,
        &setup.dm,
        &setup.levels.levels,
        HumanKind::Replay,
        writer,
    );
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let world = setup.world();
    for (e, expected) in logs.iter().enumerate() {
        human.set_episode(0, e as u32);
        let got = agent
            .run_episode_observed(&world, &mut human, &mut rng)
            .unwrap();
        assert_eq!(got.steps, expected.steps, "episode {e}");
        assert_eq!(got.kappa_changes, expected.kappa_changes, "episode {e}");
    }
    assert_eq!(agent.kappa(), &kappa);
    let (replay, writer) = human.into_parts();
    assert_eq!(
        (replay.replayed(), replay.fallbacks(), replay.unused()),
        (answers, 0, 0)
    );
    assert_eq!(writer.written(), answers);
    let again = FeedbackLog::read(&second).unwrap();
    for (a, b) in log.records.iter().zip(&again.records) {
        assert_eq!(b.record.human, HumanKind::Replay);
        assert_eq!(
            (
                &a.record.state,
                &a.record.action,
                &a.record.level,
                a.record.signal,
                a.record.granted
            ),
            (
                &b.record.state,
                &b.record.action,
                &b.record.level,
                b.record.signal,
                b.record.granted
            )
        );
    }
}

#[test]
fn a_warm_start_feeds_every_signal_and_grant() {
    let setup = Setup::new();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("log.jsonl");
    let (logs, kappa) = logged_run(&setup, setup.truth.clone(), HumanKind::Simulated, &path, 2);
    let log = FeedbackLog::read(&path).unwrap();
    let (warm, kappa0, estimator) = setup.warm_started(&log);
    let signals: usize = logs.iter().map(|l| l.signals().count()).sum();
    let grants: usize = logs
        .iter()
        .flat_map(|l| &l.permission_requests)
        .filter(|p| p.granted)
        .count();
    let withdrawals: usize = logs
        .iter()
        .flat_map(|l| &l.steps)
        .filter(|s| s.withdrawn)
        .count();
    assert_eq!(warm.signals, signals);
    assert_eq!(warm.grants, grants);
    assert_eq!(warm.withdrawals, withdrawals);
    assert_eq!(estimator.n_observations(), signals);
    // κ changes only by grants and withdrawals, each in the log, so the warm κ is the run's
    // final κ.
    assert_eq!(kappa0, kappa);
}

#[test]
fn an_exhausted_replay_stops_or_falls_back_as_stated() {
    let setup = Setup::new();
    let empty = FeedbackLog::parse("empty.jsonl", "").unwrap();
    let world = setup.world();
    let levels = &setup.levels.levels;

    let mut human = ReplayHuman::new(&empty, &setup.dm, levels, Fallback::Stop).unwrap();
    let mut agent = setup.agent(GATED);
    let err = agent
        .run_episode_observed(&world, &mut human, &mut ChaCha8Rng::seed_from_u64(1))
        .unwrap_err();
    let AgentError::Halted { reason } = &err else {
        panic!("{err}")
    };
    assert!(
        reason.starts_with("the feedback log empty.jsonl has no ")
            && reason.ends_with("(asked 1 time(s); the fallback is to stop)"),
        "{reason}"
    );
    // Nothing was learned from the discarded answer.
    assert_eq!(agent.estimator().n_observations(), 0);

    // The simulated fallback is the simulated human, draw for draw.
    let mut replay = ReplayHuman::new(
        &empty,
        &setup.dm,
        levels,
        Fallback::Simulated(Box::new(setup.truth.clone())),
    )
    .unwrap();
    let mut a = setup.agent(GATED);
    let via_replay = a
        .run_episode_observed(&world, &mut replay, &mut ChaCha8Rng::seed_from_u64(1))
        .unwrap();
    let mut b = setup.agent(GATED);
    let direct = b
        .run_episode(
            &world,
            &mut setup.truth.clone(),
            &mut ChaCha8Rng::seed_from_u64(1),
        )
        .unwrap();
    assert_eq!(via_replay.steps, direct.steps);
    assert!(replay.fallbacks() > 0 && replay.replayed() == 0);

    // A fixed answer: approve everything, refuse every new level (κ never changes).
    let mut fixed = ReplayHuman::new(
        &empty,
        &setup.dm,
        levels,
        Fallback::Fixed {
            proceed: true,
            grant: false,
        },
    )
    .unwrap();
    let mut c = setup.agent(GATED);
    let log = c
        .run_episode_observed(&world, &mut fixed, &mut ChaCha8Rng::seed_from_u64(1))
        .unwrap();
    assert!(log.signals().all(|s| s.proceeds()));
    assert!(log.kappa_changes.is_empty());
    assert_eq!(c.kappa(), &setup.kappa0());
}

/// One valid record line, with `edit` applied to its JSON.
fn line(edit: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut v = serde_json::json!({
        "v": 1, "time": "2026-12-13T17:00:00Z", "human": "operator", "trial": 0,
        "episode": 0, "step": 0, "kind": "signal", "state": "d", "state_id": 0,
        "action": "east", "level": "verified", "signal": "approve",
        "features": {"region": "b1"}
    });
    edit(&mut v);
    serde_json::to_string(&v).unwrap()
}

fn error_of(text: &str) -> String {
    let setup = Setup::new();
    let d = setup.campus.room_state("d").unwrap().index();
    let text = text.replace("\"state_id\":0", &format!("\"state_id\":{d}"));
    match FeedbackLog::parse("log.jsonl", &text) {
        Err(e) => e.to_string(),
        Ok(log) => log
            .resolve(&setup.dm, &setup.levels.levels)
            .map(|_| "no error".to_string())
            .unwrap_or_else(|e| e.to_string()),
    }
}

#[test]
fn the_reader_names_the_file_line_and_field_of_every_bad_record() {
    let good = line(|_| {});
    assert_eq!(error_of(&good), "no error");
    let withdrawal = line(|v| {
        v["kind"] = "withdrawal".into();
        v["v"] = 2.into();
        v.as_object_mut().unwrap().remove("signal");
        v["withdrawn"] = true.into();
    });
    assert_eq!(error_of(&withdrawal), "no error");
    // Version 3's times: the question's is optional (older logs have none), and a timeout
    // marks a silent ∅.
    let timed = line(|v| {
        v["v"] = 3.into();
        v["asked"] = "2026-12-13T16:59:58Z".into();
        v["level"] = "supervised".into();
        v["signal"] = "none".into();
        v["timeout"] = true.into();
    });
    assert_eq!(error_of(&timed), "no error");
    assert_eq!(error_of(&line(|v| v["v"] = 3.into())), "no error");
    let cases: Vec<(String, &str)> = vec![
        (
            format!("{good}\n{{not json\n"),
            "log.jsonl:2: not a feedback record: key must be a string",
        ),
        (
            format!("{good}\n\n{}", line(|v| v["v"] = 5.into())),
            "log.jsonl:3: field `v`: log format version 5 is not supported (this build reads 1 to 4)",
        ),
        (
            line(|v| v["asked"] = "2026-12-13T16:59:58Z".into()),
            "log.jsonl:1: field `asked` needs log format version 3 (field `v`)",
        ),
        (
            line(|v| {
                v["v"] = 3.into();
                v["kind"] = "permission".into();
                v.as_object_mut().unwrap().remove("signal");
                v["granted"] = true.into();
                v["timeout"] = true.into();
            }),
            "log.jsonl:1: field `timeout`: only a `signal` record can be given by a timeout",
        ),
        (
            line(|v| {
                v["kind"] = "withdrawal".into();
                v.as_object_mut().unwrap().remove("signal");
                v["withdrawn"] = true.into();
                v["v"] = 1.into();
            }),
            "log.jsonl:1: a `withdrawal` record needs log format version 2 (field `v`)",
        ),
        (
            line(|v| {
                v["kind"] = "withdrawal".into();
                v["v"] = 2.into();
                v.as_object_mut().unwrap().remove("signal");
            }),
            "log.jsonl:1: a `withdrawal` record needs the field `withdrawn` and none of `signal`, `granted`, `takeover`, `led_to`",
        ),
        (
            line(|v| {
                v["kind"] = "withdrawal".into();
                v.as_object_mut().unwrap().remove("signal");
                v["withdrawn"] = true.into();
                v["v"] = 2.into();
                v["level"] = "none".into();
            }),
            "log.jsonl:1: field `withdrawn`: level `none` is manual: the human never stops it, so it is never withdrawn",
        ),
        (
            line(|v| v["colour"] = "red".into()),
            "log.jsonl:1: not a feedback record: unknown field `colour`",
        ),
        (
            line(|v| {
                v.as_object_mut().unwrap().remove("action");
            }),
            "log.jsonl:1: not a feedback record: missing field `action`",
        ),
        (
            line(|v| v["time"] = "yesterday".into()),
            "log.jsonl:1: not a feedback record:",
        ),
        (
            line(|v| v["kind"] = "permission".into()),
            "log.jsonl:1: a `permission` record needs the field `granted` and none of `signal`, `withdrawn`, `takeover`, `led_to`",
        ),
        (
            line(|v| {
                v.as_object_mut().unwrap().remove("signal");
            }),
            "log.jsonl:1: a `signal` record needs the field `signal` and none of `granted`, `withdrawn`, `takeover`, `led_to`",
        ),
        (
            line(|v| v["state"] = "zz".into()),
            "log.jsonl:1: field `state`: `zz` is not a state of domain `campus`",
        ),
        (
            line(|v| v["state_id"] = 1.into()),
            "log.jsonl:1: field `state_id`: 1 is not the id of state `d`",
        ),
        (
            line(|v| v["action"] = "fly".into()),
            "log.jsonl:1: field `action`: `fly` is not an action of domain `campus` (actions: south, west",
        ),
        (
            line(|v| v["level"] = "autopilot".into()),
            "log.jsonl:1: field `level`: `autopilot` is not a level (levels: none, verified, supervised, unsupervised)",
        ),
        (
            line(|v| v["level"] = "supervised".into()),
            "log.jsonl:1: field `signal`: level `supervised` (Supervised) cannot give the signal Approve",
        ),
        (
            line(|v| v["signal"] = "maybe".into()),
            "log.jsonl:1: not a feedback record: unknown variant `maybe`",
        ),
    ];
    for (text, expected) in cases {
        let got = error_of(&text);
        assert!(got.starts_with(expected), "got {got:?}\nwant {expected:?}");
    }
}

/// A valid version-4 takeover record at level none in room d, with `edit` applied.
fn takeover(edit: impl FnOnce(&mut serde_json::Value)) -> String {
    line(|v| {
        v["v"] = 4.into();
        v["kind"] = "takeover".into();
        v["level"] = "none".into();
        v.as_object_mut().unwrap().remove("signal");
        v["takeover"] = "handle_it".into();
        v["led_to"] = "d".into();
        edit(v);
    })
}

#[test]
fn the_reader_names_the_file_line_and_field_of_every_bad_takeover() {
    assert_eq!(error_of(&takeover(|_| {})), "no error");
    let acted = takeover(|v| v["takeover"] = serde_json::json!({"act": "east"}));
    assert_eq!(error_of(&acted), "no error");
    // After an override, at a supervised level.
    assert_eq!(
        error_of(&takeover(|v| v["level"] = "supervised".into())),
        "no error"
    );
    // An action not applicable in the state: every campus action is applicable everywhere,
    // so that message is tested on a smaller domain (`feedback_log::read`'s unit tests).
    let cases: Vec<(String, String)> = vec![
        (
            takeover(|v| v["v"] = 3.into()),
            "log.jsonl:1: a `takeover` record needs log format version 4 (field `v`)".into(),
        ),
        (
            takeover(|v| {
                v.as_object_mut().unwrap().remove("led_to");
            }),
            "log.jsonl:1: a `takeover` record needs the field `led_to`".into(),
        ),
        (
            takeover(|v| {
                v.as_object_mut().unwrap().remove("takeover");
            }),
            "log.jsonl:1: a `takeover` record needs the field `takeover`".into(),
        ),
        (
            takeover(|v| v["signal"] = "none".into()),
            "log.jsonl:1: a `takeover` record needs the fields `takeover` and `led_to` and none \
             of `signal`, `granted`, `withdrawn`"
                .into(),
        ),
        (
            line(|v| {
                v["v"] = 4.into();
                v["led_to"] = "d".into();
            }),
            "log.jsonl:1: a `signal` record needs the field `signal` and none of `granted`, \
             `withdrawn`, `takeover`, `led_to`"
                .into(),
        ),
        (
            takeover(|v| v["takeover"] = serde_json::json!({"act": "fly"})),
            "log.jsonl:1: field `takeover`: `fly` is not an action of domain `campus` (actions: "
                .into(),
        ),
        (
            takeover(|v| v["takeover"] = "maybe".into()),
            "log.jsonl:1: not a feedback record: unknown variant `maybe`".into(),
        ),
        (
            takeover(|v| v["led_to"] = "zz".into()),
            "log.jsonl:1: field `led_to`: `zz` is not a state of domain `campus`".into(),
        ),
        (
            takeover(|v| v["level"] = "verified".into()),
            "log.jsonl:1: field `level`: level `verified` is Verified: the human takes over only \
             at a manual level or after an override at a supervised one"
                .into(),
        ),
        (
            takeover(|v| v["timeout"] = true.into()),
            "log.jsonl:1: field `timeout`: only a `signal` record can be given by a timeout".into(),
        ),
    ];
    for (text, expected) in cases {
        let got = error_of(&text);
        assert!(got.starts_with(&expected), "got {got:?}\nwant {expected:?}");
    }
}

/// The simulated human, except that when it acts instead of the agent it does the first
/// applicable action other than the agent's (or the agent's, when there is no other).
struct Chooser<'a> {
    truth: HumanTruth,
    dm: &'a cas_domain::DomainModel,
}

impl Human for Chooser<'_> {
    fn feedback(
        &mut self,
        s: cas_domain::StateId,
        a: cas_domain::ActionId,
        level: cas_autonomy::Level,
        draw: f64,
    ) -> Signal {
        self.truth.feedback(s, a, level, draw)
    }

    fn permit(
        &mut self,
        s: cas_domain::StateId,
        a: cas_domain::ActionId,
        level: cas_autonomy::Level,
    ) -> bool {
        self.truth.permit(s, a, level)
    }

    fn withdraw(
        &mut self,
        s: cas_domain::StateId,
        a: cas_domain::ActionId,
        level: cas_autonomy::Level,
        signal: Signal,
    ) -> bool {
        self.truth.withdraw(s, a, level, signal)
    }

    fn take_over(
        &mut self,
        s: cas_domain::StateId,
        a: cas_domain::ActionId,
        _: cas_autonomy::Level,
        _: Option<Signal>,
    ) -> Takeover {
        let other = self
            .dm
            .rows(s)
            .map(|r| self.dm.row_action(r))
            .find(|&b| b != a);
        Takeover::Act(other.unwrap_or(a))
    }
}

impl cas_agent::Observer for Chooser<'_> {}

#[test]
fn a_persons_takeovers_are_logged_with_where_they_led_and_replay_exactly() {
    let setup = Setup::new();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("chooser.jsonl");
    let chooser = Chooser {
        truth: setup.truth.clone(),
        dm: &setup.dm,
    };
    let (logs, kappa) = logged_run(&setup, chooser, HumanKind::Operator, &path, 3);
    let steps: Vec<_> = logs.iter().flat_map(|l| &l.steps).collect();
    let acted: Vec<_> = steps
        .iter()
        .filter(|s| matches!(s.takeover, Some(Takeover::Act(_))))
        .collect();
    assert!(!acted.is_empty(), "the person never acted");
    let log = FeedbackLog::read(&path).unwrap();
    let records: Vec<_> = log
        .records
        .iter()
        .filter(|r| r.record.kind == AnswerKind::Takeover)
        .collect();
    assert_eq!(records.len(), acted.len());
    for (r, step) in records.iter().zip(&acted) {
        let r = &r.record;
        assert_eq!(r.v, 4);
        assert_eq!(r.action, setup.dm.action_name(step.action));
        assert_eq!(
            r.takeover,
            Some(LoggedTakeover::Act(
                setup.dm.action_name(step.executed()).to_string()
            ))
        );
        assert_eq!(
            r.led_to.as_deref(),
            Some(setup.dm.state_name(step.next_state))
        );
    }

    // The replay gives the same choices: the same steps, κ and answers, none unused.
    let replay = ReplayHuman::new(&log, &setup.dm, &setup.levels.levels, Fallback::Stop).unwrap();
    let mut agent = setup.agent(GATED);
    let mut human = replay;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for (e, expected) in logs.iter().enumerate() {
        let got = agent
            .run_episode_observed(&setup.world(), &mut human, &mut rng)
            .unwrap();
        assert_eq!(got.steps, expected.steps, "episode {e}");
    }
    assert_eq!(agent.kappa(), &kappa);
    assert_eq!((human.fallbacks(), human.unused()), (0, 0));

    // A warm start reads the takeovers and counts them.
    let (warm, _, _) = setup.warm_started(&log);
    assert_eq!((warm.acted, warm.handled), (acted.len(), 0));
}

#[test]
fn a_log_before_version_4_replays_a_takeover_as_handling_it() {
    // A v3 log with no records: a manual step is handled by τ, not stopped by the fallback.
    let setup = Setup::new();
    let s = setup.campus.room_state("d").unwrap();
    let record = |v: u32| {
        line(|r| {
            r["v"] = v.into();
            r["state_id"] = s.index().into();
        })
    };
    let v3 = FeedbackLog::parse("old.jsonl", &record(3)).unwrap();
    let mut old = ReplayHuman::new(&v3, &setup.dm, &setup.levels.levels, Fallback::Stop).unwrap();
    let a = setup.dm.action_id("east").unwrap();
    let none = setup.levels.levels.level("none").unwrap();
    assert_eq!(old.take_over(s, a, none, None), Takeover::HandleIt);
    assert_eq!(old.fallbacks(), 0);
    // A v4 log without the answer falls back (here: stops, naming the question).
    let v4 = FeedbackLog::parse("new.jsonl", &record(4)).unwrap();
    let mut new = ReplayHuman::new(&v4, &setup.dm, &setup.levels.levels, Fallback::Stop).unwrap();
    assert_eq!(new.take_over(s, a, none, None), Takeover::HandleIt);
    let halt = cas_agent::Observer::halt(&mut new).unwrap();
    assert!(
        halt.starts_with(
            "the feedback log new.jsonl has no takeover for action `east` in state `d`"
        ),
        "{halt}"
    );
}

#[test]
fn a_missing_log_file_is_an_io_error_naming_it() {
    let err = FeedbackLog::read("/nonexistent/log.jsonl").unwrap_err();
    assert!(
        err.to_string().starts_with("/nonexistent/log.jsonl: "),
        "{err}"
    );
}
