//! Every RON file in the repository, and every RON example in the docs, through its real loader.
//!
//! * [`every_ron_file_in_the_repository_loads`]: each `*.ron` file (outside `target/`, `.git/`, `tests/corpus/`
//!   and `results/`) is either part of a domain directory (loaded with
//!   `cas_experiment::DomainBundle::load_dir`) or an experiment spec in `domains/experiments/`
//!   or a domain directory's `experiment.ron` (as `cas new` writes; loaded with
//!   `cas_experiment::LoadedSpec::resolve`, then its domain). Any other `.ron`
//!   file fails the test: a new kind of file must be given a loader here on purpose. The
//!   example downstream kind `lift` (`examples/downstream-kind/`) is registered first, as its
//!   binary does, so its domain directory loads too.
//! * [`every_ron_example_in_the_docs_parses`]: each ```` ```ron ```` block of `docs/*.md` and
//!   `crates/*/README.md` is loaded with the schema its first comment line or nearest
//!   preceding heading names (`levels.ron`, `kappa.ron`, …), against the bundled campus.
//!   Blocks whose kind cannot be told are only checked to be RON at all.

use std::collections::BTreeSet;
use std::fmt;
use std::fs;
use std::path::{Path, PathBuf};

use cas_autonomy::{KappaRules, Levels, LevelsConfig};
use cas_av::AvPassing;
use cas_campus::Campus;
use cas_compose::CasConfig;
use cas_domain::{DomainModel, FileError, SourceFile};
use cas_experiment::bundle::DOMAIN_FILES;
use cas_experiment::{DomainBundle, LoadedSpec, SpecOrigin};
use cas_feedback::{FeedbackConfig, HumanTruth};
use cas_generic::Generic;

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ sits in the workspace root")
        .to_path_buf()
}

/// `path` relative to the workspace root, for messages.
fn rel(root: &Path, path: &Path) -> String {
    path.strip_prefix(root)
        .unwrap_or(path)
        .display()
        .to_string()
}

/// Directories, relative to the root, that are not entered: build output, history, run outputs
/// (copies of inputs), and `tests/corpus/`, which holds malformed inputs on purpose
/// (`corpus.rs` checks that each of them fails).
const SKIPPED: [&str; 4] = ["target", ".git", "results", "tests/corpus"];

/// Every file under `root` whose name ends in `.ron`, sorted; `SKIPPED` directories are not
/// entered.
fn ron_files(root: &Path) -> Vec<PathBuf> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in fs::read_dir(dir).unwrap_or_else(|e| panic!("read {}: {e}", dir.display())) {
            let path = entry.expect("directory entry").path();
            if path.is_dir() {
                let skipped = path
                    .strip_prefix(root)
                    .is_ok_and(|rel| SKIPPED.iter().any(|s| rel == Path::new(s)));
                if !skipped {
                    walk(root, &path, out);
                }
            } else if path.extension().is_some_and(|e| e == "ron") {
                out.push(path);
            }
        }
    }
    let mut out = Vec::new();
    walk(root, root, &mut out);
    out.sort();
    out
}

/// Registers the example downstream kind `lift` (once per process), so its domain directory
/// under `examples/` loads as its binary `cas-lift` loads it.
fn register_example_kinds() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        cas_experiment::domain::register(cas_example_downstream::KIND)
            .expect("the example kind registers");
    });
}

