//! Every error a user of `domain.ron` can meet, each located at `file:line`.

use cas_av::{AvError, AvPassing};

/// A small valid domain whose line numbers the expectations below rely on.
const FIXTURE: &str = r#"(
    name: "t",
    costs: (step: 1.0, crash: 100.0),
    road: (
        behind: "behind",
        edged: "edged",
        lane: ["alongside", "clearing"],
        passed: "passed",
        crashed: "crashed",
    ),
    oncoming: (
        unseen: "unseen",
        clear: "none",
        vehicles: ["far", "near", "close"],
        waits_at: "near",
        wait: 0.5,
        hits_at: "close",
        moves: {
            "none": {"none": 0.8, "far": 0.2},
            "far": {"far": 0.1, "near": 0.9},
            "near": {"close": 1.0},
            "close": {"none": 0.1, "far": 0.1, "near": 0.7, "close": 0.1},
        },
    ),
    obstacles: [
        (name: "parked", advance: 1.0, creep: 0.5),
        (name: "tractor", advance: 0.75, creep: 0.4),
    ],
    locations: [
        (name: "a", obstacle: "parked", reveal: {"none": 0.2, "far": 0.4, "near": 0.3, "close": 0.1}, rear_fill: 0.2),
        (name: "b", obstacle: "tractor", reveal: {"none": 0.5, "far": 0.5}, rear_fill: 0.1, moves: {"none": {"none": 0.9, "far": 0.1}}),
    ],
)
"#;

/// The fixture with `old` (which must occur exactly once) replaced by `new`.
fn with(old: &str, new: &str) -> String {
    assert_eq!(FIXTURE.matches(old).count(), 1, "`{old}` must occur once");
    FIXTURE.replace(old, new)
}

/// The problems reported for `text`, as (line, column, message); every one must name the file
/// and a line.
fn problems(text: &str) -> Vec<(usize, usize, String)> {
    let err = AvPassing::from_ron(text).expect_err("the text should be rejected");
    let list = err.problems();
    assert!(!list.is_empty(), "not a file error: {err}");
    let rendered = err.to_string();
    for p in list {
        assert_eq!(p.file, "domain.ron");
        assert!(p.line > 0 && p.column > 0, "unlocated: {p}");
        let prefix = format!("domain.ron:{}:{}: ", p.line, p.column);
        assert!(
            rendered.contains(&format!("{prefix}{}", p.message)),
            "{rendered}"
        );
    }
    list.iter()
        .map(|p| (p.line, p.column, p.message.clone()))
        .collect()
}

/// Shorthand for one expected problem.
fn one(line: usize, column: usize, message: &str) -> Vec<(usize, usize, String)> {
    vec![(line, column, message.to_string())]
}

#[test]
fn the_fixture_is_valid() {
    let av = AvPassing::from_ron(FIXTURE).unwrap();
    assert_eq!(av.locations().len(), 2);
    assert_eq!(av.domain_model().n_states(), 68);
}

#[test]
fn syntax_and_schema_errors_come_from_ron_with_positions() {
    assert_eq!(
        problems(&with("wait: 0.5,", "wait: 0.5")),
        one(17, 9, "Expected comma")
    );
    assert_eq!(
        problems(&with("wait: 0.5,", "wiat: 0.5,")),
        one(
            16,
            9,
            "Unexpected field named `wiat` in `OncomingFile`, expected one of `unseen`, `clear`, \
             `vehicles`, `waits_at`, `wait`, `hits_at`, or `moves` instead"
        )
    );
    assert_eq!(
        problems(&with("wait: 0.5,", "wait: \"half\",")),
        one(16, 14, "Expected float")
    );
    assert_eq!(
        problems(&with(
            "    name: \"t\",\n",
            "    name: \"t\",\n    takeover: WholePass,\n"
        )),
        one(
            3,
            15,
            "Unexpected variant named `WholePass` in enum `Takeover`, expected either `SafeStep` \
             or `CompletesPass` instead"
        )
    );
    assert_eq!(
        problems(&with(
            "    name: \"t\",\n",
            "    name: \"t\",\n    takeover: \"SafeStep\",\n"
        )),
        one(3, 15, "Expected identifier")
    );
    let missing = problems(&with("        hits_at: \"close\",\n", ""));
    assert_eq!(missing.len(), 1);
    assert!(missing[0].2.contains("hits_at"), "{missing:?}");
    let not_a_map = problems(&with(
        "reveal: {\"none\": 0.5, \"far\": 0.5}",
        "reveal: [0.5, 0.5]",
    ));
    assert_eq!(not_a_map[0].0, 31);
    assert!(
        not_a_map[0].2.contains("Expected opening `{`"),
        "{not_a_map:?}"
    );
}

