//! Tests of the greedy envelope against full solves.

use cas_ssp::generate::{GridWorld, RandomMdp, StartAt, TableSsp};
use cas_ssp::{Ssp, StateId};
use proptest::prelude::*;

use crate::{Envelope, Method, Solution, SolveError, SolverConfig, SparseSsp, Unreachable};

fn cfg(envelope: Envelope, precision: f64) -> SolverConfig {
    SolverConfig {
        envelope,
        unreachable: Unreachable::Infinite,
        ..SolverConfig::new(Method::IntervalIteration, precision)
    }
}

/// The non-goal states the returned policy reaches from s₀, asserting on the way that each
/// is solved, has a policy, and that the policy reaches the goal with probability 1.
fn policy_reach(m: &SparseSsp, sol: &Solution) -> Vec<usize> {
    let mask = sol.envelope.as_ref().expect("an envelope solve has a mask");
    let n = m.n_states();
    let mut seen = vec![false; n];
    let mut order = vec![m.initial_state().index()];
    seen[order[0]] = true;
    let mut edges = Vec::new();
    let mut head = 0;
    while head < order.len() {
        let s = order[head];
        head += 1;
        assert!(mask[s], "s{s} is reached but not marked solved");
        if m.is_goal(StateId::new(s)) || sol.values[s].is_infinite() {
            continue;
        }
        let a = sol.policy[s].unwrap_or_else(|| panic!("s{s} is reached but has no action"));
        let r = m.find_row(StateId::new(s), a).unwrap();
        for t in m.successors(r) {
            edges.push((t.state.index(), s));
            if !seen[t.state.index()] {
                seen[t.state.index()] = true;
                order.push(t.state.index());
            }
        }
    }
    // Proper: every reached state reaches a goal in the policy graph.
    let mut good: Vec<bool> = (0..n).map(|s| m.is_goal(StateId::new(s))).collect();
    edges.sort_unstable();
    let mut queue: Vec<usize> = (0..n).filter(|&s| good[s]).collect();
    while let Some(t) = queue.pop() {
        let lo = edges.partition_point(|e| e.0 < t);
        for &(_, s) in edges[lo..].iter().take_while(|e| e.0 == t) {
            if !good[s] {
                good[s] = true;
                queue.push(s);
            }
        }
    }
    let reached: Vec<usize> = order
        .into_iter()
        .filter(|&s| !m.is_goal(StateId::new(s)))
        .collect();
    for &s in &reached {
        assert!(
            good[s] || sol.values[s].is_infinite(),
            "the policy is improper at s{s}"
        );
    }
    reached
}

/// The policy takes a row of least Q (within rounding) among the rows with a known Q.
fn assert_greedy_on(m: &SparseSsp, sol: &Solution, states: &[usize]) {
    for &s in states {
        let rows = m.rows(StateId::new(s));
        let best = sol.q[rows.clone()]
            .iter()
            .copied()
            .filter(|q| !q.is_nan())
            .fold(f64::INFINITY, f64::min);
        let r = m.find_row(StateId::new(s), sol.policy[s].unwrap()).unwrap();
        let tol = 1e-9 * best.abs().max(1.0) + 2.0 * sol.precision_bound;
        assert!(sol.q[r] <= best + tol, "s{s}: Q {} > best {best}", sol.q[r]);
    }
}

/// Envelope and full solve agree within both proven bounds along the policy, and the
/// policy is proper and greedy there.
fn check_against_full(m: &SparseSsp, precision: f64) -> (Solution, Solution) {
    let full = crate::solve(m, &cfg(Envelope::All, precision)).unwrap();
    let lao = crate::solve(m, &cfg(Envelope::Greedy, precision)).unwrap();
    assert!(
        lao.precision_bound.is_finite(),
        "bound {}",
        lao.precision_bound
    );
    let reached = policy_reach(m, &lao);
    for &s in &reached {
        let (x, y) = (lao.values[s], full.values[s]);
        if y.is_infinite() {
            assert_eq!(x, y);
            continue;
        }
        assert!(
            (x - y).abs() <= lao.precision_bound + full.precision_bound + 1e-12 * y,
            "s{s}: {x} vs {y} (bounds {} and {})",
            lao.precision_bound,
            full.precision_bound
        );
    }
    assert_greedy_on(m, &lao, &reached);
    (lao, full)
}

