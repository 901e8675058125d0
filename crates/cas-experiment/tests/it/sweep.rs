//! Parameter sweeps: one spec, one run directory per variant, a side-by-side table; and the
//! κ₀ / ε overrides they are built from.

use std::fs;
use std::path::Path;

use cas_domain::SourceFile;
use cas_experiment::{
    LoadedSpec, ProgressMode, RunError, RunMode, RunOptions, SpecError, SpecOrigin, run_sweep,
};

fn options(dir: &Path) -> RunOptions {
    RunOptions {
        quick: true,
        trials: Some(1),
        episodes: Some(2),
        out: Some(dir.to_path_buf()),
        progress: ProgressMode::Quiet,
        argv: vec!["test".into()],
        ..RunOptions::default()
    }
}

/// campus-sweep cut to two variants (paper and authors' κ₀), so the test stays short.
fn two_variant_sweep() -> LoadedSpec {
    let text = cas_experiment::spec::builtin("campus-sweep").unwrap();
    let start = text.find("    sweep: [").unwrap();
    let cut = format!(
        "{}    sweep: [\n        (name: \"paper-kappa\", set: []),\n        \
         (name: \"authors-kappa\", set: [Kappa(\"kappa-authors.ron\")]),\n    ],\n)\n",
        &text[..start]
    );
    LoadedSpec::parse(
        &SourceFile::new("campus-sweep.ron", cut),
        SpecOrigin::Builtin("campus-sweep".into()),
    )
    .unwrap()
}

fn invalid(text: String) -> String {
    match LoadedSpec::parse(
        &SourceFile::new("sweep.ron", text),
        SpecOrigin::File("sweep.ron".into()),
    ) {
        Err(SpecError::Invalid(es)) => es
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join("\n"),
        other => panic!("expected an invalid spec, got {other:?}"),
    }
}

#[test]
fn a_sweep_runs_each_variant_into_its_own_directory_and_tabulates_them() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("sweep");
    let loaded = two_variant_sweep();
    let sweep = run_sweep(&loaded, &options(&dir), None).unwrap();
    let names: Vec<&str> = sweep.runs.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["paper-kappa", "authors-kappa"]);
    assert_eq!(
        fs::read_to_string(dir.join("sweep.ron")).unwrap(),
        loaded.text
    );
    for name in names {
        let run = dir.join(name);
        let config = fs::read_to_string(run.join("config.ron")).unwrap();
        assert!(
            config.contains(&format!("name: \"campus-sweep-{name}\"")),
            "{config}"
        );
        assert!(
            !config.contains("sweep:"),
            "a variant's config has no sweep: {config}"
        );
        assert!(run.join("summary.md").exists());
    }
    // Each run copies the κ₀ file it used, under its own name.
    let authors = dir.join("authors-kappa");
    assert!(authors.join("inputs/domain/kappa-authors.ron").exists());
    assert!(!authors.join("inputs/domain/kappa.ron").exists());
    assert!(dir.join("paper-kappa/inputs/domain/kappa.ron").exists());
    let config = fs::read_to_string(authors.join("config.ron")).unwrap();
    assert!(config.contains("kappa: \"kappa-authors.ron\""), "{config}");

    let table = fs::read_to_string(dir.join("sweep.md")).unwrap();
    assert_eq!(table, sweep.table);
    let rows: Vec<&str> = table.lines().filter(|l| l.starts_with("| ")).collect();
    assert_eq!(rows.len(), 3, "{table}");
    assert!(
        rows[1].starts_with("| paper-kappa | `(the base spec)` | 1 | "),
        "{table}"
    );
    assert!(
        rows[2].starts_with("| authors-kappa | `Kappa(\"kappa-authors.ron\")` | 1 | "),
        "{table}"
    );
    // The two κ₀ give different models, so different level-optimality over all states.
    let lo_all = |row: &str| row.split(" | ").nth(3).unwrap().to_string();
    assert_ne!(lo_all(rows[1]), lo_all(rows[2]), "{table}");

    // A whole-sweep run refuses a non-empty directory; one variant with --force reruns only it.
    let again = run_sweep(&loaded, &options(&dir), None).unwrap_err();
    assert!(again.to_string().contains("already"), "{again}");
    let paper_summary = fs::read(dir.join("paper-kappa/summary.md")).unwrap();
    let one = run_sweep(
        &loaded,
        &RunOptions {
            force: true,
            ..options(&dir)
        },
        Some("authors-kappa"),
    )
    .unwrap();
    assert_eq!(one.runs.len(), 1);
    assert_eq!(
        fs::read(dir.join("paper-kappa/summary.md")).unwrap(),
        paper_summary
    );
    assert_eq!(fs::read_to_string(dir.join("sweep.md")).unwrap(), table);
}

#[test]
fn a_variant_equals_the_plain_spec_with_the_same_settings() {
    let tmp = tempfile::tempdir().unwrap();
    let loaded = two_variant_sweep();
    let sweep = run_sweep(
        &loaded,
        &options(&tmp.path().join("s")),
        Some("authors-kappa"),
    )
    .unwrap();
    // The same run as campus-single with --kappa kappa-authors.ron (names differ, numbers not).
    let plain = cas_experiment::run(
        &LoadedSpec::resolve("campus-single").unwrap(),
        &RunOptions {
            kappa: Some("kappa-authors.ron".into()),
            ..options(&tmp.path().join("p"))
        },
    )
    .unwrap();
    let csv = |dir: &Path| fs::read(dir.join("metrics/level_optimality.csv")).unwrap();
    assert_eq!(csv(&sweep.runs[0].1.run_dir), csv(&plain.run_dir));
}

