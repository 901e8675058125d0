//! Solver benchmarks: `cargo bench -p cas-solver` (add `CAS_BENCH_LARGE=1` for the 10⁶-state
//! grid). Groups:
//! - `bandwidth`: a STREAM-like triad and a read over 3 × 256 MiB with 2 threads, to state the
//!   sweep's bandwidth as a fraction of what this machine's DRAM delivers;
//! - `sweep`: one parallel Jacobi Bellman sweep (`SparseSsp::bellman_sweep`), throughput in
//!   bytes moved (12·nnz + 16·rows + 24·states), 1 and 2 threads;
//! - `solve`: whole solves by method, size and thread count;
//! - `warm`: re-solve after a 1% change of every probability: cold (no structure cache) vs
//!   warm (right after `refill`, from the previous solution, with a `SolveCache`);
//! - `envelope`: full against LAO* envelope solves (`Envelope::Greedy`) on a grid started near
//!   and far from the goal.

use std::cell::RefCell;
use std::hint::black_box;

use cas_solver::{
    Envelope, Method, SolveCache, SolverConfig, SparseSsp, Unreachable, WarmStart, solve,
    solve_cached,
};
use cas_ssp::generate::{GridWorld, Perturbed, RandomMdp, StartAt};
use cas_ssp::{Ssp, StateId};
use criterion::{
    BatchSize, BenchmarkId, Criterion, SamplingMode, Throughput, criterion_group, criterion_main,
};
use rayon::prelude::*;

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

fn large() -> bool {
    std::env::var("CAS_BENCH_LARGE").is_ok_and(|v| v == "1")
}

fn grid_sizes() -> Vec<usize> {
    let mut s = vec![10_000, 100_000];
    if large() {
        s.push(1_000_000);
    }
    s
}

fn bandwidth(c: &mut Criterion) {
    const N: usize = 32 << 20; // 32 Mi f64 = 256 MiB per array
    let mut a = vec![0.0f64; N];
    let b = vec![1.0f64; N];
    let d = vec![2.0f64; N];
    let mut g = c.benchmark_group("bandwidth");
    g.sample_size(10).sampling_mode(SamplingMode::Flat);
    let p = pool(2);
    g.throughput(Throughput::Bytes((3 * 8 * N) as u64));
    g.bench_function("triad_2_threads", |bench| {
        bench.iter(|| {
            p.install(|| {
                a.par_chunks_mut(1 << 16)
                    .zip(b.par_chunks(1 << 16))
                    .zip(d.par_chunks(1 << 16))
                    .for_each(|((x, y), z)| {
                        for ((x, &y), &z) in x.iter_mut().zip(y).zip(z) {
                            *x = y + 3.0 * z;
                        }
                    })
            });
            black_box(&a);
        })
    });
    g.throughput(Throughput::Bytes((8 * N) as u64));
    g.bench_function("read_2_threads", |bench| {
        bench.iter(|| {
            p.install(|| {
                black_box(
                    b.par_chunks(1 << 16)
                        .map(|x| x.iter().copied().fold(0.0f64, f64::max))
                        .reduce(|| 0.0, f64::max),
                )
            })
        })
    });
    g.finish();
}

fn sweep(c: &mut Criterion) {
    let mut g = c.benchmark_group("sweep");
    g.sample_size(20);
    for n in grid_sizes() {
        let m = SparseSsp::compile(&GridWorld::square(n)).unwrap();
        let bytes = 12 * m.n_transitions() + 16 * m.n_rows() + 24 * m.n_states();
        g.throughput(Throughput::Bytes(bytes as u64));
        let v = vec![1.0; m.n_states()];
        let mut out = vec![0.0; m.n_states()];
        for threads in [1, 2] {
            let p = pool(threads);
            g.bench_with_input(
                BenchmarkId::new(format!("grid_{threads}t"), n),
                &n,
                |bench, _| bench.iter(|| p.install(|| black_box(m.bellman_sweep(&v, &mut out)))),
            );
        }
    }
    let m = SparseSsp::compile(&RandomMdp::generate(100_000, 4, 4, 1)).unwrap();
    let bytes = 12 * m.n_transitions() + 16 * m.n_rows() + 24 * m.n_states();
    g.throughput(Throughput::Bytes(bytes as u64));
    let v = vec![1.0; m.n_states()];
    let mut out = vec![0.0; m.n_states()];
    let p = pool(2);
    g.bench_function("random_100000_2t", |bench| {
        bench.iter(|| p.install(|| black_box(m.bellman_sweep(&v, &mut out))))
    });
    g.finish();
}

