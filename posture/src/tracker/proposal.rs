//! Bottom-up proposals for lost limbs: graph nodes that no link of the
//! fitted body explains, within an arm's or a leg's reach, turned into that
//! limb's angles by inverse kinematics.
//!
//! A local search follows a limb only while its prediction stays in the
//! basin of the truth; an arm that swung in front of the trunk or out to the
//! side faster than the search reaches stays lost, and so does a thigh that
//! swung forward to sit down or to step while the search held it straight,
//! because nothing in the fitness pulls the limb across the gap. The
//! evidence shows where it went: the nodes the hand or the foot left behind
//! are explained by nothing. Model-based trackers inject such part
//! detections as extra starting points (Ganapathi et al., "Real-time human
//! pose tracking from range data", ECCV 2012; geodesic extrema in Baak et
//! al., "A data-driven approach for real-time full body pose reconstruction
//! from a depth camera", ICCV 2011); here the proposal is the unexplained
//! node farthest from the shoulder or the hip, and the tracker keeps the limb
//! fitted from it only when the whole fitness says it is better. A leg's
//! nodes lie below the hips along the trunk: an unexplained node above them
//! (a hand held at the waist) is no leg's.

use glam::{Vec3, Vec3A};

use super::layout::LEGS;
use crate::body::{BodyModel, N_ANGLES, N_LENGTHS, N_ROOT};
use crate::fitness::Evidence;
use dh_skeleton::Joint;

/// A node is unexplained when it lies farther than this share of the body
/// height outside every link's surface (9 cm at 1.75 m: twice the GNG's
/// spacing on a person at 320x240, beyond the sensor noise).
const UNEXPLAINED_RATIO: f32 = 0.05;

/// At least this many unexplained nodes within a limb's reach before it is
/// proposed a new place: one stray node is noise.
const MIN_NODES: usize = 2;

/// A proposal is only worth a search when the limb's end point is this far
/// (share of body height) from it: 10 cm at 1.75 m.
const MIN_MOVE_RATIO: f32 = 0.057;

/// Where along the hand (wrist 0, fingertips 1) the proposal's node is
/// placed: the farthest nodes on an arm lie over the fingers.
const HAND_POINT: f32 = 0.6;

/// Where along the foot (ankle 0, ball of the foot 1) a leg's proposal is
/// placed: the farthest nodes on a leg lie over the heel and the instep.
const FOOT_POINT: f32 = 0.3;

/// The joints of each limb (0 left arm, 1 right arm, 2 left leg, 3 right
/// leg): its root (shoulder or hip), middle (elbow or knee) and end (hand
/// or ankle) joint, and how far along the extremity beyond the end joint
/// (hand, foot) a proposal's node is placed.
const LIMB_JOINTS: [(Joint, Joint, Joint, f32); 4] = [
    (
        Joint::LeftShoulder,
        Joint::LeftElbow,
        Joint::LeftHand,
        HAND_POINT,
    ),
    (
        Joint::RightShoulder,
        Joint::RightElbow,
        Joint::RightHand,
        HAND_POINT,
    ),
    (Joint::LeftHip, Joint::LeftKnee, Joint::LeftFoot, FOOT_POINT),
    (
        Joint::RightHip,
        Joint::RightKnee,
        Joint::RightFoot,
        FOOT_POINT,
    ),
];

/// A place a limb's end could be.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct LimbProposal {
    /// 0 left arm, 1 right arm, 2 left leg, 3 right leg.
    pub(super) limb: usize,
    /// The node the limb's end point should reach, camera frame, metres.
    pub(super) target: Vec3,
}

/// Distance from `p` to the segment `a`-`b`.
fn segment_distance(p: Vec3, a: Vec3, b: Vec3) -> f32 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared().max(1e-12)).clamp(0.0, 1.0);
    (a + ab * t - p).length()
}

/// The end point of limb `limb` in the fitted points `points`: on the hand
/// or the foot, [`LIMB_JOINTS`]' share of the way beyond the end joint.
fn end_point(body: &BodyModel, points: &[Vec3], limb: usize) -> Vec3 {
    let (_, _, end, along) = LIMB_JOINTS[limb];
    points[end.index()].lerp(points[body.extremity_point(limb)], along)
}

/// The proposals for the limbs `limbs` (indices as in [`LimbProposal`]) of
/// a fitted pose: `points` are its fitted points ([`BodyModel::points`])
/// and `height` the body height the link radii scale with.
#[must_use]
pub(super) fn limb_proposals(
    body: &BodyModel,
    height: f32,
    points: &[Vec3],
    ev: &Evidence,
    limbs: &[usize],
) -> Vec<LimbProposal> {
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
    let hips = points[Joint::CenterHip.index()];
    let up = (points[Joint::CenterShoulder.index()] - hips).normalize_or_zero();
    let mut out = Vec::new();
    for &limb in limbs.iter().filter(|&&l| l < LIMB_JOINTS.len()) {
        let (root, middle, end, along) = LIMB_JOINTS[limb];
        let s = points[root.index()];
        let e = points[middle.index()];
        let w = points[end.index()];
        let tip = points[body.extremity_point(limb)];
        let reach = (e - s).length() + (w - e).length() + (tip - w).length() * along;
        let leg = LEGS.contains(&limb);
        let near: Vec<Vec3> = unexplained
            .iter()
            .copied()
            .filter(|g| (*g - s).length() <= reach * 1.05)
            .filter(|g| !leg || (*g - hips).dot(up) < 0.0)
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
        if (end_point(body, points, limb) - target).length() > MIN_MOVE_RATIO * height {
            out.push(LimbProposal { limb, target });
        }
    }
    out
}

