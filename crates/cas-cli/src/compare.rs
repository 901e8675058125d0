//! `cas compare RUN… --out DIR`: several run directories, or a sweep's variants, in one figure
//! and one table (`cas_report::compare`).

use std::path::{Path, PathBuf};

use anyhow::bail;
use cas_report::CompareRun;

/// Arguments of `cas compare`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Run directories with `metrics/` (as `cas experiment` or `cas aggregate` leave them). A
    /// sweep directory stands for each of its variants that has metrics, in the sweep's order.
    #[arg(required = true)]
    pub runs: Vec<PathBuf>,
    /// Where to write `compare.md` and `compare.{svg,png}` (created if needed).
    #[arg(long)]
    pub out: PathBuf,
    /// The name of each run in the legend and the table, in the order of RUN (default: the
    /// directory's last component; a sweep's variants are named by the variant). Give one per
    /// run, or none.
    #[arg(long = "label")]
    pub labels: Vec<String>,
    /// Print what was written as one JSON object instead of lines of text.
    #[arg(long)]
    pub json: bool,
}

/// The runs `paths` stand for, each with its default label.
fn expand(paths: &[PathBuf]) -> anyhow::Result<Vec<CompareRun>> {
    let mut runs = Vec::new();
    for path in paths {
        if let Some(sweep) = cas_experiment::sweep::sweep_of(path)? {
            let before = runs.len();
            for name in sweep.spec.variant_names() {
                let dir = cas_experiment::sweep::variant_dir(path, name);
                if dir.join(cas_report::METRICS_DIR).exists() {
                    runs.push(CompareRun {
                        label: name.to_string(),
                        dir,
                    });
                }
            }
            if runs.len() == before {
                bail!(
                    "{}: a sweep directory with no variant that has metrics/ yet (run `cas \
                     aggregate {}` first)",
                    path.display(),
                    path.display()
                );
            }
        } else {
            runs.push(CompareRun {
                label: default_label(path),
                dir: path.clone(),
            });
        }
    }
    Ok(runs)
}

/// The last component of `path` (its whole text when it has none, such as `.`).
fn default_label(path: &Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// Compares the runs and lists (or prints as JSON) the files written.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut runs = expand(&args.runs)?;
    if !args.labels.is_empty() {
        if args.labels.len() != runs.len() {
            bail!(
                "{} --label given for {} run{} (give one per run, or none)",
                args.labels.len(),
                runs.len(),
                if runs.len() == 1 { "" } else { "s" }
            );
        }
        for (run, label) in runs.iter_mut().zip(&args.labels) {
            run.label.clone_from(label);
        }
    }
    let out = cas_report::compare(&runs, &args.out)?;
    if args.json {
        let value = serde_json::json!({
            "runs": runs
                .iter()
                .map(|r| serde_json::json!({"label": r.label, "dir": r.dir}))
                .collect::<Vec<_>>(),
            "written": out.written,
        });
        println!("{value}");
    } else {
        for path in &out.written {
            println!("wrote {}", path.display());
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_is_named_by_its_last_component() {
        assert_eq!(
            default_label(Path::new("/tmp/runs/campus-single")),
            "campus-single"
        );
        assert_eq!(default_label(Path::new("runs/av/")), "av");
        assert_eq!(default_label(Path::new("/")), "/");
    }
}
