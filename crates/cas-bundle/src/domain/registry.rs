//! The registry of domain kinds: the built-in ones and those a downstream crate registers at
//! run time ([`register`]); [`kinds`] lists them all, and every lookup goes through it.
//!
//! A registered kind is process-wide: register it once, at the start of `main`, before any
//! domain directory is loaded (`cas_cli::main_with` does). The registry only grows, so a kind
//! found once stays found.

use std::sync::RwLock;

use cas_domain::SourceFile;

use super::{DomainKind, TaskSpec, av, campus, generic};
use crate::bundle::DOMAIN_FILES;
use crate::scaffold::SPEC_FILE;
use crate::spec::{LoadedSpec, SpecOrigin};

/// The kinds this workspace is built with, in the order messages list them.
const BUILT_IN: [DomainKind; 3] = [campus::KIND, av::KIND, generic::KIND];

/// Names no kind may be registered under besides the built-ins' own: `av`, which
/// `cas new --from av` takes for `av-passing`.
const RESERVED: [&str; 1] = ["av"];

/// The longest name a kind may have, in bytes.
pub const MAX_NAME_LEN: usize = 64;

/// The kinds registered so far, in registration order.
static REGISTERED: RwLock<Vec<DomainKind>> = RwLock::new(Vec::new());

/// Why [`register`] refused a kind; nothing was registered.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum RegisterError {
    /// The name is one of the built-in kinds (or `av`, the alias of `av-passing`).
    #[error("domain kind `{0}` is built in; a registered kind needs a name of its own")]
    BuiltIn(String),
    /// A kind of this name was registered before.
    #[error("domain kind `{0}` is already registered")]
    AlreadyRegistered(String),
    /// The name is empty or not of lowercase ASCII letters, digits and inner `-`.
    #[error(
        "domain kind name `{name}` is malformed: {why} (a name is 1 to {MAX_NAME_LEN} \
         lowercase ASCII letters, digits and `-`, starting with a letter and not ending with `-`)"
    )]
    BadName {
        /// The name given.
        name: String,
        /// What is wrong with it.
        why: &'static str,
    },
    /// The description is empty or spans several lines (`cas list` prints it on one line).
    #[error("domain kind `{0}`: its description must be one non-empty line")]
    BadDescription(String),
    /// The kind takes no task, or names a task no spec can ask for.
    #[error(
        "domain kind `{kind}`: {problem} (a kind takes one or more of: {})",
        TaskSpec::NAMES.join(", ")
    )]
    BadTasks {
        /// The kind's name.
        kind: String,
        /// What is wrong.
        problem: String,
    },
    /// Its bundled files are not a whole domain directory with a starting spec.
    #[error("domain kind `{kind}`: {problem}")]
    BadBundle {
        /// The kind's name.
        kind: String,
        /// What is wrong.
        problem: String,
    },
}

/// Every kind: the built-in ones first (`campus`, `av-passing`, `generic`), then the registered
/// ones in registration order. Every lookup of a kind, every message that lists them and
/// `cas list` go through this.
pub fn kinds() -> Vec<DomainKind> {
    let registered = REGISTERED.read().unwrap_or_else(|e| e.into_inner());
    BUILT_IN.iter().chain(registered.iter()).copied().collect()
}

/// The kind named `name` (as `domain.ron`'s `kind` gives it), if there is one: one of
/// [`kinds`].
pub fn kind(name: &str) -> Option<DomainKind> {
    kinds().into_iter().find(|k| k.name == name)
}

/// Whether `kind` is one of the built-in kinds (not registered at run time).
pub fn is_built_in(name: &str) -> bool {
    BUILT_IN.iter().any(|k| k.name == name)
}

/// Registers `kind`, so `domain.ron` may name it with `kind: "…"` and every command that loads
/// a domain directory, lists the kinds or writes one (`cas new DIR --from NAME`) knows it.
///
/// The kind is checked first: its name (1 to [`MAX_NAME_LEN`] lowercase ASCII letters, digits
/// and `-`, starting with a letter and not ending with `-`; not a built-in kind's, not `av`,
/// not one registered before), its description (one non-empty line), its tasks (one or more
/// [`TaskSpec::NAMES`]) and, if it has bundled files, that they hold the six
/// [`DOMAIN_FILES`] and an experiment spec [`SPEC_FILE`] whose `domain` is `"."` (what
/// `cas new` copies and points at the new directory).
///
/// # Errors
/// [`RegisterError`], naming the kind; the registry is unchanged.
///
/// # Examples
/// ```
/// use cas_bundle::domain::{self, RegisterError};
///
/// // A built-in name is refused, naming it.
/// let mut generic = domain::kind("generic").unwrap();
/// assert_eq!(
///     domain::register(generic).unwrap_err(),
///     RegisterError::BuiltIn("generic".into())
/// );
/// // Under a name of its own the same loader is a new kind.
/// generic.name = "my-generic";
/// generic.bundled = None;
/// domain::register(generic).unwrap();
/// assert_eq!(domain::kinds().last().unwrap().name, "my-generic");
/// assert!(matches!(
///     domain::register(generic),
///     Err(RegisterError::AlreadyRegistered(name)) if name == "my-generic"
/// ));
/// ```
pub fn register(kind: DomainKind) -> Result<(), RegisterError> {
    check_name(kind.name)?;
    if is_built_in(kind.name) || RESERVED.contains(&kind.name) {
        return Err(RegisterError::BuiltIn(kind.name.to_string()));
    }
    check_description(&kind)?;
    check_tasks(&kind)?;
    check_bundle(&kind)?;
    let mut registered = REGISTERED.write().unwrap_or_else(|e| e.into_inner());
    if registered.iter().any(|k| k.name == kind.name) {
        return Err(RegisterError::AlreadyRegistered(kind.name.to_string()));
    }
    registered.push(kind);
    Ok(())
}

