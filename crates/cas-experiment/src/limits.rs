//! The memory a run will need, estimated from the model size and the budget before anything
//! is allocated or written, so a run that cannot fit is refused at once instead of aborting
//! hours later.

use cas_bundle::spec::ExperimentSpec;

/// Bytes per CAS state of one trial's models: the composed CAS compiled for the solver, its
/// warm starts and the competence χ, with margin (docs/reliability.md measures a peak of
/// about 4.2 KB per CAS state with one trial in flight).
pub const BYTES_PER_CAS_STATE: u64 = 6 * 1024;
/// Bytes a trial keeps per episode besides its verdicts (level-optimality rows, timings).
pub const BYTES_PER_EPISODE: u64 = 256;
/// Bytes of an episode's log per step.
pub const BYTES_PER_STEP: u64 = 128;

/// What a run needs, in bytes, and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MemoryEstimate {
    /// Trials in flight at once.
    pub in_flight: u64,
    /// CAS states of one trial's model.
    pub cas_states: u64,
    /// Bytes per trial in flight.
    pub per_trial: u64,
    /// Bytes in all.
    pub total: u64,
}

/// The memory of `spec` run `in_flight` trials at a time on a CAS of `cas_states` states: per
/// trial its models ([`BYTES_PER_CAS_STATE`] each), one level-optimality verdict per CAS state
/// and episode (kept until the trial ends), [`BYTES_PER_EPISODE`] per episode and the log of
/// the longest episode. Saturating: an absurd spec gives `u64::MAX`, never a wrap.
pub fn memory_estimate(spec: &ExperimentSpec, cas_states: u64, in_flight: u64) -> MemoryEstimate {
    let episodes = u64::from(spec.episodes);
    let per_trial = cas_states
        .saturating_mul(BYTES_PER_CAS_STATE)
        .saturating_add(episodes.saturating_mul(cas_states.saturating_add(BYTES_PER_EPISODE)))
        .saturating_add(u64::from(spec.max_steps).saturating_mul(BYTES_PER_STEP));
    MemoryEstimate {
        in_flight,
        cas_states,
        per_trial,
        total: per_trial.saturating_mul(in_flight),
    }
}

/// The refusal of `estimate` when it exceeds `available` bytes (`None`: unknown, not checked).
pub fn check_memory(estimate: &MemoryEstimate, available: Option<u64>) -> Result<(), String> {
    match available {
        Some(available) if estimate.total > available => Err(format!(
            "this run needs about {} of memory, more than the {} available: {} trial{} at once, \
             each about {} ({} CAS states of models and one verdict per CAS state and episode); \
             run fewer trials at once (--threads), fewer episodes, or a smaller domain",
            gib(estimate.total),
            gib(available),
            estimate.in_flight,
            if estimate.in_flight == 1 { "" } else { "s" },
            gib(estimate.per_trial),
            estimate.cas_states,
        )),
        _ => Ok(()),
    }
}

fn gib(bytes: u64) -> String {
    format!("{:.1} GiB", bytes as f64 / f64::from(1u32 << 30))
}

/// The memory the system can give this process now (Linux: `MemAvailable` of
/// `/proc/meminfo`), `None` where it cannot be read.
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kb.checked_mul(1024)
}

#[cfg(test)]
mod tests {
    use super::*;
    use cas_bundle::spec::LoadedSpec;

    #[test]
    fn the_estimate_grows_with_states_episodes_and_trials_in_flight() {
        let mut spec = LoadedSpec::resolve("campus-single").unwrap().spec;
        spec.episodes = 1_000_000;
        spec.max_steps = 1000;
        let e = memory_estimate(&spec, 3500, 10);
        assert_eq!(
            e.per_trial,
            3500 * BYTES_PER_CAS_STATE + 1_000_000 * (3500 + BYTES_PER_EPISODE) + 1000 * 128
        );
        assert_eq!(e.total, 10 * e.per_trial);
        let refused = check_memory(&e, Some(8 << 30)).unwrap_err();
        assert!(
            refused.starts_with(
                "this run needs about 35.2 GiB of memory, more than the 8.0 GiB available: \
                 10 trials at once, each about 3.5 GiB (3500 CAS states"
            ),
            "{refused}"
        );
        assert_eq!(check_memory(&e, Some(e.total)), Ok(()));
        assert_eq!(check_memory(&e, None), Ok(()));
        assert_eq!(memory_estimate(&spec, u64::MAX, 2).total, u64::MAX);
    }

    #[test]
    fn available_memory_is_read_where_the_system_says() {
        if cfg!(target_os = "linux") {
            assert!(available_memory().is_some_and(|b| b > 0));
        }
    }
}
