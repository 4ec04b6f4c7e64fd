//! The plain reference fitness: the corrected eqs. 22-25 (ERRATA 14-16)
//! and the project's extra terms (collision, stance), written as the
//! definitions read, one node, one link and one sample at a time: no node
//! blocks, no bounding boxes, no vectors, no early abandoning, the exact
//! `exp`. The fast path ([`cost`](super::cost)) is tested against it.
//!
//! Where the fast path performs the same operations in the same order (the
//! collision and stance terms) the two agree bit for bit. Elsewhere they
//! agree within a stated tolerance ([`DATA_TOLERANCE`],
//! [`COVERAGE_TOLERANCE`]): the fast data term uses `exp_neg`, an
//! approximation of `exp(-x)` within 1.1e-3, and sums in the evidence's
//! stored order; the fast coverage term sums the samples in the body's
//! coverage order, and divides by the scale by multiplying by its inverse.

use glam::Vec3;

use super::terms::stance::{ANKLE_HEIGHT, STANCE_TOLERANCE};
use super::{FitnessForm, FitnessParams, Silhouette};
use crate::body::{BodyModel, LinkKind};
use crate::{Joint, Plane};

/// How far the fast data term may be from the reference's: the error bound
/// of `exp_neg` (1.1e-3; the term is a weighted mean of node scores, so
/// the bound carries over) plus room for the rounding of the sums.
pub const DATA_TOLERANCE: f32 = 1.2e-3;

/// How far the fast coverage term (before its weight) may be from the
/// reference's: the rounding of a sum of a hundred-odd samples of at most 4
/// in two different orders.
pub const COVERAGE_TOLERANCE: f32 = 1e-4;

/// The evidence as the reference reads it: the GNG graph as given and the
/// silhouette and floor, if any.
#[derive(Debug, Clone, Copy)]
pub struct ReferenceEvidence<'a> {
    /// The GNG nodes.
    pub nodes: &'a [Vec3],
    /// Each node's number of edges.
    pub degrees: &'a [usize],
    /// The person's silhouette.
    pub silhouette: Option<&'a Silhouette>,
    /// The floor the person stands on.
    pub ground: Option<Plane>,
}

/// The reference's terms of one pose, unweighted where the fast path
/// weights them last (the coverage).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceTerms {
    /// Eq. 22: the weighted mean node score.
    pub data: f32,
    /// The collision term, weighted.
    pub collision: f32,
    /// The stance term, weighted.
    pub stance: f32,
    /// The mean coverage penalty of the samples (ERRATA 16), in units of
    /// `coverage_scale`, each capped at 4; 0 without a silhouette.
    pub coverage: f32,
    /// `coverage_weight`.
    pub coverage_weight: f32,
}

impl ReferenceTerms {
    /// The fitness: `data + collision + stance + coverage_weight * coverage`.
    #[must_use]
    pub fn total(&self) -> f32 {
        self.data + self.collision + self.stance + self.coverage_weight * self.coverage
    }
}

/// The reference fitness of a pose (its fitted points, see
/// [`BodyModel::points`]) against `ev`, term by term.
#[must_use]
pub fn reference_terms(
    params: &FitnessParams,
    body: &BodyModel,
    body_height: f32,
    points: &[Vec3],
    ev: &ReferenceEvidence<'_>,
) -> ReferenceTerms {
    let coverage = if params.coverage_weight == 0.0 {
        0.0
    } else {
        coverage(params, body, body_height, points, ev.silhouette)
    };
    ReferenceTerms {
        data: data(params, body, body_height, points, ev),
        collision: collision(params, points, body_height),
        stance: stance(params, points, body_height, ev.ground),
        coverage,
        coverage_weight: params.coverage_weight,
    }
}

/// The distance from `p` to the segment `a`-`b`.
fn to_segment(p: Vec3, a: Vec3, b: Vec3) -> f32 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared().max(1e-12)).clamp(0.0, 1.0);
    p.distance(a + ab * t)
}

/// Eq. 23 for one node: ERRATA 14's reading (`Axis`: `r` the distance to
/// the nearest link axis within `K`; `Surface`: `|r - rho|` within
/// `rho + K`), or as printed (`Literal`: nearest joint, similarity).
fn node_score(
    params: &FitnessParams,
    body: &BodyModel,
    height: f32,
    points: &[Vec3],
    g: Vec3,
) -> f32 {
    let two_sigma2 = 2.0 * params.sigma * params.sigma;
    if params.form == FitnessForm::Literal {
        let r2 = points[..16]
            .iter()
            .map(|&j| g.distance_squared(j))
            .fold(f32::INFINITY, f32::min);
        return if r2 <= params.cutoff * params.cutoff {
            (-r2 / two_sigma2).exp()
        } else {
            params.tau
        };
    }
    let mut nearest: Option<f32> = None;
    for l in body.links() {
        let rho = match params.form {
            FitnessForm::Surface => l.kind.radius_ratio() * height,
            _ => 0.0,
        };
        let r = to_segment(g, points[l.from], points[l.to]);
        if r <= rho + params.cutoff {
            let e = (r - rho).abs();
            nearest = Some(nearest.map_or(e, |n| n.min(e)));
        }
    }
    match nearest {
        Some(e) => 1.0 - (-e * e / two_sigma2).exp(),
        None => params.tau,
    }
}

