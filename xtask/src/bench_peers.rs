//! `cargo xtask bench-peers`: our `cas solve` against Storm on the same explicit files.
//!
//! 1. Makes sure a Python virtualenv with stormpy exists under `target/storm-venv`.
//! 2. Builds `cas` in release, which generates the instances (square grid worlds, random MDPs)
//!    and writes them with `cas-explicit` under `OUT/instances/` (`cas dev write-instance`),
//!    then runs `cas solve` once per method (heavy lifting happens in that binary, never in
//!    this dev-profile xtask, which depends on no workspace crate).
//! 4. Runs `scripts/storm/solve.py` once per instance: the model is built once and checked with
//!    each Storm method.
//! 5. Compares all state values against Storm's reference method and writes `OUT/report.md`,
//!    `OUT/bench-peers.csv` (ours vs Storm) and `OUT/storm.csv` (Storm alone).

mod ours;
mod report;
mod storm;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use anyhow::{Context, Result, bail};
use serde_json::Value;

use crate::cas::workspace_root;

pub use report::Outcome;

/// Options of `cargo xtask bench-peers`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Requested state counts of the grid-world instances (`GridWorld::square(n)`).
    #[arg(long, value_delimiter = ',', default_value = "10000,100000,1000000")]
    sizes: Vec<usize>,
    /// State counts of the random-MDP instances (`RandomMdp::generate(n, 4, 4, seed)`).
    #[arg(long, value_delimiter = ',', default_value = "10000,100000")]
    random_sizes: Vec<usize>,
    /// No random-MDP instances.
    #[arg(long)]
    no_random: bool,
    /// Seed of the random MDPs.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Absolute precision for every solver (passed verbatim to `cas` and to Storm, where it is
    /// converted exactly from decimal to a rational).
    #[arg(long, default_value = "1e-6")]
    precision: String,
    /// Where the instances, values and reports go (relative paths are relative to the workspace
    /// root).
    #[arg(long, default_value = "target/bench-peers")]
    out: PathBuf,
    /// Our methods, as `cas solve --method` names.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "interval-iteration,value-iteration,gauss-seidel,policy-iteration"
    )]
    methods: Vec<String>,
    /// Storm's min-max methods (stormpy `MinMaxMethod` names). INTERVAL_ITERATION, if listed,
    /// is the reference for value differences; otherwise the last method listed.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "VALUE_ITERATION,TOPOLOGICAL,INTERVAL_ITERATION"
    )]
    storm_methods: Vec<String>,
    /// Only run Storm, not `cas solve` (`cas` is still built: it writes the instances).
    #[arg(long)]
    storm_only: bool,
    /// Reuse instance files that already exist instead of writing them again.
    #[arg(long)]
    reuse_instances: bool,
}

/// One generated instance on disk.
#[derive(Clone, Debug)]
pub struct Instance {
    /// `grid-10000`, `random-100000`, …
    pub name: String,
    /// The transitions file.
    pub tra: PathBuf,
    /// The labels file.
    pub lab: PathBuf,
    /// The transition rewards file.
    pub trew: PathBuf,
    /// The initial state.
    pub initial: usize,
}