/// Whether `name` is a well-formed kind name.
fn check_name(name: &str) -> Result<(), RegisterError> {
    let bad = |why| {
        Err(RegisterError::BadName {
            name: name.to_string(),
            why,
        })
    };
    if name.is_empty() {
        return bad("it is empty");
    }
    if name.len() > MAX_NAME_LEN {
        return bad("it is too long");
    }
    if !name.starts_with(|c: char| c.is_ascii_lowercase()) {
        return bad("it does not start with a lowercase letter");
    }
    if name.ends_with('-') {
        return bad("it ends with `-`");
    }
    if !name
        .chars()
        .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-')
    {
        return bad("it has a character other than a-z, 0-9 and `-`");
    }
    Ok(())
}

/// Whether the description is one non-empty line.
fn check_description(kind: &DomainKind) -> Result<(), RegisterError> {
    let d = kind.description;
    if d.trim().is_empty() || d.contains(['\n', '\r']) {
        return Err(RegisterError::BadDescription(kind.name.to_string()));
    }
    Ok(())
}

/// Whether the kind takes at least one task, and only tasks a spec can name.
fn check_tasks(kind: &DomainKind) -> Result<(), RegisterError> {
    let bad = |problem: String| {
        Err(RegisterError::BadTasks {
            kind: kind.name.to_string(),
            problem,
        })
    };
    if kind.tasks.is_empty() {
        return bad("it takes no task".into());
    }
    if let Some(t) = kind.tasks.iter().find(|t| !TaskSpec::NAMES.contains(t)) {
        return bad(format!("`{t}` is not a task a spec can name"));
    }
    Ok(())
}

