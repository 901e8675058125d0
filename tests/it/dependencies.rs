//! Every declared dependency of every workspace member is used: a normal dependency by the
//! member's library or binary sources (test modules excluded: a `tests.rs` file, an inline
//! `#[cfg(test)] mod … {` to the end of its file), a dev-dependency by any of its Rust files or
//! its README (the crate docs' doctests). Cargo's own view of the manifests (`cargo metadata`)
//! gives the dependencies and their crate names
//! ([`crate::workspace`], shared with the architecture checks).

use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::workspace;

/// `text` without its inline test module: from a `#[cfg(test)]` line followed by `mod … {` on.
fn without_test_module(text: &str) -> &str {
    let mut offset = 0;
    let mut lines = text.split_inclusive('\n').peekable();
    while let Some(line) = lines.next() {
        if line.trim() == "#[cfg(test)]"
            && lines
                .peek()
                .is_some_and(|next| next.trim_start().starts_with("mod ") && next.contains('{'))
        {
            return &text[..offset];
        }
        offset += line.len();
    }
    text
}

/// Every `.rs` file under `dir` (none if it does not exist).
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for entry in entries {
            let path = entry.unwrap().path();
            if path.is_dir() {
                if path.file_name().is_some_and(|n| n != "target") {
                    stack.push(path);
                }
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }
    out
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// Whether Rust source `text` uses crate `name`: `name::…`, `name!`, `use name` or
/// `extern crate name`, outside `//` comments.
fn uses(text: &str, name: &str) -> bool {
    text.lines().any(|line| {
        let code = match line.find("//") {
            Some(k) => &line[..k],
            None => line,
        };
        code.match_indices(name).any(|(k, _)| {
            let before = code[..k].chars().next_back();
            let after = &code[k + name.len()..];
            if before.is_some_and(is_ident) || after.starts_with(is_ident) {
                return false;
            }
            let prefix = code[..k].trim_end();
            after.starts_with("::")
                || after.starts_with('!')
                || prefix.ends_with("use")
                || prefix.ends_with("extern crate")
        })
    })
}

/// The unused declared dependencies of every member, as `member -> dep (kind)`.
fn unused() -> Vec<String> {
    let mut unused = Vec::new();
    for package in workspace::members() {
        let manifest = Path::new(package["manifest_path"].as_str().unwrap());
        let dir = manifest.parent().unwrap();
        // The library's and binaries' sources: the directories of their roots.
        let mut lib_files = Vec::new();
        for target in package["targets"].as_array().unwrap() {
            let kinds: Vec<&str> = target["kind"]
                .as_array()
                .unwrap()
                .iter()
                .filter_map(Value::as_str)
                .collect();
            if kinds
                .iter()
                .any(|k| ["lib", "bin", "proc-macro"].contains(k))
            {
                let src = Path::new(target["src_path"].as_str().unwrap());
                lib_files.extend(
                    rust_files(src.parent().unwrap())
                        .into_iter()
                        .filter(|f| !f.ends_with("tests.rs") && !f.ends_with("tests/mod.rs")),
                );
            }
        }
        let read = |files: &[PathBuf]| -> Vec<String> {
            files
                .iter()
                .map(|f| std::fs::read_to_string(f).unwrap())
                .collect()
        };
        let lib_texts: Vec<String> = read(&lib_files)
            .iter()
            .map(|t| without_test_module(t).to_string())
            .collect();
        let mut all_files = rust_files(dir);
        all_files.push(dir.join("README.md"));
        all_files.retain(|f| f.is_file());
        let all_texts = read(&all_files);
        for dep in package["dependencies"].as_array().unwrap() {
            let name = dep["rename"]
                .as_str()
                .unwrap_or_else(|| dep["name"].as_str().unwrap())
                .replace('-', "_");
            let (kind, texts) = match dep["kind"].as_str() {
                None => ("normal", &lib_texts),
                Some("dev") => ("dev", &all_texts),
                Some(_) => continue,
            };
            if !texts.iter().any(|t| uses(t, &name)) {
                unused.push(format!(
                    "{} -> {} ({kind})",
                    package["name"].as_str().unwrap(),
                    dep["name"].as_str().unwrap()
                ));
            }
        }
    }
    unused.sort();
    unused
}

#[test]
fn every_declared_dependency_is_used() {
    let unused = unused();
    assert!(
        unused.is_empty(),
        "declared but not used (remove them from Cargo.toml, or move a normal dependency \
         that only tests use to [dev-dependencies]): {unused:#?}"
    );
}

#[test]
fn uses_sees_paths_macros_and_use_lines_but_not_words_or_comments() {
    assert!(uses("let x = serde_json::json!({});", "serde_json"));
    assert!(uses("    use rayon::prelude::*;", "rayon"));
    assert!(uses("use anyhow;", "anyhow"));
    assert!(uses("extern crate csv;", "csv"));
    assert!(uses("#[derive(thiserror::Error)]", "thiserror"));
    assert!(!uses("// uses rand:: for draws", "rand"));
    assert!(!uses("let random = 1; random::f();", "rand"));
    assert!(!uses("my_ron::parse()", "ron"));
    assert!(!uses("ron is a format", "ron"));
}

#[test]
fn an_inline_test_module_is_cut_off() {
    let text = "use a::b;\n#[cfg(test)]\nmod tests {\n    use c::d;\n}\n";
    assert_eq!(without_test_module(text), "use a::b;\n");
    let declared = "#[cfg(test)]\nmod tests;\nuse c::d;\n";
    assert_eq!(without_test_module(declared), declared);
}
