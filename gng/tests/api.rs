//! Error paths, handles, read access, and pinned seeded results.

mod common;

use common::*;
use gng::{Gng, Gng2, Gng3, GngError, GngParams, Search, Stop};

#[test]
fn zero_dimension_is_an_error() {
    assert_eq!(
        Gng::<0>::new(GngParams::fritzke_1995()).err(),
        Some(GngError::ZeroDimension)
    );
}

#[test]
fn bad_input_gets_typed_errors() {
    let mut net = Gng2::new(GngParams::fritzke_1995()).unwrap();
    let mut r = rng(0);
    assert!(matches!(
        net.step(&[f32::NAN, 0.0], &mut r),
        Err(GngError::NonFiniteSignal { coord: 0, .. })
    ));
    assert!(matches!(
        net.step(&[0.0, 2e9], &mut r),
        Err(GngError::CoordinateTooLarge {
            point: None,
            coord: 1,
            ..
        })
    ));
    assert_eq!(
        net.train(&[], Stop::Signals(10), &mut r).err(),
        Some(GngError::EmptyPointSet)
    );
    let pts = [[0.0, 0.0], [1.0, f32::INFINITY]];
    assert!(matches!(
        net.train(&pts, Stop::Signals(10), &mut r),
        Err(GngError::NonFinitePoint {
            point: 1,
            coord: 1,
            ..
        })
    ));
    assert!(matches!(
        net.quantisation_error(&[[0.0, -1e10]]),
        Err(GngError::CoordinateTooLarge { point: Some(0), .. })
    ));
    assert_eq!(
        net.quantisation_error(&[[0.0, 0.0]]),
        Err(GngError::EmptyNetwork)
    );
    let ok = uniform::<2>(100, 1);
    assert!(matches!(
        net.train(&ok, Stop::Nodes(1000), &mut r),
        Err(GngError::StopAboveMaxNodes {
            nodes: 1000,
            max_nodes: 100
        })
    ));
    assert!(matches!(
        net.train(
            &ok,
            Stop::QuantisationError {
                target: -1.0,
                max_signals: 10
            },
            &mut r
        ),
        Err(GngError::InvalidQuantisationTarget { .. })
    ));
    // nothing was learned from the bad calls
    assert_eq!(net.node_count(), 0);
    let mut p = GngParams::toda_2016();
    p.weights = Some(vec![1.0; 2]);
    assert!(matches!(
        Gng3::new(p),
        Err(GngError::WeightLengthMismatch {
            expected: 3,
            found: 2
        })
    ));
}

#[test]
fn seeding_and_single_point_sets() {
    let mut net = Gng2::new(GngParams::fritzke_1995()).unwrap();
    let mut r = rng(3);
    net.step(&[1.0, 1.0], &mut r).unwrap();
    assert_eq!(
        (net.node_count(), net.edge_count(), net.signals()),
        (1, 0, 0)
    );
    net.step(&[2.0, 1.0], &mut r).unwrap();
    assert_eq!(
        (net.node_count(), net.edge_count(), net.signals()),
        (2, 1, 0)
    );
    net.step(&[2.0, 2.0], &mut r).unwrap();
    assert_eq!(net.signals(), 1);
    // a one-point set seeds two nodes at that point and trains fine
    let mut one = Gng2::new(GngParams::fiser_2013()).unwrap();
    let s = one
        .train(&[[0.5, 0.5]], Stop::Signals(1000), &mut r)
        .unwrap();
    assert_eq!(s.signals, 1000);
    assert!(one.nodes().all(|n| n.position() == [0.5, 0.5]));
    assert_eq!(one.quantisation_error(&[[0.5, 0.5]]), Ok(0.0));
}

#[test]
fn handles_fail_safely_after_removal() {
    // GNG-U2 removes nodes; old handles must then fail, never alias
    let pts = uniform::<2>(2000, 4);
    let mut p = GngParams::toda_2016();
    p.max_nodes = 40;
    let mut net = Gng2::new(p).unwrap();
    let mut r = rng(4);
    net.train(&pts, Stop::Signals(20_000), &mut r).unwrap();
    let before: Vec<_> = net.nodes().map(|n| (n.id(), n.position())).collect();
    let moved: Vec<[f32; 2]> = pts.iter().map(|q| [q[0] + 5.0, q[1]]).collect();
    net.train(&moved, Stop::Signals(40_000), &mut r).unwrap();
    assert!(net.removed() > 0);
    let mut gone = 0;
    for (id, _) in &before {
        match net.node(*id) {
            None => gone += 1,
            Some(n) => assert_eq!(n.id(), *id),
        }
    }
    assert!(gone > 0, "no handle went stale");
    // every live handle resolves to itself
    for n in net.nodes() {
        assert_eq!(net.node(n.id()).unwrap().position(), n.position());
    }
}

