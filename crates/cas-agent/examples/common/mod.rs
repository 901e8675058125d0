//! The bundled campus as the examples load it (`campus_plan`, `campus_speed`,
//! `campus_envelope`): one place, so the examples measure the same CAS.

// Each example uses part of this.
#![allow(dead_code)]

use cas_agent::World;
use cas_autonomy::{AutonomyProfile, KappaRules, LevelsConfig};
use cas_campus::{Campus, bundled};
use cas_compose::CasConfig;
use cas_domain::{DomainModel, SourceFile};
use cas_feedback::{FeedbackConfig, FeedbackProfile, HumanTruth};
use cas_solver::Method;

/// The command line `[reps] [method] [precision]`, defaults 200, interval iteration, 1e-6.
pub fn reps_method_precision() -> (usize, Method, f64) {
    let mut args = std::env::args().skip(1);
    let reps = args
        .next()
        .map_or(200, |a| a.parse().expect("reps: a number"));
    let method = args
        .next()
        .map_or(Method::IntervalIteration, |a| a.parse().expect("method"));
    let precision = args
        .next()
        .map_or(1e-6, |a| a.parse().expect("precision: a number"));
    (reps, method, precision)
}

/// The minimum and the (upper) median of `ms`.
pub fn stats(mut ms: Vec<f64>) -> (f64, f64) {
    ms.sort_by(f64::total_cmp);
    (ms[0], ms[ms.len() / 2])
}

/// The bundled campus files, loaded (the paper's κ₀).
pub struct BundledCampus {
    pub dm: DomainModel,
    pub levels: LevelsConfig,
    pub rules: KappaRules,
    pub feedback: FeedbackConfig,
    pub cas_config: CasConfig,
    pub truth: HumanTruth,
}

impl BundledCampus {
    pub fn load() -> BundledCampus {
        let dm = Campus::bundled().unwrap().model().clone();
        let levels = LevelsConfig::load(&SourceFile::new("levels.ron", bundled::LEVELS)).unwrap();
        let l = &levels.levels;
        let rules =
            KappaRules::load(&SourceFile::new("kappa.ron", bundled::KAPPA), &dm, l).unwrap();
        let feedback =
            FeedbackConfig::load(&SourceFile::new("feedback.ron", bundled::FEEDBACK), &dm, l)
                .unwrap();
        let cas_config = CasConfig::load(&SourceFile::new("cas.ron", bundled::CAS), l).unwrap();
        let truth =
            HumanTruth::load(&SourceFile::new("human.ron", bundled::HUMAN), &dm, l).unwrap();
        BundledCampus {
            dm,
            levels,
            rules,
            feedback,
            cas_config,
            truth,
        }
    }

    /// κ₀ over the campus.
    pub fn kappa(&self) -> AutonomyProfile {
        self.rules.profile(&self.dm, &self.levels.levels)
    }

    /// λ = `p` everywhere.
    pub fn uniform_lambda(&self, p: f64) -> FeedbackProfile {
        FeedbackProfile::from_fn(&self.dm, &self.levels.levels, |_, _, _| p).unwrap()
    }

    /// The world the agent runs in (and a CAS is composed in, with κ and λ).
    pub fn world(&self) -> World<'_> {
        World {
            domain: &self.dm,
            levels: &self.levels.levels,
            autonomy_cost: &self.levels.autonomy_cost,
            human_cost: &self.feedback.human_cost,
            human_transition: &self.feedback.human_transition,
            cas_config: &self.cas_config,
        }
    }
}
