//! The `gng` line of the report: growth on `bench/human20k.txt` with
//! Fišer et al.'s parameters (time to 200 / 1,000 / 5,000 nodes,
//! quantisation error), for the fast engine (grid search), the linear scan,
//! and the plain reference implementation; and the tracking case (2,000
//! signals per frame on a GNG-U2 network with `max_nodes = 200`, which its
//! utility removals hold at about 171 nodes on this cloud). The `lookup`
//! field: the nearest node of all 20,000 points against a trained network
//! by its own index (grid or scan), a linear scan, and a `kiddo` k-d tree
//! built for the call, plus what a k-d tree would cost per signal inside
//! the learning loop.

use std::time::Instant;

use gng::reference::ReferenceGng;
use gng::{Gng3, GngParams, Lookup, Search, Stop};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

/// Reads `bench/human20k.txt` (one `x y z` a line).
#[must_use]
pub fn human20k() -> Option<Vec<[f32; 3]>> {
    let path = crate::data_dir().join("bench/human20k.txt");
    let text = std::fs::read_to_string(path).ok()?;
    let mut out = Vec::with_capacity(20_000);
    for line in text.lines().filter(|l| !l.trim().is_empty()) {
        let mut it = line.split_whitespace().map(str::parse::<f32>);
        let (Some(Ok(x)), Some(Ok(y)), Some(Ok(z))) = (it.next(), it.next(), it.next()) else {
            return None;
        };
        out.push([x, y, z]);
    }
    Some(out)
}

/// Fišer's parameters with a given search back end.
#[must_use]
pub fn params(search: Search) -> GngParams {
    let mut p = GngParams::fiser_2013();
    p.search = search;
    p
}

/// This thread's CPU time in nanoseconds, from
/// `/proc/thread-self/schedstat` (updated at scheduler ticks and context
/// switches, so only good over many milliseconds); `None` off Linux.
#[must_use]
pub fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

/// One point of a growth run: cumulative wall and CPU seconds to reach a
/// size, and the quantisation error there (measured off the clock).
#[derive(Debug, Clone, Copy)]
pub struct GrowthPoint {
    /// Wall-clock seconds.
    pub wall_s: f64,
    /// Thread CPU seconds (NaN where unavailable).
    pub cpu_s: f64,
    /// Mean squared point-to-nearest-node distance, m².
    pub qe: f32,
}

/// One growth run: a [`GrowthPoint`] at each size in `sizes`.
#[must_use]
pub fn grow(points: &[[f32; 3]], p: &GngParams, sizes: &[usize], seed: u64) -> Vec<GrowthPoint> {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let Ok(mut net) = Gng3::new(p.clone()) else {
        return Vec::new();
    };
    let (mut wall, mut cpu) = (0.0, 0.0);
    let mut out = Vec::new();
    for &n in sizes {
        let c0 = thread_cpu_ns();
        let t = Instant::now();
        if net.train(points, Stop::Nodes(n), &mut rng).is_err() {
            return out;
        }
        wall += t.elapsed().as_secs_f64();
        cpu += match (c0, thread_cpu_ns()) {
            (Some(a), Some(b)) => b.saturating_sub(a) as f64 * 1e-9,
            _ => f64::NAN,
        };
        out.push(GrowthPoint {
            wall_s: wall,
            cpu_s: cpu,
            qe: net.quantisation_error(points).unwrap_or(f32::NAN),
        });
    }
    out
}

/// Grows a fresh network to `n` nodes (nothing else: for criterion);
/// returns the node count.
#[must_use]
pub fn grow_to(points: &[[f32; 3]], p: &GngParams, n: usize, seed: u64) -> usize {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let Ok(mut net) = Gng3::new(p.clone()) else {
        return 0;
    };
    let _ = net.train(points, Stop::Nodes(n), &mut rng);
    net.node_count()
}

/// The reference implementation grown to `n` nodes: seconds.
#[must_use]
pub fn grow_reference(points: &[[f32; 3]], n: usize, seed: u64) -> f64 {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let Ok(mut net) = ReferenceGng::<3>::new(GngParams::fiser_2013()) else {
        return f64::NAN;
    };
    let t = Instant::now();
    let _ = net.train(points, Stop::Nodes(n), &mut rng);
    t.elapsed().as_secs_f64()
}

/// A GNG-U2 network (Toda et al. 2016 preset, `max_nodes = 200`) trained
/// on the points until its size is steady, ready for tracking. GNG-U2's
/// utility removals hold it somewhat below 200 nodes on this cloud.
#[must_use]
pub fn tracking_network(points: &[[f32; 3]], seed: u64) -> Option<(Gng3, Pcg64Mcg)> {
    let mut p = GngParams::toda_2016();
    p.max_nodes = 200;
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let mut net = Gng3::new(p).ok()?;
    net.train(points, Stop::Signals(100_000), &mut rng).ok()?;
    Some((net, rng))
}

