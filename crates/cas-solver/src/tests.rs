//! Behaviour tests of the public API on closed-form models, error paths and random MDPs.

use cas_ssp::generate::{GridWorld, Perturbed, RandomMdp};
use cas_ssp::{ActionId, Ssp, StateId};
use proptest::prelude::*;

use crate::*;

use cas_ssp::generate::TableSsp as Table;

/// The checked example from Storm: V = [10/3, 4/3, 0].
fn storm_example() -> Table {
    Table {
        rows: vec![
            vec![(0, 1.0, vec![(0, 0.5), (1, 0.5)]), (1, 5.0, vec![(2, 1.0)])],
            vec![(0, 1.0, vec![(0, 0.1), (2, 0.9)]), (1, 1.0, vec![(0, 1.0)])],
            vec![(0, 0.0, vec![(2, 1.0)])],
        ],
        goals: vec![2],
        s0: 0,
    }
}

fn cfg(method: Method, precision: f64) -> SolverConfig {
    SolverConfig::new(method, precision)
}

fn solve_all(t: &dyn Ssp, precision: f64) -> Vec<Solution> {
    let m = SparseSsp::compile(t).unwrap();
    Method::ALL
        .iter()
        .map(|&meth| solve(&m, &cfg(meth, precision)).unwrap_or_else(|e| panic!("{meth}: {e}")))
        .collect()
}

fn a(i: usize) -> Option<ActionId> {
    Some(ActionId::new(i))
}

