//! `domains/examples/five-state-storm` is `five-state` with its model read from a Storm/PRISM
//! explicit triple: the same domain model, and the same run.

use std::fs;
use std::path::{Path, PathBuf};

use cas_domain::{DomainModel, SourceFile, StateId};
use cas_experiment::{LoadedSpec, ProgressMode, RunOptions};
use cas_generic::Generic;

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ sits in the workspace root")
        .join("domains/examples")
}

fn load(dir: &str) -> Generic {
    let path = examples().join(dir).join("domain.ron");
    let text = fs::read_to_string(&path).unwrap();
    Generic::from_sources(&SourceFile::new(path.display().to_string(), text))
        .unwrap_or_else(|e| panic!("{dir}: {e}"))
}

/// Everything of a domain model but its name: states, features, actions, rows, costs, goals.
fn shape(dm: &DomainModel) -> String {
    use cas_domain::Ssp;
    let schema = dm.schema();
    let mut out = format!(
        "actions {:?}\nstart {}\ngoals {:?}\n",
        dm.action_names(),
        dm.initial_state(),
        dm.goals()
    );
    for f in 0..schema.len() {
        out += &format!(
            "feature {} {:?} hidden {}\n",
            schema.names()[f],
            schema.values(f),
            schema.is_hidden(f)
        );
    }
    for s in (0..dm.n_states()).map(StateId::new) {
        out += &format!("state {} {:?}\n", dm.state_name(s), dm.feature_codes(s));
        for r in dm.rows(s) {
            out += &format!(
                "  {} cost {:?} -> {:?}\n",
                dm.action_name(dm.row_action(r)),
                dm.row_cost(r),
                dm.row_successors(r)
            );
        }
    }
    out
}

#[test]
fn the_storm_triple_gives_the_inline_five_state_model_and_takeover() {
    let (inline, storm) = (load("five-state"), load("five-state-storm"));
    let (a, b) = (inline.model(), storm.model());
    assert_eq!(shape(a), shape(b));
    assert_eq!(
        (inline.starts(), inline.goals()),
        (storm.starts(), storm.goals())
    );
    for s in (0..a.n_states()).map(StateId::new) {
        for k in 0..a.n_actions() {
            let act = cas_domain::ActionId::new(k);
            assert_eq!(
                inline.takeover(s, act),
                storm.takeover(s, act),
                "τ({s}, {k})"
            );
        }
    }
}

#[test]
fn the_storm_example_runs_as_five_state_does() {
    let scratch = std::env::temp_dir().join(format!("cas-storm-example-{}", std::process::id()));
    let mut files = Vec::new();
    for dir in ["five-state", "five-state-storm"] {
        let spec = examples().join(dir).join("experiment.ron");
        let loaded = LoadedSpec::resolve(spec.to_str().unwrap()).unwrap();
        let out = scratch.join(dir);
        let options = RunOptions {
            quick: true,
            out: Some(out.clone()),
            force: true,
            progress: ProgressMode::Quiet,
            ..RunOptions::default()
        };
        cas_experiment::run(&loaded, &options).unwrap_or_else(|e| panic!("{dir}: {e}"));
        files.push(contents(&out.join("metrics")));
        files.push(contents(&out.join("trials")));
    }
    let _ = fs::remove_dir_all(&scratch);
    assert!(!files[0].is_empty());
    assert_eq!(files[0], files[2], "metrics/ differ");
    assert_eq!(files[1], files[3], "trials/ differ");
}

/// Every file under `dir` as (path relative to `dir`, bytes), sorted.
fn contents(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<(PathBuf, Vec<u8>)>) {
        for e in fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let rel = p.strip_prefix(root).unwrap().to_path_buf();
                out.push((rel, fs::read(&p).unwrap()));
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}
