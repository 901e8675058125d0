//! `cas operate` driven through a real pseudo-terminal: scripted keys, the screen read back
//! through a terminal emulator, the feedback log and session.json checked, and the recorded
//! session replayed to the same trajectory and κ.

use std::io::{Read, Write};
use std::num::NonZeroU16;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use portable_pty::{CommandBuilder, PtySize, native_pty_system};

mod common;
use common::CAS;

/// A short campus task: room d to room a, through four doors (about 15 steps).
const TASK: [&str; 6] = ["operate", "campus-single", "--start", "d", "--goal", "a"];

struct Tui {
    screen: Arc<Mutex<vt100::Parser>>,
    writer: Box<dyn Write + Send>,
    child: Box<dyn portable_pty::Child + Send + Sync>,
}

impl Tui {
    fn spawn(args: &[&str]) -> Tui {
        let pair = native_pty_system()
            .openpty(PtySize {
                rows: 48,
                cols: 120,
                pixel_width: 0,
                pixel_height: 0,
            })
            .unwrap();
        let mut cmd = CommandBuilder::new(CAS);
        cmd.args(args);
        cmd.env("TERM", "xterm-256color");
        let child = pair.slave.spawn_command(cmd).unwrap();
        drop(pair.slave);
        let mut reader = pair.master.try_clone_reader().unwrap();
        let writer = pair.master.take_writer().unwrap();
        let screen = Arc::new(Mutex::new(vt100::Parser::new(
            NonZeroU16::new(48).unwrap(),
            NonZeroU16::new(120).unwrap(),
            0,
        )));
        let sink = Arc::clone(&screen);
        std::thread::spawn(move || {
            // The master is kept alive by this thread, so the reader sees EOF when the child
            // exits.
            let _master = pair.master;
            let mut buf = [0u8; 8192];
            while let Ok(n) = reader.read(&mut buf) {
                if n == 0 {
                    break;
                }
                sink.lock().unwrap().process(&buf[..n]);
            }
        });
        Tui {
            screen,
            writer,
            child,
        }
    }

    fn contents(&self) -> String {
        self.screen.lock().unwrap().screen().contents()
    }

    /// Waits until the screen contains `text` (true) or the process has exited (false).
    fn wait_for(&mut self, text: &str) -> bool {
        let start = Instant::now();
        loop {
            if self.contents().contains(text) {
                return true;
            }
            if self.child.try_wait().unwrap().is_some() {
                // Let the reader thread drain the last output.
                std::thread::sleep(Duration::from_millis(100));
                return self.contents().contains(text);
            }
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "timed out waiting for {text:?}; screen:\n{}",
                self.contents()
            );
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    fn key(&mut self, c: char) {
        write!(self.writer, "{c}").unwrap();
        self.writer.flush().unwrap();
    }

    fn wait_exit(&mut self) -> portable_pty::ExitStatus {
        let start = Instant::now();
        loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                std::thread::sleep(Duration::from_millis(100));
                return status;
            }
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "cas did not exit"
            );
            std::thread::sleep(Duration::from_millis(10));
        }
    }
}

