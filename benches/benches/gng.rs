//! Criterion bench `gng`: growth on `bench/human20k.txt` with Fišer et
//! al.'s parameters (grid search, linear scan, plain reference), and the
//! tracking frame update (2,000 signals on a GNG-U2 network); the
//! nearest node of every point against a trained network by its own
//! index, a linear scan and a `kiddo` k-d tree (`gng/nearest_20k`).
//!
//! `cargo bench -p posture-benches --bench gng`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use gng::reference::ReferenceGng;
use gng::{GngParams, Lookup, Search, Stop};
use posture_benches::gng::{
    grow_reference, grow_to, grown, human20k, kd_tree_in_loop_us, params, tracking_network,
};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

fn growth(c: &mut Criterion) {
    let Some(points) = human20k() else {
        eprintln!("gng bench: bench/human20k.txt not found, skipped");
        return;
    };
    let mut g = c.benchmark_group("gng/grow_human20k");
    g.sample_size(10);
    for n in [200usize, 1000, 5000] {
        // about lambda signals per inserted node
        g.throughput(Throughput::Elements(((n - 2) * 200) as u64));
        for (name, search) in [("grid", Search::AUTO), ("linear", Search::Linear)] {
            if name == "linear" && n > 1000 {
                continue;
            }
            let p = params(search);
            g.bench_with_input(BenchmarkId::new(name, n), &n, |b, &n| {
                b.iter(|| grow_to(&points, &p, n, 0));
            });
        }
        if n <= 1000 {
            g.bench_with_input(BenchmarkId::new("reference", n), &n, |b, &n| {
                b.iter(|| grow_reference(&points, n, 0));
            });
        }
    }
    g.finish();
}

fn tracking(c: &mut Criterion) {
    let Some(points) = human20k() else {
        return;
    };
    let mut g = c.benchmark_group("gng/track_frame_2000");
    g.throughput(Throughput::Elements(2000));
    for (name, search) in [("auto", Search::AUTO), ("linear", Search::Linear)] {
        let Some((mut net, mut rng)) = tracking_network(&points, 1) else {
            return;
        };
        // same network, other back end: rebuild from the same seed
        if name == "linear" {
            let mut p = GngParams::toda_2016();
            p.max_nodes = 200;
            p.search = search;
            let mut r = Pcg64Mcg::seed_from_u64(1);
            let Ok(mut n2) = gng::Gng3::new(p) else {
                return;
            };
            let _ = n2.train(&points, Stop::Signals(100_000), &mut r);
            (net, rng) = (n2, r);
        }
        g.bench_function(BenchmarkId::new(name, net.node_count()), |b| {
            b.iter(|| net.train(&points, Stop::Signals(2000), &mut rng));
        });
    }
    let mut p = GngParams::toda_2016();
    p.max_nodes = 200;
    let mut r = Pcg64Mcg::seed_from_u64(1);
    if let Ok(mut reference) = ReferenceGng::<3>::new(p) {
        let _ = reference.train(&points, Stop::Signals(100_000), &mut r);
        g.bench_function(BenchmarkId::new("reference", reference.nodes.len()), |b| {
            b.iter(|| reference.train(&points, Stop::Signals(2000), &mut r));
        });
    }
    g.finish();
}

fn nearest(c: &mut Criterion) {
    let Some(points) = human20k() else {
        return;
    };
    let mut g = c.benchmark_group("gng/nearest_20k");
    g.sample_size(10);
    g.throughput(Throughput::Elements(points.len() as u64));
    for n in [200usize, 1000, 5000] {
        let Some(net) = grown(&points, n, 0) else {
            return;
        };
        for (name, lookup) in [
            ("index", Lookup::Index),
            ("scan", Lookup::Scan),
            ("kdtree", Lookup::KdTree),
        ] {
            g.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
                b.iter(|| net.nearest_nodes_with(&points, lookup).map(|v| v.len()));
            });
        }
        // the tree's share of 1,000 learning steps, were it the index
        g.bench_with_input(BenchmarkId::new("kdtree_in_loop_1000", n), &n, |b, _| {
            b.iter(|| kd_tree_in_loop_us(&net, &points, 1000, 1));
        });
    }
    g.finish();
}

criterion_group!(benches, growth, tracking, nearest);
criterion_main!(benches);
