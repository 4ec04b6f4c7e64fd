//! The self-collision term (beyond the paper): arms inside the trunk, one
//! leg through the other.

use glam::Vec3;

use super::super::model::{Bound, Candidate, Stage, Term};

use super::super::simd::Simd;
use super::super::FitnessParams;
use crate::body::LinkKind;
use crate::Joint;

/// The self-collision term: how deep the arms reach into the trunk's core
/// and one leg into the other, summed over a few samples per limb, per
/// [`FitnessParams::coverage_scale`], times
/// [`FitnessParams::collision_weight`].
///
/// Without it a limb the nodes do not pin down can hide inside the trunk
/// (or cross through the other leg) at no cost: the nodes it should explain
/// are few, and inside the body it breaks neither the silhouette nor free
/// space. Bodies do not interpenetrate; Ganapathi et al. (*Real-time human
/// pose tracking from range data*, ECCV 2012) likewise constrain their
/// model against self-collision.
///
/// - Arms: samples from the upper arm's outer quarter to the wrist must stay
///   `(r_spine + r_upper_arm) H` (0.086 H) from the spine axis, taken from a
///   little below the shoulders (where the arm joins the trunk) to the hips.
/// - Legs: samples of one thigh and shank must stay 1.2 thigh radii from the
///   other leg's thigh and shank axes (thighs touch, they do not overlap).
pub(crate) fn collision_term(params: &FitnessParams, points: &[Vec3], body_height: f32) -> f32 {
    if params.collision_weight == 0.0 || points.len() < 16 {
        return 0.0;
    }
    let j = |x: Joint| points[x.index()];
    let core_top = j(Joint::CenterShoulder).lerp(j(Joint::CenterHip), 0.15);
    let core_bottom = j(Joint::CenterHip);
    let arm_clearance =
        (LinkKind::Spine.radius_ratio() + LinkKind::UpperArm.radius_ratio()) * body_height;
    let leg_clearance = 1.2 * LinkKind::Thigh.radius_ratio() * body_height;
    // Lanes 0-7: the arm samples against the core; lanes 8-15: the left
    // leg's four samples against the right thigh, then the right shank.
    let mut q = CollisionLanes::default();
    let mut lane = 0;
    for (shoulder, elbow, wrist) in [
        (Joint::LeftShoulder, Joint::LeftElbow, Joint::LeftHand),
        (Joint::RightShoulder, Joint::RightElbow, Joint::RightHand),
    ] {
        let (s, e, w) = (j(shoulder), j(elbow), j(wrist));
        for p in [s.lerp(e, 0.75), e, e.lerp(w, 0.5), w] {
            q.set(lane, p, core_top, core_bottom);
            lane += 1;
        }
    }
    let (lh, lk, lf) = (j(Joint::LeftHip), j(Joint::LeftKnee), j(Joint::LeftFoot));
    let (rh, rk, rf) = (j(Joint::RightHip), j(Joint::RightKnee), j(Joint::RightFoot));
    for (i, p) in [lh.lerp(lk, 0.5), lk, lk.lerp(lf, 0.5), lf]
        .into_iter()
        .enumerate()
    {
        q.set(8 + i, p, rh, rk);
        q.set(12 + i, p, rk, rf);
    }
    let d = q.distances();
    let mut depth = 0.0;
    for &di in &d[..8] {
        depth += (arm_clearance - di).max(0.0);
    }
    for i in 8..12 {
        depth += (leg_clearance - d[i].min(d[i + 4])).max(0.0);
    }
    params.collision_weight * depth / params.coverage_scale
}

/// The sixteen point-to-segment distances of [`collision_term`], one lane
/// each: point `p`, segment `a`–`b`, one array per coordinate.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct CollisionLanes {
    pub(crate) p: [[f32; 16]; 3],
    pub(crate) a: [[f32; 16]; 3],
    pub(crate) b: [[f32; 16]; 3],
}

impl CollisionLanes {
    #[inline(always)]
    pub(crate) fn set(&mut self, lane: usize, p: Vec3, a: Vec3, b: Vec3) {
        for (k, (pk, (ak, bk))) in p
            .to_array()
            .into_iter()
            .zip(a.to_array().into_iter().zip(b.to_array()))
            .enumerate()
        {
            self.p[k][lane] = pk;
            self.a[k][lane] = ak;
            self.b[k][lane] = bk;
        }
    }

    /// Each lane's distance from its point to its segment: with `ab = b -
    /// a`, `t = ((p - a) . ab / max(|ab|^2, 1e-12))` clamped to 0..1, then
    /// `|p - (a + ab t)|`, as glam computes it (the same operations in the
    /// same order), by [`Simd::collision_distances`].
    #[inline(always)]
    pub(crate) fn distances(&self) -> [f32; 16] {
        Simd::detect().collision_distances(self)
    }

    /// [`CollisionLanes::distances`] lane by lane: the portable twin of
    /// [`Simd::collision_distances`].
    #[inline(always)]
    pub(crate) fn distances_portable(&self) -> [f32; 16] {
        std::array::from_fn(|i| {
            let v = |c: &[[f32; 16]; 3]| Vec3::new(c[0][i], c[1][i], c[2][i]);
            let (p, a, b) = (v(&self.p), v(&self.a), v(&self.b));
            let ab = b - a;
            let t = ((p - a).dot(ab) / ab.length_squared().max(1e-12)).clamp(0.0, 1.0);
            p.distance(a + ab * t)
        })
    }
}

/// [`collision_term`] as a [`Term`].
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct CollisionTerm;

impl Term for CollisionTerm {
    fn stage(&self) -> Stage {
        Stage::Joints
    }

    fn value(&mut self, at: &Candidate<'_>, _: &Bound<'_>) -> f32 {
        collision_term(at.params, at.points, at.body_height)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fitness::test_support::standing_points;

    #[test]
    fn collision_term_counts_limbs_inside_the_body() {
        let params = FitnessParams::default();
        let upright = standing_points();
        assert_eq!(collision_term(&params, &upright, 1.7), 0.0);
        // The left forearm folded into the belly.
        let mut arm = upright.clone();
        arm[Joint::LeftHand.index()] = Vec3::new(-0.05, 1.0, 3.0);
        let arm_cost = collision_term(&params, &arm, 1.7);
        assert!(arm_cost > 0.0);
        // The left leg swung across through the right one.
        let mut legs = upright.clone();
        legs[Joint::LeftKnee.index()] = Vec3::new(-0.1, 0.48, 3.0);
        legs[Joint::LeftFoot.index()] = Vec3::new(-0.12, 0.07, 3.0);
        assert!(collision_term(&params, &legs, 1.7) > 0.0);
        // Deeper inside costs more; the weight scales it; 0 turns it off.
        let mut deeper = arm.clone();
        deeper[Joint::LeftElbow.index()] = Vec3::new(0.05, 1.1, 3.0);
        assert!(collision_term(&params, &deeper, 1.7) > arm_cost);
        let double = FitnessParams {
            collision_weight: 0.2,
            ..params
        };
        assert!((collision_term(&double, &arm, 1.7) - 2.0 * arm_cost).abs() < 1e-6);
        let off = FitnessParams {
            collision_weight: 0.0,
            ..params
        };
        assert_eq!(collision_term(&off, &deeper, 1.7), 0.0);
        assert!(FitnessParams {
            collision_weight: -1.0,
            ..params
        }
        .validate()
        .is_err());
    }
}
