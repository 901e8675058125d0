//! The five rule and config loaders on systematically broken copies of the bundled campus
//! files: every one-character deletion, and every string literal renamed, must give a located
//! error or a successful load, never a panic (a panic fails the test).

use cas_autonomy::{KappaRules, LevelsConfig};
use cas_campus::{Campus, bundled};
use cas_compose::CasConfig;
use cas_domain::{FileError, SourceFile};
use cas_feedback::{FeedbackConfig, HumanTruth};

/// Each variant of `text` without its comment lines (mutating a comment changes nothing, and
/// keeps the test fast): one character deleted, or one string literal's contents replaced.
fn mutations(text: &str) -> Vec<String> {
    let text: String = text
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .map(|l| format!("{l}\n"))
        .collect();
    let text = text.as_str();
    let mut out: Vec<String> = text
        .char_indices()
        .map(|(i, c)| format!("{}{}", &text[..i], &text[i + c.len_utf8()..]))
        .collect();
    let quotes: Vec<usize> = text.match_indices('"').map(|(i, _)| i).collect();
    for pair in quotes.chunks_exact(2) {
        out.push(format!("{}\"zz{}", &text[..pair[0]], &text[pair[1]..]));
    }
    out
}

/// Every located problem names the file and a line.
fn check(kind: &str, result: Result<(), Vec<FileError>>) -> usize {
    match result {
        Ok(()) => 0,
        Err(errors) => {
            assert!(!errors.is_empty(), "{kind}: an error with no problem");
            for e in &errors {
                assert_eq!(e.file, kind, "{e}");
            }
            errors.len()
        }
    }
}

#[test]
fn broken_bundled_files_give_errors_not_panics() {
    let campus = Campus::bundled().expect("bundled campus");
    let dm = campus.model();
    let levels = LevelsConfig::load(&SourceFile::new("levels.ron", bundled::LEVELS))
        .expect("bundled levels")
        .levels;
    let mut reported = 0;
    for text in mutations(bundled::LEVELS) {
        let src = SourceFile::new("levels.ron", text);
        reported += check("levels.ron", LevelsConfig::load(&src).map(drop));
    }
    for text in mutations(bundled::KAPPA) {
        let src = SourceFile::new("kappa.ron", text);
        reported += check("kappa.ron", KappaRules::load(&src, dm, &levels).map(drop));
    }
    for text in mutations(bundled::FEEDBACK) {
        let src = SourceFile::new("feedback.ron", text);
        reported += check(
            "feedback.ron",
            FeedbackConfig::load(&src, dm, &levels).map(drop),
        );
    }
    for text in mutations(bundled::CAS) {
        let src = SourceFile::new("cas.ron", text);
        reported += check("cas.ron", CasConfig::load(&src, &levels).map(drop));
    }
    for text in mutations(bundled::HUMAN) {
        let src = SourceFile::new("human.ron", text);
        reported += check("human.ron", HumanTruth::load(&src, dm, &levels).map(drop));
    }
    // The mutations do break the files (most deletions are syntax errors).
    assert!(reported > 1000, "only {reported} problems reported");
}
