//! Criterion bench `fk`: forward kinematics of the human model on the three
//! paths of `dh-skeleton` and, as the baseline in the same group, the same
//! tree in the `k` crate. Inputs are seeded (see `posture_benches::fk`).
//!
//! `cargo bench -p posture-benches --bench fk`

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use dh_skeleton::{BatchLengths, BatchPositions, BatchRoots, PoseBatch};
use posture_benches::fk::{Inputs, Setup, BATCH};

fn bench(c: &mut Criterion) {
    let mut s = Setup::new(2);
    let mut g = c.benchmark_group("fk");
    g.warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    let mut i = 0usize;
    g.throughput(Throughput::Elements(1));
    g.bench_function("reference", |b| {
        b.iter(|| {
            i = i.wrapping_add(1);
            s.reference(i);
        })
    });
    g.bench_function("fast", |b| {
        b.iter(|| {
            i = i.wrapping_add(1);
            s.fast(i);
        })
    });
    g.bench_function("k", |b| {
        b.iter(|| {
            i = i.wrapping_add(1);
            s.k(i);
        })
    });
    g.throughput(Throughput::Elements(BATCH as u64));
    g.bench_function(BenchmarkId::new("batched", BATCH), |b| {
        b.iter(|| s.batched())
    });

    // The batch-size sweep: per-pose cost against the number of poses.
    let inputs = Inputs::new(1024, 3);
    let tree = inputs.model.tree();
    for n in [8usize, 64, 1024] {
        let q: Vec<f32> = inputs.q32[..n].iter().flatten().copied().collect();
        let roots = &inputs.affines[..n];
        let mut out = BatchPositions::new(tree.frame_count(), n);
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::new("batched", n), &n, |b, _| {
            b.iter(|| {
                let batch = PoseBatch {
                    angles: black_box(&q),
                    lengths: BatchLengths::Shared(&inputs.l32),
                    roots: BatchRoots::PerPose(roots),
                };
                black_box(tree.fk_batch(&batch, &mut out).is_ok());
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
