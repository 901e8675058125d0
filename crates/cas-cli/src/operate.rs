//! `cas operate SPEC`: a person plays the human authority in a terminal UI (or a recorded log
//! does, or the simulated human), every answer goes to `feedback.jsonl`, and the session's
//! trajectory and final κ to `session.json`. See `docs/operator.md`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::Context;
use cas_agent::{Fallback, FeedbackLog, FeedbackLogWriter, HumanKind, LoggingHuman, ReplayHuman};
use cas_operator::{
    OperatorHuman, Session, SessionFile, SessionOptions, TerminalGuard, WarmStartRecord,
    view::Scene, write_session,
};

/// What a replayed log does when it has no answer.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum FallbackArg {
    /// Stop the session with an error naming the question.
    Stop,
    /// Ask the simulated human (human.ron).
    Simulated,
    /// Let the agent proceed (⊕ or ∅), grant every permission, hand every takeover to τ.
    Proceed,
    /// Stop the agent (⊖ or ⊘), refuse every permission, hand every takeover to τ.
    Refuse,
}

/// `cas operate` arguments.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// An experiment (bundled name or spec file) or a domain directory.
    #[arg(required_unless_present = "report")]
    spec: Option<String>,
    /// Episodes to run.
    #[arg(long, default_value_t = 1)]
    episodes: u32,
    /// The agent's seed (default: the spec's seed, 0 for a domain directory).
    #[arg(long)]
    seed: Option<u64>,
    /// The step cap of one episode (default: the spec's, 2000 for a domain directory).
    #[arg(long)]
    max_steps: Option<u32>,
    /// Campus: the start room (default: the spec's task, else the domain's); generic: a state
    /// of the domain's start set (default: its first).
    #[arg(long)]
    start: Option<String>,
    /// Campus: the goal room.
    #[arg(long)]
    goal: Option<String>,
    /// AV: the location.
    #[arg(long)]
    location: Option<String>,
    /// The session directory: feedback.jsonl and session.json (default:
    /// results/operate/session-SECONDS).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Warm start: feed this log's signals into λ̂ and its grants into κ before the first
    /// episode.
    #[arg(long)]
    feedback_log: Option<PathBuf>,
    /// Answer from this log instead of a person (no terminal needed).
    #[arg(long, conflicts_with = "simulated")]
    replay: Option<PathBuf>,
    /// With --replay: what to do when the log has no answer.
    #[arg(long, value_enum, default_value_t = FallbackArg::Stop, requires = "replay")]
    fallback: FallbackArg,
    /// Let the simulated human (human.ron) answer instead of a person (no terminal needed).
    #[arg(long)]
    simulated: bool,
    /// Supervision that does not block: a supervised question unanswered for SECONDS is
    /// answered ∅ ("let it run"); the countdown is on screen.
    #[arg(long, value_name = "SECONDS", value_parser = parse_timeout)]
    supervise_timeout: Option<f64>,
    /// Ask gated exploration's permission questions in one review at the end of each episode
    /// instead of at each step (give it again to replay such a session).
    #[arg(long)]
    batch_permissions: bool,
    /// Summarise the session in this directory instead of running one: questions per
    /// episode, response times, signals per level, κ changes (printed, and written to
    /// SESSION_DIR/report.md).
    #[arg(long, value_name = "SESSION_DIR", conflicts_with_all = [
        "spec", "replay", "simulated", "feedback_log", "out", "seed", "start", "goal",
        "location", "max_steps",
    ])]
    report: Option<PathBuf>,
}

/// A timeout: seconds, positive and finite.
fn parse_timeout(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s.is_finite() && s > 0.0 && s <= 86_400.0 => Ok(s),
        Ok(_) => Err(format!("`{text}` is not a number of seconds in (0, 86400]")),
        Err(e) => Err(format!("`{text}` is not a number of seconds: {e}")),
    }
}

fn default_out() -> PathBuf {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    Path::new("results/operate").join(format!("session-{secs}"))
}

/// `cas operate --report DIR`: prints the summary and writes it to `DIR/report.md`.
fn report(dir: &Path) -> anyhow::Result<()> {
    let report = cas_operator::SessionReport::load(dir)?;
    let text = report.to_markdown();
    let path = dir.join("report.md");
    cas_experiment::rundir::write_atomic(&path, text.as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))?;
    print!("{text}");
    println!("\nreport saved: {}", path.display());
    Ok(())
}

