//! Eq. 23 as printed (ERRATA 14): the nearest *joint*, scored as a
//! similarity. Kept only to show that minimising it rewards skeletons that
//! keep away from the nodes.

use glam::Vec3;

use super::super::model::{Bound, Candidate, Stage, Term};
use super::super::{Evidence, FitnessParams};
use super::node::exp_neg;

/// Eq. 23 as printed: nearest joint, similarity.
pub(crate) fn literal_term(params: &FitnessParams, points: &[Vec3], ev: &Evidence) -> f32 {
    let inv_two_sigma2 = 1.0 / (2.0 * params.sigma * params.sigma);
    let k2 = params.cutoff * params.cutoff;
    let mut sum = 0.0f32;
    for (i, &k) in ev.pos.iter().enumerate() {
        let g = ev.node(i);
        let r2 = points[..16]
            .iter()
            .map(|j| (g - *j).length_squared())
            .fold(f32::INFINITY, f32::min);
        let d = if r2 <= k2 {
            exp_neg(r2 * inv_two_sigma2)
        } else {
            params.tau
        };
        sum += ev.block_weights[k as usize] * d;
    }
    sum / ev.weight_sum
}

/// [`literal_term`] as a [`Term`].
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct LiteralTerm;

impl Term for LiteralTerm {
    fn stage(&self) -> Stage {
        Stage::Nodes
    }

    fn value(&mut self, at: &Candidate<'_>, _: &Bound<'_>) -> f32 {
        literal_term(at.params, at.points, at.evidence)
    }
}