/// max_s |B·v − v| over finite states (goal = 0, infinite states skipped).
fn residual(m: &SparseSsp, v: &[f64]) -> f64 {
    let mut out = vec![0.0; v.len()];
    m.bellman_sweep(v, &mut out);
    v.iter()
        .zip(&out)
        .filter(|(x, _)| x.is_finite())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// The policy picks a row of minimal Q (within rounding) at every finite non-goal state.
fn assert_greedy(m: &SparseSsp, sol: &Solution) {
    for s in 0..m.n_states() {
        let s = StateId::new(s);
        let rows = m.rows(s);
        if m.is_goal(s) || !sol.values[s.index()].is_finite() {
            continue;
        }
        let best = sol.q[rows.clone()]
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let r = m
            .find_row(s, sol.policy[s.index()].expect("policy at a finite state"))
            .unwrap();
        let tol = 1e-9 * (1.0 + best.abs());
        assert!(
            sol.q[r] <= best + tol,
            "state {s}: Q {} vs best {best}",
            sol.q[r]
        );
    }
}

#[test]
fn storm_checked_example_is_exact_for_every_method() {
    for sol in solve_all(&storm_example(), 1e-10) {
        let want = [10.0 / 3.0, 4.0 / 3.0, 0.0];
        for (got, want) in sol.values.iter().zip(want) {
            assert!(
                (got - want).abs() <= 1e-9,
                "{}: {:?}",
                sol.method,
                sol.values
            );
            assert!(
                (got - want).abs() <= sol.precision_bound + 1e-15,
                "{}",
                sol.method
            );
        }
        assert!(
            sol.precision_bound <= 1e-9,
            "{}: {}",
            sol.method,
            sol.precision_bound
        );
        assert_eq!(sol.policy, vec![a(0), a(0), None], "{}", sol.method);
        // Q per row: s0 a0 = 10/3, s0 a1 = 5, s1 a0 = 4/3, s1 a1 = 1 + 10/3.
        let q = [10.0 / 3.0, 5.0, 4.0 / 3.0, 13.0 / 3.0];
        for (got, want) in sol.q.iter().zip(q) {
            assert!((got - want).abs() <= 1e-9);
        }
    }
}

#[cfg(feature = "lu")]
#[test]
fn policy_iteration_is_exact_to_rounding_with_lu() {
    let m = SparseSsp::compile(&storm_example()).unwrap();
    let sol = solve(&m, &cfg(Method::PolicyIteration, 1e-6)).unwrap();
    assert!((sol.values[0] - 10.0 / 3.0).abs() < 1e-14);
    assert!((sol.values[1] - 4.0 / 3.0).abs() < 1e-14);
    assert!(sol.precision_bound < 1e-11, "{}", sol.precision_bound);
    assert_eq!(sol.stats.lu_evaluations, sol.iterations);
}

#[test]
fn geometric_retry_costs_c_over_p() {
    for (p, c) in [(0.5, 1.0), (0.1, 2.0), (0.9, 3.5), (0.01, 1.0)] {
        let t = Table {
            rows: vec![vec![(0, c, vec![(0, 1.0 - p), (1, p)])], vec![]],
            goals: vec![1],
            s0: 0,
        };
        for sol in solve_all(&t, 1e-9) {
            assert!(
                (sol.values[0] - c / p).abs() <= 1e-8 * (c / p),
                "{} p={p}: {}",
                sol.method,
                sol.values[0]
            );
            assert!(sol.precision_bound.is_finite(), "{}", sol.method);
        }
    }
}

#[test]
fn deterministic_chain_sums_its_costs() {
    let n = 200;
    let rows = (0..n)
        .map(|s| {
            if s + 1 == n {
                vec![]
            } else {
                vec![(0, (s % 7) as f64 + 0.5, vec![(s + 1, 1.0)])]
            }
        })
        .collect();
    let t = Table {
        rows,
        goals: vec![n - 1],
        s0: 0,
    };
    let want: Vec<f64> = (0..n)
        .map(|s| (s..n - 1).map(|k| (k % 7) as f64 + 0.5).sum())
        .collect();
    for sol in solve_all(&t, 1e-9) {
        for (g, w) in sol.values.iter().zip(&want) {
            assert!((g - w).abs() <= 1e-9 * w.max(1.0), "{}", sol.method);
        }
    }
}

/// s0 can go to the goal for 5 or gamble for 1: 50% goal, 50% a dead end d (self-loop).
fn dead_end() -> Table {
    Table {
        rows: vec![
            vec![(0, 1.0, vec![(1, 0.5), (2, 0.5)]), (1, 5.0, vec![(1, 1.0)])],
            vec![],
            vec![(0, 1.0, vec![(2, 1.0)])],
        ],
        goals: vec![1],
        s0: 0,
    }
}

#[test]
fn dead_end_is_an_error_or_infinite() {
    let m = SparseSsp::compile(&dead_end()).unwrap();
    let e = solve(&m, &SolverConfig::default()).unwrap_err();
    assert_eq!(
        e,
        SolveError::GoalUnreachable {
            states: vec![StateId::new(2)]
        }
    );
    assert_eq!(
        e.to_string(),
        "no policy reaches the goal with probability 1 from 1 state: 2 (solve with unreachable = infinite to give them value +inf)"
    );
    for method in Method::ALL {
        let c = SolverConfig {
            unreachable: Unreachable::Infinite,
            ..cfg(method, 1e-9)
        };
        let sol = solve(&m, &c).unwrap();
        assert_eq!(sol.values[2], f64::INFINITY);
        assert!((sol.values[0] - 5.0).abs() < 1e-9, "{method}");
        assert_eq!(sol.policy, vec![a(1), None, None]);
        assert_eq!(sol.q[0], f64::INFINITY);
        assert_eq!(sol.q[2], f64::INFINITY);
        assert!(sol.q.iter().all(|q| !q.is_nan()));
    }
}

#[test]
fn unreachable_goal_names_the_first_states() {
    // Eight states in a cycle, the goal is isolated.
    let mut rows: Vec<_> = (0..8)
        .map(|s| vec![(0, 1.0, vec![((s + 1) % 8, 1.0)])])
        .collect();
    rows.push(vec![]);
    let t = Table {
        rows,
        goals: vec![8],
        s0: 0,
    };
    let m = SparseSsp::compile(&t).unwrap();
    let e = solve(&m, &SolverConfig::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "no policy reaches the goal with probability 1 from 8 states: 0, 1, 2, 3, 4 and 3 more (solve with unreachable = infinite to give them value +inf)"
    );
    let c = SolverConfig {
        unreachable: Unreachable::Infinite,
        ..SolverConfig::default()
    };
    let sol = solve(&m, &c).unwrap();
    assert!(sol.values[..8].iter().all(|v| *v == f64::INFINITY));
    assert!(sol.policy.iter().all(Option::is_none));
    // No goal at all: every state is unreachable.
    let t = Table {
        rows: vec![vec![(0, 1.0, vec![(0, 1.0)])]],
        goals: vec![],
        s0: 0,
    };
    let e = solve(&SparseSsp::compile(&t).unwrap(), &SolverConfig::default()).unwrap_err();
    assert_eq!(
        e,
        SolveError::GoalUnreachable {
            states: vec![StateId::new(0)]
        }
    );
}

#[test]
fn the_proper_policy_avoids_a_zero_cost_trap() {
    // a0 is cheap (1) but lands in a free absorbing trap half the time: its expected cost is
    // finite (1), yet it is improper. The answer over proper policies is a1 for 10.
    let t = Table {
        rows: vec![
            vec![
                (0, 1.0, vec![(1, 0.5), (2, 0.5)]),
                (1, 10.0, vec![(1, 1.0)]),
            ],
            vec![],
            vec![(0, 0.0, vec![(2, 1.0)])],
        ],
        goals: vec![1],
        s0: 0,
    };
    let m = SparseSsp::compile(&t).unwrap();
    for method in Method::ALL {
        let c = SolverConfig {
            unreachable: Unreachable::Infinite,
            ..cfg(method, 1e-9)
        };
        let sol = solve(&m, &c).unwrap();
        assert!(
            (sol.values[0] - 10.0).abs() < 1e-9,
            "{method}: {:?}",
            sol.values
        );
        assert_eq!(sol.policy[0], a(1));
    }
}

#[test]
fn zero_cost_cycles_are_collapsed_so_iteration_from_below_converges() {
    // s0 ⇄ s1 for free; s1 exits for 3, s0 for 5; s2 has a free self-loop and an exit for 2.
    let t = Table {
        rows: vec![
            vec![(0, 0.0, vec![(1, 1.0)]), (1, 5.0, vec![(3, 1.0)])],
            vec![(0, 0.0, vec![(0, 1.0)]), (1, 3.0, vec![(3, 1.0)])],
            vec![(0, 0.0, vec![(2, 1.0)]), (1, 2.0, vec![(3, 0.5), (0, 0.5)])],
            vec![],
        ],
        goals: vec![3],
        s0: 2,
    };
    let m = SparseSsp::compile(&t).unwrap();
    for method in Method::ALL {
        let sol = solve(&m, &cfg(method, 1e-9)).unwrap();
        let want = [3.0, 3.0, 2.0 + 1.5, 0.0];
        for (g, w) in sol.values.iter().zip(want) {
            assert!((g - w).abs() < 1e-8, "{method}: {:?}", sol.values);
        }
        assert!(
            sol.precision_bound <= 1e-8,
            "{method}: {}",
            sol.precision_bound
        );
        // s0 walks to s1 for free, s1 exits, s2 takes its exit.
        assert_eq!(sol.policy, vec![a(0), a(1), a(1), None], "{method}");
        assert_eq!(sol.stats.collapsed_states, 1);
        assert_greedy(&m, &sol);
    }
}

/// Costs near the top of f64: V(s1) = 2·1e308 does not fit (V(s0) neither). Every method
/// and envelope says so at once, naming s1 (it used to sweep a million times, 83 s on this
/// model, and end "did not converge"), also when warm values start the sweeps below it.
#[test]
fn overflowing_values_are_an_error_naming_the_state() {
    let t = Table {
        rows: vec![
            vec![(0, 1.0, vec![(1, 1.0)])],
            vec![(0, 1e308, vec![(1, 0.5), (2, 0.5)])],
            vec![],
        ],
        goals: vec![2],
        s0: 0,
    };
    let m = SparseSsp::compile(&t).unwrap();
    let overflow = SolveError::Overflow {
        state: StateId::new(1),
    };
    let below = [1e307, 1e307, 0.0];
    let policy = [a(0), a(0), None];
    for method in Method::ALL {
        for envelope in Envelope::ALL {
            let c = SolverConfig {
                envelope,
                ..cfg(method, 1e-6)
            };
            assert_eq!(solve(&m, &c), Err(overflow.clone()), "{method} {envelope}");
            for hint in [
                WarmStart {
                    values: Some(&below),
                    policy: None,
                },
                WarmStart {
                    values: Some(&below),
                    policy: Some(&policy),
                },
            ] {
                assert_eq!(
                    solve_warm(&m, &c, &hint),
                    Err(overflow.clone()),
                    "{method} {envelope} warm"
                );
            }
        }
    }
    assert_eq!(
        overflow.to_string(),
        "values overflowed: a cost or value is not finite at state 1 (expected costs beyond \
         about 1.8e308 do not fit in a 64-bit float); scale the costs down"
    );
}

#[test]
fn not_converged_returns_the_partial_iterate_with_its_bound() {
    let m = SparseSsp::compile(&GridWorld::square(400)).unwrap();
    let c = SolverConfig {
        max_iterations: 3,
        ..SolverConfig::default()
    };
    match solve(&m, &c).unwrap_err() {
        SolveError::NotConverged {
            iterations,
            residual,
            partial,
        } => {
            assert_eq!(iterations, 3);
            assert!(partial.precision_bound.is_finite() && partial.precision_bound > 1e-6);
            assert_eq!(residual, partial.precision_bound);
            let msg = SolveError::NotConverged {
                iterations,
                residual,
                partial,
            }
            .to_string();
            assert!(
                msg.starts_with(
                    "interval-iteration did not converge within 3 iterations (residual "
                ),
                "{msg}"
            );
            assert!(
                msg.ends_with("raise max_iterations or loosen precision"),
                "{msg}"
            );
        }
        other => panic!("{other}"),
    }
}

#[test]
fn invalid_configuration_and_warm_start_are_explained() {
    let m = SparseSsp::compile(&storm_example()).unwrap();
    let e = solve(&m, &cfg(Method::GaussSeidel, 0.0)).unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid solver configuration: precision must be a positive finite number, got 0"
    );
    let e = solve(&m, &cfg(Method::GaussSeidel, f64::NAN)).unwrap_err();
    assert!(matches!(e, SolveError::InvalidConfig { .. }));
    let e = solve(
        &m,
        &SolverConfig {
            max_iterations: 0,
            ..SolverConfig::default()
        },
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid solver configuration: max_iterations must be at least 1"
    );
    let short = [0.0; 2];
    let e = solve_warm(
        &m,
        &SolverConfig::default(),
        &WarmStart {
            values: Some(&short),
            policy: None,
        },
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid warm start: the values have 2 entries but the model has 3 states"
    );
    let pol = [None; 4];
    let e = solve_warm(
        &m,
        &SolverConfig::default(),
        &WarmStart {
            values: None,
            policy: Some(&pol),
        },
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid warm start: the policy have 4 entries but the model has 3 states"
    );
}

