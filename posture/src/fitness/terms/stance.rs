//! The stance term (beyond the paper): the lower ankle at ankle height
//! above the floor, when the evidence says the person stands on it.

use glam::Vec3;

use super::super::model::{Bound, Candidate, Stage, Term};

use super::super::{Evidence, FitnessParams};
use crate::Joint;

pub(crate) use crate::anthropometry::ANKLE_HEIGHT;

/// Distance (metres) by which the lower ankle may miss [`ANKLE_HEIGHT`]
/// before the stance term counts: feet stand on their heels, toes or flat.
pub(crate) const STANCE_TOLERANCE: f32 = 0.02;

/// The stance term (see the module docs): how far the lower ankle is from
/// ankle height above the ground, beyond [`STANCE_TOLERANCE`], per
/// [`FitnessParams::coverage_scale`], times [`FitnessParams::stance_weight`];
/// 0 when the evidence has no ground.
pub(crate) fn stance_term(
    params: &FitnessParams,
    points: &[Vec3],
    body_height: f32,
    ev: &Evidence,
) -> f32 {
    let Some(ground) = ev.ground() else {
        return 0.0;
    };
    if params.stance_weight == 0.0 || points.len() < 16 {
        return 0.0;
    }
    let low = ground
        .height(points[Joint::LeftFoot.index()])
        .min(ground.height(points[Joint::RightFoot.index()]));
    let miss = ((low - ANKLE_HEIGHT * body_height).abs() - STANCE_TOLERANCE).max(0.0);
    params.stance_weight * miss / params.coverage_scale
}

/// [`stance_term`] as a [`Term`].
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct StanceTerm;

impl Term for StanceTerm {
    fn stage(&self) -> Stage {
        Stage::Joints
    }

    fn value(&mut self, at: &Candidate<'_>, _: &Bound<'_>) -> f32 {
        stance_term(at.params, at.points, at.body_height, at.evidence)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fitness::test_support::{one_link_evidence, standing_points};
    use crate::Plane;

    #[test]
    fn stance_term_holds_the_lower_ankle_at_ankle_height() {
        let params = FitnessParams::default();
        let floor = Plane::from_point_normal(Vec3::ZERO, Vec3::Y).unwrap();
        let ev = one_link_evidence(&[Vec3::ZERO]);
        let on = ev.clone().with_ground(floor);
        let upright = standing_points();
        // Both ankles 7 cm up, ankle height 0.039 * 1.7 = 6.6 cm: no cost.
        assert_eq!(stance_term(&params, &upright, 1.7, &on), 0.0);
        // One foot lifted (a step): the other still stands.
        let mut step = upright.clone();
        step[Joint::LeftFoot.index()].y = 0.3;
        assert_eq!(stance_term(&params, &step, 1.7, &on), 0.0);
        // Both feet 10 cm higher, or 5 cm into the floor: a cost, larger
        // the farther.
        let lifted = |dy: f32| {
            let mut p = upright.clone();
            p[Joint::LeftFoot.index()].y += dy;
            p[Joint::RightFoot.index()].y += dy;
            stance_term(&params, &p, 1.7, &on)
        };
        assert!(lifted(0.1) > 0.0);
        assert!(lifted(0.2) > lifted(0.1));
        assert!(lifted(-0.05) > 0.0);
        // (0.17 - 0.066 - 0.02) / 0.05 * 0.03
        assert!((lifted(0.1) - 0.0503).abs() < 1e-3, "{}", lifted(0.1));
        // No ground (the person does not reach the floor) or no weight: 0.
        let mut up = upright.clone();
        up[Joint::LeftFoot.index()].y = 0.5;
        up[Joint::RightFoot.index()].y = 0.5;
        assert_eq!(stance_term(&params, &up, 1.7, &ev), 0.0);
        let off = FitnessParams {
            stance_weight: 0.0,
            ..params
        };
        assert_eq!(stance_term(&off, &up, 1.7, &on), 0.0);
        assert!(FitnessParams {
            stance_weight: f32::NAN,
            ..params
        }
        .validate()
        .is_err());
    }
}
