//! cas-explicit with the solver: Storm's checked example and file round trips solve the same.

use std::path::PathBuf;

use cas_explicit::{ExplicitMdp, write};
use cas_solver::{Method, SolverConfig, SparseSsp, solve};
use cas_ssp::generate::{GridWorld, RandomMdp};
use cas_ssp::{Ssp, Tolerance, check};

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../crates/cas-explicit/tests/data")
        .join(name)
}

/// Storm 2.0.0 (stormpy), `Rmin=? [F "goal"]` with INTERVAL_ITERATION at its default precision
/// on these files; the exact values are 10/3, 4/3, 0.
const STORM_INTERVAL_ITERATION: [f64; 3] = [3.3333324438033074, 1.3333331716006014, 0.0];

#[test]
fn checked_example_solves_to_storms_values_in_both_dialects() {
    for (tra, lab, trew) in [
        ("m.tra", "m.lab", "m.trew"),
        ("m_prism.tra", "m_prism.lab", "m_prism.trew"),
    ] {
        let m = ExplicitMdp::read(&data(tra), &data(lab), Some(&data(trew)), "goal").unwrap();
        assert!(check(&m, Tolerance::default()).is_empty());
        let sparse = SparseSsp::compile(&m).unwrap();
        for method in Method::ALL {
            let sol = solve(&sparse, &SolverConfig::new(method, 1e-9)).unwrap();
            let exact = [10.0 / 3.0, 4.0 / 3.0, 0.0];
            for (s, (&v, &e)) in sol.values.iter().zip(&exact).enumerate() {
                assert!(
                    (v - e).abs() <= 1e-8,
                    "{tra} {method}: V({s}) = {v}, expected {e}"
                );
                // Storm's interval iteration is within its own 1e-6 (relative) of the truth.
                assert!((v - STORM_INTERVAL_ITERATION[s]).abs() <= 1e-5);
            }
        }
    }
}

#[test]
fn solving_the_written_files_equals_solving_the_generator() {
    // (The tests crate has no tempfile dependency: a private directory, removed at the end.)
    let dir = std::env::temp_dir().join(format!("cas-it-explicit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let models: Vec<(&str, Box<dyn Ssp>)> = vec![
        ("grid", Box::new(GridWorld::square(2_500))),
        ("random", Box::new(RandomMdp::generate(2_000, 4, 4, 11))),
    ];
    for (name, m) in models {
        let p = |ext: &str| dir.join(format!("{name}.{ext}"));
        write(m.as_ref(), &p("tra"), &p("lab"), &p("trew"), "goal").unwrap();
        let back = ExplicitMdp::read(&p("tra"), &p("lab"), Some(&p("trew")), "goal").unwrap();
        let cfg = SolverConfig::default();
        let direct = solve(&SparseSsp::compile(m.as_ref()).unwrap(), &cfg).unwrap();
        let via_files = solve(&SparseSsp::compile(&back).unwrap(), &cfg).unwrap();
        assert_eq!(direct.values, via_files.values, "{name}");
        assert_eq!(direct.policy, via_files.policy, "{name}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The `.tra` parser and the solver's compile share `cas_ssp::ROW_SUM_TOLERANCE` (and sum a
/// row in the same order), so a file that reads compiles, and a row the solver would reject is
/// reported by the parser at its line: around the tolerance and at the 0.9999995 row that used
/// to read (1e-6) and then fail to compile (1e-9).
#[test]
fn the_parser_and_the_solver_accept_the_same_row_sums() {
    use cas_explicit::FileNames;
    use cas_ssp::generate::TableSsp;
    let lab = "#DECLARATION\ninit goal\n#END\n0 init\n1 goal\n";
    for second in [
        "0.5",
        "0.4999999999",
        "0.4999999995",
        "0.49999999905",
        "0.49999999895",
        "0.4999999985",
        "0.4999995",
        "0.5000000005",
        "0.5000000015",
    ] {
        let p: f64 = second.parse().unwrap();
        let tra = format!("mdp\n0 0 0 0.5\n0 0 1 {second}\n");
        let parsed = ExplicitMdp::parse(&tra, lab, None, "goal", &FileNames::default());
        let table = TableSsp {
            rows: vec![vec![(0, 1.0, vec![(0, 0.5), (1, p)])], vec![]],
            goals: vec![1],
            s0: 0,
        };
        let compiled = SparseSsp::compile(&table);
        assert_eq!(
            parsed.is_ok(),
            compiled.is_ok(),
            "row 0.5 + {second}: parser {parsed:?}, solver {compiled:?}"
        );
        if let Ok(m) = parsed {
            SparseSsp::compile(&m).unwrap();
        }
    }
    let err = ExplicitMdp::parse(
        "mdp\n0 0 0 0.5\n0 0 1 0.4999995\n",
        lab,
        None,
        "goal",
        &FileNames::default(),
    )
    .unwrap_err();
    assert_eq!(
        err.to_string(),
        "model.tra:2: the probabilities of state 0 choice 0 sum to 0.9999994999999999, expected 1 \
         (within 1e-9)"
    );
}