/// The angles `limb_angles` of a pose moved so that limb `limb`'s end point
/// (on the hand or the foot) reaches `target` as closely as the bounds
/// `lo`..`hi` allow: a compass search on the distance from three starts
/// (the current angles, the elbow or knee straight, bent a right angle),
/// deterministic. Each angle moves at most one step of each size, so just
/// under a radian from its start: a search that kept a step while it moved
/// reached farther but measured worse, for the arms in sessions 13 and 23
/// and for the legs in session 23 (`benches/BENCHMARKS.md`). Returns the
/// angles and the distance left, metres.
#[must_use]
pub(super) fn reach_with_limb(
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
    let mut distance = |q: &[f32; N_ANGLES]| -> f32 {
        body.points(q, lengths, root, &mut fk, &mut pts);
        let d = (end_point(body, &pts, limb) - target).length();
        if d.is_finite() {
            d
        } else {
            f32::INFINITY
        }
    };
    let middle = limb_angles[3];
    let starts = [q0[middle], 0.0, std::f32::consts::FRAC_PI_2];
    let mut best = (*q0, distance(q0));
    for &e in &starts {
        let mut q = *q0;
        q[middle] = e.clamp(lo[middle], hi[middle]);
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
    use super::super::layout::LIMBS;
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

    /// Evidence of the body `moved`'s joints and three nodes along its limb
    /// `limb`, from the middle joint to the end point (what the straight
    /// body does not explain); the end point.
    fn limb_moved(body: &BodyModel, moved: &[f32; N_ANGLES], limb: usize) -> (Evidence, Vec3) {
        let up = posed(body, moved);
        let end = end_point(body, &up, limb);
        let middle = up[LIMB_JOINTS[limb].1.index()];
        let mut nodes: Vec<Vec3> = up[..16].to_vec();
        nodes.extend([end, middle.lerp(end, 0.5), middle.lerp(end, 0.8)]);
        let degrees = vec![2; nodes.len()];
        (
            Evidence::new(&nodes, &degrees, NodeWeighting::Uniform, None).unwrap(),
            end,
        )
    }

    /// Proposals for `limbs` of the straight body `q` on `ev`, each one's
    /// target reached by inverse kinematics of its limb alone: the angles
    /// reached, per proposal.
    fn reached(
        body: &BodyModel,
        q: &[f32; N_ANGLES],
        ev: &Evidence,
        limbs: &[usize],
    ) -> Vec<(LimbProposal, [f32; N_ANGLES])> {
        let limits = HumanModel::new()
            .angle_limits()
            .map(|(a, b)| (a as f32, b as f32));
        let lo = limits.map(|(a, _)| a);
        let hi = limits.map(|(_, b)| b);
        let l = HumanModel::average_adult_lengths(1.75).map(|v| v as f32);
        let root = [0.0, 0.0, 3.0, 0.0, 0.0, 0.0];
        limb_proposals(body, 1.75, &posed(body, q), ev, limbs)
            .into_iter()
            .map(|p| {
                let angles = &LIMBS[p.limb];
                let (to, left) =
                    reach_with_limb(body, (q, &l, &root), p.limb, angles, (&lo, &hi), p.target);
                assert!(left < 0.03, "limb {}: {left} m left", p.limb);
                for i in (0..N_ANGLES).filter(|i| !angles.contains(i)) {
                    assert_eq!(to[i], q[i], "angle {i} of another limb moved");
                }
                (p, to)
            })
            .collect()
    }

    #[test]
    fn nodes_where_a_raised_arm_would_be_propose_that_arm_and_ik_reaches_them() {
        let body = BodyModel::new(Vec3::NEG_Y);
        let q = [0.0f32; N_ANGLES];
        let mut raised = q;
        raised[LIMBS[0][1]] = 0.8; // left shoulder abduction
        let (ev, hand) = limb_moved(&body, &raised, 0);
        let found = reached(&body, &q, &ev, &[0, 1]);
        assert_eq!(found.len(), 1, "{found:?}");
        let (p, to) = found[0];
        assert_eq!(p.limb, 0);
        assert!((p.target - hand).length() < 1e-6, "{} vs {hand}", p.target);
        // with the arm where the nodes are, nothing is proposed
        assert!(limb_proposals(&body, 1.75, &posed(&body, &to), &ev, &[0, 1]).is_empty());
    }

    #[test]
    fn nodes_where_a_thigh_swung_forward_would_be_propose_that_leg_only_below_the_hips() {
        let body = BodyModel::new(Vec3::NEG_Y);
        let q = [0.0f32; N_ANGLES];
        // a step forward: the left thigh forward, the knee bent
        let mut stepped = q;
        stepped[LIMBS[2][0]] = 0.9;
        stepped[LIMBS[2][3]] = 0.9;
        let (ev, foot) = limb_moved(&body, &stepped, 2);
        // either leg could reach the nodes; the left one is proposed
        let found = reached(&body, &q, &ev, &[2, 3]);
        let Some(&(p, to)) = found.iter().find(|(p, _)| p.limb == 2) else {
            panic!("no left leg proposal: {found:?}");
        };
        assert!((p.target - foot).length() < 1e-6, "{} vs {foot}", p.target);
        assert!(limb_proposals(&body, 1.75, &posed(&body, &to), &ev, &[2, 3]).is_empty());
        // the same nodes with the arms asked: the arms do not reach them
        assert!(limb_proposals(&body, 1.75, &posed(&body, &q), &ev, &[0, 1]).is_empty());
        // a thigh raised past the hips' height (a high kick) is no leg's
        let mut kick = q;
        kick[LIMBS[2][0]] = 2.2;
        let (ev, _) = limb_moved(&body, &kick, 2);
        assert!(limb_proposals(&body, 1.75, &posed(&body, &q), &ev, &[2, 3]).is_empty());
    }
}
