//! The fast path against the reference: bit for bit for the collision and
//! stance terms, within the stated tolerances for the others.

use rand::{Rng, SeedableRng};

use super::*;
use crate::fitness::terms::collision::collision_term;
use crate::fitness::terms::coverage::coverage_sums;
use crate::fitness::terms::node::data_term;
use crate::fitness::terms::stance::stance_term;
use crate::fitness::test_support::{jittered_body, standing_scene};
use crate::fitness::NodeWeighting;
use crate::fitness::{cost, cost_partial, Evidence, PartialBase, Scratch};

/// Runs `check` on 150 poses around the standing body (up to 12 cm off)
/// with the evidence of [`standing_scene`] (mixed degrees), for every
/// form and weighting.
fn each_pose(
    mut check: impl FnMut(&FitnessParams, &BodyModel, &[Vec3], &Evidence, &ReferenceEvidence<'_>),
) {
    let body = BodyModel::new(Vec3::NEG_Y);
    let (nodes, degrees, sil, floor) = standing_scene(&body, |i| 1 + i % 5);
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(29);
    for form in [
        FitnessForm::Surface,
        FitnessForm::Axis,
        FitnessForm::Literal,
    ] {
        for weighting in [
            NodeWeighting::InverseDegree,
            NodeWeighting::Degree,
            NodeWeighting::Uniform,
        ] {
            let params = FitnessParams {
                form,
                weighting,
                ..FitnessParams::default()
            };
            let ev = Evidence::new(&nodes, &degrees, weighting, Some(sil.clone()))
                .unwrap()
                .with_ground(floor);
            let plain = ReferenceEvidence {
                nodes: &nodes,
                degrees: &degrees,
                silhouette: Some(&sil),
                ground: Some(floor),
            };
            for _ in 0..50 {
                let jitter = rng.random_range(0.0..0.12);
                let pose = jittered_body(&mut rng, body.point_count(), jitter);
                check(&params, &body, &pose, &ev, &plain);
            }
        }
    }
}

#[test]
fn collision_and_stance_equal_the_reference_bit_for_bit() {
    let mut touching = 0;
    each_pose(|params, body, pose, ev, plain| {
        let r = reference_terms(params, body, 1.7, pose, plain);
        let c = collision_term(params, pose, 1.7);
        assert_eq!(c.to_bits(), r.collision.to_bits(), "{c} vs {}", r.collision);
        let s = stance_term(params, pose, 1.7, ev);
        assert_eq!(s.to_bits(), r.stance.to_bits(), "{s} vs {}", r.stance);
        touching += usize::from(c > 0.0 && s > 0.0);
    });
    assert!(touching > 20, "only {touching} poses test both terms");
}

#[test]
fn the_data_and_coverage_terms_are_within_their_tolerances() {
    let mut scratch = Scratch::default();
    each_pose(|params, body, pose, ev, plain| {
        let r = reference_terms(params, body, 1.7, pose, plain);
        let data = if params.form == FitnessForm::Literal {
            crate::fitness::terms::literal::literal_term(params, pose, ev)
        } else {
            data_term(params, body.links(), 1.7, pose, ev, &mut scratch)
        };
        assert!(
            (data - r.data).abs() <= DATA_TOLERANCE,
            "{data} vs {}",
            r.data
        );
        let links = body.coverage_order().iter().map(|&k| &body.links()[k]);
        let (sum, count) = coverage_sums(params, links, 1.7, pose, ev, |_| false);
        let coverage = sum / count as f32;
        assert!(
            (coverage - r.coverage).abs() <= COVERAGE_TOLERANCE,
            "{coverage} vs {}",
            r.coverage
        );
        assert!(r.data > 0.0 && r.coverage > 0.0);
    });
}

#[test]
fn the_whole_and_partial_costs_are_the_reference_within_tolerance() {
    let mut scratch = Scratch::default();
    let moving = BodyModel::new(Vec3::NEG_Y).limb_links(2);
    each_pose(|params, body, pose, ev, plain| {
        let r = reference_terms(params, body, 1.7, pose, plain).total();
        let tolerance = DATA_TOLERANCE + params.coverage_weight * COVERAGE_TOLERANCE + 1e-5;
        let whole = cost(params, body, 1.7, pose, ev, &mut scratch);
        assert!((whole - r).abs() <= tolerance, "{whole} vs {r}");
        if params.form != FitnessForm::Literal {
            // The fixed links from another pose, moved back to this one's.
            let base = PartialBase::new(params, body, 1.7, pose, ev, &moving);
            let part = cost_partial(params, 1.7, pose, ev, &mut scratch, &base);
            assert!((part - r).abs() <= tolerance, "{part} vs {r}");
        }
    });
}

#[test]
fn node_weights_follow_eqs_24_and_25() {
    assert_eq!(NodeWeighting::Uniform.weight(4), 1.0);
    assert_eq!(NodeWeighting::Degree.weight(4), 4.0);
    assert_eq!(NodeWeighting::InverseDegree.weight(4), 0.25);
    // a node without edges weighs as one with one
    assert_eq!(NodeWeighting::InverseDegree.weight(0), 1.0);
}
