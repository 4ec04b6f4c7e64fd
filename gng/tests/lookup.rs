//! Nearest-node queries (`Gng::nearest`, `Gng::nearest_nodes_with`) against
//! a brute-force scan written here: the same node, ties to the node listed
//! first, and the distance bit for bit, whichever structure answers.

mod common;

use common::{rng, uniform};
use gng::{Gng, Gng3, GngError, GngParams, Lookup, Search, Stop};
use proptest::prelude::*;
use rand::Rng;

const ALL: [Lookup; 4] = [Lookup::Auto, Lookup::Index, Lookup::Scan, Lookup::KdTree];

/// Index (in `net.nodes()` order) and squared distance of the nearest node.
fn brute<const D: usize>(net: &Gng<D>, w: &[f32; D], p: &[f32; D]) -> (usize, f32) {
    let mut best = (usize::MAX, f32::INFINITY);
    for (i, n) in net.nodes().enumerate() {
        let v = n.position();
        let mut d = 0.0f32;
        for j in 0..D {
            let t = w[j] * (p[j] - v[j]);
            d += t * t;
        }
        if d < best.1 {
            best = (i, d);
        }
    }
    best
}

fn check<const D: usize>(net: &Gng<D>, w: &[f32; D], queries: &[[f32; D]]) {
    let ids: Vec<_> = net.nodes().map(|n| n.id()).collect();
    for lookup in ALL {
        let got = net.nearest_nodes_with(queries, lookup).unwrap();
        assert_eq!(got.len(), queries.len());
        for (q, g) in queries.iter().zip(&got) {
            let (i, d) = brute(net, w, q);
            assert_eq!(g.node, ids[i], "{lookup:?} at {q:?}");
            assert_eq!(g.dist_sq.to_bits(), d.to_bits(), "{lookup:?} at {q:?}");
        }
    }
    for q in queries.iter().take(50) {
        let one = net.nearest(q).unwrap();
        let (i, d) = brute(net, w, q);
        assert_eq!((one.node, one.dist_sq.to_bits()), (ids[i], d.to_bits()));
    }
}

fn trained(search: Search, nodes: usize, seed: u64) -> (Gng3, Vec<[f32; 3]>) {
    let pts = uniform::<3>(4000, seed);
    let mut p = GngParams::fiser_2013();
    p.search = search;
    let mut net = Gng3::new(p).unwrap();
    net.train(&pts, Stop::Nodes(nodes), &mut rng(seed)).unwrap();
    (net, pts)
}

#[test]
fn every_lookup_is_the_brute_force_scan() {
    for (search, nodes) in [
        (Search::Linear, 40),
        (Search::AUTO, 300),
        (
            Search::Grid {
                nodes_per_cell: 3.0,
            },
            500,
        ),
    ] {
        let (net, pts) = trained(search, nodes, nodes as u64);
        // the training points, points outside the cloud, and the nodes
        // themselves (distance 0)
        let mut r = rng(9);
        let mut q: Vec<[f32; 3]> = pts.iter().step_by(7).copied().collect();
        q.extend((0..300).map(|_| std::array::from_fn(|_| r.random_range(-2.0f32..3.0))));
        q.extend(net.nodes().map(|n| n.position()));
        check(&net, &[1.0; 3], &q);
    }
}

#[test]
fn equally_near_nodes_go_to_the_first_listed() {
    // a network on a lattice: its nodes sit on few distinct coordinates,
    // so queries between them are exactly equidistant from several
    let pts: Vec<[f32; 2]> = (0..400)
        .map(|k| [(k % 20) as f32 * 0.25, (k / 20) as f32 * 0.25])
        .collect();
    let mut p = GngParams::fritzke_1995();
    p.eps_b = 1.0; // the winner jumps onto the signal: nodes on lattice points
    p.eps_n = 0.0;
    let mut net = gng::Gng2::new(p).unwrap();
    net.train(&pts, Stop::Nodes(60), &mut rng(4)).unwrap();
    let mut q = Vec::new();
    for a in 0..40 {
        for b in 0..40 {
            q.push([a as f32 * 0.125, b as f32 * 0.125]);
        }
    }
    // the case is there: many queries have two or more nearest nodes
    let ties = q
        .iter()
        .filter(|p| {
            let d = brute(&net, &[1.0; 2], p).1;
            net.nodes()
                .filter(|n| {
                    let v = n.position();
                    (p[0] - v[0]) * (p[0] - v[0]) + (p[1] - v[1]) * (p[1] - v[1]) == d
                })
                .count()
                > 1
        })
        .count();
    assert!(ties > 100, "only {ties} tied queries");
    check(&net, &[1.0; 2], &q);
}

#[test]
fn weighted_networks_use_their_weights() {
    let pts = uniform::<3>(3000, 21);
    let mut p = GngParams::toda_2016();
    p.weights = Some(vec![1.0, 2.0, 0.5]);
    let mut net = Gng3::new(p).unwrap();
    net.train(&pts, Stop::Signals(20_000), &mut rng(21))
        .unwrap();
    check(&net, &[1.0, 2.0, 0.5], &pts[..1000]);
}

#[test]
fn quantisation_error_is_the_mean_nearest_distance() {
    let (net, pts) = trained(Search::AUTO, 200, 5);
    let by_hand: f64 = pts
        .iter()
        .map(|p| f64::from(brute(&net, &[1.0; 3], p).1))
        .sum::<f64>()
        / pts.len() as f64;
    assert_eq!(net.quantisation_error(&pts).unwrap(), by_hand as f32);
}

#[test]
fn bad_queries_get_typed_errors() {
    let empty = Gng3::new(GngParams::fiser_2013()).unwrap();
    assert_eq!(empty.nearest(&[0.0; 3]), Err(GngError::EmptyNetwork));
    assert_eq!(
        empty.nearest_nodes(&[[0.0; 3]]).unwrap_err(),
        GngError::EmptyNetwork
    );
    let (net, _) = trained(Search::AUTO, 20, 1);
    assert!(net.nearest_nodes(&[]).unwrap().is_empty());
    assert!(matches!(
        net.nearest(&[0.0, f32::NAN, 0.0]),
        Err(GngError::NonFiniteSignal { coord: 1, .. })
    ));
    assert!(matches!(
        net.nearest_nodes_with(&[[0.0; 3], [0.0, 0.0, f32::INFINITY]], Lookup::KdTree),
        Err(GngError::NonFinitePoint {
            point: 1,
            coord: 2,
            ..
        })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn kd_tree_agrees_on_any_network(seed in 0u64..1000, nodes in 2usize..150, n in 1usize..400) {
        let (net, _) = trained(Search::AUTO, nodes, seed);
        let mut r = rng(seed ^ 0xabc);
        let q: Vec<[f32; 3]> = (0..n)
            .map(|_| std::array::from_fn(|_| r.random_range(-0.5f32..1.5)))
            .collect();
        check(&net, &[1.0; 3], &q);
    }
}