fn storm_example() -> TableSsp {
    TableSsp {
        rows: vec![
            vec![(0, 1.0, vec![(0, 0.5), (1, 0.5)]), (1, 5.0, vec![(2, 1.0)])],
            vec![(0, 1.0, vec![(0, 0.1), (2, 0.9)]), (1, 1.0, vec![(0, 1.0)])],
            vec![(0, 0.0, vec![(2, 1.0)])],
        ],
        goals: vec![2],
        s0: 0,
    }
}

#[test]
fn the_checked_example_gives_its_exact_values() {
    let m = SparseSsp::compile(&storm_example()).unwrap();
    let sol = crate::solve(&m, &cfg(Envelope::Greedy, 1e-10)).unwrap();
    assert!((sol.values[0] - 10.0 / 3.0).abs() <= 1e-9);
    assert!((sol.values[1] - 4.0 / 3.0).abs() <= 1e-9);
    assert!(
        sol.precision_bound <= 1e-10,
        "bound {}",
        sol.precision_bound
    );
    assert_eq!(sol.envelope, Some(vec![true, true, true]));
    assert!(sol.stats.envelope_solves >= 1);
}

#[test]
fn a_start_near_the_goal_expands_a_small_part_of_a_grid() {
    // Without slip the greedy policy reaches only its path; with slip, every state a
    // chain of slips can reach is in its support, which on a grid is nearly all of it.
    for (slip, most) in [(0.0, 40), (0.1, 3600)] {
        let grid = GridWorld {
            width: 60,
            height: 60,
            slip,
        };
        // Three steps from the goal (the bottom-right corner).
        let near = StartAt {
            model: grid.clone(),
            initial: StateId::new(60 * 59 + 56),
        };
        let m = SparseSsp::compile(&near).unwrap();
        let (lao, full) = check_against_full(&m, 1e-8);
        let s0 = m.initial_state().index();
        assert!((lao.values[s0] - full.values[s0]).abs() <= 1e-7);
        assert!(lao.values[s0] >= 3.0 && lao.values[s0] < 4.0);
        assert!(
            lao.stats.quotient_states <= most,
            "{}",
            lao.stats.quotient_states
        );
        let solved = lao
            .envelope
            .as_ref()
            .unwrap()
            .iter()
            .filter(|&&b| b)
            .count();
        assert!(solved <= lao.stats.quotient_states + 1);
        assert_eq!(
            lao.values.iter().filter(|v| !v.is_nan()).count(),
            solved,
            "values are given exactly at the solved states"
        );
        // From the far corner it agrees too.
        let m = SparseSsp::compile(&grid).unwrap();
        let (lao, full) = check_against_full(&m, 1e-8);
        assert!((lao.values[0] - full.values[0]).abs() <= 1e-7);
    }
}

#[test]
fn an_unreachable_goal_is_the_same_error_as_a_reachable_solve() {
    // s0 → {s1, s2}; s1 reaches the goal s3, s2 is a dead end (loops on itself); s4 is a
    // dead end that s0 cannot reach.
    let t = TableSsp {
        rows: vec![
            vec![(0, 1.0, vec![(1, 0.5), (2, 0.5)]), (1, 3.0, vec![(1, 1.0)])],
            vec![(0, 1.0, vec![(3, 1.0)])],
            vec![(0, 1.0, vec![(2, 1.0)])],
            vec![],
            vec![(0, 1.0, vec![(4, 1.0)])],
        ],
        goals: vec![3],
        s0: 0,
    };
    let m = SparseSsp::compile(&t).unwrap();
    let err = |e: Envelope| {
        let c = SolverConfig {
            envelope: e,
            ..SolverConfig::default()
        };
        crate::solve(&m, &c).unwrap_err()
    };
    let expected = SolveError::GoalUnreachable {
        states: vec![StateId::new(2)],
    };
    assert_eq!(err(Envelope::Greedy), expected);
    assert_eq!(err(Envelope::Reachable), expected);
    // Under `Infinite` the risky action is avoided: the other one costs 3 + 1.
    let sol = crate::solve(&m, &cfg(Envelope::Greedy, 1e-9)).unwrap();
    assert!((sol.values[0] - 4.0).abs() <= 1e-9);
    assert_eq!(sol.values[2], f64::INFINITY);
    assert!(sol.values[4].is_nan());
    assert_eq!((sol.q[0], sol.q[1]), (f64::INFINITY, 4.0));

    // With s0 itself a dead end: the same error, or +∞ at s0.
    let dead = TableSsp { s0: 2, ..t };
    let m = SparseSsp::compile(&dead).unwrap();
    let c = SolverConfig {
        envelope: Envelope::Greedy,
        ..SolverConfig::default()
    };
    assert_eq!(
        crate::solve(&m, &c).unwrap_err(),
        SolveError::GoalUnreachable {
            states: vec![StateId::new(2)]
        }
    );
    let sol = crate::solve(&m, &cfg(Envelope::Greedy, 1e-9)).unwrap();
    assert_eq!(sol.values[2], f64::INFINITY);
    assert_eq!(sol.policy[2], None);
}

