//! Every error a user of `domain.ron` can meet: each test edits the bundled file and asserts the
//! message, the file name and the line (and column where it is exact).

use cas_campus::{Campus, CampusError, bundled};
use cas_domain::SourceFile;

/// The bundled file with `from` replaced by `to` (which must occur).
fn edit(from: &str, to: &str) -> String {
    assert!(
        bundled::DOMAIN.contains(from),
        "`{from}` is not in domain.ron"
    );
    bundled::DOMAIN.replacen(from, to, 1)
}

/// The error of loading `text` as `domain.ron`.
fn load_err(text: &str) -> CampusError {
    match Campus::from_sources(&SourceFile::new("domain.ron", text)) {
        Ok(_) => panic!("the edited file loaded"),
        Err(e) => e,
    }
}

/// The 1-based line of the first occurrence of `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .unwrap_or_else(|| panic!("`{needle}` not found"))
        + 1
}

/// The 1-based line of map row `row` (the rows end in `// <row>`).
fn row_line(text: &str, row: usize) -> usize {
    let tag = format!(", // {row}");
    text.lines()
        .position(|l| l.ends_with(&tag))
        .unwrap_or_else(|| panic!("map row {row} not found"))
        + 1
}

/// The 1-based (line, column) of the first occurrence of `needle`, in characters.
fn pos_of(text: &str, needle: &str) -> (usize, usize) {
    let line = line_of(text, needle);
    let l = text.lines().nth(line - 1).unwrap();
    (line, l[..l.find(needle).unwrap()].chars().count() + 1)
}

/// Asserts that `err` is exactly one problem, at `line`, whose message contains `what`.
#[track_caller]
fn assert_one(err: &CampusError, line: usize, what: &str) {
    let errors = err.problems();
    assert_eq!(errors.len(), 1, "{err}");
    let msg = err.to_string();
    assert!(
        msg.starts_with(&format!("domain.ron:{line}:")),
        "expected domain.ron:{line}: in\n{msg}"
    );
    assert!(msg.contains(what), "expected `{what}` in\n{msg}");
}

/// Asserts that one of the problems of `err` is at `line` and its message contains `what`.
#[track_caller]
fn assert_has(err: &CampusError, line: usize, what: &str) {
    let prefix = format!("domain.ron:{line}:");
    assert!(
        err.problems()
            .iter()
            .map(ToString::to_string)
            .any(|m| m.starts_with(&prefix) && m.contains(what)),
        "expected `{prefix} … {what}` in\n{err}"
    );
}

const ROW_4: &str = "\". X g L . M . . L . H X . . X . . X . X . . X . X .\", // 4";

#[test]
fn malformed_ron_is_reported_at_its_position() {
    let text = edit("    name: \"campus\",", "    name: \"campus\"");
    let err = load_err(&text);
    let e = &err.problems()[0];
    assert_eq!(err.problems().len(), 1);
    assert_eq!(e.file, "domain.ron");
    // ron stops at the next field, which it cannot take for a comma.
    assert_eq!(e.line, line_of(&text, "    map: ["));
    assert!(
        err.to_string()
            .starts_with(&format!("domain.ron:{}:", e.line))
    );
}

#[test]
fn unknown_field_is_reported_with_its_name() {
    let text = edit(
        "    name: \"campus\",",
        "    name: \"campus\",\n    speed: 2.0,",
    );
    assert_one(
        &load_err(&text),
        line_of(&text, "speed"),
        "Unexpected field named `speed`",
    );
}

#[test]
fn door_without_colour_is_a_missing_attribute() {
    let text = edit("\"M\": Door(color: \"green\"),", "\"M\": Door(),");
    let err = load_err(&text);
    assert_one(&err, line_of(&text, "\"M\": Door()"), "color");
}

#[test]
fn unknown_colour_is_reported_at_the_colour() {
    let text = edit(
        "\"M\": Door(color: \"green\"),",
        "\"M\": Door(color: \"purple\"),",
    );
    let (line, col) = pos_of(&text, "\"purple\"");
    let err = load_err(&text);
    assert_one(
        &err,
        line,
        "door symbol `M` has colour `purple`, which `colors` does not list",
    );
    assert!(
        err.to_string()
            .starts_with(&format!("domain.ron:{line}:{col}:"))
    );
}