#[test]
fn planning_a_sweep_prepares_every_variant_and_refuses_plain_run() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("plan");
    let loaded = two_variant_sweep();
    let planned = run_sweep(
        &loaded,
        &RunOptions {
            mode: RunMode::Plan,
            ..options(&dir)
        },
        None,
    )
    .unwrap();
    assert!(planned.table.is_empty());
    for v in ["paper-kappa", "authors-kappa"] {
        let manifest = fs::read_to_string(dir.join(v).join("manifest.json")).unwrap();
        assert!(manifest.contains("\"status\": \"planned\""), "{manifest}");
    }
    // `run` takes one spec: a sweep is refused with the way out in the message.
    let e = cas_experiment::run(&loaded, &options(&tmp.path().join("x"))).unwrap_err();
    assert!(matches!(e, RunError::Sweep(_)), "{e}");
    assert!(e.to_string().contains("--variant"), "{e}");
    let e = run_sweep(&loaded, &options(&dir), Some("nope")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "experiment `campus-sweep` has no sweep variant `nope` (it has: paper-kappa, \
         authors-kappa)"
    );
    let plain = LoadedSpec::resolve("campus-single").unwrap();
    let e = run_sweep(&plain, &options(&dir), None).unwrap_err();
    assert!(e.to_string().contains("has no sweep"), "{e}");
}

#[test]
fn bad_sweeps_are_located_at_the_variant() {
    let text = cas_experiment::spec::builtin("campus-sweep").unwrap();
    let e = invalid(text.replace(
        "(name: \"noisy-human\", set: [HumanEpsilon(0.2)])",
        "(name: \"noisy-human\", set: [Persistence(0.5)])",
    ));
    assert!(e.starts_with("sweep.ron:"), "{e}");
    assert!(
        e.contains(
            "sweep variant `noisy-human`: Persistence does not apply to the exploration Gated"
        ),
        "{e}"
    );
    let line_of = |needle: &str| text.lines().position(|l| l.contains(needle)).unwrap() + 1;
    assert!(
        e.starts_with(&format!("sweep.ron:{}:", line_of("\"noisy-human\""))),
        "{e}"
    );

    let e = invalid(text.replace("HumanEpsilon(0.2)", "HumanEpsilon(1.2)"));
    assert!(
        e.contains("sweep variant `noisy-human`: human_epsilon must be in [0, 1], got 1.2"),
        "{e}"
    );
    let e = invalid(text.replace("\"noisy-human\"", "\"noiseless-human\""));
    assert!(
        e.contains("sweep variant `noiseless-human` is named twice"),
        "{e}"
    );
    let e = invalid(text.replace("\"noisy-human\"", "\"noisy human\""));
    assert!(e.contains("name `noisy human` must be non-empty"), "{e}");
    let e = invalid(text.replace("Kappa(\"kappa-authors.ron\")]", "Kappa(\"../kappa.ron\")]"));
    assert!(
        e.contains("kappa `../kappa.ron` must be the name of a .ron file"),
        "{e}"
    );
    let e = invalid(text.replace("set: []", "set: [Epsilon(0.1)]"));
    assert!(e.starts_with("sweep.ron:") && e.contains("Epsilon"), "{e}");
}

#[test]
fn kappa_and_epsilon_overrides_are_checked() {
    let tmp = tempfile::tempdir().unwrap();
    let loaded = LoadedSpec::resolve("campus-single").unwrap();
    let fail = |edit: &dyn Fn(&mut RunOptions)| {
        let mut o = options(&tmp.path().join("r"));
        edit(&mut o);
        cas_experiment::run(&loaded, &o).unwrap_err().to_string()
    };
    let e = fail(&|o| o.kappa = Some("kappa-nope.ron".into()));
    assert!(e.contains("domains/campus/kappa-nope.ron"), "{e}");
    assert!(e.contains("not a bundled file (bundled: domain.ron"), "{e}");
    let e = fail(&|o| o.kappa = Some("/etc/passwd".into()));
    assert!(
        e.contains(
            "after the command-line overrides: kappa `/etc/passwd` must be the name of a .ron file"
        ),
        "{e}"
    );
    let e = fail(&|o| o.human_epsilon = Some(-0.5));
    assert!(
        e.contains("after the command-line overrides: human_epsilon must be in [0, 1], got -0.5"),
        "{e}"
    );
    assert!(
        !tmp.path().join("r").exists(),
        "nothing is written for a refused override"
    );
}

#[test]
fn a_spec_file_with_an_alternative_kappa_reads_it_from_the_domain_directory() {
    let tmp = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../domains");
    let spec = tmp.path().join("experiments/mine.ron");
    fs::create_dir_all(spec.parent().unwrap()).unwrap();
    let domain = tmp.path().join("campus");
    fs::create_dir_all(&domain).unwrap();
    for entry in fs::read_dir(root.join("campus")).unwrap() {
        let path = entry.unwrap().path();
        fs::copy(&path, domain.join(path.file_name().unwrap())).unwrap();
    }
    fs::remove_file(domain.join("kappa-authors.ron")).unwrap();
    let text = fs::read_to_string(root.join("experiments/campus-single.ron"))
        .unwrap()
        .replace("kappa: \"kappa.ron\"", "kappa: \"kappa-authors.ron\"");
    fs::write(&spec, text).unwrap();
    let loaded = LoadedSpec::resolve(spec.to_str().unwrap()).unwrap();
    let e = loaded.load_domain().unwrap_err().to_string();
    assert!(e.starts_with("cannot read "), "{e}");
    assert!(e.contains("/campus/kappa-authors.ron: "), "{e}");
}
