//! The data term (eqs. 22-23 with the weights of eqs. 24-25, read as
//! ERRATA 14-15): each node's distance to the nearest cylinder's surface
//! (or axis) scored `1 - exp(-r^2 / 2 sigma^2)` inside, `tau` outside, the
//! weighted scores summed and divided by the total weight.

#[cfg(test)]
use glam::Vec3;

use super::super::evidence::BLOCK;
use super::super::model::{Bound, Candidate, Stage, Term};
use super::super::segments::{fill_segments, nearest_cylinder, Segments, OUTSIDE};
use super::super::simd::Simd;
#[cfg(test)]
use super::super::Scratch;
use super::super::{Evidence, FitnessParams};
use crate::body::Link;

/// exp(-x) for x >= 0 by (1 - x/256)^256: vectorisable, absolute error below
/// 1.1e-3, exact at 0 and monotone.
#[inline]
pub(crate) fn exp_neg(x: f32) -> f32 {
    let mut y = (1.0 - x.min(200.0) * (1.0 / 256.0)).max(0.0);
    for _ in 0..8 {
        y *= y;
    }
    y
}

/// [`exp_neg`] by comparisons instead of `f32::min` and `f32::max` (their
/// NaN rule costs the vector loops): the same value for every `x` but NaN.
#[inline(always)]
#[allow(clippy::manual_clamp)]
pub(crate) fn exp_neg_ordered(x: f32) -> f32 {
    let x = if x < 200.0 { x } else { 200.0 };
    let y = 1.0 - x * (1.0 / 256.0);
    let mut y = if y > 0.0 { y } else { 0.0 };
    for _ in 0..8 {
        y *= y;
    }
    y
}

/// Eq. 22 over per-node distances (`best`, the evidence's stored nodes),
/// divided by the total weight (so that the value does not depend on the
/// node count).
///
/// Summed in the stored order, one accumulator per lane of a block (eight
/// independent chains of additions, not one whose latency bounds the loop),
/// then the accumulators in a fixed tree; the padding that fills the last
/// block weighs 0 and adds exactly 0. The stored order depends only on the
/// nodes given, so the cost does too.
#[inline]
pub(crate) fn score_nodes(params: &FitnessParams, best: &[f32], ev: &Evidence) -> f32 {
    Simd::detect().score_nodes(params, best, ev)
}

/// [`score_nodes`] lane by lane: the portable twin of
/// [`Simd::score_nodes`].
#[inline(always)]
pub(crate) fn score_nodes_portable(params: &FitnessParams, best: &[f32], ev: &Evidence) -> f32 {
    let inv_two_sigma2 = 1.0 / (2.0 * params.sigma * params.sigma);
    let tau = params.tau;
    let mut acc = [0.0f32; BLOCK];
    for (e, w) in best
        .chunks_exact(BLOCK)
        .zip(ev.block_weights.chunks_exact(BLOCK))
    {
        for i in 0..BLOCK {
            // Both sides computed, then one chosen: a loop without branches
            // (`OUTSIDE` squared stays finite in `f32`).
            let inside = 1.0 - exp_neg_ordered(e[i] * e[i] * inv_two_sigma2);
            let d = if e[i] < OUTSIDE { inside } else { tau };
            acc[i] += w[i] * d;
        }
    }
    let sum = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
    sum / ev.weight_sum
}

/// The mean weighted node score of a pose (eqs. 22–23).
#[cfg(test)]
pub(crate) fn data_term(
    params: &FitnessParams,
    links: &[Link],
    body_height: f32,
    points: &[Vec3],
    ev: &Evidence,
    scratch: &mut Scratch,
) -> f32 {
    let at = Candidate::new(params, body_height, points, ev);
    let mut term = NodeTerm {
        links,
        init: None,
        best: &mut scratch.best,
        segments: &mut scratch.segments,
    };
    term.value(&at, &Bound::NEVER)
}