#[test]
fn every_ron_file_in_the_repository_loads() {
    register_example_kinds();
    let root = workspace_root();
    let files = ron_files(&root);
    let experiments = root.join("domains").join("experiments");

    // Rule 1: a directory holding `domain.ron` is a domain directory; its six files are loaded
    // together. Rule 2: a file directly in domains/experiments/ is an experiment spec, and so
    // is a domain directory's `experiment.ron` (the spec it carries, as `cas new` writes one).
    let domain_dirs: BTreeSet<PathBuf> = files
        .iter()
        .filter(|p| p.file_name().is_some_and(|n| n == "domain.ron"))
        .filter_map(|p| p.parent().map(Path::to_path_buf))
        .collect();
    let specs: Vec<&PathBuf> = files
        .iter()
        .filter(|p| {
            p.parent() == Some(experiments.as_path())
                || (p.file_name().is_some_and(|n| n == "experiment.ron")
                    && p.parent().is_some_and(|d| domain_dirs.contains(d)))
        })
        .collect();

    let mut failures = Vec::new();
    let mut covered: BTreeSet<PathBuf> = BTreeSet::new();
    for dir in &domain_dirs {
        covered.extend(DOMAIN_FILES.iter().map(|name| dir.join(name)));
        if let Err(e) = DomainBundle::load_dir(dir) {
            failures.push(format!("domain directory {}:\n{e}", rel(&root, dir)));
        }
        // Rule 3: another `kappa-*.ron` of a domain directory is an alternative κ₀, loaded
        // with the directory's other five files.
        for alt in files.iter().filter(|p| {
            p.parent() == Some(dir.as_path())
                && p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with("kappa-"))
        }) {
            covered.insert(alt.clone());
            let name = alt
                .file_name()
                .and_then(|n| n.to_str())
                .expect("UTF-8 name");
            if let Err(e) = DomainBundle::load_dir_with(dir, name) {
                failures.push(format!("alternative κ₀ {}:\n{e}", rel(&root, alt)));
            }
        }
    }
    for spec in &specs {
        if !covered.insert((*spec).clone()) {
            failures.push(format!(
                "{} is both a domain file and an experiment spec",
                rel(&root, spec)
            ));
            continue;
        }
        let path = spec.to_str().expect("UTF-8 path");
        // A sweep's variants may name other files (a κ₀, an ε): each is loaded as it is run.
        let loaded = LoadedSpec::resolve(path).and_then(|s| {
            s.load_domain()?;
            for v in s.spec.variant_names() {
                s.variant(v)?.load_domain()?;
            }
            Ok(s)
        });
        match loaded {
            Ok(s) => assert_eq!(s.origin, SpecOrigin::File((*spec).clone())),
            Err(e) => failures.push(format!("experiment spec {}:\n{e}", rel(&root, spec))),
        }
    }
    for file in &files {
        if !covered.contains(file) {
            failures.push(format!(
                "{}: a .ron file that is neither part of a domain directory nor an experiment \
                 spec (in domains/experiments/, or a domain directory's experiment.ron); give \
                 it a loader in tests/it/ron_files.rs",
                rel(&root, file)
            ));
        }
    }

    assert!(
        failures.is_empty(),
        "{} problem(s):\n\n{}",
        failures.len(),
        failures.join("\n\n")
    );
    assert!(
        domain_dirs.len() >= 3,
        "expected at least 3 domain directories (campus, av-passing, examples/five-state), found {:?}",
        domain_dirs
    );
    assert!(
        specs.len() >= 3,
        "expected at least 3 experiment specs, found {specs:?}"
    );
}

/// The schema of a doc example, named by the file it shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Domain,
    Levels,
    Kappa,
    Feedback,
    Cas,
    Human,
    Spec,
}

/// The kind of file `text` (a heading or a comment line) names: a word ending in `.ron`,
/// either one of the six domain files or a path under `experiments/`.
fn kind_named_in(text: &str) -> Option<Kind> {
    text.split(|c: char| c.is_whitespace() || matches!(c, '`' | '(' | ')' | ',' | ':' | '"'))
        .filter(|w| w.ends_with(".ron"))
        .find_map(|word| {
            let file = word.rsplit('/').next().unwrap_or(word);
            match file {
                "domain.ron" => Some(Kind::Domain),
                "levels.ron" => Some(Kind::Levels),
                "kappa.ron" => Some(Kind::Kappa),
                "feedback.ron" => Some(Kind::Feedback),
                "cas.ron" => Some(Kind::Cas),
                "human.ron" => Some(Kind::Human),
                _ if word.contains("experiments/") => Some(Kind::Spec),
                _ => None,
            }
        })
}

