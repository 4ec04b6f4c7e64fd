//! Criterion bench `pso`: the solver's own overhead per evaluation (trivial
//! cost, 40 particles x 1,000 iterations) against argmin 0.11's
//! `ParticleSwarm` in the same group, over dimensions; and whole runs on
//! 30-D Rosenbrock.
//!
//! `cargo bench -p posture-benches --bench pso`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use posture_benches::pso::{argmin, ours, ITERATIONS, PARTICLES, ROSENBROCK, TRIVIAL};
use std::hint::black_box;

fn overhead(c: &mut Criterion) {
    let mut group = c.benchmark_group("pso_overhead");
    group.sample_size(10);
    let evaluations = (PARTICLES * (ITERATIONS + 1)) as u64;
    group.throughput(Throughput::Elements(evaluations));
    for dim in [2, 8, 26, 64] {
        group.bench_with_input(BenchmarkId::new("pso", dim), &dim, |b, &dim| {
            b.iter(|| black_box(ours(TRIVIAL, dim, PARTICLES, ITERATIONS, 1)));
        });
        group.bench_with_input(BenchmarkId::new("argmin", dim), &dim, |b, &dim| {
            b.iter(|| black_box(argmin(TRIVIAL, dim, PARTICLES, ITERATIONS, 1)));
        });
    }
    group.finish();
}

fn rosenbrock(c: &mut Criterion) {
    let mut group = c.benchmark_group("pso_rosenbrock30");
    group.sample_size(10);
    group.throughput(Throughput::Elements((PARTICLES * (ITERATIONS + 1)) as u64));
    group.bench_function("pso", |b| {
        b.iter(|| black_box(ours(ROSENBROCK, 30, PARTICLES, ITERATIONS, 1)));
    });
    group.bench_function("argmin", |b| {
        b.iter(|| black_box(argmin(ROSENBROCK, 30, PARTICLES, ITERATIONS, 1)));
    });
    group.finish();
}

criterion_group!(benches, overhead, rosenbrock);
criterion_main!(benches);