#[test]
fn snapshot_matches_views() {
    let pts = uniform::<3>(1000, 6);
    let mut net = Gng3::new(GngParams::toda_2016()).unwrap();
    net.train(&pts, Stop::Signals(5000), &mut rng(6)).unwrap();
    let s = net.snapshot();
    assert_eq!(s.nodes.len(), net.node_count());
    assert_eq!(s.edges.len(), net.edge_count());
    assert_eq!(s.signals, 5000);
    for n in &s.nodes {
        let live = net.node(n.id).unwrap();
        assert_eq!(live.position(), n.position);
        assert_eq!(live.degree(), n.degree);
    }
}

#[cfg(feature = "serde")]
#[test]
fn snapshot_round_trips_through_json() {
    let pts = uniform::<3>(500, 7);
    let mut net = Gng3::new(GngParams::fiser_2013()).unwrap();
    net.train(&pts, Stop::Nodes(20), &mut rng(7)).unwrap();
    let s = net.snapshot();
    let text = serde_json::to_string(&s).unwrap();
    let back: gng::Snapshot<3> = serde_json::from_str(&text).unwrap();
    assert_eq!(back, s);
    assert!(serde_json::from_str::<gng::Snapshot<2>>(&text).is_err());
    let p: GngParams =
        serde_json::from_str(&serde_json::to_string(&GngParams::toda_2016()).unwrap()).unwrap();
    assert_eq!(p, GngParams::toda_2016());
}

#[test]
fn stop_rules() {
    let pts = uniform::<2>(3000, 8);
    let mut net = Gng2::new(GngParams::fiser_2013()).unwrap();
    let mut r = rng(8);
    let s = net.train(&pts, Stop::Nodes(25), &mut r).unwrap();
    assert!(s.reached && s.nodes == 25 && s.inserted == 23);
    let s = net
        .train(
            &pts,
            Stop::QuantisationError {
                target: 2e-3,
                max_signals: 1_000_000,
            },
            &mut r,
        )
        .unwrap();
    let qe = s.quantisation_error.unwrap();
    assert!(s.reached && qe <= 2e-3, "{s:?}");
    assert_eq!(net.quantisation_error(&pts).unwrap(), qe);
    // an unreachable target stops at the budget
    let s = net
        .train(
            &pts,
            Stop::QuantisationError {
                target: 0.0,
                max_signals: 5000,
            },
            &mut r,
        )
        .unwrap();
    assert!(!s.reached);
    assert_eq!(s.signals, 5000);
}

/// Seeded runs are value-stable: these numbers are pinned (any change to
/// the algorithm's arithmetic or RNG use shows up here), and every search
/// back end gives the same ones.
#[test]
fn seeded_runs_are_pinned() {
    let pts = uniform::<3>(5000, 9);
    let mut results = Vec::new();
    for search in [
        Search::Linear,
        Search::Grid {
            nodes_per_cell: 2.0,
        },
        Search::AUTO,
    ] {
        let mut p = GngParams::fiser_2013();
        p.search = search;
        let mut net = Gng3::new(p).unwrap();
        net.train(&pts, Stop::Nodes(300), &mut rng(9)).unwrap();
        net.train(&pts, Stop::Signals(10_000), &mut rng(10))
            .unwrap();
        let qe = net.quantisation_error(&pts).unwrap();
        results.push((
            net.node_count(),
            net.edge_count(),
            net.signals(),
            qe.to_bits(),
        ));
        println!(
            "{search:?}: {} nodes, {} edges, {} signals, qe {qe:e}",
            net.node_count(),
            net.edge_count(),
            net.signals()
        );
    }
    assert!(results.iter().all(|r| *r == results[0]), "{results:?}");
    let (nodes, edges, signals, qe) = results[0];
    assert_eq!((nodes, edges, signals), PINNED_COUNTS);
    assert_eq!(f32::from_bits(qe), PINNED_QE);
}

const PINNED_COUNTS: (usize, usize, u64) = (350, 1427, 69600);
const PINNED_QE: f32 = 4.700_311_5e-3;