#[test]
fn unknown_map_symbol_names_row_column_and_symbol_at_its_exact_position() {
    let row = ROW_4.replacen('M', "Q", 1);
    let text = edit(ROW_4, &row);
    let (line, col) = pos_of(&text, "Q . . L");
    let err = load_err(&text);
    assert_one(
        &err,
        line,
        "unknown map symbol `Q` at row 4, column 5; the legend defines: ",
    );
    assert!(
        err.to_string()
            .starts_with(&format!("domain.ron:{line}:{col}:")),
        "{err}"
    );
}

#[test]
fn a_symbol_missing_from_the_legend_is_reported_once_with_a_count() {
    let text = edit("        \"X\": Blocked,", "");
    let err = load_err(&text);
    // Row 1, column 1 is the first `X`; 371 cells in all.
    assert_one(
        &err,
        row_line(&text, 1),
        "unknown map symbol `X` at row 1, column 1 (and 370 more cells)",
    );
}

#[test]
fn ragged_row_is_reported_with_both_lengths() {
    let row7 = "\". X X X L X X X X X . X . . X . . X . X . . X . X .\", // 7";
    let text = edit(row7, &row7.replacen(". X ", "", 1));
    assert_one(
        &load_err(&text),
        row_line(&text, 7),
        "map row 7 has 24 cells, but row 0 has 26",
    );
}

#[test]
fn room_walled_in_is_a_room_on_a_wall() {
    // Room g (4,2) is reached only through the door (4,3); wall the door up.
    let text = edit(ROW_4, &ROW_4.replacen("g L", "g X", 1));
    assert_one(
        &load_err(&text),
        row_line(&text, 4),
        "room `g` at row 4, column 2 is walled in: none of its four neighbours is walkable",
    );
}

#[test]
fn duplicate_room_letter_names_both_cells() {
    let row10 = "\". X h L . . M . . L . X . . X . . X k X X X X l X .\", // 10";
    let text = edit(row10, &row10.replacen('h', "g", 1));
    assert_one(
        &load_err(&text),
        row_line(&text, 10),
        "room `g` appears twice: at row 4, column 2 and at row 10, column 2",
    );
}

#[test]
fn duplicate_legend_symbol_is_rejected_with_both_positions() {
    let text = edit(
        "        \".\": Free,",
        "        \".\": Free,\n        \"a\": Free,",
    );
    let err = load_err(&text);
    let (l1, c1) = pos_of(&text, "\"a\": Free");
    let (l2, c2) = pos_of(&text, "\"a\": Room");
    assert_eq!(
        err.to_string(),
        format!(
            "domain.ron:{l2}:{c2}: `legend` gives the key \"a\" twice (first at \
             domain.ron:{l1}:{c1}); a map holds one value per key, so one of them would be lost"
        )
    );
}

#[test]
fn whitespace_in_a_legend_symbol_is_rejected() {
    let text = edit(
        "        \".\": Free,",
        "        \".\": Free,\n        \"a b\": Free,",
    );
    assert_one(
        &load_err(&text),
        line_of(&text, "\"a b\""),
        "legend symbol `a b` must be non-empty",
    );
}

#[test]
fn reserved_or_repeated_colour_is_rejected() {
    let text = edit(
        "colors: [\"blue\", \"green\", \"red\"]",
        "colors: [\"blue\", \"green\", \"red\", \"none\", \"red\"]",
    );
    let err = load_err(&text);
    assert_eq!(err.problems().len(), 2, "{err}");
    let line = line_of(&text, "colors: [");
    assert!(err.problems().iter().all(|e| e.line == line), "{err}");
    assert!(err.to_string().contains("`none` cannot be a door colour"));
    assert!(
        err.to_string()
            .contains("door colour `red` is listed twice")
    );
}

#[test]
fn crosswalk_without_attributes_is_reported_at_the_cell() {
    let text = edit(
        "        (at: (15, 21), name: \"r3\", visibility: Low),\n",
        "",
    );
    let line = row_line(&text, 15);
    assert_one(
        &load_err(&text),
        line,
        "crosswalk at row 15, column 21 has no entry in `crosswalks`: its name and visibility are required",
    );
}