#[test]
fn names_must_be_spelled_safely() {
    assert_eq!(
        problems(&with("name: \"t\"", "name: \"\"")),
        one(
            2,
            11,
            "model name `` must be non-empty and use only letters, digits, '-' and '_'"
        )
    );
    assert_eq!(
        problems(&with("\"clearing\"", "\"clear ing\"")),
        one(
            7,
            29,
            "position `clear ing` must be non-empty and use only letters, digits, '-' and '_'"
        )
    );
    assert_eq!(
        problems(&with("edged: \"edged\"", "edged: \"ed/ged\"")),
        one(
            6,
            16,
            "position `ed/ged` must be non-empty and use only letters, digits, '-' and '_'"
        )
    );
    assert_eq!(
        problems(&with("unseen: \"unseen\"", "unseen: \"un seen\"")),
        one(
            12,
            17,
            "oncoming value `un seen` must be non-empty and use only letters, digits, '-' and '_'"
        )
    );
    assert_eq!(
        problems(&with("(name: \"b\"", "(name: \"b b\"")),
        one(
            31,
            16,
            "location `b b` must be non-empty and use only letters, digits, '-' and '_'"
        )
    );
    // The obstacle is renamed where it is declared and where location `b` names it.
    let text = FIXTURE.replace("\"tractor\"", "\"trac tor\"");
    assert_eq!(
        problems(&text),
        one(
            27,
            16,
            "obstacle `trac tor` must be non-empty and use only letters, digits, '-' and '_'"
        )
    );
}

#[test]
fn names_must_be_unique() {
    assert_eq!(
        problems(&with("passed: \"passed\"", "passed: \"edged\"")),
        one(8, 17, "position `edged` is used twice")
    );
    // Only the root cause: the uses of the broken value list are not checked.
    assert_eq!(
        problems(&with("clear: \"none\"", "clear: \"unseen\"")),
        one(13, 16, "oncoming value `unseen` is used twice")
    );
    assert_eq!(
        problems(&with(
            "(name: \"tractor\", advance: 0.75, creep: 0.4)",
            "(name: \"tractor\", advance: 0.75, creep: 0.4), (name: \"parked\", advance: 1.0, creep: 1.0)"
        )),
        one(27, 62, "obstacle `parked` is used twice")
    );
    assert_eq!(
        problems(&with("(name: \"b\"", "(name: \"a\"")),
        one(31, 16, "location `a` is used twice")
    );
}

#[test]
fn costs_must_be_finite_and_non_negative() {
    assert_eq!(
        problems(&with("step: 1.0", "step: -1.0")),
        one(
            3,
            13,
            "`costs.step` is -1, expected a finite non-negative cost"
        )
    );
    assert_eq!(
        problems(&with("crash: 100.0", "crash: inf")),
        one(
            3,
            24,
            "`costs.crash` is inf, expected a finite non-negative cost"
        )
    );
    assert_eq!(
        problems(&with("crash: 100.0", "crash: 1e200")),
        one(
            3,
            24,
            "`costs.crash` is 1e200, more than the largest accepted cost 1e100: larger costs \
             can overflow the sums of costs the solver computes"
        )
    );
}

