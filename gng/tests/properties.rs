//! Property tests: graph invariants after training, for random parameters
//! and inputs, and agreement with the reference implementation.

mod common;

use std::collections::HashSet;

use common::*;
use gng::reference::ReferenceGng;
use gng::{Gng2, GngParams, Inherit, Insertion, Metric, Search, Stop, UtilityParams};
use proptest::prelude::*;

/// Random but valid parameters of every variant and search back end.
fn params() -> impl Strategy<Value = GngParams> {
    (
        (2usize..60, 1usize..80, 1u32..60),
        (0.0f32..=1.0, 0.0f32..=0.2, 0.0f32..=1.0, 0.0f32..=0.05),
        (0usize..3, 0usize..3, prop::bool::ANY),
        prop::option::of((0.5f32..2000.0, 1usize..50, 0.0f32..=0.05)),
        (0usize..3, prop::option::of(0.0f32..0.05)),
    )
        .prop_map(
            |(
                (max_nodes, lambda, age_max),
                (eps_b, eps_n, alpha, beta),
                (rule, search, euclid),
                utility,
                (urule, threshold),
            )| {
                let inherit = |k: usize| match k {
                    0 => Inherit::CopyQ,
                    1 => Inherit::Mean,
                    _ => Inherit::ScaledSum(0.1),
                };
                let mut p = GngParams::fritzke_1995();
                p.max_nodes = max_nodes;
                p.lambda = lambda;
                p.age_max = age_max;
                p.eps_b = eps_b;
                p.eps_n = eps_n;
                p.alpha = alpha;
                p.beta = beta;
                p.new_node_error = inherit(rule);
                p.metric = if euclid {
                    Metric::Euclidean
                } else {
                    Metric::SquaredEuclidean
                };
                p.insertion = threshold.map_or(Insertion::Periodic, Insertion::ErrorThreshold);
                p.utility = utility.map(|(k, kappa, chi)| UtilityParams {
                    k,
                    kappa,
                    chi,
                    new_node_utility: inherit(urule),
                });
                p.search = match search {
                    0 => Search::Linear,
                    1 => Search::Grid {
                        nodes_per_cell: 1.0,
                    },
                    _ => Search::Auto {
                        grid_from: 8,
                        nodes_per_cell: 2.5,
                    },
                };
                p
            },
        )
}

/// Parameters without built-in exact ties: the winner moves, neighbours
/// move, new errors are interpolated.
fn generic_params() -> impl Strategy<Value = GngParams> {
    (params(), 0.01f32..=1.0, 1e-4f32..=0.2, prop::bool::ANY).prop_map(
        |(mut p, eps_b, eps_n, mean)| {
            p.eps_b = eps_b;
            p.eps_n = eps_n;
            p.new_node_error = if mean {
                Inherit::Mean
            } else {
                Inherit::ScaledSum(0.3)
            };
            if let Some(u) = &mut p.utility {
                u.new_node_utility = Inherit::Mean;
            }
            p
        },
    )
}

/// Many distinct points spread over a box: ties that exact arithmetic
/// would have (and that lazy and eager decay could round apart) do not
/// occur.
fn spread_points() -> impl Strategy<Value = Vec<[f32; 2]>> {
    prop::collection::vec(
        (-10.0f32..10.0, -10.0f32..10.0).prop_map(|(x, y)| [x, y]),
        30..200,
    )
}

/// A small 2-D point set: a cluster, a line, or a uniform box.
fn points() -> impl Strategy<Value = Vec<[f32; 2]>> {
    prop_oneof![
        prop::collection::vec(
            (-10.0f32..10.0, -10.0f32..10.0).prop_map(|(x, y)| [x, y]),
            1..200
        ),
        prop::collection::vec((0.0f32..1.0).prop_map(|t| [t, 2.0 * t]), 2..100),
        prop::collection::vec(
            (0.0f32..0.01, 0.0f32..0.01).prop_map(|(x, y)| [x, y]),
            2..50
        ),
    ]
}

