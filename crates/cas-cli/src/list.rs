//! `cas list`: the bundled experiments and the registered domain kinds, one line each.

use cas_experiment::domain::kinds;
use cas_experiment::spec::BUILTIN;

/// Arguments of `cas list` (none).
#[derive(clap::Args, Debug)]
pub struct Args {}

/// The longest description shown, in characters (a longer one is cut at a word, with `…`).
const MAX_DESCRIPTION: usize = 100;

/// A bundled spec's description: the first sentence of the comment it opens with (every
/// bundled spec opens with one), cut to [`MAX_DESCRIPTION`] characters.
fn description(text: &str) -> String {
    let comment: Vec<&str> = text
        .lines()
        .map_while(|l| l.trim().strip_prefix("//"))
        .map(str::trim)
        .collect();
    let comment = comment.join(" ");
    let sentence = comment
        .find(". ")
        .map_or(comment.as_str(), |end| &comment[..=end]);
    if sentence.chars().count() <= MAX_DESCRIPTION {
        return sentence.to_string();
    }
    let mut cut: String = sentence.chars().take(MAX_DESCRIPTION).collect();
    if let Some(space) = cut.rfind(' ') {
        cut.truncate(space);
    }
    format!("{}…", cut.trim_end_matches([',', ';', ':']))
}

/// The text `cas list` prints.
pub fn listing() -> String {
    let mut out = String::from("Bundled experiments (cas experiment NAME, cas operate NAME):\n");
    let width = BUILTIN.iter().map(|(n, _)| n.len()).max().unwrap_or(0);
    for (name, text) in BUILTIN {
        out.push_str(&format!("  {name:<width$}  {}\n", description(text)));
    }
    out.push_str("\nDomain kinds (domain.ron's `kind`; cas new DIR --from KIND):\n");
    let kinds = kinds();
    let width = kinds.iter().map(|k| k.name.len()).max().unwrap_or(0);
    for k in &kinds {
        out.push_str(&format!("  {:<width$}  {}\n", k.name, k.description));
    }
    out
}

/// Prints the listing.
pub fn run(_: Args) -> anyhow::Result<()> {
    print!("{}", listing());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_description_is_the_first_sentence_cut_at_a_word() {
        assert_eq!(
            description("// One sentence. And more\n// that wraps.\n(name: \"x\")"),
            "One sentence."
        );
        let long = format!("// {}\n()", "word ".repeat(40));
        let d = description(&long);
        assert!(
            d.ends_with("word…") && d.chars().count() <= MAX_DESCRIPTION + 1,
            "{d}"
        );
        assert_eq!(description("(name: \"x\")"), "");
    }
}