#[test]
fn lists_must_be_neither_empty_nor_absurdly_long() {
    assert_eq!(
        problems(&with("lane: [\"alongside\", \"clearing\"]", "lane: []")),
        one(
            7,
            9,
            "`road.lane` is empty: the oncoming lane needs at least one position beside the obstacle"
        )
    );
    let long: Vec<String> = (0..17).map(|k| format!("\"l{k}\"")).collect();
    assert_eq!(
        problems(&with(
            "lane: [\"alongside\", \"clearing\"]",
            &format!("lane: [{}]", long.join(", "))
        )),
        one(
            7,
            9,
            "`road.lane` lists 17 positions, at most 16 are supported"
        )
    );
    let many: Vec<String> = (0..17).map(|k| format!("\"v{k}\"")).collect();
    let text = with(
        "vehicles: [\"far\", \"near\", \"close\"]",
        &format!(
            "vehicles: [\"far\", \"near\", \"close\", {}]",
            many.join(", ")
        ),
    );
    assert_eq!(
        problems(&text),
        one(
            14,
            9,
            "`oncoming.vehicles` lists 20 distances, at most 16 are supported"
        )
    );
    let obstacles: Vec<String> = (0..15)
        .map(|k| format!("(name: \"o{k}\", advance: 1.0, creep: 1.0)"))
        .collect();
    assert_eq!(
        problems(&with(
            "(name: \"tractor\", advance: 0.75, creep: 0.4),",
            &format!(
                "(name: \"tractor\", advance: 0.75, creep: 0.4), {},",
                obstacles.join(", ")
            )
        )),
        one(
            25,
            5,
            "`obstacles` lists 17 kinds, at most 16 are supported"
        )
    );
    let locations: Vec<String> = (0..63)
        .map(|k| {
            format!(
                "(name: \"x{k}\", obstacle: \"parked\", reveal: {{\"none\": 1.0}}, rear_fill: 0.0),"
            )
        })
        .collect();
    assert_eq!(
        problems(&with(
            "    ],\n)",
            &format!("    {}\n    ],\n)", locations.join("\n    "))
        )),
        one(
            29,
            5,
            "`locations` lists 65 locations, at most 64 are supported"
        )
    );
    let no_obstacles = with(
        "        (name: \"parked\", advance: 1.0, creep: 0.5),\n        (name: \"tractor\", advance: 0.75, creep: 0.4),\n",
        "",
    );
    assert_eq!(
        problems(&no_obstacles),
        vec![
            (
                25,
                5,
                "`obstacles` is empty: declare at least one obstacle kind".to_string()
            ),
            (
                28,
                31,
                "location `a`: unknown obstacle `parked` (known: )".to_string()
            ),
            (
                29,
                31,
                "location `b`: unknown obstacle `tractor` (known: )".to_string()
            ),
        ]
    );
    let start = FIXTURE.find("        (name: \"a\"").unwrap();
    let end = FIXTURE.find("    ],\n)").unwrap();
    let no_locations = format!("{}{}", &FIXTURE[..start], &FIXTURE[end..]);
    assert_eq!(
        problems(&no_locations),
        one(
            29,
            5,
            "`locations` is empty: declare at least one road location"
        )
    );
}

#[test]
fn vehicle_distances_and_their_roles() {
    // The roles `waits_at`/`hits_at` and the traffic tables are not checked against an empty list.
    assert_eq!(
        problems(&with(
            "vehicles: [\"far\", \"near\", \"close\"]",
            "vehicles: []"
        )),
        one(
            14,
            9,
            "`oncoming.vehicles` is empty: list at least one distance of an oncoming vehicle"
        )
    );
    assert_eq!(
        problems(&with("hits_at: \"close\"", "hits_at: \"none\"")),
        one(
            17,
            18,
            "`oncoming.hits_at` names `none`, which is not a vehicle distance (known: far, near, close)"
        )
    );
    assert_eq!(
        problems(&with("waits_at: \"near\"", "waits_at: \"nearby\"")),
        one(
            15,
            19,
            "`oncoming.waits_at` names `nearby`, which is not a vehicle distance (known: far, near, close)"
        )
    );
    assert_eq!(
        problems(&with("waits_at: \"near\"", "waits_at: \"close\"")),
        one(
            17,
            9,
            "`oncoming.waits_at` and `oncoming.hits_at` are both `close`: a waiting vehicle cannot also be the one that hits"
        )
    );
    assert_eq!(
        problems(&with("wait: 0.5", "wait: 1.5")),
        one(
            16,
            9,
            "`oncoming.wait` is 1.5, expected a probability in [0, 1]"
        )
    );
}