#[test]
fn bad_warm_hints_cost_time_not_correctness() {
    let m = SparseSsp::compile(&storm_example()).unwrap();
    // An improper policy (s0 → s1 → s0 via a1 forever) and nonsense values.
    let pol = [a(0), a(1), None];
    let vals = [f64::NAN, -3.0, 7.0];
    for method in Method::ALL {
        let sol = solve_warm(
            &m,
            &cfg(method, 1e-10),
            &WarmStart {
                values: Some(&vals),
                policy: Some(&pol),
            },
        )
        .unwrap();
        assert!((sol.values[0] - 10.0 / 3.0).abs() < 1e-9, "{method}");
        assert_eq!(sol.policy, vec![a(0), a(0), None]);
    }
    // An action the state does not offer is ignored.
    let pol = [Some(ActionId::new(9)), None, None];
    let sol = solve_warm(
        &m,
        &cfg(Method::PolicyIteration, 1e-9),
        &WarmStart {
            values: None,
            policy: Some(&pol),
        },
    )
    .unwrap();
    assert!((sol.values[0] - 10.0 / 3.0).abs() < 1e-12);
}

#[test]
fn warm_re_solve_after_refill_matches_cold() {
    let mut m = SparseSsp::compile(&GridWorld {
        width: 30,
        height: 30,
        slip: 0.1,
    })
    .unwrap();
    let first = solve(&m, &SolverConfig::default()).unwrap();
    m.refill(&GridWorld {
        width: 30,
        height: 30,
        slip: 0.11,
    })
    .unwrap();
    let cold = solve(&m, &cfg(Method::PolicyIteration, 1e-9)).unwrap();
    let warm = WarmStart {
        values: Some(&first.values),
        policy: Some(&first.policy),
    };
    for method in Method::ALL {
        let sol = solve_warm(&m, &cfg(method, 1e-7), &warm).unwrap();
        let err = sol
            .values
            .iter()
            .zip(&cold.values)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(
            err <= sol.precision_bound + 1e-9,
            "{method}: {err} > {}",
            sol.precision_bound
        );
        assert!(
            sol.precision_bound <= 1e-3,
            "{method}: {}",
            sol.precision_bound
        );
    }
    // Slip went up, so the old values are a proven lower bound on the new ones (without a
    // policy hint, interval iteration sweeps from the warm values).
    let values_only = WarmStart {
        values: Some(&first.values),
        policy: None,
    };
    let ii = solve_warm(&m, &SolverConfig::default(), &values_only).unwrap();
    assert!(ii.stats.warm_bounds.0, "{:?}", ii.stats);
    assert_eq!(ii.stats.warm_policy_rounds, 0);
    // With the policy hint it finishes by certified policy iteration instead, from the old
    // policy, which is still optimal.
    let ii = solve_warm(&m, &SolverConfig::default(), &warm).unwrap();
    assert_eq!(ii.stats.warm_policy_rounds, ii.iterations, "{:?}", ii.stats);
    assert!(ii.precision_bound <= 1e-6);
    let pi = solve_warm(&m, &cfg(Method::PolicyIteration, 1e-9), &warm).unwrap();
    assert!(
        pi.iterations < cold.iterations,
        "{} vs {}",
        pi.iterations,
        cold.iterations
    );
}