/// Eq. 22: the weighted node scores over the total weight.
fn data(
    params: &FitnessParams,
    body: &BodyModel,
    height: f32,
    points: &[Vec3],
    ev: &ReferenceEvidence<'_>,
) -> f32 {
    if ev.nodes.is_empty() {
        return 0.0;
    }
    let mut sum = 0.0f32;
    let mut weight = 0.0f32;
    for (&g, &k) in ev.nodes.iter().zip(ev.degrees) {
        let w = params.weighting.weight(k);
        sum += w * node_score(params, body, height, points, g);
        weight += w;
    }
    sum / weight.max(1e-6)
}

/// Collision: arm samples (from the upper arm's outer quarter to the hand)
/// closer than `(r_spine + r_upper_arm) H` to the trunk's core, and samples
/// of the left thigh and shank closer than `1.2 r_thigh H` to the right
/// leg's axes, the depths summed over `coverage_scale`, weighted.
fn collision(params: &FitnessParams, points: &[Vec3], height: f32) -> f32 {
    if params.collision_weight == 0.0 || points.len() < 16 {
        return 0.0;
    }
    let j = |x: Joint| points[x.index()];
    let top = j(Joint::CenterShoulder).lerp(j(Joint::CenterHip), 0.15);
    let bottom = j(Joint::CenterHip);
    let arm_gap = (LinkKind::Spine.radius_ratio() + LinkKind::UpperArm.radius_ratio()) * height;
    let leg_gap = 1.2 * LinkKind::Thigh.radius_ratio() * height;
    let mut depth = 0.0f32;
    let arms = [
        (Joint::LeftShoulder, Joint::LeftElbow, Joint::LeftHand),
        (Joint::RightShoulder, Joint::RightElbow, Joint::RightHand),
    ];
    for (s, e, h) in arms.map(|(s, e, h)| (j(s), j(e), j(h))) {
        for p in [s.lerp(e, 0.75), e, e.lerp(h, 0.5), h] {
            depth += (arm_gap - to_segment(p, top, bottom)).max(0.0);
        }
    }
    let (hip, knee, foot) = (j(Joint::LeftHip), j(Joint::LeftKnee), j(Joint::LeftFoot));
    let (rhip, rknee, rfoot) = (j(Joint::RightHip), j(Joint::RightKnee), j(Joint::RightFoot));
    for p in [hip.lerp(knee, 0.5), knee, knee.lerp(foot, 0.5), foot] {
        let d = to_segment(p, rhip, rknee).min(to_segment(p, rknee, rfoot));
        depth += (leg_gap - d).max(0.0);
    }
    params.collision_weight * depth / params.coverage_scale
}

/// Stance: how far the lower ankle misses ankle height above the ground,
/// beyond the tolerance, over `coverage_scale`, weighted; 0 off the floor.
fn stance(params: &FitnessParams, points: &[Vec3], height: f32, ground: Option<Plane>) -> f32 {
    let Some(floor) = ground else {
        return 0.0;
    };
    if params.stance_weight == 0.0 || points.len() < 16 {
        return 0.0;
    }
    let left = floor.height(points[Joint::LeftFoot.index()]);
    let right = floor.height(points[Joint::RightFoot.index()]);
    let miss = (left.min(right) - ANKLE_HEIGHT * height).abs() - STANCE_TOLERANCE;
    params.stance_weight * miss.max(0.0) / params.coverage_scale
}

/// Coverage (ERRATA 16): the mean over every link's samples (at
/// `(k + 1/2) / s` of its length) of the silhouette penalty over
/// `coverage_scale`, capped at 4.
fn coverage(
    params: &FitnessParams,
    body: &BodyModel,
    height: f32,
    points: &[Vec3],
    sil: Option<&Silhouette>,
) -> f32 {
    let Some(sil) = sil else {
        return 0.0;
    };
    let s = params.samples_per_link;
    let mut sum = 0.0f32;
    let mut count = 0usize;
    for l in body.links() {
        let rho = l.kind.radius_ratio() * height;
        let (a, b) = (points[l.from], points[l.to]);
        for k in 0..s {
            let p = a + (b - a) * ((k as f32 + 0.5) / s as f32);
            sum += (sil.penalty(p, rho) / params.coverage_scale).min(4.0);
            count += 1;
        }
    }
    if count == 0 {
        0.0
    } else {
        sum / count as f32
    }
}

#[cfg(test)]
mod tests;
