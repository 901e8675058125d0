//! `cas inspect SOURCE`: the sizes of a domain's CAS and its κ₀.

use cas_experiment::Inspection;

/// Arguments of `cas inspect`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A domain directory (domain.ron, levels.ron, kappa.ron, feedback.ron, cas.ron,
    /// human.ron), or an experiment (a bundled name or a spec file) whose domain to inspect.
    pub source: String,
    /// Print one JSON object (kind, name, start, goals, levels with their modes, the CAS's
    /// sizes, the κ₀ histogram) instead of the text.
    #[arg(long)]
    pub json: bool,
}

/// `inspection` as one JSON object, its pairs as named fields.
fn to_json(inspection: &Inspection) -> serde_json::Value {
    let s = &inspection.sizes;
    serde_json::json!({
        "kind": inspection.kind,
        "name": inspection.name,
        "start": inspection.start,
        "goals": inspection.goals,
        "levels": inspection
            .levels
            .iter()
            .map(|(name, mode)| serde_json::json!({"name": name, "mode": mode}))
            .collect::<Vec<_>>(),
        "sizes": {
            "domain_states": s.n_domain_states,
            "domain_actions": s.n_domain_actions,
            "levels": s.n_levels,
            "cas_states": s.n_states,
            "rows": s.n_rows,
            "transitions": s.n_transitions,
        },
        "kappa0": inspection
            .kappa0
            .iter()
            .map(|(set, pairs)| serde_json::json!({"levels": set, "pairs": pairs}))
            .collect::<Vec<_>>(),
    })
}

/// Prints the sizes and the κ₀ histogram, as text or as JSON.
pub fn run(args: Args) -> anyhow::Result<()> {
    let bundle = cas_experiment::domain_of(&args.source)?;
    let inspection = cas_experiment::inspect(&bundle)?;
    if args.json {
        println!("{}", to_json(&inspection));
    } else {
        print!("{inspection}");
    }
    Ok(())
}