#[test]
fn crosswalk_entry_on_a_wall_and_the_orphaned_crosswalk_are_both_reported() {
    let text = edit("(at: (15, 21),", "(at: (15, 20),");
    let err = load_err(&text);
    let errors = err.problems();
    assert_eq!(errors.len(), 2, "{err}");
    // In file order: the map row first, then the entry.
    assert_eq!(errors[0].line, row_line(&text, 15));
    assert!(
        errors[0]
            .message
            .contains("crosswalk at row 15, column 21 has no entry")
    );
    assert_eq!(errors[1].line, line_of(&text, "(at: (15, 20)"));
    assert!(errors[1].message.contains(
        "crosswalk entry at row 15, column 20 is on `X`, which is not a crosswalk symbol"
    ));
}

#[test]
fn crosswalk_entry_outside_the_map_is_rejected() {
    let text = edit("(at: (15, 21),", "(at: (40, 21),");
    let err = load_err(&text);
    assert_has(
        &err,
        line_of(&text, "(at: (40, 21)"),
        "crosswalk entry at row 40, column 21 is outside the 34 × 26 map",
    );
}

#[test]
fn crosswalk_visibility_must_be_low_or_high() {
    let text = edit(
        "visibility: Low),\n        (at: (15, 6)",
        "visibility: Medium),\n        (at: (15, 6)",
    );
    let err = load_err(&text);
    assert_one(&err, line_of(&text, "Medium"), "Medium");
}

#[test]
fn duplicate_or_reserved_crosswalk_names_are_rejected() {
    let text = edit("name: \"r2\", visibility", "name: \"r1\", visibility");
    assert_one(
        &load_err(&text),
        line_of(&text, "(at: (15, 6)"),
        "crosswalk name `r1` is used twice",
    );
    let text = edit("name: \"r2\", visibility", "name: \"none\", visibility");
    assert_one(
        &load_err(&text),
        line_of(&text, "(at: (15, 6)"),
        "`none` cannot be a crosswalk name",
    );
}

#[test]
fn region_leaving_the_map_is_rejected() {
    let text = edit(
        "(name: \"b2\", rows: (0, 14), cols: (15, 25))",
        "(name: \"b2\", rows: (0, 14), cols: (15, 26))",
    );
    let err = load_err(&text);
    let line = line_of(&text, "cols: (15, 26)");
    assert_has(
        &err,
        line,
        "region `b2` covers rows 0..=14 and columns 15..=26, which is empty or leaves the 34 × 26 map",
    );
}

#[test]
fn cell_in_no_region_is_rejected() {
    let text = edit(
        "        (name: \"r1\", rows: (0, 14), cols: (14, 14)),\n",
        "",
    );
    assert_one(
        &load_err(&text),
        line_of(&text, "    regions: ["),
        "the cell at row 0, column 14 is in no region (and 1 more cell)",
    );
}

#[test]
fn entry_traffic_that_does_not_sum_to_one_is_rejected() {
    let text = edit(
        "entry_traffic: [0.3333333333333333, 0.3333333333333333, 0.3333333333333334]",
        "entry_traffic: [0.5, 0.25, 0.2]",
    );
    assert_one(
        &load_err(&text),
        line_of(&text, "entry_traffic:"),
        "`entry_traffic` sums to 0.95, expected 1",
    );
    let text = edit(
        "entry_traffic: [0.3333333333333333, 0.3333333333333333, 0.3333333333333334]",
        "entry_traffic: [0.5, 0.5]",
    );
    assert_one(
        &load_err(&text),
        line_of(&text, "entry_traffic:"),
        "`entry_traffic` has 2 entries, expected 3",
    );
}

#[test]
fn wait_row_that_is_not_a_distribution_is_reported_at_the_row() {
    let text = edit("[0.25, 0.5, 0.25],", "[0.25, 0.5, 0.2],");
    assert_one(
        &load_err(&text),
        line_of(&text, "[0.25, 0.5, 0.2],"),
        "`wait_traffic` row 1 (from `light`) sums to 0.95, expected 1",
    );
    let text = edit("[0.0, 0.25, 0.75],", "[-0.25, 0.5, 0.75],");
    assert_one(
        &load_err(&text),
        line_of(&text, "[-0.25, 0.5, 0.75],"),
        "`wait_traffic` row 2 (from `heavy`) contains -0.25, which is not a probability in [0, 1]",
    );
    let text = edit("            [0.0, 0.25, 0.75],\n", "");
    assert_one(
        &load_err(&text),
        line_of(&text, "wait_traffic:"),
        "`wait_traffic` has 2 rows, expected one per traffic level (3)",
    );
}