fn check_invariants(net: &Gng2, p: &GngParams) -> Result<(), TestCaseError> {
    let n = net.node_count();
    prop_assert!((2..=p.max_nodes).contains(&n), "node count {n}");
    let ids: HashSet<_> = net.nodes().map(|x| x.id()).collect();
    prop_assert_eq!(ids.len(), n);
    let mut seen = HashSet::new();
    let mut degree = std::collections::HashMap::new();
    for e in net.edges() {
        prop_assert!(e.a != e.b, "self-loop");
        prop_assert!(ids.contains(&e.a) && ids.contains(&e.b), "dangling edge");
        prop_assert!(e.age <= p.age_max, "age {} > {}", e.age, p.age_max);
        let key = if e.a < e.b { (e.a, e.b) } else { (e.b, e.a) };
        prop_assert!(seen.insert(key), "duplicate edge");
        *degree.entry(e.a).or_insert(0usize) += 1;
        *degree.entry(e.b).or_insert(0usize) += 1;
    }
    for node in net.nodes() {
        let d = degree.get(&node.id()).copied().unwrap_or(0);
        prop_assert!(d > 0, "isolated node");
        prop_assert_eq!(node.degree(), d);
        // symmetric adjacency: each neighbour lists this node back
        for nb in node.neighbours() {
            let back = net.node(nb).expect("neighbour exists");
            prop_assert!(back.neighbours().any(|x| x == node.id()));
        }
        prop_assert!(node.error().is_finite() && node.error() >= 0.0);
        prop_assert!(node.utility().is_finite() && node.utility() >= 0.0);
        prop_assert!(node.position().iter().all(|x| x.is_finite()));
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn invariants_hold(p in params(), pts in points(), signals in 0usize..3000, seed in 0u64..1000) {
        let mut net = Gng2::new(p.clone()).unwrap();
        let mut r = rng(seed);
        let half = signals / 2;
        net.train(&pts, Stop::Signals(half), &mut r).unwrap();
        check_invariants(&net, &p)?;
        // continue on moved points, as when tracking
        let moved: Vec<[f32; 2]> = pts.iter().map(|q| [q[0] + 3.0, q[1]]).collect();
        net.train(&moved, Stop::Signals(signals - half), &mut r).unwrap();
        check_invariants(&net, &p)?;
    }

    /// Every search back end gives the bit-identical network, on any input
    /// (degenerate ones with exact ties included).
    #[test]
    fn backends_agree(p in params(), pts in points(), signals in 0usize..3000, seed in 0u64..1000) {
        let run = |search: Search| {
            let mut q = p.clone();
            q.search = search;
            let mut net = Gng2::new(q).unwrap();
            net.train(&pts, Stop::Signals(signals), &mut rng(seed)).unwrap();
            (shape(&net), values(&net))
        };
        let linear = run(Search::Linear);
        prop_assert_eq!(&run(Search::Grid { nodes_per_cell: 1.0 }), &linear);
        prop_assert_eq!(&run(Search::Auto { grid_from: 6, nodes_per_cell: 4.0 }), &linear);
    }

    /// The fast engine (lazy decay) equals the plain reference (eager
    /// decay): the same graph, errors within float tolerance. Two errors
    /// that are equal in exact arithmetic (a node that never moves, or
    /// copies of `E_q` decayed in another order) can round apart
    /// differently under the two schemes and break a tie the other way
    /// (see `degenerate_ties_may_break_differently`), so this runs on
    /// spread-out points, moving nodes and interpolated new errors.
    #[test]
    fn fast_engine_equals_reference(p in generic_params(), pts in spread_points(), signals in 0usize..2000, seed in 0u64..1000) {
        let mut net = Gng2::new(p.clone()).unwrap();
        let mut reference = ReferenceGng::<2>::new(p).unwrap();
        net.train(&pts, Stop::Signals(signals), &mut rng(seed)).unwrap();
        reference.train(&pts, Stop::Signals(signals), &mut rng(seed)).unwrap();
        prop_assert_eq!(shape(&net), ref_shape(&reference));
        let (a, b) = (values(&net), ref_values(&reference));
        for (x, y) in a.iter().zip(&b) {
            for (u, v) in [(x.0, y.0), (x.1, y.1)] {
                prop_assert!(approx::relative_eq!(u, v, epsilon = 1e-30, max_relative = 1e-5), "{} vs {}", u, v);
            }
        }
    }

    #[test]
    fn step_by_step_equals_train(pts in points(), seed in 0u64..1000) {
        // `step` on an empty network seeds it with the first two signals
        let mut a = Gng2::new(GngParams::fritzke_1995()).unwrap();
        let mut r = rng(seed);
        for q in pts.iter().cycle().take(500) {
            a.step(q, &mut r).unwrap();
        }
        prop_assert!(a.node_count() >= 2);
        prop_assert_eq!(a.signals(), 498);
        check_invariants(&a, &GngParams::fritzke_1995())?;
    }
}

/// The case proptest found: two nearly coincident points, so nodes pile
/// up and accumulate equal errors along different rounding paths. The back
/// ends still agree exactly; the eager reference may order a tie otherwise.
#[test]
fn degenerate_ties_may_break_differently() {
    let mut p = GngParams::fritzke_1995();
    p.max_nodes = 25;
    p.lambda = 5;
    p.eps_b = 0.804_811_5;
    p.eps_n = 0.150_459_99;
    p.age_max = 1;
    p.alpha = 0.732_951_6;
    p.beta = 0.046_407_45;
    let pts = [
        [0.006_334_548_4, 0.008_350_728],
        [0.000_950_020_33, 0.007_711_423],
    ];
    let mut shapes = Vec::new();
    for search in [
        Search::Linear,
        Search::Grid {
            nodes_per_cell: 1.0,
        },
    ] {
        let mut q = p.clone();
        q.search = search;
        let mut net = Gng2::new(q).unwrap();
        net.train(&pts, Stop::Signals(100), &mut rng(444)).unwrap();
        check_invariants(&net, &p).unwrap();
        shapes.push(shape(&net));
    }
    assert_eq!(shapes[0], shapes[1]);
    let mut reference = ReferenceGng::<2>::new(p).unwrap();
    reference
        .train(&pts, Stop::Signals(100), &mut rng(444))
        .unwrap();
    let r = ref_shape(&reference);
    // same node count and edge count either way
    assert_eq!(
        (r.0.len(), r.1.len()),
        (shapes[0].0.len(), shapes[0].1.len())
    );
}
