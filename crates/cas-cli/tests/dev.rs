//! `cas dev …`: the steps `cargo xtask bench-peers` and `cargo xtask scale-campus` run in the
//! release binary.

use std::process::Output;

mod common;
use common::{cas_in, ok, root};

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn write_instance_writes_the_explicit_files_and_reports_them() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("inst");
    let args = [
        "dev",
        "write-instance",
        "--model",
        "random",
        "--states",
        "50",
        "--seed",
        "3",
        "--name",
        "random-50",
        "--out",
        out.to_str().unwrap(),
    ];
    let v = json(&cas_in(tmp.path(), &args));
    assert_eq!(v["reused"], false);
    assert_eq!(v["n_states"], 50);
    assert!(v["n_transitions"].as_u64().unwrap() >= v["n_choices"].as_u64().unwrap());
    let tra = out.join("random-50.tra");
    assert_eq!(v["tra"], tra.to_str().unwrap());
    let text = std::fs::read_to_string(&tra).unwrap();
    // `mdp`, then one line per transition.
    assert_eq!(
        text.lines().count() as u64 - 1,
        v["n_transitions"].as_u64().unwrap()
    );
    // The same seed gives the same bytes; --reuse leaves existing files alone.
    std::fs::remove_file(&tra).unwrap();
    json(&cas_in(tmp.path(), &args));
    assert_eq!(std::fs::read_to_string(&tra).unwrap(), text);
    std::fs::write(&tra, "kept").unwrap();
    let mut reuse = args.to_vec();
    reuse.push("--reuse");
    let v = json(&cas_in(tmp.path(), &reuse));
    assert_eq!(v["reused"], true);
    assert_eq!(v["initial"], 0);
    assert_eq!(std::fs::read_to_string(&tra).unwrap(), "kept");
}

#[test]
fn write_instance_refuses_bad_arguments_with_a_message() {
    let tmp = tempfile::tempdir().unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec!["dev", "write-instance", "--out", "x"];
        args.extend(extra);
        let o = cas_in(tmp.path(), &args);
        assert_eq!(o.status.code(), Some(1));
        String::from_utf8(o.stderr).unwrap()
    };
    let e = run(&["--model", "random", "--states", "1", "--name", "r"]);
    assert_eq!(
        e,
        "error: --states must be at least 2 for a random MDP (a start and a goal)\n"
    );
    let e = run(&["--model", "grid", "--states", "9", "--name", "a/b"]);
    assert_eq!(e, "error: --name \"a/b\" must be a plain file stem\n");
    assert!(!tmp.path().join("x").exists());
}

#[test]
fn scale_campus_writes_a_domain_directory_that_loads() {
    let tmp = tempfile::tempdir().unwrap();
    let o = cas_in(
        tmp.path(),
        &["dev", "scale-campus", "--factor", "2", "--out", "x2"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert!(stdout.starts_with("x2: 1 × 2 tiles, "), "{stdout}");
    for f in ["domain.ron", "kappa.ron", "human.ron", "experiment.ron"] {
        assert!(tmp.path().join("x2").join(f).is_file(), "{f}");
    }
    let o = cas_in(tmp.path(), &["inspect", "x2"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = cas_in(
        tmp.path(),
        &["dev", "scale-campus", "--factor", "0", "--out", "x0"],
    );
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        String::from_utf8(o.stderr).unwrap(),
        "error: --factor must be at least 1\n"
    );
}

#[test]
fn the_cli_reference_in_docs_is_the_one_the_commands_define() {
    let generated = ok(&["dev", "cli-reference"]);
    let path = root().join("docs/cli.md");
    let file = std::fs::read_to_string(&path).unwrap();
    assert!(
        file == generated,
        "{} is out of date: regenerate it with \
         `cargo run -p cas-cli -- dev cli-reference > docs/cli.md`",
        path.display()
    );
    // Every command `cas --help` lists has its section, and the hidden ones none.
    for name in [
        "solve",
        "experiment",
        "aggregate",
        "plot",
        "operate",
        "list",
        "new",
    ] {
        assert!(file.contains(&format!("\n## cas {name}\n")), "{name}");
    }
    assert!(!file.contains("## cas dev"));
}