#[test]
fn traffic_levels_must_be_distinct_and_not_na() {
    let text = edit(
        "traffic: [\"none\", \"light\", \"heavy\"]",
        "traffic: [\"none\", \"na\", \"heavy\"]",
    );
    assert_one(
        &load_err(&text),
        line_of(&text, "traffic: [\"none\""),
        "`na` cannot be a traffic level",
    );
    let text = edit(
        "traffic: [\"none\", \"light\", \"heavy\"]",
        "traffic: [\"none\", \"light\", \"light\"]",
    );
    assert_one(
        &load_err(&text),
        line_of(&text, "traffic: [\"none\""),
        "traffic level `light` is listed twice",
    );
}

#[test]
fn open_success_must_be_a_positive_probability() {
    for bad in ["0.0", "1.5"] {
        let text = edit("open_success: 1.0", &format!("open_success: {bad}"));
        assert_one(
            &load_err(&text),
            line_of(&text, "open_success:"),
            "expected a probability in (0, 1]",
        );
    }
}

#[test]
fn negative_cost_is_rejected() {
    let text = edit("wait: 1.0)", "wait: -1.0)");
    assert_one(
        &load_err(&text),
        line_of(&text, "costs: ("),
        "cost `wait` is -1, expected a finite non-negative number",
    );
}

#[test]
fn unknown_task_room_is_reported_at_the_name() {
    let text = edit(
        "task: (start: \"d\", goal: \"s\")",
        "task: (start: \"d\", goal: \"x\")",
    );
    let (line, col) = pos_of(&text, "\"x\")");
    let err = load_err(&text);
    assert_one(
        &err,
        line,
        "the task's goal `x` is not a room on the map (rooms: a, b, c, ",
    );
    assert!(
        err.to_string()
            .starts_with(&format!("domain.ron:{line}:{col}:")),
        "{err}"
    );
}

/// The bundled map with both east–west crosswalks bricked up: north and south are cut apart.
fn split_campus() -> String {
    let row15 = "\"X X X X X X C X X X X X X X X X X X X X X C X X X X\", // 15";
    edit(row15, &row15.replace('C', "X"))
        .replace(
            "        (at: (15, 6), name: \"r2\", visibility: High),\n",
            "",
        )
        .replace(
            "        (at: (15, 21), name: \"r3\", visibility: Low),\n",
            "",
        )
}

#[test]
fn rooms_sealed_off_are_reported_at_load_with_the_cell_and_room() {
    // North and south cut apart: the southern rooms cannot reach `d`, the task's start. One
    // problem for the whole southern part, at its first room in map order.
    let text = split_campus();
    let err = load_err(&text);
    let errors = err.problems();
    assert_eq!(errors.len(), 1, "{err}");
    let (line, col) = (row_line(&text, 21), 52);
    assert_eq!(
        err.to_string(),
        format!(
            "domain.ron:{line}:{col}: room `o` at row 21, column 21 (and rooms sealed off with \
             it: `p`, `z`, `v`, `w`, `y`, `t`, `u`, `q`, `r`, `s`) cannot reach room `d` at row \
             6, column 6 (the task's start): no walkable path joins them, and every walkable \
             cell must reach every room"
        )
    );
    // With the start in the south, the northern part is the one reported.
    let south = text.replace("start: \"d\"", "start: \"s\"");
    let err = load_err(&south);
    let e = &err.problems()[0];
    assert!(
        e.message
            .starts_with("room `f` at row 2, column 4 (and rooms "),
        "{e}"
    );
    assert!(
        e.message
            .contains("cannot reach room `s` at row 31, column 19 (the task's start)"),
        "{e}"
    );
}

/// `text` with map row `row`'s cells `cols` set to `X`.
fn wall(text: &str, row: usize, cols: &[usize]) -> String {
    let line = text.lines().nth(row_line(text, row) - 1).unwrap();
    let open = line.find('"').unwrap();
    let close = open + 1 + line[open + 1..].find('"').unwrap();
    let mut cells: Vec<&str> = line[open + 1..close].split(' ').collect();
    for &c in cols {
        cells[c] = "X";
    }
    let new = format!("{}{}{}", &line[..=open], cells.join(" "), &line[close..]);
    text.replacen(line, &new, 1)
}