#[test]
fn distributions_must_be_over_known_values_and_sum_to_one() {
    assert_eq!(
        problems(&with(
            "{\"none\": 0.5, \"far\": 0.5}",
            "{\"none\": 0.5, \"fra\": 0.5}"
        )),
        one(
            31,
            64,
            "location `b`: `reveal`: unknown oncoming value `fra` (known: none, far, near, close)"
        )
    );
    assert_eq!(
        problems(&with(
            "{\"none\": 0.5, \"far\": 0.5}",
            "{\"none\": 0.5, \"unseen\": 0.5}"
        )),
        one(
            31,
            64,
            "location `b`: `reveal`: `unseen` cannot be an outcome here (the lane is in view)"
        )
    );
    assert_eq!(
        problems(&with(
            "{\"none\": 0.5, \"far\": 0.5}",
            "{\"none\": 0.5, \"none\": 0.5}"
        )),
        // A key given twice is refused when the file is parsed, with both positions.
        one(
            31,
            64,
            "`reveal` gives the key \"none\" twice (first at domain.ron:31:51); a map holds \
             one value per key, so one of them would be lost"
        )
    );
    assert_eq!(
        problems(&with(
            "{\"none\": 0.5, \"far\": 0.5}",
            "{\"none\": -0.5, \"far\": 1.5}"
        )),
        vec![
            (
                31,
                51,
                "location `b`: `reveal`: probability -0.5 of `none` is not in [0, 1]".to_string()
            ),
            (
                31,
                65,
                "location `b`: `reveal`: probability 1.5 of `far` is not in [0, 1]".to_string()
            ),
        ]
    );
    assert_eq!(
        problems(&with(
            "\"near\": 0.3, \"close\": 0.1}",
            "\"near\": 0.3, \"close\": 0.05}"
        )),
        one(30, 41, "location `a`: `reveal` sums to 0.95, expected 1")
    );
    assert_eq!(
        problems(&with(
            "\"far\": {\"far\": 0.1, \"near\": 0.9}",
            "\"far\": {\"far\": 0.1, \"near\": 0.8}"
        )),
        one(
            20,
            13,
            "`oncoming.moves`: the row of `far` sums to 0.9, expected 1"
        )
    );
}

#[test]
fn traffic_tables_need_one_row_per_in_view_value() {
    assert_eq!(
        problems(&with("            \"near\": {\"close\": 1.0},\n", "")),
        one(
            18,
            9,
            "`oncoming.moves` has no row for `near`: every in-view value needs one"
        )
    );
    assert_eq!(
        problems(&with(
            "            \"near\": {\"close\": 1.0},\n",
            "            \"near\": {\"close\": 1.0},\n            \"near\": {\"near\": 1.0},\n"
        )),
        one(
            22,
            13,
            "`moves` gives the key \"near\" twice (first at domain.ron:21:13); a map holds one \
             value per key, so one of them would be lost"
        )
    );
    assert_eq!(
        problems(&with(
            "            \"near\": {\"close\": 1.0},\n",
            "            \"near\": {\"close\": 1.0},\n            \"unseen\": {\"near\": 1.0},\n"
        )),
        one(
            22,
            13,
            "`oncoming.moves`: `unseen` has no row (traffic only moves while the lane is in view)"
        )
    );
    assert_eq!(
        problems(&with(
            "moves: {\"none\": {\"none\": 0.9, \"far\": 0.1}}",
            "moves: {\"nnoe\": {\"none\": 0.9, \"far\": 0.1}}"
        )),
        one(
            31,
            101,
            "location `b`: `moves`: unknown oncoming value `nnoe` (known: none, far, near, close)"
        )
    );
    assert_eq!(
        problems(&with(
            "moves: {\"none\": {\"none\": 0.9, \"far\": 0.1}}",
            "moves: {\"none\": {\"none\": 0.9, \"far\": 0.2}}"
        )),
        one(
            31,
            101,
            "location `b`: `moves`: the row of `none` sums to 1.1, expected 1"
        )
    );
}