/// Runs `cas operate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(dir) = &args.report {
        return report(dir);
    }
    let Some(spec) = args.spec.clone() else {
        anyhow::bail!("cas operate needs SPEC (an experiment or a domain directory)");
    };
    let interactive = args.replay.is_none() && !args.simulated;
    // Checked first: nothing is written by a session that cannot ask anybody.
    if interactive && !(std::io::stdin().is_terminal() && std::io::stdout().is_terminal()) {
        anyhow::bail!(
            "cas operate needs a terminal: {} is not a TTY (to run without a person, give \
             --replay LOG or --simulated)",
            if std::io::stdin().is_terminal() {
                "stdout"
            } else {
                "stdin"
            }
        );
    }
    let options = SessionOptions {
        episodes: Some(args.episodes),
        seed: args.seed,
        max_steps: args.max_steps,
        start: args.start.clone(),
        goal: args.goal.clone(),
        location: args.location.clone(),
        batch_permissions: args.batch_permissions,
    };
    let session = Session::load(&spec, &options)?;
    let warm_log = args
        .feedback_log
        .as_ref()
        .map(FeedbackLog::read)
        .transpose()?;
    let (mut agent, warm) = session.agent(warm_log.as_ref())?;
    let replay_log = args.replay.as_ref().map(FeedbackLog::read).transpose()?;

    let out = args.out.clone().unwrap_or_else(default_out);
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let log_path = out.join("feedback.jsonl");
    anyhow::ensure!(
        !log_path.exists(),
        "{} already exists: give a new --out directory for a new session",
        log_path.display()
    );
    let writer = FeedbackLogWriter::append(&log_path)?;
    let base = session.bundle.base_model();
    let levels = session.bundle.levels();

    let (kind, outcome, records, replay_stats) = if let Some(log) = &replay_log {
        let fallback = match args.fallback {
            FallbackArg::Stop => Fallback::Stop,
            FallbackArg::Simulated => Fallback::Simulated(Box::new(session.bundle.truth.clone())),
            FallbackArg::Proceed => Fallback::Fixed {
                proceed: true,
                grant: true,
            },
            FallbackArg::Refuse => Fallback::Fixed {
                proceed: false,
                grant: false,
            },
        };
        let replay = ReplayHuman::new(log, base, levels, fallback)?;
        let mut human = LoggingHuman::new(replay, base, levels, HumanKind::Replay, writer);
        let outcome = session.run(&mut agent, &mut human)?;
        let (replay, writer) = human.into_parts();
        let stats = (replay.replayed(), replay.fallbacks(), replay.unused());
        (HumanKind::Replay, outcome, writer.written(), Some(stats))
    } else if args.simulated {
        let truth = session.bundle.truth.clone();
        let mut human = LoggingHuman::new(truth, base, levels, HumanKind::Simulated, writer);
        let outcome = session.run(&mut agent, &mut human)?;
        (
            HumanKind::Simulated,
            outcome,
            human.writer().written(),
            None,
        )
    } else {
        let guard = TerminalGuard::enter().context("cannot set up the terminal")?;
        let scene = Scene {
            domain: session.bundle.domain.as_ref(),
            dm: &session.dm,
            levels,
            world: Some(session.world()),
        };
        let operator = OperatorHuman::new(guard, scene, session.episodes)
            .with_supervise_timeout(args.supervise_timeout.map(Duration::from_secs_f64));
        let mut human = LoggingHuman::new(operator, base, levels, HumanKind::Operator, writer);
        let result = session.run(&mut agent, &mut human);
        let records = human.writer().written();
        // Restores the terminal before anything is printed.
        drop(human);
        (HumanKind::Operator, result?, records, None)
    };

    let warm_start = match (&args.feedback_log, warm) {
        (Some(path), Some(w)) => Some(WarmStartRecord {
            log: path.display().to_string(),
            signals: w.signals,
            grants: w.grants,
            already_allowed: w.already_allowed,
            refusals: w.refusals,
            withdrawals: w.withdrawals,
            handled: w.handled,
            acted: w.acted,
        }),
        _ => None,
    };
    let file = SessionFile {
        source: &session.source,
        domain: session.bundle.domain.kind(),
        task: &session.task,
        seed: session.seed,
        human: kind.name(),
        supervise_timeout: args.supervise_timeout,
        batch_permissions: args.batch_permissions,
        feedback_log: "feedback.jsonl",
        records,
        warm_start,
        outcome: &outcome,
    };
    let saved = write_session(&out, &file)?;
    let steps: usize = outcome.episodes.iter().map(|e| e.steps.len()).sum();
    println!(
        "session saved: {} ({} episode(s), {steps} step(s), {records} answer(s) in {}, κ \
         changed at {} (s, a))",
        saved.display(),
        outcome.episodes.len(),
        log_path.display(),
        outcome.kappa.len()
    );
    if let Some((replayed, fallbacks, unused)) = replay_stats {
        println!(
            "replay: {replayed} answer(s) from the log, {fallbacks} from the fallback, {unused} unused"
        );
    }
    match (&outcome.halted, kind) {
        (Some(reason), HumanKind::Replay) => anyhow::bail!("replay stopped: {reason}"),
        (Some(reason), _) => println!("stopped early: {reason}"),
        (None, _) => {}
    }
    Ok(())
}