fn read_log(dir: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(dir.join("feedback.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn session(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("session.json")).unwrap()).unwrap()
}

/// Answers every question by the script: approve the first verified question and disapprove
/// the others, refuse every second permission question, withdraw the level after every second
/// stop, hand every takeover to τ (`t`) except, when `act`, the first at level none, where it
/// does an action other than the agent's plan; otherwise the first key (approve, let it run,
/// grant). Returns the keys sent, in order, and the screen of the action chosen.
fn operate(tui: &mut Tui, act: bool) -> (Vec<char>, Option<String>) {
    let mut sent = Vec::new();
    let mut chosen = None;
    let (mut verified, mut permissions, mut stops) = (0, 0, 0);
    for n in 1.. {
        if !tui.wait_for(&format!("Question {n}:")) {
            break;
        }
        let screen = tui.contents();
        let key = if screen.contains("[a] approve ⊕") {
            verified += 1;
            if verified == 1 { 'a' } else { 'd' }
        } else if screen.contains("[l] let it run ∅") {
            'l'
        } else if screen.contains("[y] grant") {
            permissions += 1;
            if permissions % 2 == 0 { 'n' } else { 'y' }
        } else if screen.contains("[t] handle") {
            match other_action(&screen) {
                Some(k) if act && chosen.is_none() && screen.contains("no autonomy (none)") => {
                    chosen = Some(screen.clone());
                    k
                }
                _ => 't',
            }
        } else if screen.contains("[k] keep the level") {
            stops += 1;
            if stops % 2 == 0 { 'w' } else { 'k' }
        } else {
            panic!("question {n} offers no known key:\n{screen}");
        };
        tui.key(key);
        sent.push(key);
        assert!(n < 300, "the session did not end");
    }
    (sent, chosen)
}

/// The key of a takeover's first action that is not the agent's plan (`[1] south`), if the
/// screen offers one.
fn other_action(screen: &str) -> Option<char> {
    screen.match_indices('[').find_map(|(i, _)| {
        let rest = &screen[i..];
        let mut chars = rest.chars();
        let (_, k, close, space) = (chars.next()?, chars.next()?, chars.next()?, chars.next()?);
        let label = rest[4..].split(['│', '\n']).next()?.split("   ").next()?;
        (k.is_ascii_digit() && close == ']' && space == ' ' && !label.contains("agent's plan"))
            .then_some(k)
    })
}

#[test]
fn an_operator_session_is_logged_and_replays_to_the_same_trajectory_and_kappa() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("operator");
    let out_s = out.to_str().unwrap();
    // d → s, the experiment's task: it crosses the road, where the human takes over.
    let task = ["operate", "campus-single", "--start", "d", "--goal", "s"];
    let mut args = task.to_vec();
    args.extend(["--out", out_s]);
    let mut tui = Tui::spawn(&args);

    // The first screen: the map with the agent and the goal, the state, the plan, λ̂, a
    // question with its keys.
    assert!(tui.wait_for("Question 1:"));
    let first = tui.contents();
    for expected in [
        "cas operate · campus · episode 1/1 · step ",
        " map ",
        "@",
        "G",
        "State      (6,5) west closed",
        "region: ",
        "Action     ",
        "λ̂          ",
        "κ(s, a)    {",
        "[q] quit",
    ] {
        assert!(first.contains(expected), "no {expected:?} in\n{first}");
    }

    let (sent, _) = operate(&mut tui, false);
    let status = tui.wait_exit();
    assert!(status.success(), "{status:?}\n{}", tui.contents());
    // The terminal is restored: off the alternate screen, the summary printed.
    assert!(!tui.screen.lock().unwrap().screen().alternate_screen());
    assert!(
        tui.contents().contains("session saved: "),
        "{}",
        tui.contents()
    );

    // Every signal, permission, withdrawal and takeover is logged with the operator's key.
    let log = read_log(&out);
    let answers = sent.clone();
    // The script reached every kind of question: permissions granted and refused, approvals
    // and disapprovals at verified levels, and (after a disapproval left only the manual
    // level) a take-over.
    for key in ['y', 'n', 'a', 'd', 'k', 'w', 't'] {
        assert!(sent.contains(&key), "no {key:?} in {sent:?}");
    }
    assert_eq!(log.len(), answers.len());
    for (record, key) in log.iter().zip(&answers) {
        assert_eq!(record["human"], "operator");
        let expected = match key {
            'a' => ("signal", serde_json::json!("approve")),
            'd' => ("signal", serde_json::json!("disapprove")),
            'l' => ("signal", serde_json::json!("none")),
            'y' => ("permission", serde_json::json!(true)),
            'n' => ("permission", serde_json::json!(false)),
            'k' => ("withdrawal", serde_json::json!(false)),
            'w' => ("withdrawal", serde_json::json!(true)),
            't' => ("takeover", serde_json::json!("handle_it")),
            other => panic!("unexpected key {other}"),
        };
        assert_eq!(record["kind"], expected.0);
        let field = match expected.0 {
            "signal" => "signal",
            "permission" => "granted",
            "takeover" => "takeover",
            _ => "withdrawn",
        };
        assert_eq!(record[field], expected.1, "{record}");
        assert!(record["time"].as_str().unwrap().ends_with('Z'));
    }
    let operated = session(&out);
    assert_eq!(operated["human"], "operator");
    assert_eq!(operated["episodes"][0]["reached_goal"], true);
    assert_eq!(operated["halted"], serde_json::Value::Null);

    // The replay needs no terminal and reproduces the trajectory and κ exactly.
    let replayed_dir = dir.path().join("replay");
    let log_path = out.join("feedback.jsonl");
    let o = Command::new(CAS)
        .args(task)
        .args(["--replay", log_path.to_str().unwrap(), "--fallback", "stop"])
        .args(["--out", replayed_dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains(&format!(
            "replay: {} answer(s) from the log, 0 from the fallback, 0 unused",
            answers.len()
        )),
        "{stdout}"
    );
    let replayed = session(&replayed_dir);
    assert_eq!(replayed["human"], "replay");
    assert_eq!(replayed["episodes"], operated["episodes"]);
    assert_eq!(replayed["kappa"], operated["kappa"]);
}

#[test]
fn q_ends_the_session_cleanly_and_saves_what_was_answered() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("quit");
    let mut args = TASK.to_vec();
    args.extend(["--out", out.to_str().unwrap(), "--episodes", "3"]);
    let mut tui = Tui::spawn(&args);
    let mut answered = 0;
    for n in 1..=2 {
        assert!(tui.wait_for(&format!("Question {n}:")));
        let screen = tui.contents();
        let key = ['a', 'l', 'y', 't']
            .into_iter()
            .find(|k| screen.contains(&format!("[{k}] ")))
            .unwrap();
        tui.key(key);
        answered += 1;
    }
    assert!(tui.wait_for("Question 3:"));
    tui.key('q');
    let status = tui.wait_exit();
    assert!(status.success(), "{status:?}");
    assert!(!tui.screen.lock().unwrap().screen().alternate_screen());
    let text = tui.contents();
    assert!(
        text.contains("stopped early: the operator quit (q)"),
        "{text}"
    );
    assert_eq!(read_log(&out).len(), answered);
    let s = session(&out);
    assert_eq!(s["halted"], "the operator quit (q)");
    assert_eq!(s["episodes"].as_array().unwrap().len(), 1);
    assert_eq!(s["episodes"][0]["halted"], "the operator quit (q)");
}

#[test]
fn without_a_terminal_operate_fails_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("none");
    let o = Command::new(CAS)
        .args(TASK)
        .args(["--out", out.to_str().unwrap()])
        .stdin(std::process::Stdio::null())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.starts_with("error: cas operate needs a terminal: stdin is not a TTY"),
        "{stderr}"
    );
    assert!(!out.exists(), "nothing is written");
}