fn solves(c: &mut Criterion) {
    let mut g = c.benchmark_group("solve");
    g.sample_size(10).sampling_mode(SamplingMode::Flat);
    for n in grid_sizes() {
        let m = SparseSsp::compile(&GridWorld::square(n)).unwrap();
        for method in Method::ALL {
            // Jacobi and cold PI take tens of seconds per solve beyond 10^5 states.
            if n > 100_000 && matches!(method, Method::ValueIteration | Method::PolicyIteration) {
                continue;
            }
            for threads in [1, 2] {
                let p = pool(threads);
                let cfg = SolverConfig::new(method, 1e-6);
                g.bench_with_input(
                    BenchmarkId::new(format!("grid_{}_{threads}t", method.name()), n),
                    &n,
                    |bench, _| bench.iter(|| p.install(|| black_box(solve(&m, &cfg).unwrap()))),
                );
            }
        }
    }
    let m = SparseSsp::compile(&RandomMdp::generate(10_000, 4, 4, 7)).unwrap();
    let p = pool(2);
    for method in Method::ALL {
        let cfg = SolverConfig {
            unreachable: Unreachable::Infinite,
            ..SolverConfig::new(method, 1e-6)
        };
        g.bench_function(format!("random_10000_{}_2t", method.name()), |bench| {
            bench.iter(|| p.install(|| black_box(solve(&m, &cfg).unwrap())))
        });
    }
    g.finish();
}

/// Every probability scaled by 1 ± 1 % and renormalised: the same pattern, new numbers.
fn one_percent<M: Ssp>(inner: &M) -> Perturbed<'_, M> {
    Perturbed {
        inner,
        eps: 0.01,
        cost: 1.0,
    }
}

fn warm(c: &mut Criterion) {
    let mut g = c.benchmark_group("warm");
    g.sample_size(10).sampling_mode(SamplingMode::Flat);
    let p = pool(2);
    let cases: Vec<(String, SparseSsp, SparseSsp)> = {
        let grid = GridWorld::square(10_000);
        let rnd = RandomMdp::generate(10_000, 4, 4, 7);
        vec![
            (
                "grid_10000".into(),
                SparseSsp::compile(&grid).unwrap(),
                SparseSsp::compile(&grid).unwrap(),
            ),
            (
                "random_10000".into(),
                SparseSsp::compile(&rnd).unwrap(),
                SparseSsp::compile(&rnd).unwrap(),
            ),
        ]
    };
    for (name, old, new) in cases {
        let refill = |m: &mut SparseSsp| {
            if name.starts_with("grid") {
                m.refill(&one_percent(&GridWorld::square(10_000))).unwrap();
            } else {
                m.refill(&one_percent(&RandomMdp::generate(10_000, 4, 4, 7)))
                    .unwrap();
            }
        };
        let new = RefCell::new(new);
        let cache = RefCell::new(SolveCache::new());
        refill(&mut new.borrow_mut());
        for method in [
            Method::IntervalIteration,
            Method::PolicyIteration,
            Method::GaussSeidel,
        ] {
            let cfg = SolverConfig {
                unreachable: Unreachable::Infinite,
                ..SolverConfig::new(method, 1e-6)
            };
            let prev = p.install(|| solve(&old, &cfg).unwrap());
            let hint = WarmStart {
                values: Some(&prev.values),
                policy: Some(&prev.policy),
            };
            // Cold: without cached structure.
            g.bench_function(format!("{name}_{}_cold", method.name()), |bench| {
                let m = new.borrow();
                let m: &SparseSsp = &m;
                bench.iter(|| p.install(|| black_box(solve(m, &cfg).unwrap())))
            });
            // Warm: as an agent does it, right after a refill (not timed) of a model solved
            // before, from the previous solution, with the structure cached then.
            g.bench_function(format!("{name}_{}_warm", method.name()), |bench| {
                bench.iter_batched(
                    || refill(&mut new.borrow_mut()),
                    |()| {
                        let m = new.borrow();
                        let m: &SparseSsp = &m;
                        let mut cache = cache.borrow_mut();
                        let cache: &mut SolveCache = &mut cache;
                        p.install(|| black_box(solve_cached(m, &cfg, &hint, cache).unwrap()))
                    },
                    BatchSize::PerIteration,
                )
            });
        }
    }
    g.finish();
}

/// Full against LAO* envelope solves (`Envelope::Greedy`), cold (without a structure
/// cache), on a 100×100 grid started 4 moves from
/// the goal (with and without slip) and in the far corner.
fn envelope(c: &mut Criterion) {
    let mut g = c.benchmark_group("envelope");
    g.sample_size(10);
    let p = pool(2);
    let side = 100;
    let near = (side - 3) * side + (side - 3);
    for (name, slip, initial) in [
        ("grid_10000_near_noslip", 0.0, near),
        ("grid_10000_near", 0.1, near),
        ("grid_10000_far", 0.1, 0),
    ] {
        let grid = GridWorld {
            width: side,
            height: side,
            slip,
        };
        let m = SparseSsp::compile(&StartAt {
            model: grid,
            initial: StateId::new(initial),
        })
        .unwrap();
        for envelope in [Envelope::All, Envelope::Greedy] {
            let cfg = SolverConfig {
                envelope,
                ..SolverConfig::new(Method::IntervalIteration, 1e-6)
            };
            g.bench_function(format!("{name}_{envelope}_2t"), |bench| {
                bench.iter(|| p.install(|| black_box(solve(&m, &cfg).unwrap())))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bandwidth, sweep, solves, warm, envelope);
criterion_main!(benches);
