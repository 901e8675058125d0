//! "Did you mean …?" for a misspelt bundled name or path (strsim's Jaro–Winkler similarity,
//! the measure clap uses for misspelt subcommands).

use std::path::{Path, PathBuf};

/// How similar a candidate must be to be suggested (clap's threshold for subcommands is 0.7;
/// a little stricter, as names here share long prefixes such as `campus-`).
const THRESHOLD: f64 = 0.8;

/// The candidate most similar to `word`, if one is similar enough (and not `word` itself).
pub fn closest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .into_iter()
        .filter(|c| *c != word)
        .map(|c| (strsim::jaro_winkler(word, c), c))
        .filter(|(score, _)| *score >= THRESHOLD)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, c)| c)
}

/// For a path that does not exist: the entry of its parent directory whose name is closest to
/// its file name (`domains/campsu` → `domains/campus`), keeping the entries `keep` accepts.
pub fn closest_sibling(path: &Path, keep: impl Fn(&Path) -> bool) -> Option<PathBuf> {
    let name = path.file_name()?.to_str()?;
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let entries: Vec<String> = std::fs::read_dir(parent)
        .ok()?
        .filter_map(Result::ok)
        .filter(|e| keep(&e.path()))
        .filter_map(|e| e.file_name().into_string().ok())
        .collect();
    let best = closest(name, entries.iter().map(String::as_str))?;
    Some(path.with_file_name(best))
}

/// ` (did you mean `X`?)` for a suggestion, empty without one.
pub fn did_you_mean(suggestion: Option<impl std::fmt::Display>) -> String {
    suggestion.map_or_else(String::new, |s| format!(" (did you mean `{s}`?)"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn close_names_are_suggested_and_far_ones_are_not() {
        let names = [
            "campus-single",
            "campus-random",
            "av-passing",
            "campus-sweep",
        ];
        assert_eq!(closest("campus-singel", names), Some("campus-single"));
        assert_eq!(closest("campus-randon", names), Some("campus-random"));
        assert_eq!(closest("av-pasing", names), Some("av-passing"));
        assert_eq!(closest("campsu", ["campus", "av-passing"]), Some("campus"));
        assert_eq!(closest("grid", names), None);
        assert_eq!(closest("campus-single", ["campus-single"]), None);
    }

    #[test]
    fn a_misspelt_path_is_matched_against_its_siblings() {
        let tmp = tempfile::tempdir().unwrap();
        std::fs::create_dir(tmp.path().join("campus")).unwrap();
        std::fs::write(tmp.path().join("campus.txt"), "").unwrap();
        let is_dir = |p: &Path| p.is_dir();
        assert_eq!(
            closest_sibling(&tmp.path().join("campsu"), is_dir),
            Some(tmp.path().join("campus"))
        );
        assert_eq!(closest_sibling(&tmp.path().join("zzz"), is_dir), None);
        assert_eq!(closest_sibling(&tmp.path().join("x/campsu"), is_dir), None);
        assert_eq!(did_you_mean(Some("campus")), " (did you mean `campus`?)");
        assert_eq!(did_you_mean(None::<&str>), "");
    }
}
