//! Oracles: the fast engine against the plain reference (linear scan, eager
//! decay), and every search back end against the others.

mod common;

use common::*;
use gng::reference::ReferenceGng;
use gng::{Gng, GngParams, Search, Stop};

fn with_search(mut p: GngParams, s: Search) -> GngParams {
    p.search = s;
    p
}

const BACKENDS: [Search; 3] = [
    Search::Linear,
    Search::Grid {
        nodes_per_cell: 1.5,
    },
    Search::Auto {
        grid_from: 20,
        nodes_per_cell: 3.0,
    },
];

fn check_against_reference<const D: usize>(p: GngParams, points: &[[f32; D]], signals: usize) {
    let mut reference = ReferenceGng::<D>::new(p.clone()).unwrap();
    reference
        .train(points, Stop::Signals(signals), &mut rng(11))
        .unwrap();
    let want = ref_shape(&reference);
    for s in BACKENDS {
        let mut net = Gng::<D>::new(with_search(p.clone(), s)).unwrap();
        net.train(points, Stop::Signals(signals), &mut rng(11))
            .unwrap();
        assert_eq!(shape(&net), want, "{s:?}");
        assert_close(&values(&net), &ref_values(&reference), 1e-6);
    }
}

#[test]
fn gng_matches_reference_2d() {
    let mut p = GngParams::fritzke_1995();
    p.max_nodes = 60;
    check_against_reference(p, &ring(3000, 1), 12_000);
}

#[test]
fn fiser_params_match_reference_3d() {
    let mut p = GngParams::fiser_2013();
    p.max_nodes = 80;
    p.lambda = 50;
    check_against_reference(p, &uniform::<3>(3000, 2), 8_000);
}

#[test]
fn gng_u_matches_reference() {
    let mut p = GngParams::fritzke_1997();
    p.lambda = 30;
    p.utility.as_mut().unwrap().kappa = 30;
    check_against_reference(p, &uniform::<2>(2000, 3), 8_000);
}

#[test]
fn gng_u2_weighted_matches_reference() {
    let mut p = GngParams::toda_2016();
    p.lambda = 40;
    p.max_nodes = 70;
    p.weights = Some(vec![1.0, 2.0, 0.5]);
    check_against_reference(p, &uniform::<3>(2000, 4), 8_000);
}

#[test]
fn six_dimensions_match_reference() {
    let mut p = GngParams::toda_2016();
    p.lambda = 40;
    p.max_nodes = 50;
    check_against_reference(p, &uniform::<6>(1500, 5), 5_000);
}

/// Strong decay folds the lazy factor back into the stored errors many
/// times (below 1e-150 every ~6,900 signals here); the errors must still
/// equal the eager ones.
#[test]
fn lazy_decay_with_rescaling_matches_eager() {
    let mut p = GngParams::toda_2016();
    p.beta = 0.05;
    p.utility.as_mut().unwrap().chi = 0.05;
    p.max_nodes = 40;
    p.lambda = 100;
    check_against_reference(p, &ring(2000, 6), 30_000);
}

/// The paper's literal rules (ERRATA 3, 4): threshold insertion and
/// `E_r = 0.1 (E_q + E_f)`.
#[test]
fn literal_paper_rules_match_reference() {
    let mut p = GngParams::fritzke_1995();
    p.insertion = gng::Insertion::ErrorThreshold(0.05);
    p.lambda = 20;
    p.new_node_error = gng::Inherit::ScaledSum(0.1);
    check_against_reference(p, &uniform::<2>(2000, 7), 10_000);
}