/// Whether the bundled files, if any, are a whole domain directory with a starting spec whose
/// domain is the directory itself.
fn check_bundle(kind: &DomainKind) -> Result<(), RegisterError> {
    let Some((dir, files)) = kind.bundled else {
        return Ok(());
    };
    let bad = |problem: String| {
        Err(RegisterError::BadBundle {
            kind: kind.name.to_string(),
            problem,
        })
    };
    let missing: Vec<&str> = DOMAIN_FILES
        .iter()
        .chain([&SPEC_FILE])
        .copied()
        .filter(|name| !files.iter().any(|(n, _)| n == name))
        .collect();
    if !missing.is_empty() {
        return bad(format!("its bundled files lack {}", missing.join(", ")));
    }
    let spec = files
        .iter()
        .find(|(n, _)| *n == SPEC_FILE)
        .map(|(_, text)| *text)
        .expect("checked above");
    let path = format!("{dir}/{SPEC_FILE}");
    let src = SourceFile::new(path.clone(), spec);
    match LoadedSpec::parse(&src, SpecOrigin::File(path.into())) {
        Ok(loaded) if loaded.spec.domain == "." => Ok(()),
        Ok(loaded) => bad(format!(
            "its bundled {SPEC_FILE} names domain `{}`, not `.` (the directory `cas new` writes)",
            loaded.spec.domain
        )),
        Err(e) => bad(format!("its bundled {SPEC_FILE} is not a valid spec:\n{e}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The generic kind under another name, with no bundled files.
    fn renamed(name: &'static str) -> DomainKind {
        DomainKind {
            name,
            bundled: None,
            ..generic::KIND
        }
    }

    #[test]
    fn every_built_in_kind_is_listed_first_and_refused_by_register() {
        let names: Vec<&str> = kinds().iter().take(3).map(|k| k.name).collect();
        assert_eq!(names, ["campus", "av-passing", "generic"]);
        for name in ["campus", "av-passing", "generic", "av"] {
            assert_eq!(
                register(renamed(name)),
                Err(RegisterError::BuiltIn(name.into())),
                "{name}"
            );
        }
    }

    #[test]
    fn a_malformed_name_is_refused_naming_it() {
        for (name, why) in [
            ("", "it is empty"),
            ("Lift", "it does not start with a lowercase letter"),
            ("1lift", "it does not start with a lowercase letter"),
            ("lift-", "it ends with `-`"),
            ("my lift", "it has a character other than a-z, 0-9 and `-`"),
            ("lift_2", "it has a character other than a-z, 0-9 and `-`"),
        ] {
            let e = register(renamed(name)).unwrap_err();
            assert_eq!(
                e,
                RegisterError::BadName {
                    name: name.into(),
                    why
                }
            );
            assert!(e.to_string().contains(&format!("`{name}`")), "{e}");
        }
        let long: &'static str = "a".repeat(MAX_NAME_LEN + 1).leak();
        assert!(matches!(
            register(renamed(long)),
            Err(RegisterError::BadName {
                why: "it is too long",
                ..
            })
        ));
        assert!(kinds().iter().all(|k| k.name != "Lift" && k.name != long));
    }

    #[test]
    fn a_registered_kind_is_listed_after_the_built_ins_and_only_once() {
        register(renamed("registry-test-a")).unwrap();
        register(renamed("registry-test-b")).unwrap();
        let names: Vec<&str> = kinds().iter().map(|k| k.name).collect();
        let a = names.iter().position(|n| *n == "registry-test-a").unwrap();
        let b = names.iter().position(|n| *n == "registry-test-b").unwrap();
        assert!(3 <= a && a < b, "{names:?}");
        assert_eq!(
            register(renamed("registry-test-a")),
            Err(RegisterError::AlreadyRegistered("registry-test-a".into()))
        );
        let after: Vec<&str> = kinds().iter().map(|k| k.name).collect();
        assert_eq!(after.iter().filter(|n| **n == "registry-test-a").count(), 1);
        assert_eq!(
            kind("registry-test-b").map(|k| k.name),
            Some("registry-test-b")
        );
        assert!(!is_built_in("registry-test-b") && is_built_in("generic"));
    }

    #[test]
    fn a_bad_description_task_list_or_bundle_is_refused() {
        let two_lines = DomainKind {
            description: "one\ntwo",
            ..renamed("registry-test-c")
        };
        assert_eq!(
            register(two_lines),
            Err(RegisterError::BadDescription("registry-test-c".into()))
        );
        let no_task = DomainKind {
            tasks: &[],
            ..renamed("registry-test-c")
        };
        assert!(
            register(no_task)
                .unwrap_err()
                .to_string()
                .contains("`registry-test-c`: it takes no task")
        );
        let odd_task = DomainKind {
            tasks: &["Anywhere"],
            ..renamed("registry-test-c")
        };
        let e = register(odd_task).unwrap_err().to_string();
        assert!(
            e.contains("`Anywhere` is not a task a spec can name"),
            "{e}"
        );
        // The five-state toy's files with its experiment.ron (which points at itself) are a
        // whole bundle; with a spec that points elsewhere, or without the other files, not.
        let f = cas_generic::bundled::FILES;
        let spec = include_str!("../../../../domains/examples/five-state/experiment.ron");
        let whole: &'static [(&str, &str)] =
            vec![f[0], f[1], f[2], f[3], f[4], f[5], (SPEC_FILE, spec)].leak();
        let bundled = |files| DomainKind {
            bundled: Some(("somewhere", files)),
            ..renamed("registry-test-c")
        };
        let elsewhere = spec.replacen("domain: \".\",", "domain: \"../five-state\",", 1);
        let mut pointing_away = whole.to_vec();
        pointing_away[6] = (SPEC_FILE, elsewhere.leak());
        let e = register(bundled(pointing_away.leak()))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("its bundled experiment.ron names domain `../five-state`, not `.`"),
            "{e}"
        );
        let mut broken = whole.to_vec();
        broken[6] = (SPEC_FILE, "(name: \"x\")");
        let e = register(bundled(broken.leak())).unwrap_err().to_string();
        assert!(
            e.contains(
                "its bundled experiment.ron is not a valid spec:\nsomewhere/experiment.ron:"
            ),
            "{e}"
        );
        register(bundled(whole)).unwrap();
        assert!(kind("registry-test-c").is_some_and(|k| k.bundled.is_some()));
        const PART: [(&str, &str); 1] = [("domain.ron", "()")];
        let e = register(DomainKind {
            bundled: Some(("somewhere", &PART)),
            ..renamed("registry-test-e")
        })
        .unwrap_err()
        .to_string();
        assert!(
            e.contains(
                "`registry-test-e`: its bundled files lack levels.ron, kappa.ron, feedback.ron, \
                 cas.ron, human.ron, experiment.ron"
            ),
            "{e}"
        );
        assert!(kind("registry-test-e").is_none());
    }
}
