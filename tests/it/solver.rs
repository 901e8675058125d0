//! cas-explicit → cas-solver: the checked example from Storm read from the explicit format and
//! solved by every method, and generated models round-tripping through the solver.

use cas_explicit::{ExplicitMdp, FileNames};
use cas_solver::{Method, SolverConfig, SparseSsp, Unreachable, solve};
use cas_ssp::generate::RandomMdp;

const TRA: &str = "mdp\n0 0 0 0.5\n0 0 1 0.5\n0 1 2 1\n1 0 0 0.1\n1 0 2 0.9\n1 1 0 1\n2 0 2 1\n";
const LAB: &str = "#DECLARATION\ninit goal\n#END\n0 init\n2 goal\n";
const TREW: &str = "0 0 0 1\n0 0 1 1\n0 1 2 5\n1 0 0 1\n1 0 2 1\n1 1 0 1\n";

#[test]
fn storm_checked_example_from_explicit_files() {
    let mdp = ExplicitMdp::parse(TRA, LAB, Some(TREW), "goal", &FileNames::default()).unwrap();
    let m = SparseSsp::compile(&mdp).unwrap();
    assert_eq!((m.n_states(), m.n_rows(), m.n_transitions()), (3, 4, 6));
    for method in Method::ALL {
        let sol = solve(&m, &SolverConfig::new(method, 1e-10)).unwrap();
        let want = [10.0 / 3.0, 4.0 / 3.0, 0.0];
        for (g, w) in sol.values.iter().zip(want) {
            assert!((g - w).abs() < 1e-9, "{method}: {:?}", sol.values);
        }
        assert!(sol.precision_bound <= 1e-9, "{method}");
    }
}

#[test]
fn random_mdps_solve_identically_directly_and_compiled_twice() {
    for seed in 0..5 {
        let model = RandomMdp::generate(200, 3, 4, seed);
        let a = SparseSsp::compile(&model).unwrap();
        let b = SparseSsp::compile(&model).unwrap();
        let cfg = SolverConfig {
            unreachable: Unreachable::Infinite,
            ..SolverConfig::default()
        };
        let x = solve(&a, &cfg).unwrap();
        let y = solve(&b, &cfg).unwrap();
        assert_eq!(x, y);
        assert!(x.values[0].is_finite());
    }
}