/// Runs the benchmark.
pub fn run(args: Args) -> Result<()> {
    let precision: f64 = args
        .precision
        .parse()
        .with_context(|| format!("--precision {} is not a number", args.precision))?;
    if !(precision > 0.0 && precision.is_finite()) {
        bail!("--precision must be positive and finite");
    }
    if args.storm_methods.is_empty() {
        bail!("--storm-methods must name at least one Storm method");
    }
    let root = workspace_root();
    let out = if args.out.is_absolute() {
        args.out.clone()
    } else {
        root.join(&args.out)
    };
    let inst_dir = out.join("instances");
    let values_dir = out.join("values");
    std::fs::create_dir_all(&inst_dir)
        .and_then(|()| std::fs::create_dir_all(&values_dir))
        .with_context(|| format!("creating {}", out.display()))?;

    let python = storm::ensure_venv(&root)?;
    eprintln!("== building cas");
    let cas_bin = crate::cas::build(&root, &["lu"])?;
    let cas = (!args.storm_only).then_some(&cas_bin);

    let mut models: Vec<(&str, usize)> = args.sizes.iter().map(|&n| ("grid", n)).collect();
    if !args.no_random {
        models.extend(args.random_sizes.iter().map(|&n| ("random", n)));
    }

    let mut outcomes = Vec::new();
    for &(model, n) in &models {
        let name = format!("{model}-{n}");
        let instance = write_instance(
            &cas_bin,
            &name,
            &[
                "--model",
                model,
                "--states",
                &n.to_string(),
                "--seed",
                &args.seed.to_string(),
            ],
            &inst_dir,
            args.reuse_instances,
        )?;
        eprintln!("== {name}: Storm ({})", args.storm_methods.join(", "));
        let storm_runs = storm::solve(
            &python,
            &root,
            &instance,
            &args.storm_methods,
            &args.precision,
            &values_dir,
        )?;
        for r in &storm_runs {
            eprintln!(
                "   Storm {:<20} build {:>8.3} s  solve {:>8.3} s  V(s0) = {}",
                r.method, r.build_seconds, r.solve_seconds, r.initial_value
            );
        }
        let mut ours_runs = Vec::new();
        if let Some(cas) = cas {
            for method in &args.methods {
                eprintln!("== {name}: cas solve --method {method}");
                let run = ours::solve(cas, &instance, method, &args.precision, &values_dir);
                match &run {
                    Ok(r) => eprintln!(
                        "   cas {:<22} build {:>8.3} s  solve {:>8.3} s  V(s0) = {}",
                        r.method, r.build_seconds, r.solve_seconds, r.initial_value
                    ),
                    Err(e) => eprintln!("   cas {method}: FAILED: {e:#}"),
                }
                ours_runs.push((method.clone(), run));
            }
        }
        outcomes.push(Outcome::new(instance, storm_runs, ours_runs)?);
    }

    let machine = report::machine();
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    let md = report::markdown(&outcomes, &machine, &command, &args.precision);
    report::write_file(&out.join("report.md"), &md)?;
    report::write_file(&out.join("bench-peers.csv"), &report::ours_csv(&outcomes))?;
    report::write_file(&out.join("storm.csv"), &report::storm_csv(&outcomes))?;
    println!("{md}");
    eprintln!(
        "wrote {}, {} and {}",
        out.join("report.md").display(),
        out.join("bench-peers.csv").display(),
        out.join("storm.csv").display()
    );
    let failed: Vec<String> = outcomes
        .iter()
        .flat_map(|o| {
            o.ours
                .iter()
                .filter(|r| r.result.is_err())
                .map(move |r| format!("{} {}", o.instance.name, r.method))
        })
        .collect();
    if !failed.is_empty() {
        bail!(
            "`cas solve` failed for: {} (Storm's numbers were still recorded)",
            failed.join(", ")
        );
    }
    Ok(())
}

/// Has `cas dev write-instance MODEL_ARGS… --name NAME --out DIR` write the instance
/// `DIR/NAME.{tra,lab,trew}` (or reuse the files) and reads its one-line JSON report.
fn write_instance(
    cas: &Path,
    name: &str,
    model_args: &[&str],
    dir: &Path,
    reuse: bool,
) -> Result<Instance> {
    let mut cmd = Command::new(cas);
    cmd.args(["dev", "write-instance"])
        .args(model_args)
        .arg("--name")
        .arg(name)
        .arg("--out")
        .arg(dir);
    if reuse {
        cmd.arg("--reuse");
    }
    let output = cmd
        .stderr(Stdio::inherit())
        .output()
        .with_context(|| format!("could not run {}", cas.display()))?;
    let stdout = String::from_utf8_lossy(&output.stdout);
    if !output.status.success() {
        bail!(
            "`cas dev write-instance` for {name} exited with {}",
            output.status
        );
    }
    parse_written(name, stdout.trim())
}

