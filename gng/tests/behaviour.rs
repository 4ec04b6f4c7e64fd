//! Behaviour on known distributions, asserted with measured numbers.

mod common;

use common::*;
use gng::{Gng, Gng2, Gng3, GngParams, Stop};
use rand::Rng;

/// On a uniform square and cube, the quantisation error falls as the
/// network grows. For `n` nodes tiling a d-dimensional unit box the error
/// scales like `n^(-2/d)`; measured (seed 1): square 1.30e-2 / 2.99e-3 /
/// 7.19e-4 at 16 / 64 / 256 nodes, cube 4.89e-2 / 1.82e-2 / 6.72e-3.
#[test]
fn quantisation_error_falls_as_nodes_grow() {
    fn run<const D: usize>(points: &[[f32; D]]) -> Vec<f32> {
        let mut p = GngParams::fiser_2013();
        p.lambda = 100;
        let mut net = Gng::<D>::new(p).unwrap();
        let mut r = rng(1);
        [16, 64, 256]
            .iter()
            .map(|&n| {
                let s = net.train(points, Stop::Nodes(n), &mut r).unwrap();
                assert!(s.reached);
                net.quantisation_error(points).unwrap()
            })
            .collect()
    }
    let sq = run(&uniform::<2>(5000, 10));
    let cube = run(&uniform::<3>(5000, 11));
    println!("square {sq:?}\ncube {cube:?}");
    for qe in [&sq, &cube] {
        assert!(qe[0] > qe[1] && qe[1] > qe[2], "{qe:?}");
    }
    // 4x the nodes: about 1/4 the error in 2-D, 1/4^(2/3) = 0.40 in 3-D
    for k in 0..2 {
        let r2 = sq[k + 1] / sq[k];
        let r3 = cube[k + 1] / cube[k];
        assert!((0.15..0.40).contains(&r2), "square ratio {r2}");
        assert!((0.25..0.55).contains(&r3), "cube ratio {r3}");
    }
}

/// Fritzke's (1997) non-stationary experiment: the distribution jumps from
/// one square to another far away. GNG keeps the nodes of the first square
/// (they never win again, so their edges never age); GNG-U and GNG-U2
/// remove them as useless and re-grow the network in the new square.
/// Measured (60 nodes, 60,000 signals on each square): GNG keeps 54 of its
/// 60 nodes in the old square, GNG-U and GNG-U2 keep none; quantisation
/// error on the new square 7.8e-2 (GNG), 2.6e-3 (GNG-U), 2.9e-3 (GNG-U2).
#[test]
fn utility_removes_stale_nodes_after_a_jump() {
    let mut r = rng(5);
    let a: Vec<[f32; 2]> = (0..4000)
        .map(|_| [r.random::<f32>(), r.random::<f32>()])
        .collect();
    let b: Vec<[f32; 2]> = a.iter().map(|p| [p[0] + 4.0, p[1]]).collect();
    let stale = |net: &Gng2| net.nodes().filter(|n| n.position()[0] < 1.5).count();
    let mut out = Vec::new();
    for (name, mut p) in [
        ("GNG", GngParams::fritzke_1995()),
        ("GNG-U", GngParams::fritzke_1997()),
        ("GNG-U2", GngParams::toda_2016()),
    ] {
        p.max_nodes = 60;
        let mut net = Gng2::new(p).unwrap();
        let mut r = rng(6);
        net.train(&a, Stop::Signals(60_000), &mut r).unwrap();
        let before = (net.node_count(), stale(&net));
        net.train(&b, Stop::Signals(60_000), &mut r).unwrap();
        let after = (net.node_count(), stale(&net));
        let qe_b = net.quantisation_error(&b).unwrap();
        println!("{name}: before {before:?}, after {after:?} (nodes, in old square); qe on new {qe_b:.2e}");
        out.push((before, after, qe_b));
    }
    let (gng, gng_u, gng_u2) = (out[0], out[1], out[2]);
    // all three first learn the old square with many nodes
    for (before, _, _) in &out {
        assert!(before.1 >= 20, "{before:?}");
    }
    // plain GNG keeps most of them
    assert!(gng.1 .1 * 2 >= gng.0 .1, "GNG lost its old nodes: {gng:?}");
    // GNG-U and GNG-U2 remove (almost) all of them and cover the new square
    assert!(gng_u.1 .1 <= 2, "GNG-U kept {gng_u:?}");
    assert!(gng_u2.1 .1 <= 2, "GNG-U2 kept {gng_u2:?}");
    assert!(gng_u.2 < gng.2 && gng_u2.2 < gng.2);
}

/// A 3-D smoke test on the tracking use: the graph follows a cloud that
/// moves a little each frame.
#[test]
fn tracking_follows_a_moving_cloud() {
    let base = uniform::<3>(3000, 21);
    let mut p = GngParams::toda_2016();
    p.max_nodes = 80;
    let mut net = Gng3::new(p).unwrap();
    let mut r = rng(22);
    net.train(&base, Stop::Signals(30_000), &mut r).unwrap();
    let mut frame = base.clone();
    for _ in 0..50 {
        for q in &mut frame {
            q[0] += 0.02;
        }
        net.train(&frame, Stop::Signals(2000), &mut r).unwrap();
    }
    let cx: f32 = net.nodes().map(|n| n.position()[0]).sum::<f32>() / net.node_count() as f32;
    println!("centroid x {cx} (cloud centre 1.5)");
    approx::assert_abs_diff_eq!(cx, 1.5, epsilon = 0.1);
    assert!(net.quantisation_error(&frame).unwrap() < 0.02);
}