/// Milliseconds per 2,000-signal frame update: the median wall time over
/// `frames` frames and the mean thread CPU time, the points shifted a
/// little each frame as a walking person would be; also the network's node
/// count.
#[must_use]
pub fn frame_ms(points: &[[f32; 3]], frames: usize, seed: u64) -> (f64, f64, usize) {
    let Some((mut net, mut rng)) = tracking_network(points, seed) else {
        return (f64::NAN, f64::NAN, 0);
    };
    let mut frame = points.to_vec();
    let mut times = Vec::with_capacity(frames);
    // CPU time read once around the loop: a read per frame (a system
    // call) would evict the caches between frames
    let c0 = thread_cpu_ns();
    for _ in 0..frames {
        for p in &mut frame {
            p[0] += 0.003;
        }
        let t = Instant::now();
        let _ = net.train(&frame, Stop::Signals(2000), &mut rng);
        times.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let cpu_ns = match (c0, thread_cpu_ns()) {
        (Some(a), Some(b)) => b.saturating_sub(a),
        _ => 0,
    };
    let cpu = cpu_ns as f64 * 1e-6 / frames.max(1) as f64;
    (median(&mut times), cpu, net.node_count())
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        f64::NAN
    } else {
        v[v.len() / 2]
    }
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// Measures and returns the report's JSON line; `quick` keeps it under a
/// few seconds. Times are medians over seeds of wall-clock seconds; the
/// `cpu_` fields are means of the thread's CPU time (less sensitive to a
/// busy machine; `cpu_t200_s` over 20 extra runs, as one is a few ticks).
#[must_use]
pub fn report(quick: bool) -> Option<serde_json::Value> {
    let points = human20k()?;
    // the tracking case first, on a fresh heap
    let (frame, frame_cpu, frame_nodes) = frame_ms(&points, if quick { 20 } else { 500 }, 1);
    let seeds: u64 = if quick { 1 } else { 5 };
    let sizes: &[usize] = if quick {
        &[200, 1000]
    } else {
        &[200, 1000, 5000]
    };
    let fast = params(Search::AUTO);
    let runs: Vec<Vec<GrowthPoint>> = (0..seeds).map(|s| grow(&points, &fast, sizes, s)).collect();
    let col = |runs: &[Vec<GrowthPoint>], k: usize, f: fn(&GrowthPoint) -> f64| -> Option<f64> {
        let mut v: Vec<f64> = runs.iter().filter_map(|r| r.get(k)).map(f).collect();
        (!v.is_empty()).then(|| median(&mut v))
    };
    let cpu = |runs: &[Vec<GrowthPoint>], k: usize| -> Option<f64> {
        let v: Vec<f64> = runs
            .iter()
            .filter_map(|r| r.get(k))
            .map(|g| g.cpu_s)
            .collect();
        (!v.is_empty()).then(|| mean(&v))
    };
    let wall = |g: &GrowthPoint| g.wall_s;
    let qe = |g: &GrowthPoint| f64::from(g.qe);
    let small: Vec<Vec<GrowthPoint>> = (0..if quick { 4 } else { 20 })
        .map(|s| grow(&points, &fast, &[200], 100 + s))
        .collect();
    let linear: Vec<Vec<GrowthPoint>> = (0..seeds)
        .map(|s| grow(&points, &params(Search::Linear), &[200, 1000], s))
        .collect();
    let naive_seeds = if quick { 1 } else { 3 };
    let mut naive: Vec<f64> = (0..naive_seeds)
        .map(|s| grow_reference(&points, 1000, s))
        .collect();
    let naive_t1000 = median(&mut naive);
    let lookup = lookup_report(&points, sizes, if quick { 1 } else { 5 });
    Some(serde_json::json!({
        "bench": "gng",
        "t200_s": col(&runs, 0, wall),
        "t1000_s": col(&runs, 1, wall),
        "t5000_s": col(&runs, 2, wall),
        "qe200": col(&runs, 0, qe),
        "qe1000": col(&runs, 1, qe),
        "qe5000": col(&runs, 2, qe),
        "naive_t1000_s": naive_t1000,
        "frame_2000_signals_ms": frame,
        "linear_t200_s": col(&linear, 0, wall),
        "linear_t1000_s": col(&linear, 1, wall),
        "cpu_t200_s": cpu(&small, 0),
        "cpu_t1000_s": cpu(&runs, 1),
        "cpu_t5000_s": cpu(&runs, 2),
        "cpu_frame_ms": frame_cpu,
        "frame_nodes": frame_nodes,
        "seeds": seeds,
        "lookup": lookup,
    }))
}

/// A network grown to `n` nodes on the points with Fišer's parameters
/// (the training picks its index: the grid from 200 nodes on).
#[must_use]
pub fn grown(points: &[[f32; 3]], n: usize, seed: u64) -> Option<Gng3> {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let mut net = Gng3::new(params(Search::AUTO)).ok()?;
    net.train(points, Stop::Nodes(n), &mut rng).ok()?;
    Some(net)
}

/// Milliseconds for the nearest node of every point, by `lookup` (the
/// k-d tree's build included), the best of `reps` runs (a lower bound
/// that a busy machine inflates least).
#[must_use]
pub fn lookup_ms(net: &Gng3, points: &[[f32; 3]], lookup: Lookup, reps: usize) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..reps.max(1) {
        let t = Instant::now();
        let found = net.nearest_nodes_with(points, lookup).map(|v| v.len());
        let ms = t.elapsed().as_secs_f64() * 1e3;
        if found.ok() != Some(points.len()) {
            return f64::NAN;
        }
        best = best.min(ms);
    }
    best
}

