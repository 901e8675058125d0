//! The bundled experiment specs, compiled into the crate: `domains/experiments/*.ron`.

/// The bundled specs: (name, text), in documentation order.
pub const BUILTIN: [(&str, &str); 5] = [
    (
        "campus-single",
        include_str!("../../../../domains/experiments/campus-single.ron"),
    ),
    (
        "campus-random",
        include_str!("../../../../domains/experiments/campus-random.ron"),
    ),
    (
        "av-passing",
        include_str!("../../../../domains/experiments/av-passing.ron"),
    ),
    (
        "campus-sweep",
        include_str!("../../../../domains/experiments/campus-sweep.ron"),
    ),
    (
        "av-sweep",
        include_str!("../../../../domains/experiments/av-sweep.ron"),
    ),
];

/// The bundled specs' names, comma-separated in documentation order: the one list every help
/// text and error names them from.
pub fn builtin_names() -> String {
    BUILTIN.map(|b| b.0).join(", ")
}

/// The bundled spec called `name`, if there is one.
pub fn builtin(name: &str) -> Option<&'static str> {
    BUILTIN.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}
