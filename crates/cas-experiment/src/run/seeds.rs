//! The seeds and random streams of a run's trials.

use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use serde::Serialize;

/// The streams of trial K: `3K + AGENT_STREAM` etc.
pub const STREAMS_PER_TRIAL: u64 = 3;
/// The agent's stream offset (execution, exploration).
pub const AGENT_STREAM: u64 = 0;
/// The simulated human's stream offset (its ε noise).
pub const HUMAN_STREAM: u64 = 1;
/// The task draws' stream offset.
pub const TASK_STREAM: u64 = 2;
/// The seeds and streams of one trial (recorded in the manifest and `done.json`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct TrialSeeds {
    /// The trial index.
    pub trial: u32,
    /// The base seed (`ChaCha8Rng::seed_from_u64`).
    pub seed: u64,
    /// The agent's stream.
    pub agent_stream: u64,
    /// The simulated human's stream.
    pub human_stream: u64,
    /// The task draws' stream.
    pub task_stream: u64,
}

impl TrialSeeds {
    /// The seeds of trial `trial` with base seed `seed`.
    pub fn of(seed: u64, trial: u32) -> TrialSeeds {
        let base = u64::from(trial) * STREAMS_PER_TRIAL;
        TrialSeeds {
            trial,
            seed,
            agent_stream: base + AGENT_STREAM,
            human_stream: base + HUMAN_STREAM,
            task_stream: base + TASK_STREAM,
        }
    }

    /// The random stream `stream` of the base seed (one of this trial's `*_stream` fields).
    pub fn rng(&self, stream: u64) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        rng.set_stream(stream);
        rng
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trial_streams_are_disjoint() {
        let mut seen = std::collections::BTreeSet::new();
        for k in 0..10 {
            let s = TrialSeeds::of(1, k);
            for x in [s.agent_stream, s.human_stream, s.task_stream] {
                assert!(seen.insert(x), "stream {x} used twice");
            }
        }
    }
}
