//! `cas list`: the bundled experiments and the registered domain kinds, one line each.

use cas_experiment::domain::kinds;
use cas_experiment::spec::BUILTIN;

/// Arguments of `cas list`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Print one JSON object instead: `experiments` (name, description) and `kinds` (name,
    /// description, the spec tasks it takes, whether `cas new --from` can write it)
    #[arg(long)]
    pub json: bool,
}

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

/// The listing as one JSON object, with the same names and descriptions as the text.
pub fn listing_json() -> serde_json::Value {
    let experiments: Vec<serde_json::Value> = BUILTIN
        .iter()
        .map(|(name, text)| serde_json::json!({"name": name, "description": description(text)}))
        .collect();
    let kinds: Vec<serde_json::Value> = kinds()
        .iter()
        .map(|k| {
            serde_json::json!({
                "name": k.name,
                "description": k.description,
                "tasks": k.tasks,
                "bundled": k.bundled.is_some(),
            })
        })
        .collect();
    serde_json::json!({"experiments": experiments, "kinds": kinds})
}

/// Prints the listing, as text or JSON.
pub fn run(args: Args) -> anyhow::Result<()> {
    if args.json {
        println!("{}", listing_json());
    } else {
        print!("{}", listing());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_json_listing_names_what_the_text_lists() {
        let text = listing();
        let json = listing_json();
        let experiments = json["experiments"].as_array().unwrap();
        assert_eq!(experiments.len(), BUILTIN.len());
        let kinds = json["kinds"].as_array().unwrap();
        assert!(kinds.len() >= 3);
        for entry in experiments.iter().chain(kinds) {
            let name = entry["name"].as_str().unwrap();
            let description = entry["description"].as_str().unwrap();
            assert!(
                text.lines()
                    .any(|l| l.trim_start().starts_with(name) && l.ends_with(description)),
                "{name}: {description}"
            );
        }
        let campus = kinds.iter().find(|k| k["name"] == "campus").unwrap();
        assert_eq!(campus["bundled"], true);
        assert!(
            campus["tasks"]
                .as_array()
                .unwrap()
                .contains(&"Fixed".into())
        );
    }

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