/// The [`Instance`] that `cas dev write-instance` reported (and says so on stderr).
fn parse_written(name: &str, text: &str) -> Result<Instance> {
    let v: Value = serde_json::from_str(text).with_context(|| {
        format!("`cas dev write-instance` did not print one JSON object (it printed {text:?})")
    })?;
    let int = |k: &str| {
        v[k].as_u64()
            .with_context(|| format!("`cas dev write-instance` output lacks integer `{k}`: {text}"))
    };
    let path = |k: &str| {
        v[k].as_str()
            .map(PathBuf::from)
            .with_context(|| format!("`cas dev write-instance` output lacks path `{k}`: {text}"))
    };
    let instance = Instance {
        name: name.to_owned(),
        tra: path("tra")?,
        lab: path("lab")?,
        trew: path("trew")?,
        initial: usize::try_from(int("initial")?).context("initial state out of range")?,
    };
    if v["reused"].as_bool() == Some(true) {
        eprintln!("== {name}: reusing {}", instance.tra.display());
    } else {
        eprintln!(
            "== {name}: wrote {} states, {} choices, {} transitions in {:.2} s",
            int("n_states")?,
            int("n_choices")?,
            int("n_transitions")?,
            report::json_number(&v, "seconds")?
        );
    }
    Ok(instance)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Storm on the checked example (`crates/cas-explicit/tests/data/m.*`) must give
    /// Rmin = [10/3, 4/3, 0]: this pins the `.trew` cost mapping and solve.py's settings.
    /// Ignored by default because it needs stormpy (it installs it into `target/storm-venv` if
    /// missing): `cargo test -p xtask -- --ignored`.
    #[test]
    #[ignore = "needs stormpy from PyPI (installed into target/storm-venv on first use)"]
    fn storm_gives_the_checked_values() {
        let root = workspace_root();
        let python = storm::ensure_venv(&root).unwrap();
        let data = root.join("crates/cas-explicit/tests/data");
        let out = std::env::temp_dir().join(format!("xtask-storm-{}", std::process::id()));
        std::fs::create_dir_all(&out).unwrap();
        let instance = Instance {
            name: "m".into(),
            tra: data.join("m.tra"),
            lab: data.join("m.lab"),
            trew: data.join("m.trew"),
            initial: 0,
        };
        let methods: Vec<String> = ["VALUE_ITERATION", "TOPOLOGICAL", "INTERVAL_ITERATION"]
            .map(String::from)
            .to_vec();
        let runs = storm::solve(&python, &root, &instance, &methods, "1e-9", &out).unwrap();
        assert_eq!(runs.len(), 3);
        for r in &runs {
            assert_eq!((r.n_states, r.n_choices, r.n_transitions), (3, 5, 7));
            let values = report::read_values(&r.values).unwrap();
            let exact = [10.0 / 3.0, 4.0 / 3.0, 0.0];
            for (v, e) in values.iter().zip(exact) {
                assert!((v - e).abs() < 1e-8, "{}: {values:?}", r.method);
            }
        }
        std::fs::remove_dir_all(&out).unwrap();
    }
}

#[cfg(test)]
mod pipeline_tests {
    use std::os::unix::fs::PermissionsExt;

    use super::ours::solve as cas_solve;
    use super::report::{markdown, ours_csv};
    use super::storm::StormRun;
    use super::*;