#[test]
fn a_goal_start_and_zero_cost_cycles_are_handled() {
    let goal_start = TableSsp {
        s0: 2,
        ..storm_example()
    };
    let m = SparseSsp::compile(&goal_start).unwrap();
    let sol = crate::solve(&m, &cfg(Envelope::Greedy, 1e-9)).unwrap();
    assert_eq!(sol.values[2], 0.0);
    assert!(sol.values[0].is_nan());
    assert_eq!(sol.precision_bound, 0.0);
    // A zero-cost cycle 0 ↔ 1 with a paid exit from each: V = 2 (exit from 1).
    let zc = TableSsp {
        rows: vec![
            vec![(0, 0.0, vec![(1, 1.0)]), (1, 5.0, vec![(2, 1.0)])],
            vec![(0, 0.0, vec![(0, 1.0)]), (1, 2.0, vec![(2, 1.0)])],
            vec![],
        ],
        goals: vec![2],
        s0: 0,
    };
    let m = SparseSsp::compile(&zc).unwrap();
    let (lao, _) = check_against_full(&m, 1e-9);
    assert!((lao.values[0] - 2.0).abs() <= 1e-9);
}

#[test]
fn running_out_of_iterations_is_reported_with_the_partial_envelope() {
    let m = SparseSsp::compile(&GridWorld {
        width: 20,
        height: 20,
        slip: 0.1,
    })
    .unwrap();
    // Value iteration to a residual far below what the cheap backups leave.
    let c = SolverConfig {
        max_iterations: 1,
        method: Method::ValueIteration,
        ..cfg(Envelope::Greedy, 1e-13)
    };
    match crate::solve(&m, &c) {
        Err(SolveError::NotConverged { partial, .. }) => {
            assert_eq!(partial.precision_bound, f64::INFINITY);
            assert!(partial.envelope.as_ref().unwrap()[0]);
            assert!(partial.values[0].is_finite());
        }
        other => panic!("expected NotConverged, got {other:?}"),
    }
}

#[test]
fn warm_hints_change_the_work_not_the_answer() {
    let grid = GridWorld {
        width: 30,
        height: 30,
        slip: 0.1,
    };
    let m = SparseSsp::compile(&grid).unwrap();
    let c = cfg(Envelope::Greedy, 1e-9);
    let cold = crate::solve(&m, &c).unwrap();
    let full = crate::solve(&m, &cfg(Envelope::All, 1e-9)).unwrap();
    // Good hints (the full solution) and bad ones (values far too high, no policy).
    let high = vec![1e6; m.n_states()];
    for hints in [
        crate::WarmStart {
            values: Some(&full.values),
            policy: Some(&full.policy),
        },
        crate::WarmStart {
            values: Some(&high),
            policy: None,
        },
    ] {
        let warm = crate::solve_warm(&m, &c, &hints).unwrap();
        policy_reach(&m, &warm);
        let bound = warm.precision_bound + cold.precision_bound;
        assert!((warm.values[0] - cold.values[0]).abs() <= bound + 1e-12);
    }
}

/// Solves `m` with `c` on one thread and on two, and asserts the results are bit-identical.
fn same_bits_on_one_and_two_threads(m: &SparseSsp, c: &SolverConfig) {
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let x = pool(1).install(|| crate::solve(m, c)).unwrap();
    let y = pool(2).install(|| crate::solve(m, c)).unwrap();
    same_bits(&x, &y);
}

