//! The `gng` line of the report: growth on `bench/human20k.txt` with
//! Fišer et al.'s parameters (time to 200 / 1,000 / 5,000 nodes,
//! quantisation error), for the fast engine (grid search), the linear scan,
//! and the plain reference implementation; and the tracking case (2,000
//! signals per frame on a 200-node GNG-U2 network).

use std::time::Instant;

use gng::reference::ReferenceGng;
use gng::{Gng3, GngParams, Search, Stop};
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

/// One growth run: seconds to reach each size in `sizes` (cumulative) and
/// the quantisation error there (measured off the clock).
#[must_use]
pub fn grow(points: &[[f32; 3]], p: &GngParams, sizes: &[usize], seed: u64) -> Vec<(f64, f32)> {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let Ok(mut net) = Gng3::new(p.clone()) else {
        return Vec::new();
    };
    let mut elapsed = 0.0;
    let mut out = Vec::new();
    for &n in sizes {
        let t = Instant::now();
        if net.train(points, Stop::Nodes(n), &mut rng).is_err() {
            return out;
        }
        elapsed += t.elapsed().as_secs_f64();
        out.push((elapsed, net.quantisation_error(points).unwrap_or(f32::NAN)));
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

/// Milliseconds per 2,000-signal frame update (median over `frames`),
/// the points shifted a little each frame as a walking person would be;
/// also the network's node count.
#[must_use]
pub fn frame_ms(points: &[[f32; 3]], frames: usize, seed: u64) -> (f64, usize) {
    let Some((mut net, mut rng)) = tracking_network(points, seed) else {
        return (f64::NAN, 0);
    };
    let mut frame = points.to_vec();
    let mut times = Vec::with_capacity(frames);
    for _ in 0..frames {
        for p in &mut frame {
            p[0] += 0.003;
        }
        let t = Instant::now();
        let _ = net.train(&frame, Stop::Signals(2000), &mut rng);
        times.push(t.elapsed().as_secs_f64() * 1e3);
    }
    (median(&mut times), net.node_count())
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        f64::NAN
    } else {
        v[v.len() / 2]
    }
}

/// Measures and returns the report's JSON line; `quick` keeps it under a
/// few seconds.
#[must_use]
pub fn report(quick: bool) -> Option<serde_json::Value> {
    let points = human20k()?;
    let seeds: u64 = if quick { 1 } else { 5 };
    let sizes: &[usize] = if quick {
        &[200, 1000]
    } else {
        &[200, 1000, 5000]
    };
    let fast = params(Search::AUTO);
    let mut runs: Vec<Vec<(f64, f32)>> =
        (0..seeds).map(|s| grow(&points, &fast, sizes, s)).collect();
    let col = |runs: &mut Vec<Vec<(f64, f32)>>, k: usize, time: bool| -> Option<f64> {
        let mut v: Vec<f64> = runs
            .iter()
            .filter_map(|r| r.get(k))
            .map(|&(t, q)| if time { t } else { f64::from(q) })
            .collect();
        (!v.is_empty()).then(|| median(&mut v))
    };
    let t200 = col(&mut runs, 0, true);
    let t1000 = col(&mut runs, 1, true);
    let t5000 = col(&mut runs, 2, true);
    let qe200 = col(&mut runs, 0, false);
    let qe1000 = col(&mut runs, 1, false);
    let qe5000 = col(&mut runs, 2, false);
    let mut linear: Vec<Vec<(f64, f32)>> = (0..seeds)
        .map(|s| grow(&points, &params(Search::Linear), &[200, 1000], s))
        .collect();
    let linear_t1000 = col(&mut linear, 1, true);
    let naive_seeds = if quick { 1 } else { 3 };
    let mut naive: Vec<f64> = (0..naive_seeds)
        .map(|s| grow_reference(&points, 1000, s))
        .collect();
    let naive_t1000 = median(&mut naive);
    let (frame, frame_nodes) = frame_ms(&points, if quick { 20 } else { 500 }, 1);
    Some(serde_json::json!({
        "bench": "gng",
        "t200_s": t200,
        "t1000_s": t1000,
        "t5000_s": t5000,
        "qe200": qe200,
        "qe1000": qe1000,
        "qe5000": qe5000,
        "linear_t1000_s": linear_t1000,
        "naive_t1000_s": naive_t1000,
        "frame_2000_signals_ms": frame,
        "frame_nodes": frame_nodes,
        "seeds": seeds,
    }))
}