#[test]
fn obstacles_and_locations_must_use_probabilities_and_known_names() {
    assert_eq!(
        problems(&with("advance: 0.75", "advance: 1.75")),
        one(
            27,
            27,
            "obstacle `tractor`: `advance` is 1.75, expected a probability in [0, 1]"
        )
    );
    assert_eq!(
        problems(&with("creep: 0.4", "creep: NaN")),
        one(
            27,
            42,
            "obstacle `tractor`: `creep` is NaN, expected a probability in [0, 1]"
        )
    );
    assert_eq!(
        problems(&with("obstacle: \"tractor\"", "obstacle: \"boat\"")),
        one(
            31,
            31,
            "location `b`: unknown obstacle `boat` (known: parked, tractor)"
        )
    );
    assert_eq!(
        problems(&with("rear_fill: 0.1", "rear_fill: -0.1")),
        one(
            31,
            77,
            "location `b`: `rear_fill` is -0.1, expected a probability in [0, 1]"
        )
    );
}

#[test]
fn a_location_whose_goal_needs_a_crash_is_rejected() {
    assert_eq!(
        problems(&with(
            "advance: 0.75, creep: 0.4",
            "advance: 0.0, creep: 0.0"
        )),
        one(
            31,
            16,
            "location `b`: the goal `passed` cannot be reached from the start without crashing \
             (check obstacle `tractor`'s `advance`/`creep` and the oncoming traffic's `reveal`/`moves`)"
        )
    );
    // Traffic can do it too: every vehicle ends up close and stays close.
    let text = with(
        "\"far\": {\"far\": 0.1, \"near\": 0.9}",
        "\"far\": {\"close\": 1.0}",
    )
    .replace(
        "\"close\": {\"none\": 0.1, \"far\": 0.1, \"near\": 0.7, \"close\": 0.1}",
        "\"close\": {\"close\": 1.0}",
    )
    .replace(
        "\"none\": {\"none\": 0.8, \"far\": 0.2}",
        "\"none\": {\"far\": 1.0}",
    )
    .replace("{\"none\": 0.9, \"far\": 0.1}", "{\"far\": 1.0}")
    .replace(
        "{\"none\": 0.2, \"far\": 0.4, \"near\": 0.3, \"close\": 0.1}",
        "{\"close\": 1.0}",
    )
    .replace("{\"none\": 0.5, \"far\": 0.5}", "{\"close\": 1.0}");
    let got = problems(&text);
    assert_eq!(got.len(), 2, "{got:?}");
    assert_eq!((got[0].0, got[1].0), (30, 31));
}

#[test]
fn every_problem_is_reported_at_once() {
    let text = with("step: 1.0", "step: -1.0")
        .replace("wait: 0.5", "wait: 2.0")
        .replace("rear_fill: 0.1", "rear_fill: 7.0");
    let got = problems(&text);
    let lines: Vec<usize> = got.iter().map(|p| p.0).collect();
    assert_eq!(lines, [3, 16, 31]);
    let err = AvPassing::from_ron(&text).unwrap_err();
    assert_eq!(err.to_string().lines().count(), 3);
}

#[test]
fn io_and_lookup_errors_name_what_is_missing() {
    let err = AvPassing::load_dir("/nonexistent/av").unwrap_err();
    let AvError::Io { path, .. } = &err else {
        panic!("{err}")
    };
    assert_eq!(path, "/nonexistent/av/domain.ron");
    assert!(
        err.to_string()
            .starts_with("cannot read `/nonexistent/av/domain.ron`: "),
        "{err}"
    );
    assert!(err.problems().is_empty());
    let av = AvPassing::from_ron(FIXTURE).unwrap();
    assert_eq!(
        av.model_for("c").unwrap_err().to_string(),
        "unknown location `c` (known: a, b)"
    );
    assert_eq!(
        av.location("").unwrap_err().to_string(),
        "unknown location `` (known: a, b)"
    );
}

#[test]
fn load_dir_reports_the_path_it_read() {
    let dir = std::env::temp_dir().join(format!("cas-av-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("domain.ron"), with("step: 1.0", "step: -1.0")).unwrap();
    let err = AvPassing::load_dir(&dir).unwrap_err();
    std::fs::remove_dir_all(&dir).unwrap();
    let expected = format!(
        "{}:3:13: `costs.step` is -1, expected a finite non-negative cost",
        dir.join("domain.ron").display()
    );
    assert_eq!(err.to_string(), expected);
}