#[test]
fn a_walkable_pocket_without_rooms_is_reported_at_its_first_cell() {
    // A ring of walls in the open south: rows 18–19, columns 14–16 are cut off.
    let mut text = bundled::DOMAIN.to_string();
    for (row, cols) in [
        (17, &[13, 14, 15, 16, 17][..]),
        (18, &[13, 17]),
        (19, &[13, 17]),
        (20, &[13, 14, 15, 16, 17]),
    ] {
        text = wall(&text, row, cols);
    }
    let err = load_err(&text);
    assert_one(
        &err,
        row_line(&text, 18),
        "the pocket of 6 walkable cells at row 18, column 14 cannot reach room `d` at row 6, \
         column 6 (the task's start): no walkable path joins them, and every walkable cell must \
         reach every room",
    );
}

#[test]
fn empty_and_absurd_maps_are_rejected_before_any_work() {
    let start = bundled::DOMAIN.find("    map: [").unwrap();
    let end = start + bundled::DOMAIN[start..].find("    ],").unwrap() + "    ],".len();
    let with_map = |rows: &str| {
        format!(
            "{}    map: [{rows}],{}",
            &bundled::DOMAIN[..start],
            &bundled::DOMAIN[end..]
        )
    };
    let text = with_map("");
    assert_one(
        &load_err(&text),
        line_of(&text, "map: []"),
        "the map has no rows",
    );
    let text = with_map("\"\"");
    assert_one(
        &load_err(&text),
        line_of(&text, "map: [\"\"]"),
        "map row 0 is empty",
    );
    // 10 rows of 1 000 001 cells (judged by row 0, before the other rows are read).
    let wide = format!("\"{}\"", ". ".repeat(1_000_001));
    let text = with_map(&format!("{wide}{}", ", \".\"".repeat(9)));
    assert_one(
        &load_err(&text),
        line_of(&text, "map: [\""),
        "the map is 10 rows × 1000001 columns (as row 0), more than the limit of 10000000 cells",
    );
    // The limit on the total of ragged rows is tested in the unit tests with a small limit.
}

/// The bundled file with its map replaced by `rows`, one string per line.
fn with_rows(rows: &[String]) -> String {
    let start = bundled::DOMAIN.find("    map: [").unwrap();
    let end = start + bundled::DOMAIN[start..].find("    ],").unwrap() + "    ],".len();
    let rows: String = rows.iter().map(|r| format!("        \"{r}\",\n")).collect();
    format!(
        "{}    map: [\n{rows}    ],{}",
        &bundled::DOMAIN[..start],
        &bundled::DOMAIN[end..]
    )
}

/// Locating a problem in each of many map rows was quadratic (each row's position was found by
/// a scan from the start): 1000 ragged rows give the first 100 in order, each at its own row's
/// line, and a count of the rest (a correctness test: docs/reliability.md has the timing).
#[test]
fn a_thousand_ragged_rows_are_located_in_order_and_capped() {
    let mut rows = vec![". . .".to_string()];
    rows.extend((1..=1000).map(|_| ". .".to_string()));
    let text = with_rows(&rows);
    let first = line_of(&text, "map: [") + 1;
    let errors = load_err(&text).problems().to_vec();
    assert_eq!(errors.len(), 101);
    for (k, e) in errors[..100].iter().enumerate() {
        assert_eq!((e.line, e.column), (first + 1 + k, 9), "{e}");
        assert_eq!(
            e.message,
            format!(
                "map row {} has 2 cells, but row 0 has 3: every row must have the same length",
                k + 1
            )
        );
    }
    assert_eq!(
        errors[100].to_string(),
        "domain.ron:?: … and 900 more problems"
    );
}