fn same_bits(x: &Solution, y: &Solution) {
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&x.values), bits(&y.values));
    assert_eq!(bits(&x.q), bits(&y.q));
    assert_eq!(x.policy, y.policy);
    assert_eq!(x.envelope, y.envelope);
    assert_eq!(x.iterations, y.iterations);
    assert_eq!(x.precision_bound.to_bits(), y.precision_bound.to_bits());
    assert_eq!(x.stats, y.stats);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn random_ssps_agree_with_the_full_solve(
        n in 4usize..150, a in 1usize..4, b in 1usize..5, seed in any::<u64>(),
        s0 in any::<prop::sample::Index>(), method in 0usize..4
    ) {
        let model = RandomMdp::generate(n, a, b, seed);
        let start = StateId::new(s0.index(model.n_states()));
        let m = SparseSsp::compile(&StartAt { model, initial: start }).unwrap();
        // Values reach ~1000 here; an absolute precision of 1e-7 is 1e-10 relative, well above
        // what the bounds' f64 rounding allows (1e-9 and tighter failed to certify on some
        // instances: see `tight_random_instances_that_once_failed`).
        let (lao, full) = check_against_full(&m, 1e-7);
        let x = lao.values[start.index()];
        let y = full.values[start.index()];
        prop_assert!((x - y).abs() <= 1e-8 * y.max(1.0), "{} vs {}", x, y);
        // Every method drives the envelope solves to the same answer: the certified ones
        // within their proven bounds at 1e-7 (1e-10 is below what their rounding allowance can
        // prove at these values: the seed in proptest-regressions/envelope/tests.txt), value
        // iteration, whose stopping rule certifies nothing, at the tight precision.
        let me = Method::ALL[method];
        let precision = if me == Method::ValueIteration { 1e-10 } else { 1e-7 };
        let c = SolverConfig { method: me, ..cfg(Envelope::Greedy, precision) };
        let other = crate::solve(&m, &c).unwrap();
        let x = other.values[start.index()];
        let slack = if me == Method::ValueIteration {
            1e-8 * y.max(1.0)
        } else {
            other.precision_bound + full.precision_bound + 1e-9 * y.max(1.0)
        };
        prop_assert!((x - y).abs() <= slack, "{}: {} vs {}", me, x, y);
    }

    #[test]
    fn small_grids_agree_with_the_full_solve(
        w in 2usize..25, h in 2usize..25, slip in 0.0f64..0.5, s0 in any::<prop::sample::Index>()
    ) {
        let grid = GridWorld { width: w, height: h, slip };
        let start = StateId::new(s0.index(w * h));
        let m = SparseSsp::compile(&StartAt { model: grid, initial: start }).unwrap();
        let (lao, full) = check_against_full(&m, 1e-10);
        let (x, y) = (lao.values[start.index()], full.values[start.index()]);
        prop_assert!((x - y).abs() <= 1e-8 * y.max(1.0), "{} vs {}", x, y);
    }

    #[test]
    fn results_are_bit_identical_for_one_and_two_threads(
        n in 4usize..200, a in 1usize..4, b in 1usize..5, seed in any::<u64>(),
        s0 in any::<prop::sample::Index>()
    ) {
        let model = RandomMdp::generate(n, a, b, seed);
        let start = StateId::new(s0.index(model.n_states()));
        let m = SparseSsp::compile(&StartAt { model, initial: start }).unwrap();
        same_bits_on_one_and_two_threads(&m, &cfg(Envelope::Greedy, 1e-7));
    }
}

#[test]
fn a_larger_grid_is_bit_identical_for_one_and_two_threads() {
    let grid = GridWorld::square(4_900);
    let near = StartAt {
        initial: StateId::new(grid.n_states() - 1 - 3 * grid.width - 3),
        model: grid,
    };
    let m = SparseSsp::compile(&near).unwrap();
    // Several Gauss–Seidel blocks, so the envelope solves do run in parallel.
    let c = SolverConfig {
        gauss_seidel_blocks: 4,
        ..cfg(Envelope::Greedy, 1e-8)
    };
    same_bits_on_one_and_two_threads(&m, &c);
}

/// Two generated instances on which the property tests above once failed at absolute
/// precisions of 1e-9 and 1e-10 (values near 1000, so 1e-12 relative and tighter): at the
/// precision those tests now use, the envelope solve agrees with the full solve and is
/// bit-identical across thread counts.
#[test]
fn tight_random_instances_that_once_failed() {
    for (n, a, b, seed, s0) in [
        (90, 1, 3, 11490507579926734526u64, 1236048594692usize),
        (41, 1, 4, 14199488546929767885, 1784223130810),
    ] {
        let model = RandomMdp::generate(n, a, b, seed);
        // proptest's `Index::index`: a fixed-point multiply, not a remainder.
        let start = StateId::new(((model.n_states() as u128 * s0 as u128) >> 64) as usize);
        let m = SparseSsp::compile(&StartAt {
            model,
            initial: start,
        })
        .unwrap();
        let (lao, full) = check_against_full(&m, 1e-7);
        let (x, y) = (lao.values[start.index()], full.values[start.index()]);
        assert!((x - y).abs() <= 1e-8 * y.max(1.0), "{x} vs {y}");
        same_bits_on_one_and_two_threads(&m, &cfg(Envelope::Greedy, 1e-7));
    }
}
