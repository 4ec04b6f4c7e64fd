//! Bottom-up proposals for lost arms: graph nodes that no link of the fitted
//! body explains, within an arm's reach, turned into that arm's angles by
//! inverse kinematics.
//!
//! A local search follows an arm only while its prediction stays in the
//! basin of the truth; an arm that swung in front of the trunk or out to the
//! side faster than the search reaches stays lost, because nothing in the
//! fitness pulls it across the gap. The evidence shows where it went: the
//! nodes the hand left behind are explained by nothing. Model-based trackers
//! inject such part detections as extra starting points (Ganapathi et al.,
//! "Real-time human pose tracking from range data", ECCV 2012; geodesic
//! extrema in Baak et al., "A data-driven approach for real-time full body
//! pose reconstruction from a depth camera", ICCV 2011); here the proposal
//! is the unexplained node farthest from the shoulder, and the tracker keeps
//! the arm fitted from it only when the whole fitness says it is better.

use glam::{Vec3, Vec3A};

use crate::body::{BodyModel, N_ANGLES, N_LENGTHS, N_ROOT};
use crate::fitness::Evidence;
use dh_skeleton::Joint;

/// A node is unexplained when it lies farther than this share of the body
/// height outside every link's surface (9 cm at 1.75 m: twice the GNG's
/// spacing on a person at 320x240, beyond the sensor noise).
const UNEXPLAINED_RATIO: f32 = 0.05;

/// At least this many unexplained nodes within an arm's reach before it is
/// proposed a new place: one stray node is noise.
const MIN_NODES: usize = 2;

/// A proposal is only worth a search when the arm's hand is this far
/// (share of body height) from it: 10 cm at 1.75 m.
const MIN_MOVE_RATIO: f32 = 0.057;

/// Where along the hand (wrist 0, fingertips 1) the proposal's node is
/// placed: the farthest nodes on an arm lie over the fingers.
const HAND_POINT: f32 = 0.6;

/// A place an arm's hand could be: `limb` 0 is the left arm, 1 the right.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct ArmProposal {
    /// 0 left arm, 1 right arm.
    pub(super) limb: usize,
    /// The node the hand should reach, camera frame, metres.
    pub(super) target: Vec3,
}

/// Distance from `p` to the segment `a`-`b`.
fn segment_distance(p: Vec3, a: Vec3, b: Vec3) -> f32 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared().max(1e-12)).clamp(0.0, 1.0);
    (a + ab * t - p).length()
}

/// The arms' proposals for a fitted pose: `points` are its fitted points
/// ([`BodyModel::points`]) and `height` the body height the link radii
/// scale with.
#[must_use]
pub(super) fn arm_proposals(
    body: &BodyModel,
    height: f32,
    points: &[Vec3],
    ev: &Evidence,
) -> Vec<ArmProposal> {
    if points.len() < body.point_count() || !height.is_finite() || height <= 0.0 {
        return Vec::new();
    }
    let limit = UNEXPLAINED_RATIO * height;
    let unexplained: Vec<Vec3> = (0..ev.node_count())
        .map(|i| ev.node(i))
        .filter(|&g| {
            body.links().iter().all(|l| {
                let r = l.kind.radius_ratio() * height;
                segment_distance(g, points[l.from], points[l.to]) - r > limit
            })
        })
        .collect();
    if unexplained.len() < MIN_NODES {
        return Vec::new();
    }
    let mut out = Vec::new();
    for (limb, (shoulder, elbow, wrist)) in [
        (Joint::LeftShoulder, Joint::LeftElbow, Joint::LeftHand),
        (Joint::RightShoulder, Joint::RightElbow, Joint::RightHand),
    ]
    .into_iter()
    .enumerate()
    {
        let s = points[shoulder.index()];
        let e = points[elbow.index()];
        let w = points[wrist.index()];
        let tip = points[body.extremity_point(limb)];
        let reach = (e - s).length() + (w - e).length() + (tip - w).length() * HAND_POINT;
        let near: Vec<Vec3> = unexplained
            .iter()
            .copied()
            .filter(|g| (*g - s).length() <= reach * 1.05)
            .collect();
        if near.len() < MIN_NODES {
            continue;
        }
        let Some(target) = near
            .iter()
            .copied()
            .max_by(|a, b| (*a - s).length().total_cmp(&(*b - s).length()))
        else {
            continue;
        };
        let hand = w.lerp(tip, HAND_POINT);
        if (hand - target).length() > MIN_MOVE_RATIO * height {
            out.push(ArmProposal { limb, target });
        }
    }
    out
}