/// One ```` ```ron ```` block of a markdown file.
struct Block {
    /// The markdown file, relative to the root.
    file: String,
    /// The 1-based line of the opening fence.
    fence_line: usize,
    /// The nearest preceding heading (`""` if none).
    heading: String,
    /// The block's lines, without the fences.
    text: String,
}

impl Block {
    /// The kind its first comment line names, or else its heading.
    fn kind(&self) -> Option<Kind> {
        let first = self
            .text
            .lines()
            .find(|l| !l.trim().is_empty())
            .unwrap_or("");
        let comment = first
            .trim_start()
            .strip_prefix("//")
            .and_then(kind_named_in);
        comment.or_else(|| kind_named_in(&self.heading))
    }

    /// The block as a source file named by the markdown file, padded with blank lines so every
    /// error's line is the line in the markdown file.
    fn source(&self) -> SourceFile {
        let padding = "\n".repeat(self.fence_line);
        SourceFile::new(self.file.clone(), format!("{padding}{}", self.text))
    }
}

impl fmt::Display for Block {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{} (under `{}`)",
            self.file, self.fence_line, self.heading
        )
    }
}

/// Every ```` ```ron ```` block of `path`, with its nearest preceding heading. Lines inside
/// any fence are never taken for headings.
fn ron_blocks(root: &Path, path: &Path) -> Vec<Block> {
    let markdown =
        fs::read_to_string(path).unwrap_or_else(|e| panic!("read {}: {e}", path.display()));
    let mut blocks = Vec::new();
    let mut heading = String::new();
    // The open fence: (is it ```ron, its 1-based line, the lines so far).
    let mut open: Option<(bool, usize, Vec<&str>)> = None;
    for (i, line) in markdown.lines().enumerate() {
        let trimmed = line.trim_start();
        match &mut open {
            None if trimmed.starts_with("```") => {
                let info = trimmed.trim_start_matches('`').trim();
                let is_ron = info.split([' ', ',', '{']).next() == Some("ron");
                open = Some((is_ron, i + 1, Vec::new()));
            }
            None if trimmed.starts_with('#') => {
                heading = trimmed.trim_start_matches('#').trim().to_string();
            }
            None => {}
            Some((is_ron, fence_line, lines)) => {
                if trimmed.starts_with("```") {
                    if *is_ron {
                        blocks.push(Block {
                            file: rel(root, path),
                            fence_line: *fence_line,
                            heading: heading.clone(),
                            text: lines.join("\n"),
                        });
                    }
                    open = None;
                } else {
                    lines.push(line);
                }
            }
        }
    }
    assert!(
        open.is_none(),
        "{}: a code fence is never closed",
        rel(root, path)
    );
    blocks
}

/// The markdown files whose RON examples are checked: docs/*.md and crates/*/README.md.
fn documentation(root: &Path) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = fs::read_dir(root.join("docs"))
        .expect("docs/")
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    for entry in fs::read_dir(root.join("crates")).expect("crates/") {
        let readme = entry.expect("directory entry").path().join("README.md");
        if readme.is_file() {
            out.push(readme);
        }
    }
    out.sort();
    out
}

/// What the doc examples are checked against: the bundled campus and its levels.
struct Context {
    model: DomainModel,
    levels: Levels,
}

impl Context {
    fn bundled_campus() -> Context {
        let campus = Campus::bundled().expect("bundled campus");
        let levels = LevelsConfig::load(&SourceFile::new(
            "domains/campus/levels.ron",
            cas_campus::bundled::LEVELS,
        ))
        .expect("bundled campus levels");
        Context {
            model: campus.model().clone(),
            levels: levels.levels,
        }
    }

