//! What every fuzz target checks: the loader does not panic, and when it fails, every problem
//! it reports names one of the input files and a line (1-based) in it.
//!
//! The RON targets feed the input as one file of a domain directory whose other five files are
//! the bundled ones, through [`DomainBundle::from_sources`], the string-level entry behind
//! `DomainBundle::load_dir`; so a file is checked against the files it depends on (κ rules
//! against the domain's features, `cas.ron` against the levels, …), as a user's would be.
//! The files nothing else depends on (`kappa.ron`, `feedback.ron`, `human.ron`, `cas.ron`) go
//! straight to their owner's loader, with the bundled domains loaded once ([`loader`]): the same
//! code `from_sources` calls, a hundred times faster than re-parsing the map on every input.

use std::path::Path;
use std::sync::OnceLock;

use cas_autonomy::KappaRules;
use cas_compose::CasConfig;
use cas_feedback::{FeedbackConfig, HumanTruth};

use cas_domain::{FileError, SourceFile};
use cas_experiment::bundle::DOMAIN_FILES;
use cas_experiment::spec::{LoadedSpec, SpecError, SpecOrigin};
use cas_experiment::{BundleError, DomainBundle, Problem};
use cas_explicit::{ExplicitError, ExplicitMdp, FileNames};

/// The bundled domain whose other files accompany the fuzzed one.
#[derive(Clone, Copy, Debug)]
pub enum Companions {
    /// `domains/campus/`.
    Campus,
    /// `domains/av-passing/`.
    Av,
    /// `domains/examples/five-state/`, the toy generic domain.
    Generic,
}

impl Companions {
    fn texts(self) -> [&'static str; 6] {
        match self {
            Companions::Campus => {
                use cas_campus::bundled as b;
                [
                    b::DOMAIN,
                    b::LEVELS,
                    b::KAPPA,
                    b::FEEDBACK,
                    b::CAS,
                    b::HUMAN,
                ]
            }
            Companions::Av => {
                use cas_av::bundled as b;
                [
                    b::DOMAIN,
                    b::LEVELS,
                    b::KAPPA,
                    b::FEEDBACK,
                    b::CAS,
                    b::HUMAN,
                ]
            }
            Companions::Generic => {
                use cas_generic::bundled as b;
                [
                    b::DOMAIN,
                    b::LEVELS,
                    b::KAPPA,
                    b::FEEDBACK,
                    b::CAS,
                    b::HUMAN,
                ]
            }
        }
    }

    fn dir(self) -> &'static str {
        match self {
            Companions::Campus => "fuzz/campus",
            Companions::Av => "fuzz/av-passing",
            Companions::Generic => "fuzz/five-state",
        }
    }
}

/// Loads a domain directory whose file `file` (one of [`DOMAIN_FILES`]) is `data` and whose
/// other files are those of `companions`, and checks the outcome.
pub fn bundle_with(companions: Companions, file: &str, data: &[u8]) {
    // The loaders take text (`std::fs::read_to_string` rejects other bytes before they run).
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let dir = companions.dir();
    let sources: Vec<SourceFile> = DOMAIN_FILES
        .iter()
        .zip(companions.texts())
        .map(|(name, bundled)| {
            let body = if *name == file { text } else { bundled };
            SourceFile::new(format!("{dir}/{name}"), body)
        })
        .collect();
    match DomainBundle::from_sources(dir, &sources) {
        Ok(bundle) => {
            // A bundle that loaded must also yield κ₀ and λ̂ (what every episode asks first).
            let dm = bundle.base_model();
            let _ = bundle.kappa0(dm);
            bundle
                .estimator(dm)
                .expect("a loaded bundle builds its estimator");
        }
        Err(e) => check_bundle_error(&e, &sources),
    }
}

/// Both bundled domains, loaded once per process.
fn bundled() -> &'static [DomainBundle; 2] {
    static BUNDLES: OnceLock<[DomainBundle; 2]> = OnceLock::new();
    BUNDLES.get_or_init(|| {
        let campus = DomainBundle::bundled_campus().expect("the bundled campus loads");
        let av = DomainBundle::bundled_av().expect("the bundled AV domain loads");
        [campus, av]
    })
}

/// `data` as `file` (`kappa.ron`, `feedback.ron`, `human.ron` or `cas.ron`) of each bundled
/// domain, through that file's own loader; what loads is also evaluated as an episode would.
pub fn loader(file: &str, data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for bundle in bundled() {
        let name = format!("fuzz/{}/{file}", bundle.domain.kind());
        let src = SourceFile::new(name.clone(), text);
        let (dm, lv) = (bundle.base_model(), bundle.levels());
        let result = match file {
            "kappa.ron" => KappaRules::load(&src, dm, lv).map(|k| drop(k.profile(dm, lv))),
            "feedback.ron" => {
                let takeover = bundle.domain.takeover();
                let loaded = FeedbackConfig::load_with_takeover(&src, dm, lv, takeover.as_deref());
                loaded.map(|f| {
                    f.estimator(dm, lv)
                        .expect("a loaded feedback.ron builds its estimator");
                })
            }
            "human.ron" => HumanTruth::load(&src, dm, lv).map(|t| {
                t.profile(dm, lv).expect("a loaded human.ron gives λᴴ");
                t.kappa_profile(dm, lv)
                    .expect("a loaded human.ron gives κᴴ");
            }),
            "cas.ron" => CasConfig::load(&src, lv).map(drop),
            other => panic!("no direct loader for `{other}`"),
        };
        if let Err(errors) = result {
            assert!(!errors.is_empty(), "a loader failed without a problem");
            for e in &errors {
                check_file_error(e, std::iter::once(name.as_str()));
            }
        }
    }
}