/// The same for cells walled in, found per cell in map order.
#[test]
fn a_thousand_walled_in_cells_are_located_in_order_and_capped() {
    let rows: Vec<String> = (0..1000)
        .map(|r| if r % 2 == 0 { "X X X" } else { "X . X" }.to_string())
        .collect();
    let text = with_rows(&rows);
    let first = line_of(&text, "map: [") + 1;
    let errors = load_err(&text).problems().to_vec();
    assert_eq!(errors.len(), 101);
    for (k, e) in errors[..100].iter().enumerate() {
        let row = 2 * k + 1;
        assert_eq!((e.line, e.column), (first + row, 12), "{e}");
        assert_eq!(
            e.message,
            format!(
                "free cell at row {row}, column 1 is walled in: none of its four neighbours is \
                 walkable"
            )
        );
    }
    // 500 walled-in cells; the regions and the task of the bundled file do not fit this map.
    assert!(errors[100].message.starts_with("… and "), "{}", errors[100]);
    let more: usize = errors[100].message["… and ".len()..]
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(more >= 400, "{}", errors[100]);
}

/// A 3000 × 3000 map under the limit on cells aborted while building its model (about 1.6 KB
/// per state): the state count is checked before anything per state is built.
#[test]
fn a_map_with_too_many_states_is_refused_before_its_model_is_built() {
    let row = vec!["."; 1500].join(" ");
    let text = with_rows(&vec![row; 1500]);
    let err = load_err(&text);
    assert!(
        err.problems().iter().any(|e| e.message
            == format!(
                "the model would have 2250000 states, more than the limit of {}",
                cas_campus::MAX_STATES
            )),
        "{err}"
    );
}

#[test]
fn a_cost_too_large_to_sum_is_refused_at_its_entry() {
    let text = edit("move: 1.0", "move: 1e308");
    assert_one(
        &load_err(&text),
        line_of(&text, "costs: ("),
        "cost `move` is 1e308, more than the largest accepted cost 1e100: larger costs can \
         overflow the sums of costs the solver computes",
    );
}

#[test]
fn all_problems_are_reported_at_once_in_file_order() {
    let text = edit(ROW_4, &ROW_4.replacen('M', "Q", 1))
        .replacen("wait: 1.0)", "wait: -1.0)", 1)
        .replacen("goal: \"s\"", "goal: \"x\"", 1);
    let err = load_err(&text);
    let lines: Vec<usize> = err.problems().iter().map(|e| e.line).collect();
    assert_eq!(
        lines,
        [
            line_of(&text, "Q . . L"),
            line_of(&text, "costs: ("),
            line_of(&text, "goal: \"x\"")
        ],
        "{err}"
    );
    assert_eq!(err.to_string().lines().count(), 3);
    assert!(
        err.to_string()
            .lines()
            .all(|l| l.starts_with("domain.ron:"))
    );
}

#[test]
fn two_entries_for_one_crosswalk_are_rejected() {
    let text = edit(
        "        (at: (15, 21), name: \"r3\", visibility: Low),\n",
        "        (at: (15, 21), name: \"r3\", visibility: Low),\n        (at: (15, 21), name: \"r4\", visibility: High),\n",
    );
    assert_one(
        &load_err(&text),
        line_of(&text, "name: \"r4\""),
        "crosswalk at row 15, column 21 has two entries",
    );
}

#[test]
fn region_needs_a_name_and_at_most_1000_of_them() {
    let text = edit("(name: \"b2\", rows", "(name: \"\", rows");
    let err = load_err(&text);
    let line = line_of(&text, "(name: \"\", rows");
    assert_has(&err, line, "a region needs a non-empty name");
    let many: String = (0..1001)
        .map(|k| format!("        (name: \"z{k}\", rows: (0, 0), cols: (0, 0)),\n"))
        .collect();
    let text = edit("    regions: [\n", &format!("    regions: [\n{many}"));
    assert_one(
        &load_err(&text),
        line_of(&text, "    regions: ["),
        "more than 1000 regions",
    );
}

#[test]
fn a_crosswalk_needs_a_traffic_level() {
    let text = edit("traffic: [\"none\", \"light\", \"heavy\"]", "traffic: []");
    let err = load_err(&text);
    let line = line_of(&text, "traffic: []");
    assert_has(&err, line, "a crosswalk needs at least one traffic level");
}

#[test]
fn a_room_symbol_cannot_look_like_a_cell_name() {
    let text = edit("\"a\": Room,", "\"(0,1)\": Room,");
    let text = text.replacen(". X X X . L d X a L", ". X X X . L d X (0,1) L", 1);
    assert_one(
        &load_err(&text),
        line_of(&text, "\"(0,1)\": Room"),
        "room symbol `(0,1)` cannot start with `(`",
    );
}