/// What a k-d tree would cost inside the learning loop, where each signal
/// moves its winner and the winner's neighbours: per signal, one
/// nearest-and-second query on a mutable `kiddo` tree plus a remove and an
/// add for each node that moves (by Fišer's `eps_b`, `eps_n`, over the
/// network's own edges). Only the search structure's work, none of the
/// rest of a step; microseconds per signal, the best of `reps` runs of
/// `signals` signals. Compare it with a whole step of the engine
/// ([`grow`]'s times over its signals): when the tree's share alone is
/// larger, the tree cannot win there.
#[must_use]
pub fn kd_tree_in_loop_us(net: &Gng3, points: &[[f32; 3]], signals: usize, reps: usize) -> f64 {
    use kiddo::{MutableKdTree, SquaredEuclidean};
    let index: std::collections::HashMap<_, _> =
        net.nodes().enumerate().map(|(i, n)| (n.id(), i)).collect();
    let nbrs: Vec<Vec<usize>> = net
        .nodes()
        .map(|n| {
            n.neighbours()
                .filter_map(|m| index.get(&m).copied())
                .collect()
        })
        .collect();
    let p = GngParams::fiser_2013();
    let two = std::num::NonZeroUsize::MIN.saturating_add(1);
    let mut best = f64::INFINITY;
    for rep in 0..reps.max(1) {
        let mut pos: Vec<[f32; 3]> = net.nodes().map(|n| n.position()).collect();
        let Ok(mut tree) = MutableKdTree::<f32, 3>::new_from_slice(&pos) else {
            return f64::NAN;
        };
        let mut rng = Pcg64Mcg::seed_from_u64(rep as u64);
        let t = Instant::now();
        for _ in 0..signals {
            let v = points[rand::Rng::random_range(&mut rng, 0..points.len())];
            let near = tree
                .query(&v)
                .nearest_n::<SquaredEuclidean<f32>>(two)
                .execute();
            let Some(w) = near.first().map(|r| r.item as usize) else {
                return f64::NAN;
            };
            let movers = std::iter::once((w, p.eps_b)).chain(nbrs[w].iter().map(|&m| (m, p.eps_n)));
            for (i, eps) in movers {
                let old = pos[i];
                let new: [f32; 3] = std::array::from_fn(|j| old[j] + eps * (v[j] - old[j]));
                tree.remove(&old, i as u32);
                if tree.add(&new, i as u32).is_err() {
                    return f64::NAN;
                }
                pos[i] = new;
            }
        }
        best = best.min(t.elapsed().as_secs_f64() * 1e6 / signals.max(1) as f64);
    }
    best
}

/// As many points as `points`, uniform over their bounding box (queries
/// mostly away from the cloud, in its empty space).
#[must_use]
pub fn box_queries(points: &[[f32; 3]], seed: u64) -> Vec<[f32; 3]> {
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in points {
        for j in 0..3 {
            lo[j] = lo[j].min(p[j]);
            hi[j] = hi[j].max(p[j]);
        }
    }
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    (0..points.len())
        .map(|_| {
            std::array::from_fn(|j| lo[j] + (hi[j] - lo[j]) * rand::Rng::random::<f32>(&mut rng))
        })
        .collect()
}

/// The `lookup` part of the report: at each size, the milliseconds for
/// the nearest node of all 20,000 points by the network's own index, a
/// linear scan and a k-d tree (built in the call), and what
/// [`Lookup::Auto`] takes; the same for 20,000 points uniform over the
/// cloud's bounding box (`box_` fields); and the k-d tree's in-loop cost
/// per signal.
#[must_use]
pub fn lookup_report(points: &[[f32; 3]], sizes: &[usize], reps: usize) -> serde_json::Value {
    let mut rows = serde_json::Map::new();
    let spread = box_queries(points, 5);
    for &n in sizes {
        let Some(net) = grown(points, n, 0) else {
            continue;
        };
        let ms = |l| lookup_ms(&net, points, l, reps);
        let box_ms = |l| lookup_ms(&net, &spread, l, reps);
        rows.insert(
            n.to_string(),
            serde_json::json!({
                "index_ms": ms(Lookup::Index),
                "scan_ms": ms(Lookup::Scan),
                "kdtree_ms": ms(Lookup::KdTree),
                "auto_ms": ms(Lookup::Auto),
                "box_index_ms": box_ms(Lookup::Index),
                "box_scan_ms": box_ms(Lookup::Scan),
                "box_kdtree_ms": box_ms(Lookup::KdTree),
                "index_is_grid": net.uses_grid(),
                "kdtree_in_loop_us_per_signal": kd_tree_in_loop_us(&net, points, 20_000, reps),
            }),
        );
    }
    serde_json::Value::Object(rows)
}