fn check_bundle_error(e: &BundleError, sources: &[SourceFile]) {
    assert!(!e.problems.is_empty(), "a BundleError without problems");
    for p in &e.problems {
        match p {
            Problem::File(f) => check_file_error(f, sources.iter().map(SourceFile::name)),
            Problem::Io { .. } => panic!("from_sources reads no file, yet: {p}"),
        }
    }
}

/// `f` names one of `names` and a line, and renders as `file:line…`.
fn check_file_error<'a>(f: &FileError, mut names: impl Iterator<Item = &'a str>) {
    assert!(
        names.any(|n| n == f.file),
        "an error names a file that is not an input: {f}"
    );
    assert!(f.line >= 1, "an error without a line: {f}");
    let shown = f.to_string();
    let prefix = format!("{}:{}", f.file, f.line);
    assert!(
        shown.starts_with(&prefix),
        "`{shown}` does not start `{prefix}`"
    );
}

/// An experiment spec, parsed as a file in the repository's `domains/experiments/`, then its
/// domain loaded (relative paths resolve against the repository's `domains/`).
pub fn spec(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../domains/experiments/fuzz.ron");
    let name = path.display().to_string();
    let src = SourceFile::new(name.clone(), text);
    let loaded = LoadedSpec::parse(&src, SpecOrigin::File(path));
    // A sweep's variants are loaded too: they may name another κ₀ file or an ε.
    let result = loaded.and_then(|s| {
        s.load_domain()?;
        for v in s.spec.variant_names() {
            s.variant(v)?.load_domain()?;
        }
        Ok(())
    });
    match result {
        Ok(()) => {}
        Err(SpecError::Invalid(errors)) => {
            assert!(!errors.is_empty(), "SpecError::Invalid without errors");
            for f in &errors {
                check_file_error(f, std::iter::once(name.as_str()));
            }
        }
        // The spec may name any directory; a missing file there is reported by path, a
        // located problem in one by the loaders (checked like any domain file).
        Err(SpecError::Domain(e)) => {
            assert!(!e.problems.is_empty(), "a BundleError without problems");
            for p in &e.problems {
                match p {
                    Problem::File(f) => {
                        assert!(f.line >= 1, "an error without a line: {f}");
                        assert!(p.to_string().starts_with(&format!("{}:{}", f.file, f.line)));
                    }
                    Problem::Io { path, .. } => {
                        assert!(p.to_string().contains(&path.display().to_string()));
                    }
                }
            }
        }
        Err(e @ (SpecError::Unknown(..) | SpecError::NotBundled { .. })) => {
            panic!("a spec file cannot be unknown or bundled: {e}")
        }
        Err(e @ SpecError::NoVariant(_)) => {
            panic!("the spec's own variant names must resolve: {e}")
        }
    }
}

/// The explicit reader on `data` split at NUL bytes into `.tra`, `.lab` and `.trew` (without a
/// second part the bundled three-state `.lab`; without a third, no rewards).
pub fn explicit(data: &[u8]) {
    const LAB: &[u8] = b"#DECLARATION\ninit goal\n#END\n0 init\n2 goal\n";
    let mut parts = data.splitn(3, |&b| b == 0);
    let tra = parts.next().unwrap_or_default();
    let lab = parts.next().unwrap_or(LAB);
    let trew = parts.next();
    let names = FileNames::default();
    match ExplicitMdp::parse_bytes(tra, lab, trew, "goal", &names) {
        Ok(m) => {
            // What the parser accepted must meet the Ssp contract the solver relies on.
            let tol = cas_ssp::Tolerance { row_sum: 1e-5 };
            let defects = cas_ssp::check(&m, tol);
            assert!(defects.is_empty(), "accepted, yet {defects:?}");
        }
        Err(ExplicitError::Invalid {
            diagnostics,
            omitted,
        }) => {
            assert!(
                !diagnostics.is_empty(),
                "Invalid without diagnostics ({omitted} omitted)"
            );
            let files = [names.tra.as_str(), names.lab.as_str(), names.trew.as_str()];
            for d in &diagnostics {
                assert!(files.contains(&d.file.as_str()), "unknown file in {d}");
                assert!(d.line >= 1, "a diagnostic without a line: {d}");
                assert!(
                    d.to_string()
                        .starts_with(&format!("{}:{}: ", d.file, d.line))
                );
            }
        }
        Err(e) => panic!("parsing bytes cannot fail with I/O: {e}"),
    }
}
