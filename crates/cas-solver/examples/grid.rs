//! Times compile and solve on `GridWorld::square(N)` (slip 0.1):
//! `cargo run --release -p cas-solver --example grid -- N THREADS [METHOD…]`; with N written
//! `random-N`, on `RandomMdp::generate(N, 4, 4, 1)` instead (the bench-peers instance).
//! Prints one line per method: sweeps, bound, seconds, and the sweep bandwidth estimate.

use std::time::Instant;

use cas_solver::{Method, SolverConfig, SparseSsp, Unreachable, solve};
use cas_ssp::generate::{GridWorld, RandomMdp};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let first = args.first().map_or("1000000", String::as_str);
    let (random, n) = match first.strip_prefix("random-") {
        Some(n) => (true, n),
        None => (false, first),
    };
    let n: usize = n.parse().expect("N: a number of states");
    let threads: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(2);
    let methods: Vec<Method> = if args.len() > 2 {
        args[2..]
            .iter()
            .map(|m| m.parse().expect("method name"))
            .collect()
    } else {
        Method::ALL.to_vec()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let t = Instant::now();
        let m = if random {
            SparseSsp::compile(&RandomMdp::generate(n, 4, 4, 1)).unwrap()
        } else {
            SparseSsp::compile(&GridWorld::square(n)).unwrap()
        };
        println!(
            "{} {} states, {} rows, {} transitions; compile {:.3}s; {threads} threads",
            if random { "random" } else { "grid" },
            m.n_states(),
            m.n_rows(),
            m.n_transitions(),
            t.elapsed().as_secs_f64()
        );
        // One Jacobi sweep: bytes ≈ 12·nnz + 16·rows + 24·states.
        let bytes = 12 * m.n_transitions() + 16 * m.n_rows() + 24 * m.n_states();
        let v = vec![0.0; m.n_states()];
        let mut out = vec![0.0; m.n_states()];
        m.bellman_sweep(&v, &mut out);
        let reps = 20;
        let t = Instant::now();
        for _ in 0..reps {
            m.bellman_sweep(&v, &mut out);
        }
        let dt = t.elapsed().as_secs_f64() / reps as f64;
        println!(
            "jacobi sweep {:.2} ms, {:.2} GB/s",
            dt * 1e3,
            bytes as f64 / dt / 1e9
        );
        for method in methods {
            let cfg = SolverConfig {
                unreachable: Unreachable::Infinite,
                ..SolverConfig::new(method, 1e-6)
            };
            let t = Instant::now();
            let sol = solve(&m, &cfg).unwrap();
            println!(
                "{method}: {:.3}s, {} iterations, bound {:.3e}, V(s0) = {:.6}, {:?}",
                t.elapsed().as_secs_f64(),
                sol.iterations,
                sol.precision_bound,
                sol.value(m.initial_state()),
                sol.stats
            );
        }
    });
}