#[test]
fn a_warm_start_from_a_simulated_session_is_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let first = dir.path().join("sim");
    let o = Command::new(CAS)
        .args(TASK)
        .args([
            "--simulated",
            "--episodes",
            "2",
            "--out",
            first.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let log = read_log(&first);
    let signals = log.iter().filter(|r| r["kind"] == "signal").count();
    assert!(signals > 0 && log.iter().all(|r| r["human"] == "simulated"));

    let second = dir.path().join("warm");
    let o = Command::new(CAS)
        .args(TASK)
        .args(["--simulated", "--out", second.to_str().unwrap()])
        .args([
            "--feedback-log",
            first.join("feedback.jsonl").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = session(&second);
    assert_eq!(s["warm_start"]["signals"], signals);

    // A log that does not fit the domain is refused with its file:line and field.
    let bad = dir.path().join("bad.jsonl");
    let mut text = std::fs::read_to_string(first.join("feedback.jsonl")).unwrap();
    let second_line = text.lines().nth(1).unwrap().to_string();
    let broken = second_line.replacen("\"action\":\"", "\"action\":\"fly", 1);
    text = text.replacen(&second_line, &broken, 1);
    std::fs::write(&bad, text).unwrap();
    let o = Command::new(CAS)
        .args(TASK)
        .args([
            "--simulated",
            "--out",
            dir.path().join("x").to_str().unwrap(),
        ])
        .args(["--feedback-log", bad.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.starts_with(&format!("error: {}:2: field `action`: `fly", bad.display())),
        "{stderr}"
    );
}

/// The number of the question on screen, if one is shown.
fn question_number(screen: &str) -> Option<usize> {
    let at = screen.find("Question ")? + "Question ".len();
    let digits: String = screen[at..]
        .chars()
        .take_while(char::is_ascii_digit)
        .collect();
    digits.parse().ok()
}

/// Answers as a person who agrees with everything: approve, grant (all the rest, in a
/// review), take over; a supervised question is left to its timeout. Returns the keys sent
/// and whether a countdown and a review were seen.
fn agree(tui: &mut Tui) -> (Vec<char>, bool, bool) {
    let (mut sent, mut countdown, mut review) = (Vec::new(), false, false);
    let mut last = 0;
    loop {
        let start = Instant::now();
        let (n, screen) = loop {
            let screen = tui.contents();
            if let Some(n) = question_number(&screen)
                && n > last
            {
                break (n, screen);
            }
            if tui.child.try_wait().unwrap().is_some() {
                return (sent, countdown, review);
            }
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "no question after {last}:\n{screen}"
            );
            std::thread::sleep(Duration::from_millis(10));
        };
        let key = if screen.contains("[l] let it run ∅") {
            // Silence: the countdown answers.
            countdown |= screen.contains("No key in ");
            None
        } else if screen.contains("[a] grant all left") {
            review = true;
            Some('a')
        } else if screen.contains("[a] approve ⊕") {
            Some('a')
        } else if screen.contains("[y] grant") {
            Some('y')
        } else if screen.contains("[t] handle") {
            Some('t')
        } else {
            panic!("question {n} offers no known key:\n{screen}");
        };
        if let Some(k) = key {
            tui.key(k);
            sent.push(k);
        }
        last = n;
        assert!(n < 300, "the session did not end");
    }
}

/// Replays `dir`'s log of `task` with `extra` flags and checks that it reproduces the
/// session's episodes and κ, with `answers` (if given) all taken from the log; returns the
/// replay's directory.
fn replay_reproduces(task: &[&str], dir: &Path, extra: &[&str], answers: Option<usize>) -> PathBuf {
    let replayed = dir.with_extension("replay");
    let o = Command::new(CAS)
        .args(task)
        .args(extra)
        .args([
            "--replay",
            dir.join("feedback.jsonl").to_str().unwrap(),
            "--out",
            replayed.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    if let Some(answers) = answers {
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(
            stdout.contains(&format!(
                "replay: {answers} answer(s) from the log, 0 from the fallback, 0 unused"
            )),
            "{stdout}"
        );
    }
    let (a, b) = (session(dir), session(&replayed));
    assert_eq!(b["episodes"], a["episodes"]);
    assert_eq!(b["kappa"], a["kappa"]);
    replayed
}

#[test]
fn silence_at_a_supervised_level_lets_the_agent_run_and_is_logged_replayed_and_reported() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("timeout");
    let mut args = TASK.to_vec();
    args.extend(["--out", out.to_str().unwrap(), "--supervise-timeout", "0.5"]);
    let mut tui = Tui::spawn(&args);
    let (sent, countdown, _) = agree(&mut tui);
    assert!(tui.wait_exit().success(), "{}", tui.contents());
    assert!(countdown, "no countdown was shown");
    assert!(!sent.contains(&'l'), "{sent:?}");

    // Every supervised signal is a silent ∅; every record has the time of its question.
    let log = read_log(&out);
    let supervised: Vec<_> = log
        .iter()
        .filter(|r| r["kind"] == "signal" && r["level"] == "supervised")
        .collect();
    assert!(!supervised.is_empty());
    for r in &supervised {
        assert_eq!(
            (&r["signal"], &r["timeout"]),
            (&"none".into(), &true.into()),
            "{r}"
        );
    }
    for r in &log {
        assert_eq!(r["v"], 4);
        let (asked, time) = (r["asked"].as_str().unwrap(), r["time"].as_str().unwrap());
        assert!(asked <= time, "{r}");
    }
    let s = session(&out);
    assert_eq!(s["supervise_timeout"], 0.5);
    assert_eq!(s["episodes"][0]["reached_goal"], true);
    replay_reproduces(&TASK, &out, &[], Some(log.len()));

    // The report: a table on stdout and report.md.
    let o = Command::new(CAS)
        .args(["operate", "--report", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(stdout.starts_with(&md), "{stdout}");
    let timeouts = supervised.len();
    for expected in [
        "## Questions per episode".to_string(),
        "| episode | steps | questions | signals | timeouts |".to_string(),
        format!(
            "| 1       | {:<5} | {:<9} |",
            s["episodes"][0]["steps"].as_array().unwrap().len(),
            log.len()
        ),
        "## Signals per level".to_string(),
        "| supervised |".to_string(),
        "## κ changes".to_string(),
    ] {
        assert!(stdout.contains(&expected), "no {expected:?} in\n{stdout}");
    }
    assert!(stdout.contains(&format!(" {timeouts} ")), "{stdout}");

    // A broken log is named by file and line.
    let mut text = std::fs::read_to_string(out.join("feedback.jsonl")).unwrap();
    text.push_str("{\"v\":3,\n");
    std::fs::write(out.join("feedback.jsonl"), &text).unwrap();
    let o = Command::new(CAS)
        .args(["operate", "--report", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&o.stderr);
    let line = text.lines().count();
    assert!(
        stderr.starts_with(&format!(
            "error: {}:{line}: not a feedback record",
            out.join("feedback.jsonl").display()
        )),
        "{stderr}"
    );
}

#[test]
fn batched_permissions_are_reviewed_at_the_episode_end_in_one_key_and_replayed() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("batch");
    let mut args = TASK.to_vec();
    args.extend([
        "--out",
        out.to_str().unwrap(),
        "--episodes",
        "2",
        "--supervise-timeout",
        "0.3",
        "--batch-permissions",
    ]);
    let mut tui = Tui::spawn(&args);
    let (sent, _, review) = agree(&mut tui);
    assert!(tui.wait_exit().success(), "{}", tui.contents());
    assert!(review, "no review was shown");
    // No permission question during the episodes: only the review's one key for all.
    assert!(!sent.contains(&'y'), "{sent:?}");
    eprintln!("keys for two d → a episodes, agreeing with everything: {sent:?}");

    let log = read_log(&out);
    let permissions: Vec<_> = log.iter().filter(|r| r["kind"] == "permission").collect();
    assert!(!permissions.is_empty());
    for p in &permissions {
        assert_eq!(
            (&p["step"], &p["granted"]),
            (&serde_json::Value::Null, &true.into()),
            "{p}"
        );
    }
    let s = session(&out);
    assert_eq!(s["batch_permissions"], true);
    let first = &s["episodes"][0];
    let deferred = first["steps"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|st| st["permission"]["deferred"] == true)
        .count();
    let reviewed = first["review"].as_array().unwrap();
    assert!(deferred >= 1 && reviewed.len() <= deferred, "{first}");
    assert!(reviewed.iter().all(|r| r["granted"] == true));
    // The grants are in κ for the second episode: κ differs from κ₀ at the end.
    assert!(!s["kappa"].as_array().unwrap().is_empty());
    replay_reproduces(
        &TASK,
        &out,
        &["--episodes", "2", "--batch-permissions"],
        Some(log.len()),
    );
}

#[test]
fn a_person_picks_an_action_at_level_none_and_the_replay_reproduces_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("choice");
    // d → s crosses the road; the script's disapprovals leave only level none at doors.
    let task = ["operate", "campus-single", "--start", "d", "--goal", "s"];
    let mut args = task.to_vec();
    args.extend(["--out", out.to_str().unwrap()]);
    let mut tui = Tui::spawn(&args);
    let (sent, chosen) = operate(&mut tui, true);
    assert!(tui.wait_exit().success(), "{}", tui.contents());
    let screen = chosen.expect("no takeover at level none offered another action");
    // The choice on screen: the state's actions with keys, the plan marked, handling it, the
    // plain words.
    for expected in [
        "no autonomy (none) for `",
        "What do you do?",
        "[1] ",
        "(the agent's plan)",
        "[t] handle it (τ)",
        "[q] quit",
        "Handle it [t]: you deal with it your own way",
    ] {
        assert!(screen.contains(expected), "no {expected:?} in\n{screen}");
    }
    eprintln!("the takeover question:\n{screen}");

    // The takeover record names the action done and the state it led to, and session.json's
    // step records the same.
    let log = read_log(&out);
    assert_eq!(log.len(), sent.len());
    let acted: Vec<_> = log
        .iter()
        .filter(|r| r["kind"] == "takeover" && r["takeover"].get("act").is_some())
        .collect();
    assert_eq!(acted.len(), 1, "{log:?}");
    let record = acted[0];
    eprintln!("the takeover record: {record}");
    assert_eq!(
        (&record["level"], &record["v"]),
        (&"none".into(), &4.into())
    );
    assert_ne!(record["takeover"]["act"], record["action"]);
    let operated = session(&out);
    let step = &operated["episodes"][0]["steps"][record["step"].as_u64().unwrap() as usize];
    assert_eq!(step["takeover"], record["takeover"], "{step}");
    assert_eq!(step["next_state"], record["led_to"], "{step}");

    // The replay reproduces it: same steps (states, choices, costs), κ and log.
    let replayed_dir = replay_reproduces(&task, &out, &["--fallback", "stop"], Some(log.len()));
    let again = read_log(&replayed_dir);
    let answer = |r: &serde_json::Value| {
        let mut r = r.clone();
        for field in ["time", "asked", "human"] {
            r.as_object_mut().unwrap().remove(field);
        }
        r
    };
    assert_eq!(
        again.iter().map(answer).collect::<Vec<_>>(),
        log.iter().map(answer).collect::<Vec<_>>()
    );

    // The report counts the takeovers by choice.
    let o = Command::new(CAS)
        .args(["operate", "--report", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let act = record["takeover"]["act"].as_str().unwrap();
    assert!(stdout.contains("## Takeovers by choice"), "{stdout}");
    assert!(stdout.contains(&format!("| `{act}`")), "{stdout}");
    let handled = sent.iter().filter(|&&k| k == 't').count();
    if handled > 0 {
        assert!(
            stdout.contains(&format!("| handle it (τ) | {handled:<9} |")),
            "{stdout}"
        );
    }
}

#[test]
fn on_the_av_from_behind_the_person_chooses_among_the_real_actions_and_the_replay_agrees() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("av");
    let task = ["operate", "av-passing"];
    let mut args = task.to_vec();
    args.extend(["--out", out.to_str().unwrap()]);
    let mut tui = Tui::spawn(&args);
    let (sent, chosen) = operate(&mut tui, true);
    assert!(tui.wait_exit().success(), "{}", tui.contents());
    let screen = chosen.expect("no takeover at level none offered another action");
    eprintln!("the AV's takeover question:\n{screen}");
    // Behind the parked car, the lane unseen: the person is offered the state's actions, not
    // only the agent's `go`.
    assert!(screen.contains("county-road/behind"), "{screen}");
    assert!(screen.contains("go (the agent's plan)"), "{screen}");
    let offered = ('1'..='9')
        .filter(|k| screen.contains(&format!("[{k}] ")))
        .count();
    assert!(offered >= 2, "{screen}");
    let log = read_log(&out);
    assert_eq!(log.len(), sent.len());
    replay_reproduces(&task, &out, &["--fallback", "stop"], None);
}

#[test]
fn after_an_override_the_person_chooses_an_action_and_the_replay_agrees() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("override");
    let task = TASK;
    let mut args = task.to_vec();
    args.extend(["--out", out.to_str().unwrap()]);
    let mut tui = Tui::spawn(&args);
    // Override the first supervised step and do another action than the agent's; otherwise
    // agree (approve, let it run, grant, keep, hand takeovers to τ).
    let (mut overrode, mut chosen, mut sent) = (false, None, Vec::new());
    for n in 1.. {
        if !tui.wait_for(&format!("Question {n}:")) {
            break;
        }
        let screen = tui.contents();
        let key = if screen.contains("[l] let it run ∅") {
            if overrode { 'l' } else { 'o' }
        } else if screen.contains("[t] handle") {
            match other_action(&screen) {
                Some(k) if chosen.is_none() && screen.contains("you overrode `") => {
                    chosen = Some(screen.clone());
                    k
                }
                _ => 't',
            }
        } else if screen.contains("[a] approve ⊕") {
            'a'
        } else if screen.contains("[y] grant") {
            'y'
        } else if screen.contains("[k] keep the level") {
            'k'
        } else {
            panic!("question {n} offers no known key:\n{screen}");
        };
        overrode |= key == 'o';
        tui.key(key);
        sent.push(key);
        assert!(n < 300, "the session did not end");
    }
    assert!(tui.wait_exit().success(), "{}", tui.contents());
    let screen = chosen.unwrap_or_else(|| panic!("no override offered another action: {sent:?}"));
    assert!(screen.contains("what do you do instead?"), "{screen}");
    // The override is a signal about the agent's action; the takeover names the action done.
    let log = read_log(&out);
    assert_eq!(log.len(), sent.len());
    let at = log
        .iter()
        .position(|r| r["signal"] == "override")
        .expect("no override logged");
    let takeover = log[at + 1..]
        .iter()
        .find(|r| r["kind"] == "takeover")
        .expect("no takeover after the override");
    assert_eq!(takeover["level"], log[at]["level"]);
    assert_eq!(takeover["action"], log[at]["action"]);
    assert!(takeover["takeover"].get("act").is_some(), "{takeover}");
    replay_reproduces(&task, &out, &["--fallback", "stop"], None);
}