/// The angles `limb_angles` of a pose moved so that arm `limb`'s hand point
/// reaches `target` as closely as the bounds `lo`..`hi` allow: a compass
/// search on the distance from three starts (the current angles, the elbow
/// straight, the elbow bent a right angle), deterministic. Returns the
/// angles and the distance left, metres.
#[must_use]
pub(super) fn reach_with_arm(
    body: &BodyModel,
    pose: (&[f32; N_ANGLES], &[f32; N_LENGTHS], &[f32; N_ROOT]),
    limb: usize,
    limb_angles: &[usize; 4],
    bounds: (&[f32; N_ANGLES], &[f32; N_ANGLES]),
    target: Vec3,
) -> ([f32; N_ANGLES], f32) {
    let (q0, lengths, root) = pose;
    let (lo, hi) = bounds;
    let mut fk: Vec<Vec3A> = Vec::new();
    let mut pts = vec![Vec3::ZERO; body.point_count()];
    let wrist = if limb == 0 {
        Joint::LeftHand
    } else {
        Joint::RightHand
    };
    let tip_index = body.extremity_point(limb);
    let mut distance = |q: &[f32; N_ANGLES]| -> f32 {
        body.points(q, lengths, root, &mut fk, &mut pts);
        let hand = pts[wrist.index()].lerp(pts[tip_index], HAND_POINT);
        let d = (hand - target).length();
        if d.is_finite() {
            d
        } else {
            f32::INFINITY
        }
    };
    let elbow = limb_angles[3];
    let starts = [q0[elbow], 0.0, std::f32::consts::FRAC_PI_2];
    let mut best = (*q0, distance(q0));
    for &e in &starts {
        let mut q = *q0;
        q[elbow] = e.clamp(lo[elbow], hi[elbow]);
        let mut d = distance(&q);
        let mut step = 0.5f32;
        for _ in 0..7 {
            for &i in limb_angles {
                let old = q[i];
                for sign in [1.0, -1.0] {
                    q[i] = (old + sign * step).clamp(lo[i], hi[i]);
                    let dq = distance(&q);
                    if dq < d {
                        d = dq;
                        break;
                    }
                    q[i] = old;
                }
            }
            step *= 0.5;
        }
        if d < best.1 {
            best = (q, d);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fitness::NodeWeighting;
    use dh_skeleton::HumanModel;

    /// The fitted points of angles `q` for a 1.75 m adult 3 m in front of
    /// the camera.
    fn posed(body: &BodyModel, q: &[f32; N_ANGLES]) -> Vec<Vec3> {
        let l = HumanModel::average_adult_lengths(1.75).map(|v| v as f32);
        let root = [0.0, 0.0, 3.0, 0.0, 0.0, 0.0];
        let mut pts = vec![Vec3::ZERO; body.point_count()];
        body.points(q, &l, &root, &mut Vec::new(), &mut pts);
        pts
    }

    #[test]
    fn nodes_where_a_raised_arm_would_be_propose_that_arm_and_ik_reaches_them() {
        let body = BodyModel::new(Vec3::NEG_Y);
        let q = [0.0f32; N_ANGLES];
        let pts = posed(&body, &q);
        // the body's joints as nodes (explained), and three nodes along the
        // left arm raised 0.8 rad sideways (which nothing explains)
        let mut raised = q;
        raised[1] = 0.8; // left shoulder abduction
        let up = posed(&body, &raised);
        let hand = up[Joint::LeftHand.index()].lerp(up[body.extremity_point(0)], HAND_POINT);
        let elbow = up[Joint::LeftElbow.index()];
        let mut nodes: Vec<Vec3> = pts[..16].to_vec();
        nodes.extend([hand, elbow.lerp(hand, 0.5), elbow.lerp(hand, 0.8)]);
        let degrees = vec![2; nodes.len()];
        let ev = Evidence::new(&nodes, &degrees, NodeWeighting::Uniform, None).unwrap();
        let proposals = arm_proposals(&body, 1.75, &pts, &ev);
        assert_eq!(proposals.len(), 1, "{proposals:?}");
        assert_eq!(proposals[0].limb, 0);
        let target = proposals[0].target;
        assert!((target - hand).length() < 1e-6, "{target} vs {hand}");
        // inverse kinematics moves the left arm's angles only, to the node
        let limits = HumanModel::new()
            .angle_limits()
            .map(|(a, b)| (a as f32, b as f32));
        let lo = limits.map(|(a, _)| a);
        let hi = limits.map(|(_, b)| b);
        let l = HumanModel::average_adult_lengths(1.75).map(|v| v as f32);
        let root = [0.0, 0.0, 3.0, 0.0, 0.0, 0.0];
        let arm = [0, 1, 2, 3];
        let (reached, left) = reach_with_arm(&body, (&q, &l, &root), 0, &arm, (&lo, &hi), target);
        assert!(left < 0.03, "{left} m left");
        assert_eq!(reached[4..], q[4..]);
        // with the arm where the nodes are, nothing is proposed
        assert!(arm_proposals(&body, 1.75, &posed(&body, &reached), &ev).is_empty());
    }
}