#[test]
fn restricting_to_reachable_states_solves_only_those() {
    // States 3 and 4 are unreachable from s0 = 0; 4 is even a dead end.
    let t = Table {
        rows: vec![
            vec![(0, 1.0, vec![(1, 1.0)])],
            vec![(0, 2.0, vec![(2, 1.0)])],
            vec![],
            vec![(0, 1.0, vec![(2, 1.0)])],
            vec![(0, 1.0, vec![(4, 1.0)])],
        ],
        goals: vec![2],
        s0: 0,
    };
    let m = SparseSsp::compile(&t).unwrap();
    assert!(matches!(
        solve(&m, &SolverConfig::default()),
        Err(SolveError::GoalUnreachable { .. })
    ));
    let c = SolverConfig {
        envelope: Envelope::Reachable,
        ..SolverConfig::default()
    };
    let sol = solve(&m, &c).unwrap();
    assert_eq!(sol.envelope, Some(vec![true, true, true, false, false]));
    assert!((sol.values[0] - 3.0).abs() < 1e-9 && (sol.values[1] - 2.0).abs() < 1e-9);
    assert!(sol.values[3].is_nan() && sol.values[4].is_nan());
    // Rows 2 and 3 belong to states 3 and 4 (the goal has none).
    assert!(sol.q[2].is_nan() && sol.q[3].is_nan() && !sol.q[1].is_nan());
    assert_eq!(sol.policy, vec![a(0), a(0), None, None, None]);
    assert_eq!(sol.stats.quotient_states, 2);
}

#[test]
fn goal_initial_state_and_tiny_models() {
    let t = Table {
        rows: vec![vec![]],
        goals: vec![0],
        s0: 0,
    };
    let m = SparseSsp::compile(&t).unwrap();
    for method in Method::ALL {
        let sol = solve(&m, &cfg(method, 1e-6)).unwrap();
        assert_eq!(sol.values, vec![0.0]);
        assert_eq!(sol.precision_bound, 0.0);
        assert_eq!(sol.policy, vec![None]);
    }
}

#[test]
fn grid_world_methods_agree_and_bounds_hold() {
    let m = SparseSsp::compile(&GridWorld::square(2500)).unwrap();
    let sols: Vec<Solution> = Method::ALL
        .iter()
        .map(|&me| solve(&m, &cfg(me, 1e-8)).unwrap())
        .collect();
    let exact = &sols[3].values;
    for sol in &sols {
        let err = sol
            .values
            .iter()
            .zip(exact)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err <= 1e-6, "{}: {err}", sol.method);
        assert!(
            residual(&m, &sol.values) <= 2.0 * sol.precision_bound + 1e-12,
            "{}",
            sol.method
        );
        assert_greedy(&m, sol);
    }
    assert!(sols[0].precision_bound <= 1e-8);
    assert!(sols[0].stats.bound_sweeps > 0);
}