/// The data term as a [`Term`]: the nodes' distances to the cylinders of
/// `links`, min-merged with `init` (the distances to the links that do not
/// move, see [`PartialBase`](crate::fitness::PartialBase)) when given,
/// scored by eqs. 22-23. `best` and `segments` are reused buffers.
pub(crate) struct NodeTerm<'a> {
    pub(crate) links: &'a [Link],
    pub(crate) init: Option<&'a [f32]>,
    pub(crate) best: &'a mut Vec<f32>,
    pub(crate) segments: &'a mut Segments,
}

impl Term for NodeTerm<'_> {
    fn stage(&self) -> Stage {
        Stage::Nodes
    }

    fn value(&mut self, at: &Candidate<'_>, _: &Bound<'_>) -> f32 {
        let ev = at.evidence;
        if ev.node_count() == 0 {
            return 0.0;
        }
        fill_segments(
            at.params,
            self.links,
            at.body_height,
            at.points,
            self.segments,
        );
        if let Some(init) = self.init {
            debug_assert_eq!(init.len(), ev.stored_len(), "base from other evidence");
        }
        self.best.resize(ev.stored_len(), OUTSIDE);
        nearest_cylinder(self.segments, ev, self.init, self.best);
        score_nodes(at.params, self.best, ev)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::LinkKind;
    use crate::fitness::test_support::one_link_evidence;
    use crate::fitness::FitnessForm;

    #[test]
    fn fast_exp_is_close() {
        for i in 0..200 {
            let x = i as f32 * 0.05;
            assert!((exp_neg(x) - (-x).exp()).abs() < 1.2e-3, "x = {x}");
        }
        assert_eq!(exp_neg(0.0), 1.0);
        assert!(exp_neg(1000.0) >= 0.0);
    }

    fn one_link_cost(form: FitnessForm, node: Vec3) -> f32 {
        let params = FitnessParams {
            form,
            coverage_weight: 0.0,
            ..FitnessParams::default()
        };
        let links = [Link {
            from: 0,
            to: 1,
            kind: LinkKind::UpperArm,
        }];
        // body height chosen so that the upper arm's radius is 0.05 m
        let height = 0.05 / LinkKind::UpperArm.radius_ratio();
        let points = [Vec3::ZERO, Vec3::X];
        let mut scratch = Scratch::default();
        data_term(
            &params,
            &links,
            height,
            &points,
            &one_link_evidence(&[node]),
            &mut scratch,
        )
    }

    #[test]
    fn node_inside_and_outside_a_cylinder_match_hand_values() {
        // sigma 0.04, K 0.12, tau 1.5; node 0.08 m from the axis of a link of radius 0.05
        let inside = Vec3::new(0.5, 0.08, 0.0);
        let surface = 1.0 - (-(0.03f32 * 0.03) / (2.0 * 0.04 * 0.04)).exp(); // 0.2452
        let axis = 1.0 - (-(0.08f32 * 0.08) / (2.0 * 0.04 * 0.04)).exp(); // 0.8647
        assert!((one_link_cost(FitnessForm::Surface, inside) - surface).abs() < 2e-3);
        assert!((one_link_cost(FitnessForm::Axis, inside) - axis).abs() < 2e-3);
        // beyond the end of the segment the distance is to the end point
        let beyond = Vec3::new(1.1, 0.0, 0.0);
        let e = 0.1f32 - 0.05;
        assert!(
            (one_link_cost(FitnessForm::Surface, beyond) - (1.0 - (-(e * e) / 0.0032).exp())).abs()
                < 2e-3
        );
        // outside the cylinder (0.5 m > 0.05 + 0.12): tau
        let far = Vec3::new(0.5, 0.5, 0.0);
        assert_eq!(one_link_cost(FitnessForm::Surface, far), 1.5);
        assert_eq!(one_link_cost(FitnessForm::Axis, far), 1.5);
    }
}
