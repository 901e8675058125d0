//! Our side: the release `cas` binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use anyhow::{Context, Result, bail};
use serde_json::Value;

use super::Instance;
use super::report::json_number;

/// One `cas solve` run.
#[derive(Clone, Debug)]
pub struct OursRun {
    /// The method as `cas` reports it.
    pub method: String,
    /// `cas`'s state count.
    pub n_states: u64,
    /// Main-loop iterations.
    pub iterations: u64,
    /// The proven error bound `cas` reports.
    pub precision_bound: f64,
    /// Reading and compiling the model.
    pub build_seconds: f64,
    /// Solving.
    pub solve_seconds: f64,
    /// V(s₀).
    pub initial_value: f64,
    /// All state values.
    pub values: PathBuf,
}

/// Runs `cas solve` on `instance` with `method`.
pub fn solve(
    cas: &Path,
    instance: &Instance,
    method: &str,
    precision: &str,
    values_dir: &Path,
) -> Result<OursRun> {
    let values = values_dir.join(format!("{}.cas.{method}.txt", instance.name));
    let output = Command::new(cas)
        .arg("solve")
        .arg(&instance.tra)
        .arg("--labels")
        .arg(&instance.lab)
        .arg("--costs")
        .arg(&instance.trew)
        .arg("--method")
        .arg(method)
        .arg("--precision")
        .arg(precision)
        .arg("--values-out")
        .arg(&values)
        .stderr(Stdio::inherit())
        .output()
        .with_context(|| format!("could not run {}", cas.display()))?;
    let stdout = String::from_utf8_lossy(&output.stdout);
    if !output.status.success() {
        bail!("`cas solve` exited with {}: {stdout}", output.status);
    }
    let text = stdout.trim();
    let v: Value = serde_json::from_str(text).with_context(|| {
        format!("`cas solve` did not print one JSON object (it printed {text:?})")
    })?;
    let int = |k: &str| {
        v[k].as_u64()
            .with_context(|| format!("`cas solve` output lacks integer `{k}`: {text}"))
    };
    if !values.exists() {
        bail!("`cas solve` did not write {}", values.display());
    }
    Ok(OursRun {
        method: v["method"].as_str().unwrap_or(method).to_owned(),
        n_states: int("n_states")?,
        iterations: int("iterations")?,
        precision_bound: json_number(&v, "precision_bound")?,
        build_seconds: json_number(&v, "build_seconds")?,
        solve_seconds: json_number(&v, "solve_seconds")?,
        initial_value: json_number(&v, "initial_value")?,
        values,
    })
}