fn proper_random(n: usize, a: usize, b: usize, seed: u64) -> (SparseSsp, Vec<Solution>) {
    let model = RandomMdp::generate(n, a, b, seed);
    let m = SparseSsp::compile(&model).unwrap();
    // Interval iteration certifies its bound, and with values near 1000 an absolute 1e-10
    // (1e-13 relative) is below what f64 rounding of the bounds allows on some instances
    // (`an_instance_interval_iteration_could_not_certify_at_1e_10`); 1e-7 is 1e-10 relative.
    // The other methods' stopping rules prove nothing, so they keep the tight precision.
    let c = |me| SolverConfig {
        unreachable: Unreachable::Infinite,
        ..cfg(
            me,
            if me == Method::IntervalIteration {
                1e-7
            } else {
                1e-10
            },
        )
    };
    let sols = Method::ALL
        .iter()
        .map(|&me| solve(&m, &c(me)).unwrap())
        .collect();
    (m, sols)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn random_mdps_every_method_agrees_and_proves_its_bound(
        n in 4usize..120, a in 1usize..4, b in 1usize..5, seed in any::<u64>()
    ) {
        // n ≥ b: RandomMdp::generate loops forever when max_successors > n_states.
        let (m, sols) = proper_random(n, a, b, seed);
        let exact = &sols[3].values;
        for sol in &sols {
            for (s, (x, y)) in sol.values.iter().zip(exact).enumerate() {
                if y.is_finite() {
                    // Interval iteration runs at 1e-7 (`proper_random`), the others at 1e-10.
                    let asked = if sol.method == Method::IntervalIteration { 1e-7 } else { 0.0 };
                    prop_assert!((x - y).abs() <= asked + 1e-8 * y.max(1.0), "{} s{}: {} vs {}", sol.method, s, x, y);
                    prop_assert!((x - y).abs() <= sol.precision_bound + 1e-9 * y.max(1.0));
                } else {
                    prop_assert_eq!(*x, f64::INFINITY);
                }
            }
            prop_assert!(sol.precision_bound.is_finite(), "{}", sol.method);
            prop_assert!(residual(&m, &sol.values) <= 2.0 * sol.precision_bound + 1e-9);
            assert_greedy(&m, sol);
        }
        // State 0 always reaches the goal under "always action 0".
        prop_assert!(exact[0].is_finite());
    }

    #[test]
    fn random_mdps_are_bit_identical_for_one_and_two_threads(
        n in 4usize..300, a in 1usize..4, b in 1usize..5, seed in any::<u64>(),
        blocks in 0usize..5
    ) {
        let m = SparseSsp::compile(&RandomMdp::generate(n, a, b, seed)).unwrap();
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        for method in Method::ALL {
            // Interval iteration at 1e-7: 1e-9 is below what its rounding allowance can prove
            // at values ~10³ on some instances (`NotConverged`: proptest-regressions/tests.txt).
            let precision = if method == Method::IntervalIteration { 1e-7 } else { 1e-9 };
            let c = SolverConfig {
                unreachable: Unreachable::Infinite,
                gauss_seidel_blocks: blocks,
                ..cfg(method, precision)
            };
            let x = one.install(|| solve(&m, &c)).unwrap();
            let y = two.install(|| solve(&m, &c)).unwrap();
            prop_assert_eq!(x.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                            y.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
            prop_assert_eq!(x.q.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                            y.q.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
            prop_assert_eq!(&x.policy, &y.policy);
            prop_assert_eq!(x.iterations, y.iterations);
            prop_assert_eq!(x.precision_bound.to_bits(), y.precision_bound.to_bits());
        }
    }
}

#[test]
fn large_grid_is_bit_identical_across_threads_with_many_blocks() {
    // Big enough for several Gauss–Seidel blocks and parallel Jacobi chunks.
    let m = SparseSsp::compile(&GridWorld::square(40_000)).unwrap();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    for method in [Method::IntervalIteration, Method::ValueIteration] {
        let c = SolverConfig {
            gauss_seidel_blocks: 6,
            ..cfg(method, 1e-6)
        };
        let x = one.install(|| solve(&m, &c)).unwrap();
        let y = two.install(|| solve(&m, &c)).unwrap();
        assert!(
            x.values
                .iter()
                .zip(&y.values)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
        assert_eq!(x.iterations, y.iterations);
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// The same solution bit for bit (values, Q, policy, counts, bound).
fn assert_same(x: &Solution, y: &Solution, what: &str) {
    assert_eq!(bits(&x.values), bits(&y.values), "{what}: values");
    assert_eq!(bits(&x.q), bits(&y.q), "{what}: q");
    assert_eq!(x.policy, y.policy, "{what}: policy");
    assert_eq!(x.iterations, y.iterations, "{what}: iterations");
    assert_eq!(
        x.precision_bound.to_bits(),
        y.precision_bound.to_bits(),
        "{what}: bound"
    );
    assert_eq!(x.stats, y.stats, "{what}: stats");
}

#[test]
fn the_cached_structure_is_kept_across_refills_and_gives_identical_results() {
    let grid = GridWorld {
        width: 20,
        height: 20,
        slip: 0.1,
    };
    let mut m = SparseSsp::compile(&grid).unwrap();
    let mut cache = SolveCache::new();
    assert!(cache.is_empty());
    let first = solve_cached(
        &m,
        &SolverConfig::default(),
        &WarmStart::default(),
        &mut cache,
    )
    .unwrap();
    assert!(!cache.is_empty());
    // A clone starts empty.
    assert!(cache.clone().is_empty());
    let warm = WarmStart {
        values: Some(&first.values),
        policy: Some(&first.policy),
    };
    for (eps, cost) in [(0.01, 1.0), (0.05, 1.0), (0.01, 2.0), (0.0, 1.0)] {
        let p = Perturbed {
            inner: &grid,
            eps,
            cost,
        };
        m.refill(&p).unwrap();
        let fresh = SparseSsp::compile(&p).unwrap();
        for method in Method::ALL {
            let c = cfg(method, 1e-8);
            for hint in [WarmStart::default(), warm] {
                let x = solve_cached(&m, &c, &hint, &mut cache).unwrap();
                let y = solve_warm(&fresh, &c, &hint).unwrap();
                assert_same(&x, &y, &format!("{method}, eps {eps}, cost ×{cost}"));
            }
        }
    }
    // Other settings rebuild the structure; going back reuses nothing stale.
    let restricted = SolverConfig {
        envelope: Envelope::Reachable,
        gauss_seidel_blocks: 3,
        ..SolverConfig::default()
    };
    let fresh = SparseSsp::compile(&Perturbed {
        inner: &grid,
        eps: 0.0,
        cost: 1.0,
    })
    .unwrap();
    for c in [restricted, SolverConfig::default()] {
        assert_same(
            &solve_cached(&m, &c, &WarmStart::default(), &mut cache).unwrap(),
            &solve(&fresh, &c).unwrap(),
            "settings",
        );
    }
}

#[test]
fn refill_with_a_changed_zero_cost_pattern_rebuilds_the_collapse() {
    // The model of `zero_cost_cycles_are_collapsed_...` with the free moves priced `c`.
    let table = |c: f64| Table {
        rows: vec![
            vec![(0, c, vec![(1, 1.0)]), (1, 5.0, vec![(3, 1.0)])],
            vec![(0, c, vec![(0, 1.0)]), (1, 3.0, vec![(3, 1.0)])],
            vec![(0, c, vec![(2, 1.0)]), (1, 2.0, vec![(3, 0.5), (0, 0.5)])],
            vec![],
        ],
        goals: vec![3],
        s0: 2,
    };
    let mut m = SparseSsp::compile(&table(0.0)).unwrap();
    let mut cache = SolveCache::new();
    for c in [0.0, 0.5, 0.0, 0.25, 0.0] {
        m.refill(&table(c)).unwrap();
        let fresh = SparseSsp::compile(&table(c)).unwrap();
        for method in Method::ALL {
            let x =
                solve_cached(&m, &cfg(method, 1e-9), &WarmStart::default(), &mut cache).unwrap();
            let y = solve(&fresh, &cfg(method, 1e-9)).unwrap();
            assert_same(&x, &y, &format!("{method}, cost {c}"));
            assert_eq!(
                x.stats.collapsed_states,
                usize::from(c == 0.0),
                "{method}, cost {c}"
            );
            // s1 exits for 3 or, with priced moves, walks to s0 and back: V1 = 3 when c = 0.
            if c == 0.0 {
                assert!((x.values[1] - 3.0).abs() < 1e-8, "{method}: {:?}", x.values);
            }
        }
    }
}

#[test]
fn warm_bounds_that_fail_their_check_fall_back_to_the_cold_ones() {
    let grid = GridWorld {
        width: 15,
        height: 15,
        slip: 0.1,
    };
    let m = SparseSsp::compile(&grid).unwrap();
    let exact = solve(&m, &cfg(Method::PolicyIteration, 1e-11)).unwrap();
    let c = cfg(Method::IntervalIteration, 1e-8);
    let cold = solve(&m, &c).unwrap();
    assert_eq!(cold.stats.warm_bounds, (false, false));
    // Scaled values are scaled further until they verify, but a non-goal state at 0 can never
    // be part of an upper bound (its cost is positive): that check must fail and the cold
    // upper bound is used. A wild mix exercises whatever verifies.
    let mut zeroed: Vec<f64> = exact.values.iter().map(|v| 0.5 * v).collect();
    let far = (0..zeroed.len())
        .max_by(|&x, &y| exact.values[x].total_cmp(&exact.values[y]))
        .unwrap();
    zeroed[far] = 0.0;
    let wild: Vec<f64> = exact
        .values
        .iter()
        .enumerate()
        .map(|(s, v)| if s % 2 == 0 { 3.0 * v } else { 0.1 * v })
        .collect();
    let twice: Vec<f64> = exact.values.iter().map(|v| 2.0 * v).collect();
    for (vals, want_upper) in [(&zeroed, Some(false)), (&twice, Some(true)), (&wild, None)] {
        let sol = solve_warm(
            &m,
            &c,
            &WarmStart {
                values: Some(vals),
                policy: None,
            },
        )
        .unwrap();
        if let Some(u) = want_upper {
            assert_eq!(sol.stats.warm_bounds.1, u, "{:?}", sol.stats);
        }
        let err = sol
            .values
            .iter()
            .zip(&exact.values)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(
            err <= sol.precision_bound + 1e-10,
            "{err} > {}",
            sol.precision_bound
        );
        assert!(sol.precision_bound <= 1e-8);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn warm_re_solves_after_refill_match_cold_within_the_bound(
        n in 4usize..150, a in 1usize..4, b in 1usize..5, seed in any::<u64>(),
        eps in 0.0f64..0.05, cost in 0.5f64..2.0
    ) {
        let model = RandomMdp::generate(n, a, b, seed);
        let mut m = SparseSsp::compile(&model).unwrap();
        // Values reach ~2000 here. The certified methods prove 1e-7 on every instance; 1e-9 is
        // below what interval iteration's rounding allowance (∝ V²/min cost) can prove on
        // some (they stop with `NotConverged`: the seed in proptest-regressions/tests.txt).
        // Value iteration certifies nothing and keeps the tight precision.
        let c = |me| SolverConfig {
            unreachable: Unreachable::Infinite,
            ..cfg(me, if me == Method::ValueIteration { 1e-9 } else { 1e-7 })
        };
        let mut cache = SolveCache::new();
        let first = solve_cached(&m, &c(Method::IntervalIteration), &WarmStart::default(), &mut cache).unwrap();
        let p = Perturbed { inner: &model, eps, cost };
        m.refill(&p).unwrap();
        let fresh = SparseSsp::compile(&p).unwrap();
        let warm = WarmStart { values: Some(&first.values), policy: Some(&first.policy) };
        let exact = solve(&fresh, &c(Method::PolicyIteration)).unwrap();
        for method in Method::ALL {
            let w = solve_cached(&m, &c(method), &warm, &mut cache).unwrap();
            let y = solve_warm(&fresh, &c(method), &warm).unwrap();
            // The cached structure changes nothing.
            prop_assert_eq!(bits(&w.values), bits(&y.values));
            prop_assert_eq!(&w.policy, &y.policy);
            prop_assert_eq!(w.iterations, y.iterations);
            let cold = solve(&m, &c(method)).unwrap();
            for (s, ((x, z), e)) in w.values.iter().zip(&cold.values).zip(&exact.values).enumerate() {
                if e.is_finite() {
                    prop_assert!((x - e).abs() <= w.precision_bound + 1e-9 * e.max(1.0),
                        "{} warm s{}: {} vs {}", method, s, x, e);
                    prop_assert!((x - z).abs() <= w.precision_bound + cold.precision_bound
                        + 1e-9 * e.max(1.0), "{} s{}: warm {} cold {}", method, s, x, z);
                } else {
                    prop_assert_eq!(*x, f64::INFINITY);
                    prop_assert_eq!(*z, f64::INFINITY);
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Interval iteration from a policy hint (certified policy iteration first): from the
    /// previous optimal policy after a perturbation, and from an arbitrary (possibly improper)
    /// policy, the values are within the proven bound of the exact ones, the bound meets the
    /// precision, the policy is greedy, and 1 and 2 threads give the same bits.
    #[test]
    fn interval_iteration_from_a_policy_hint_is_certified_greedy_and_thread_independent(
        n in 4usize..150, a in 1usize..4, b in 1usize..5, seed in any::<u64>(),
        eps in 0.0f64..0.05, picks in proptest::collection::vec(0usize..4, 150)
    ) {
        let model = RandomMdp::generate(n, a, b, seed);
        let mut m = SparseSsp::compile(&model).unwrap();
        let c = SolverConfig { unreachable: Unreachable::Infinite, ..cfg(Method::IntervalIteration, 1e-8) };
        let first = solve(&m, &c).unwrap();
        m.refill(&Perturbed { inner: &model, eps, cost: 1.0 }).unwrap();
        let exact = solve(&m, &SolverConfig { unreachable: Unreachable::Infinite, ..cfg(Method::PolicyIteration, 1e-11) }).unwrap();
        // Any offered action per state, whether or not it is proper.
        let arbitrary: Vec<Option<ActionId>> = (0..n)
            .map(|s| {
                let rows = m.rows(StateId::new(s));
                (!rows.is_empty()).then(|| m.row_action(rows.start + picks[s] % rows.len()))
            })
            .collect();
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        for (values, policy) in [(Some(&first.values[..]), &first.policy), (None, &arbitrary)] {
            let warm = WarmStart { values, policy: Some(policy) };
            let x = one.install(|| solve_warm(&m, &c, &warm)).unwrap();
            let y = two.install(|| solve_warm(&m, &c, &warm)).unwrap();
            assert_same(&x, &y, "1 vs 2 threads");
            prop_assert!(x.precision_bound <= 1e-8, "{:?}", x.stats);
            for (s, (v, e)) in x.values.iter().zip(&exact.values).enumerate() {
                if e.is_finite() {
                    prop_assert!((v - e).abs() <= x.precision_bound + 1e-10 * e.max(1.0),
                        "s{}: {} vs {} (bound {})", s, v, e, x.precision_bound);
                } else {
                    prop_assert_eq!(*v, f64::INFINITY);
                }
            }
            prop_assert!(residual(&m, &x.values) <= 2.0 * x.precision_bound + 1e-9);
            assert_greedy(&m, &x);
        }
    }
}

#[test]
fn a_warm_policy_hint_on_a_grid_finishes_by_certified_policy_iteration() {
    // Slip makes the policy graph one large cycle-rich component, evaluated by Gauss–Seidel
    // inside it; the campus-like acyclic case is evaluated in one ordered pass.
    let grid = GridWorld {
        width: 25,
        height: 25,
        slip: 0.1,
    };
    let mut m = SparseSsp::compile(&grid).unwrap();
    let first = solve(&m, &SolverConfig::default()).unwrap();
    let next = GridWorld {
        slip: 0.101,
        ..grid
    };
    m.refill(&next).unwrap();
    let warm = WarmStart {
        values: Some(&first.values),
        policy: Some(&first.policy),
    };
    let sol = solve_warm(&m, &SolverConfig::default(), &warm).unwrap();
    assert!(sol.stats.warm_policy_rounds >= 1, "{:?}", sol.stats);
    assert_eq!(sol.iterations, sol.stats.warm_policy_rounds);
    assert!(sol.precision_bound <= 1e-6);
    let exact = solve(
        &SparseSsp::compile(&next).unwrap(),
        &cfg(Method::PolicyIteration, 1e-11),
    )
    .unwrap();
    let err = (sol.values.iter().zip(&exact.values))
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(
        err <= sol.precision_bound,
        "{err} > {}",
        sol.precision_bound
    );
    assert_greedy(&m, &sol);
    // A deterministic chain (acyclic policy graph) is evaluated exactly in one pass.
    let chain = Table {
        rows: vec![
            vec![(0, 1.0, vec![(1, 1.0)]), (1, 5.0, vec![(3, 1.0)])],
            vec![(0, 2.0, vec![(1, 0.5), (2, 0.5)])],
            vec![(0, 3.0, vec![(3, 1.0)])],
            vec![],
        ],
        goals: vec![3],
        s0: 0,
    };
    let m = SparseSsp::compile(&chain).unwrap();
    // V(2) = 3, V(1) = (2 + 0.5·3)/0.5 = 7, V(0) = min(1 + 7, 5) = 5. From the optimal
    // policy one round; from the worse first action one improvement, then stable.
    for (start, rounds) in [(a(1), 1), (a(0), 2)] {
        let sol = solve_warm(
            &m,
            &SolverConfig::default(),
            &WarmStart {
                values: None,
                policy: Some(&[start, a(0), a(0), None]),
            },
        )
        .unwrap();
        assert_eq!(sol.values, vec![5.0, 7.0, 3.0, 0.0]);
        assert_eq!(sol.policy, vec![a(1), a(0), a(0), None]);
        assert_eq!(sol.stats.warm_policy_rounds, rounds);
        assert!(sol.precision_bound <= 1e-10);
    }
}

/// Policy iteration with iterative (Gauss–Seidel) evaluations only, as on models too large
/// for LU.
fn iterative_pi(precision: f64, blocks: usize) -> SolverConfig {
    SolverConfig {
        unreachable: Unreachable::Infinite,
        lu_max_states: 0,
        gauss_seidel_blocks: blocks,
        ..cfg(Method::PolicyIteration, precision)
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Up to 11 successors a row: rows with more than 8 take the evaluation over the full
    /// matrix, the others the compact policy rows.
    #[test]
    fn iterative_policy_iteration_is_certified_and_agrees_with_lu(
        n in 12usize..200, a in 1usize..4, b in 1usize..12, seed in any::<u64>(),
        blocks in 0usize..4
    ) {
        let m = SparseSsp::compile(&RandomMdp::generate(n, a, b, seed)).unwrap();
        let lu = solve(&m, &SolverConfig {
            unreachable: Unreachable::Infinite,
            ..cfg(Method::PolicyIteration, 1e-10)
        }).unwrap();
        // At 1e-10 a certified bound for values ~10³ would be near rounding (it needs
        // residuals of a few ulps), which iterative evaluations do not always reach.
        let c = iterative_pi(1e-8, blocks);
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let x = one.install(|| solve(&m, &c)).unwrap();
        let y = two.install(|| solve(&m, &c)).unwrap();
        prop_assert_eq!(bits(&x.values), bits(&y.values));
        prop_assert_eq!(&x.policy, &y.policy);
        prop_assert_eq!(x.precision_bound.to_bits(), y.precision_bound.to_bits());
        if x.stats.quotient_states > 0 {
            prop_assert_eq!(x.stats.lu_evaluations, 0);
            prop_assert!(x.stats.iterative_evaluations >= 1);
        }
        // An a-posteriori bound is about residual·max V / c_min, so on slowly mixing chains
        // not even the exact LU values certify to ε; the iterative ones should do about as
        // well as those: within a factor 8 (4.08 was seen once in 900 cases, the seed in
        // proptest-regressions/tests.txt).
        prop_assert!(x.precision_bound <= 1e-8f64.max(8.0 * lu.precision_bound),
            "{} vs LU {}: {:?}", x.precision_bound, lu.precision_bound, x.stats);
        for (s, (v, e)) in x.values.iter().zip(&lu.values).enumerate() {
            if e.is_finite() {
                prop_assert!((v - e).abs() <= 1e-8 * e.max(1.0), "s{}: {} vs {}", s, v, e);
                prop_assert!((v - e).abs() <= x.precision_bound + lu.precision_bound
                    + 1e-12 * e.max(1.0), "s{}: {} vs {}", s, v, e);
            } else {
                prop_assert_eq!(*v, f64::INFINITY);
            }
        }
        prop_assert!(residual(&m, &x.values) <= 2.0 * x.precision_bound + 1e-9);
        assert_greedy(&m, &x);
    }
}

#[test]
fn iterative_policy_iteration_on_a_grid_reaches_the_precision() {
    // Values up to ~140 and near-tied moves everywhere: before, a relative switching guard of
    // 1e-12·V kept the certified bound above ε on large grids.
    let m = SparseSsp::compile(&GridWorld::square(4900)).unwrap();
    let ii = solve(&m, &cfg(Method::IntervalIteration, 1e-9)).unwrap();
    for blocks in [1, 5] {
        let pi = solve(&m, &iterative_pi(1e-9, blocks)).unwrap();
        assert!(pi.precision_bound <= 1e-9, "{:?}", pi.stats);
        assert!(pi.stats.iterative_evaluations >= 2, "{:?}", pi.stats);
        for (a, b) in pi.values.iter().zip(&ii.values) {
            assert!((a - b).abs() <= pi.precision_bound + ii.precision_bound);
        }
        assert_greedy(&m, &pi);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// Warm re-solves on grids, whose policy graph has one large cyclic component (swept over
    /// the policy's rows copied out): within the proven bound of the exact values, the bound
    /// meets the precision, greedy, and the same bits for 1 and 2 threads; policy iteration
    /// from the same hint (iterative evaluations from the warm values) too.
    #[test]
    fn warm_hints_on_grids_are_certified_and_thread_independent(
        side in 17usize..36, slip in 0.02f64..0.3, eps in 0.0f64..0.05, blocks in 0usize..4
    ) {
        let grid = GridWorld { width: side, height: side, slip };
        let mut m = SparseSsp::compile(&grid).unwrap();
        let c = SolverConfig { gauss_seidel_blocks: blocks, ..cfg(Method::IntervalIteration, 1e-8) };
        let first = solve(&m, &c).unwrap();
        let next = Perturbed { inner: &grid, eps, cost: 1.0 };
        m.refill(&next).unwrap();
        let exact = solve(&SparseSsp::compile(&next).unwrap(), &cfg(Method::PolicyIteration, 1e-11)).unwrap();
        let warm = WarmStart { values: Some(&first.values), policy: Some(&first.policy) };
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        for c in [c.clone(), SolverConfig { method: Method::PolicyIteration, lu_max_states: 0, ..c.clone() }] {
            let x = one.install(|| solve_warm(&m, &c, &warm)).unwrap();
            let y = two.install(|| solve_warm(&m, &c, &warm)).unwrap();
            assert_same(&x, &y, "1 vs 2 threads");
            prop_assert!(x.precision_bound <= 1e-8, "{}: {:?}", c.method, x.stats);
            for (v, e) in x.values.iter().zip(&exact.values) {
                prop_assert!((v - e).abs() <= x.precision_bound + exact.precision_bound + 1e-12 * e.max(1.0));
            }
            assert_greedy(&m, &x);
        }
    }
}

/// A deterministic chain s0 → s1 → … → goal whose costs 1.x are not dyadic: V*(sᵢ) is the
/// exact sum of the costs from sᵢ on, but every method computes it by rounded additions, ~1e-11
/// off at s0 (V ≈ 3000, an ulp 4.5e-13). Interval iteration used to start (and stop) with lower
/// = upper = the rounded sums and claim a bound of 0; the proven bound must cover the error.
#[test]
fn the_proven_bound_covers_the_rounding_of_the_sweeps() {
    let n = 2000;
    let costs: Vec<f64> = (0..n)
        .map(|i| 1.0 + ((i * 7919) % 1000) as f64 / 1001.0)
        .collect();
    let rows = (0..n)
        .map(|i| vec![(0, costs[i], vec![(i + 1, 1.0)])])
        .chain([vec![]])
        .collect();
    let m = SparseSsp::compile(&Table {
        rows,
        goals: vec![n],
        s0: 0,
    })
    .unwrap();
    // Exact sums: every cost ≥ 1 is an integer multiple of 2⁻⁵², and so is every sum.
    let scale = 2f64.powi(52);
    let fixed = |x: f64| (x * scale) as i128;
    let mut exact = vec![0i128; n + 1];
    for i in (0..n).rev() {
        exact[i] = exact[i + 1] + fixed(costs[i]);
    }
    let error = |v: &[f64]| {
        (0..=n)
            .map(|i| (fixed(v[i]) - exact[i]).unsigned_abs() as f64 / scale)
            .fold(0.0, f64::max)
    };
    for method in Method::ALL {
        let sol = solve(&m, &cfg(method, 1e-6)).unwrap();
        let err = error(&sol.values);
        assert!(
            err <= sol.precision_bound,
            "{method}: error {err:e} > bound {:e}",
            sol.precision_bound
        );
        assert!(sol.precision_bound <= 1e-6);
        if method == Method::IntervalIteration {
            // The model does expose rounding: the sums are off.
            assert!(err > 1e-12, "error {err:e}");
        }
    }
}

#[test]
fn an_instance_interval_iteration_could_not_certify_at_1e_10() {
    let (m, sols) = proper_random(27, 2, 3, 16087171885952880440);
    let exact = &sols[3].values;
    for sol in &sols {
        assert!(sol.precision_bound.is_finite(), "{}", sol.method);
        for (x, y) in sol.values.iter().zip(exact) {
            if y.is_finite() {
                assert!(
                    (x - y).abs() <= 1e-8 * y.max(1.0),
                    "{}: {x} vs {y}",
                    sol.method
                );
            }
        }
        assert!(residual(&m, &sol.values) <= 2.0 * sol.precision_bound + 1e-9);
    }
}

/// Without the `lu` feature, policy iteration evaluates iteratively, and its values are still
/// within the bound it certifies.
#[cfg(not(feature = "lu"))]
#[test]
fn policy_iteration_without_lu_evaluates_iteratively_and_certifies() {
    let m = SparseSsp::compile(&storm_example()).unwrap();
    let sol = solve(&m, &cfg(Method::PolicyIteration, 1e-6)).unwrap();
    assert_eq!(sol.stats.lu_evaluations, 0);
    assert!(sol.stats.iterative_evaluations > 0);
    assert!(sol.precision_bound <= 1e-6, "{}", sol.precision_bound);
    assert!((sol.values[0] - 10.0 / 3.0).abs() <= sol.precision_bound);
    assert!((sol.values[1] - 4.0 / 3.0).abs() <= sol.precision_bound);
}