    /// Loads `src` with the real loader of `kind`; the error as text.
    fn load(&self, kind: Kind, src: &SourceFile, md: &Path) -> Result<(), String> {
        let (dm, lv) = (&self.model, &self.levels);
        let s = |e: &dyn fmt::Display| e.to_string();
        // The file loaders report every problem, one per line.
        let all = |es: Vec<FileError>| {
            es.iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join("\n")
        };
        match kind {
            Kind::Levels => LevelsConfig::load(src).map(drop).map_err(all),
            Kind::Kappa => KappaRules::load(src, dm, lv).map(drop).map_err(all),
            Kind::Feedback => FeedbackConfig::load(src, dm, lv).map(drop).map_err(all),
            Kind::Cas => CasConfig::load(src, lv).map(drop).map_err(all),
            Kind::Human => HumanTruth::load(src, dm, lv).map(drop).map_err(all),
            Kind::Domain => {
                // By the fields each kind requires: a campus file has a `map`, an AV file
                // `locations`, a generic file `states`, the example downstream kind `lift`
                // (docs/own-kind.md) `floors`.
                let value: ron::Value = ron::from_str(src.text()).map_err(|e| s(&e))?;
                let has = |field: &str| match &value {
                    ron::Value::Map(m) => m
                        .iter()
                        .any(|(k, _)| matches!(k, ron::Value::String(n) if n == field)),
                    _ => false,
                };
                if has("map") {
                    Campus::from_sources(src).map(drop).map_err(|e| s(&e))
                } else if has("locations") {
                    AvPassing::from_sources(src).map(drop).map_err(|e| s(&e))
                } else if has("states") {
                    Generic::from_sources(src).map(drop).map_err(|e| s(&e))
                } else if has("floors") {
                    cas_example_downstream::Lift::from_source(src)
                        .map(drop)
                        .map_err(all)
                } else {
                    Err(
                        "a domain.ron example with none of `map`, `locations`, `states`, `floors`"
                            .into(),
                    )
                }
            }
            Kind::Spec => LoadedSpec::parse(src, SpecOrigin::File(md.to_path_buf()))
                .map(drop)
                .map_err(|e| s(&e)),
        }
    }
}

#[test]
fn every_ron_example_in_the_docs_parses() {
    let root = workspace_root();
    let context = Context::bundled_campus();
    let mut failures = Vec::new();
    let mut schema_checked = Vec::new();
    let mut syntax_only = Vec::new();
    for md in documentation(&root) {
        for block in ron_blocks(&root, &md) {
            let src = block.source();
            match block.kind() {
                Some(kind) => match context.load(kind, &src, &md) {
                    Ok(()) => schema_checked.push(format!("{block}: {kind:?}")),
                    Err(e) => failures.push(format!("{block}, loaded as {kind:?}:\n{e}")),
                },
                None => match ron::from_str::<ron::Value>(src.text()) {
                    Ok(_) => syntax_only.push(block.to_string()),
                    Err(e) => failures.push(format!("{block}, not even RON: {e}")),
                },
            }
        }
    }
    // Shown with --no-capture: which blocks had their schema checked, which only their syntax.
    println!(
        "schema-checked RON examples:\n  {}",
        schema_checked.join("\n  ")
    );
    println!(
        "syntax-only RON examples (kind unknown):\n  {}",
        syntax_only.join("\n  ")
    );

    assert!(
        failures.is_empty(),
        "{} doc example(s) do not load:\n\n{}",
        failures.len(),
        failures.join("\n\n")
    );
    // The blocks whose kind cannot be told (`file.md:line (under `heading`)`); a new
    // syntax-only block must be listed here on purpose, or given a heading or first comment
    // line naming its file.
    let expected_syntax_only: [&str; 0] = [];
    assert_eq!(
        syntax_only, expected_syntax_only,
        "RON examples only syntax-checked (give them a heading or a first `// <file>.ron` \
         comment line naming their file, or list them here)"
    );
    assert!(
        schema_checked.len() >= 5,
        "expected at least 5 schema-checked RON examples, found {}: {schema_checked:?}",
        schema_checked.len()
    );
}