    /// Instances are written by a stand-in `cas dev write-instance` that checks the arguments
    /// and answers with the documented JSON; its paths and initial state become the instance.
    #[test]
    fn instances_come_from_cas_dev_write_instance() {
        let dir = std::env::temp_dir().join(format!("xtask-instance-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let cas = dir.join("cas");
        std::fs::write(
            &cas,
            "#!/bin/sh\n\
             [ \"$1 $2 $3 $4 $5 $6\" = 'dev write-instance --model grid --states 100' ] \
             && [ \"$9 ${10}\" = '--name grid-100' ] && [ \"${11}\" = --out ] \
             || { echo bad args: \"$@\" >&2; exit 2; }\n\
             [ \"${13}\" = --reuse ] && reused=true || reused=false\n\
             echo '{\"tra\": \"'\"${12}\"'/g.tra\", \"lab\": \"l.lab\", \"trew\": \"r.trew\", \
             \"initial\": 7, \"n_states\": 100, \"n_choices\": 400, \"n_transitions\": 900, \
             \"seconds\": 0.25, \"reused\": '$reused'}'\n",
        )
        .unwrap();
        std::fs::set_permissions(&cas, std::fs::Permissions::from_mode(0o755)).unwrap();
        let model = ["--model", "grid", "--states", "100", "--seed", "1"];
        for reuse in [false, true] {
            let i = write_instance(&cas, "grid-100", &model, &dir, reuse).unwrap();
            assert_eq!(i.tra, dir.join("g.tra"));
            assert_eq!(
                (i.lab.as_path(), i.trew.as_path()),
                (Path::new("l.lab"), Path::new("r.trew"))
            );
            assert_eq!((i.name.as_str(), i.initial), ("grid-100", 7));
        }
        let e = write_instance(&cas, "grid-100", &["--model", "random"], &dir, false).unwrap_err();
        assert!(e.to_string().contains("exited with"), "{e}");
        let e = parse_written("x", r#"{"tra": "a", "lab": "b", "trew": "c"}"#).unwrap_err();
        assert!(e.to_string().contains("lacks integer `initial`"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// The ours-half against a stand-in `cas` that prints the documented JSON and writes a
    /// values file: arguments, parsing, value differences and the report rows.
    #[test]
    fn a_cas_run_is_parsed_compared_and_reported() {
        let dir = std::env::temp_dir().join(format!("xtask-pipeline-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let cas = dir.join("cas");
        // Checks the argument order the xtask promises, then answers like `cas solve`.
        std::fs::write(
            &cas,
            "#!/bin/sh\n\
             [ \"$1\" = solve ] && [ \"$3\" = --labels ] && [ \"$5\" = --costs ] \
             && [ \"$7\" = --method ] && [ \"$9\" = --precision ] && [ \"${10}\" = 1e-6 ] \
             && [ \"${11}\" = --values-out ] || { echo bad args: \"$@\" >&2; exit 2; }\n\
             printf '3.3333335\\n1.3333334\\n0\\n' > \"${12}\"\n\
             echo '{\"initial_value\": 3.3333335, \"n_states\": 3, \"n_choices\": 4, \
             \"n_transitions\": 5, \"method\": \"'\"$8\"'\", \"iterations\": 17, \
             \"precision_bound\": 1e-6, \"build_seconds\": 0.5, \"solve_seconds\": 1.5}'\n",
        )
        .unwrap();
        std::fs::set_permissions(&cas, std::fs::Permissions::from_mode(0o755)).unwrap();
        let instance = Instance {
            name: "m".into(),
            tra: dir.join("m.tra"),
            lab: dir.join("m.lab"),
            trew: dir.join("m.trew"),
            initial: 0,
        };
        let run = cas_solve(&cas, &instance, "interval-iteration", "1e-6", &dir).unwrap();
        assert_eq!((run.iterations, run.n_states), (17, 3));
        assert_eq!((run.build_seconds, run.solve_seconds), (0.5, 1.5));
        let storm_values = dir.join("storm.txt");
        std::fs::write(&storm_values, "3.3333333\n1.3333333\n0.0\n").unwrap();
        let storm = |method: &str, solve_seconds: f64| StormRun {
            method: method.into(),
            n_states: 3,
            n_choices: 5,
            n_transitions: 7,
            build_seconds: 0.5,
            solve_seconds,
            initial_value: 3.3333333,
            values: storm_values.clone(),
        };
        let outcome = Outcome::new(
            instance,
            vec![
                storm("VALUE_ITERATION", 0.25),
                storm("INTERVAL_ITERATION", 1.0),
            ],
            vec![
                ("interval-iteration".into(), Ok(run)),
                (
                    "policy-iteration".into(),
                    Err(anyhow::anyhow!("no such method")),
                ),
            ],
        )
        .unwrap();
        let (_, d) = outcome.ours[0].result.as_ref().unwrap();
        assert!((d.max_abs - 2e-7).abs() < 1e-12 && (d.at_s0 - 2e-7).abs() < 1e-12);
        let md = markdown(
            std::slice::from_ref(&outcome),
            "test machine",
            "cmd",
            "1e-6",
        );
        // total 2.0 / (0.5 + 0.25) and solve 1.5 / 0.25 against Storm's fastest (VI).
        assert!(
            md.contains(
                "| m | 3 | interval-iteration | 0.500 | 1.500 | 2.000 | 17 | 1.0e-6 | \
                 VALUE_ITERATION (0.250) | 2.67 | 6.00 | 2.0e-7 | 2.0e-7 |"
            ),
            "{md}"
        );
        assert!(
            md.contains("| m | | policy-iteration | failed: no such method |"),
            "{md}"
        );
        let csv = ours_csv(std::slice::from_ref(&outcome));
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 3);
        let columns = lines[0].split(',').count();
        assert!(
            lines.iter().all(|l| l.split(',').count() == columns),
            "{csv}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
