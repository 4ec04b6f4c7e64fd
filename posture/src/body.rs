//! The fitted body: the DH human model, its links as cylinders, and the
//! parameter vectors the swarm searches over.
//!
//! A pose is the 20 joint angles of [`HumanModel`] plus a root pose of 6
//! numbers: a translation in the camera frame and three rotations (yaw about
//! the scene's up direction, then pitch and roll about the body's own axes)
//! applied after a fixed *base orientation* that maps the body frame (x
//! forward, y left, z up) to "upright, facing the camera" in the camera frame.
//! Working relative to that base keeps the search bounds small and makes the
//! tracker indifferent to camera tilt: the base comes from the floor normal.

use dh_skeleton::{BatchLengths, BatchPositions, BatchRoots, HumanModel, Joint, PoseBatch};
use glam::{Affine3A, Mat3, Vec3, Vec3A};

use crate::anthropometry::{
    CHEST_RIB_INSET, FLANK_RADIUS, FOOT_PER_SHANK, FOOT_RADIUS, FOREARM_RADIUS, HAND_PER_FOREARM,
    HAND_RADIUS, HEAD_RADIUS, PALM_ALONG_HAND, PELVIS_RADIUS, SHANK_RADIUS, SHOULDER_GIRDLE_RADIUS,
    SPINE_RADIUS, THIGH_RADIUS, TOE_DROP_PER_SHANK, UPPER_ARM_RADIUS, WAIST_RIB_INSET,
};

mod partial;

pub use partial::PartialPose;

/// Number of angles of the human model.
pub const N_ANGLES: usize = HumanModel::N_ANGLES;
/// Number of link lengths of the human model.
pub const N_LENGTHS: usize = HumanModel::N_LENGTHS;
/// Number of root parameters (3 translations, 3 rotations).
pub const N_ROOT: usize = 6;
/// Length of a pose vector: angles then root.
pub const POSE_DIM: usize = N_ANGLES + N_ROOT;

/// Which part of the body a link belongs to (for its radius).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkKind {
    /// Neck to top of head.
    Head,
    /// Shoulder girdle (centre to one shoulder).
    ShoulderGirdle,
    /// The spine, `center_hip` to `center_shoulder`.
    Spine,
    /// A side of the trunk (a "rib" line, ERRATA item 11).
    Flank,
    /// Pelvis (centre to one hip).
    Pelvis,
    /// Shoulder to elbow.
    UpperArm,
    /// Elbow to hand.
    Forearm,
    /// Hip to knee.
    Thigh,
    /// Knee to foot.
    Shank,
    /// Wrist to fingertips (beyond the model's `hand` joint).
    Hand,
    /// Ankle to toes (beyond the model's `foot` joint).
    Foot,
}

impl LinkKind {
    /// Half-thickness of this body part as a fraction of body height: the
    /// distance from the bone's axis to the skin a depth camera sees (the
    /// radii of [`crate::anthropometry`], with their source).
    #[must_use]
    pub fn radius_ratio(self) -> f32 {
        match self {
            LinkKind::Head => HEAD_RADIUS,
            LinkKind::ShoulderGirdle => SHOULDER_GIRDLE_RADIUS,
            LinkKind::Spine => SPINE_RADIUS,
            LinkKind::Flank => FLANK_RADIUS,
            LinkKind::Pelvis => PELVIS_RADIUS,
            LinkKind::UpperArm => UPPER_ARM_RADIUS,
            LinkKind::Forearm => FOREARM_RADIUS,
            LinkKind::Thigh => THIGH_RADIUS,
            LinkKind::Shank => SHANK_RADIUS,
            LinkKind::Hand => HAND_RADIUS,
            LinkKind::Foot => FOOT_RADIUS,
        }
    }
}

/// A link of the fitted body: a segment between two model points, a cylinder
/// for the fitness.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    /// Index of the start point in the model's point list.
    pub from: usize,
    /// Index of the end point.
    pub to: usize,
    /// Body part.
    pub kind: LinkKind,
}

/// Reusable buffers of [`BodyModel::points_batch`] and
/// [`BodyModel::points_batch_partial`].
#[derive(Debug, Clone)]
pub struct PointsBatch {
    angles: Vec<f32>,
    lengths: Vec<f32>,
    roots: Vec<Affine3A>,
    fk: BatchPositions,
    /// The moving frames' output of `points_batch_partial`.
    moving: BatchPositions,
}

impl Default for PointsBatch {
    fn default() -> Self {
        PointsBatch {
            angles: Vec::new(),
            lengths: Vec::new(),
            roots: Vec::new(),
            fk: BatchPositions::new(0, 0),
            moving: BatchPositions::new(0, 0),
        }
    }
}

/// The human model prepared for fitting: which FK frames are points, the
/// links between them and the base orientation.
#[derive(Debug, Clone)]
pub struct BodyModel {
    model: HumanModel,
    /// FK frame index of each fitted point: the 16 joints then the rib points.
    point_frames: Vec<usize>,
    links: Vec<Link>,
    /// The links, farthest from the root first (see
    /// [`BodyModel::coverage_order`]).
    coverage_order: Vec<usize>,
    base: Mat3,
    /// Index of the first extremity point (hand tips, toes) in the points.
    first_extra: usize,
}

/// Index of the first rib point in [`BodyModel::points`] output.
pub const FIRST_RIB_POINT: usize = 16;

/// The links between the model's joints (from, to, body part), in the
/// order the fitness sums them; the flanks and the extremities follow (see
/// [`BodyModel::new`]).
const JOINT_LINKS: [(Joint, Joint, LinkKind); 14] = [
    (Joint::CenterShoulder, Joint::Head, LinkKind::Head),
    (
        Joint::CenterShoulder,
        Joint::LeftShoulder,
        LinkKind::ShoulderGirdle,
    ),
    (
        Joint::CenterShoulder,
        Joint::RightShoulder,
        LinkKind::ShoulderGirdle,
    ),
    (Joint::CenterHip, Joint::CenterShoulder, LinkKind::Spine),
    (Joint::CenterHip, Joint::LeftHip, LinkKind::Pelvis),
    (Joint::CenterHip, Joint::RightHip, LinkKind::Pelvis),
    (Joint::LeftShoulder, Joint::LeftElbow, LinkKind::UpperArm),
    (Joint::LeftElbow, Joint::LeftHand, LinkKind::Forearm),
    (Joint::RightShoulder, Joint::RightElbow, LinkKind::UpperArm),
    (Joint::RightElbow, Joint::RightHand, LinkKind::Forearm),
    (Joint::LeftHip, Joint::LeftKnee, LinkKind::Thigh),
    (Joint::LeftKnee, Joint::LeftFoot, LinkKind::Shank),
    (Joint::RightHip, Joint::RightKnee, LinkKind::Thigh),
    (Joint::RightKnee, Joint::RightFoot, LinkKind::Shank),
];

impl BodyModel {
    /// The paper's human model with base orientation "upright, facing the
    /// camera" for a scene whose up direction (camera frame) is `up`.
    #[must_use]
    pub fn new(up: Vec3) -> Self {
        let model = HumanModel::new();
        let mut point_frames: Vec<usize> =
            Joint::ALL.iter().map(|&j| model.joint_frame(j)).collect();
        let ribs: Vec<usize> = model.rib_frames().to_vec();
        point_frames.extend_from_slice(&ribs);
        let j = |joint: Joint| joint.index();
        let mut links: Vec<Link> = JOINT_LINKS
            .iter()
            .map(|&(from, to, kind)| Link {
                from: from.index(),
                to: to.index(),
                kind,
            })
            .collect();
        // Flanks: hip side to shoulder side through the rib points when the
        // model has them, otherwise straight.
        let left_side = [j(Joint::LeftHip), j(Joint::LeftShoulder)];
        let right_side = [j(Joint::RightHip), j(Joint::RightShoulder)];
        if ribs.is_empty() {
            for [a, b] in [left_side, right_side] {
                links.push(Link {
                    from: a,
                    to: b,
                    kind: LinkKind::Flank,
                });
            }
        } else {
            // Rib points alternate sides or not: attach each rib point to the
            // nearer side in the zero pose and chain the flank through them.
            let zero = Self::zero_pose_points(&model, &point_frames);
            let mut left: Vec<usize> = Vec::new();
            let mut right: Vec<usize> = Vec::new();
            for r in 0..ribs.len() {
                let idx = FIRST_RIB_POINT + r;
                if zero[idx].y >= 0.0 {
                    left.push(idx);
                } else {
                    right.push(idx);
                }
            }
            for (side, mut ribs_side) in [(left_side, left), (right_side, right)] {
                ribs_side.sort_by(|&a, &b| zero[a].z.total_cmp(&zero[b].z));
                let mut chain = vec![side[0]];
                chain.extend(ribs_side);
                chain.push(side[1]);
                for w in chain.windows(2) {
                    links.push(Link {
                        from: w[0],
                        to: w[1],
                        kind: LinkKind::Flank,
                    });
                }
            }
        }
        // Extremities beyond the model's end joints: real bodies have hands
        // and feet, and their points would otherwise stretch the forearm and
        // shank.
        let first_extra = point_frames.len();
        let extremities = [
            (j(Joint::LeftHand), LinkKind::Hand),
            (j(Joint::RightHand), LinkKind::Hand),
            (j(Joint::LeftFoot), LinkKind::Foot),
            (j(Joint::RightFoot), LinkKind::Foot),
        ];
        for (k, (from, kind)) in extremities.into_iter().enumerate() {
            links.push(Link {
                from,
                to: first_extra + k,
                kind,
            });
        }
        let mut body = BodyModel {
            model,
            point_frames,
            links,
            coverage_order: Vec::new(),
            base: base_orientation(up),
            first_extra,
        };
        // The links by how many links from the centre hip their far end
        // lies (breadth first over the links), deepest first: a hand or a
        // foot before a forearm or a shank, the spine and pelvis last (ties
        // by index).
        let mut depth = vec![usize::MAX; body.point_count()];
        depth[Joint::CenterHip.index()] = 0;
        for _ in 0..body.links.len() {
            for l in &body.links {
                let (a, b) = (depth[l.from], depth[l.to]);
                depth[l.to] = b.min(a.saturating_add(1));
                depth[l.from] = a.min(b.saturating_add(1));
            }
        }
        let far = |l: &Link| depth[l.from].max(depth[l.to]);
        let mut order: Vec<usize> = (0..body.links.len()).collect();
        order.sort_by(|&a, &b| {
            far(&body.links[b])
                .cmp(&far(&body.links[a]))
                .then(a.cmp(&b))
        });
        body.coverage_order = order;
        body
    }

    fn zero_pose_points(model: &HumanModel, frames: &[usize]) -> Vec<Vec3> {
        let tree = model.tree();
        let mut out = vec![Vec3A::ZERO; tree.frame_count()];
        let l = HumanModel::default_lengths().map(|v| v as f32);
        let q = [0.0f32; N_ANGLES];
        // The table is fixed and tested; a failure here would be a bug in it.
        if tree.fk_fast(&q, &l, &Affine3A::IDENTITY, &mut out).is_err() {
            return vec![Vec3::ZERO; frames.len()];
        }
        frames.iter().map(|&f| Vec3::from(out[f])).collect()
    }

    /// Pulls the rib points toward the spine axis (the centre shoulder to
    /// centre hip line) by [`CHEST_RIB_INSET`] and [`WAIST_RIB_INSET`].
    fn inset_ribs(&self, points: &mut [Vec3]) {
        let a = points[Joint::CenterShoulder.index()];
        let ab = points[Joint::CenterHip.index()] - a;
        let inv = 1.0 / ab.length_squared().max(1e-12);
        for r in 0..4 {
            let Some(p) = points.get_mut(FIRST_RIB_POINT + r) else {
                break;
            };
            let c = a + ab * ((*p - a).dot(ab) * inv);
            let k = if r < 2 {
                CHEST_RIB_INSET
            } else {
                WAIST_RIB_INSET
            };
            *p = c + (*p - c) * k;
        }
    }

    /// The underlying DH model.
    #[must_use]
    pub fn human(&self) -> &HumanModel {
        &self.model
    }

    /// The links (cylinders) of the fitness.
    #[must_use]
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// Indices into [`BodyModel::links`], the links whose far end lies the
    /// most links away from the centre hip first (hands, then forearms and
    /// feet, ..., the spine and pelvis last). The coverage term
    /// sums its samples in this order: a pose that a search moved too far
    /// shows it first at the extremities, and the evaluation can stop
    /// sooner (see [`crate::fitness`]'s early abandoning).
    #[must_use]
    pub fn coverage_order(&self) -> &[usize] {
        &self.coverage_order
    }

    /// Number of fitted points: the 16 joints, the rib points, then the
    /// left and right fingertips and toes.
    #[must_use]
    pub fn point_count(&self) -> usize {
        self.point_frames.len() + 4
    }

    /// Index (in the fitted points) of an extremity: 0 left fingertips,
    /// 1 right fingertips, 2 left toes, 3 right toes.
    #[must_use]
    pub fn extremity_point(&self, k: usize) -> usize {
        self.first_extra + k.min(3)
    }

    /// The links that move when only the given limb's angles change
    /// (0 left arm, 1 right arm, 2 left leg, 3 right leg): those ending at
    /// the limb's middle joint, end joint or extremity.
    #[must_use]
    pub fn limb_links(&self, limb: usize) -> Vec<usize> {
        let ends: [usize; 3] = match limb {
            0 => [
                Joint::LeftElbow.index(),
                Joint::LeftHand.index(),
                self.extremity_point(0),
            ],
            1 => [
                Joint::RightElbow.index(),
                Joint::RightHand.index(),
                self.extremity_point(1),
            ],
            2 => [
                Joint::LeftKnee.index(),
                Joint::LeftFoot.index(),
                self.extremity_point(2),
            ],
            _ => [
                Joint::RightKnee.index(),
                Joint::RightFoot.index(),
                self.extremity_point(3),
            ],
        };
        self.links
            .iter()
            .enumerate()
            .filter(|(_, l)| ends.contains(&l.to))
            .map(|(k, _)| k)
            .collect()
    }

    /// The base orientation (body frame to camera frame, before the root's
    /// own rotations).
    #[must_use]
    pub fn base(&self) -> Mat3 {
        self.base
    }

    /// The root transform of a root parameter vector
    /// `[tx, ty, tz, yaw, pitch, roll]`:
    /// `T(t) * base * Rz(yaw) * Ry(pitch) * Rx(roll)`.
    #[must_use]
    pub fn root_transform(&self, root: &[f32; N_ROOT]) -> Affine3A {
        // The FK's polynomial sine and cosine (3e-7), not libm's: this runs
        // for every pose a swarm evaluates.
        let (sz, cz) = dh_skeleton::sin_cos(root[3]);
        let (sy, cy) = dh_skeleton::sin_cos(root[4]);
        let (sx, cx) = dh_skeleton::sin_cos(root[5]);
        let rz = Mat3::from_cols(Vec3::new(cz, sz, 0.0), Vec3::new(-sz, cz, 0.0), Vec3::Z);
        let ry = Mat3::from_cols(Vec3::new(cy, 0.0, -sy), Vec3::Y, Vec3::new(sy, 0.0, cy));
        let rx = Mat3::from_cols(Vec3::X, Vec3::new(0.0, cx, sx), Vec3::new(0.0, -sx, cx));
        let rot = self.base * rz * ry * rx;
        Affine3A::from_mat3_translation(rot, Vec3::new(root[0], root[1], root[2]))
    }

    /// Forward kinematics of a pose: writes the fitted points (16 joints then
    /// rib points) into `points`, using `scratch` (one entry per FK frame).
    pub fn points(
        &self,
        q: &[f32; N_ANGLES],
        lengths: &[f32; N_LENGTHS],
        root: &[f32; N_ROOT],
        scratch: &mut Vec<Vec3A>,
        points: &mut [Vec3],
    ) {
        let tree = self.model.tree();
        scratch.resize(tree.frame_count(), Vec3A::ZERO);
        let tf = self.root_transform(root);
        // Lengths of the right size: fk_fast cannot fail here.
        if tree.fk_fast(q, lengths, &tf, scratch).is_err() {
            points.iter_mut().for_each(|p| *p = Vec3::splat(f32::NAN));
            return;
        }
        for (p, &f) in points.iter_mut().zip(&self.point_frames) {
            *p = Vec3::from(scratch[f]);
        }
        self.finish_points(&tf, points);
    }

    /// [`BodyModel::points`] for many poses at once, with the batched FK
    /// (eight poses per SIMD group, [`KinematicTree::fk_batch`]): pose `i`
    /// has the angles `angles[i]`, lengths `lengths[i]` and root `roots[i]`,
    /// and its fitted points go to `points[i * point_count ..]` (resized to
    /// hold them all). The points equal [`BodyModel::points`]' bit for bit
    /// (tested): the swarms' costs and the other evaluations of the
    /// tracker, which use `points`, agree.
    ///
    /// [`KinematicTree::fk_batch`]: dh_skeleton::KinematicTree::fk_batch
    pub fn points_batch(
        &self,
        angles: &[[f32; N_ANGLES]],
        lengths: &[[f32; N_LENGTHS]],
        roots: &[[f32; N_ROOT]],
        scratch: &mut PointsBatch,
        points: &mut Vec<Vec3>,
    ) {
        let n = angles.len().min(lengths.len()).min(roots.len());
        let tree = self.model.tree();
        let per = self.point_count();
        if !self.start_batch(&angles[..n], scratch, points) {
            return;
        }
        scratch.lengths.clear();
        scratch.lengths.extend(lengths[..n].iter().flatten());
        scratch.roots.clear();
        scratch
            .roots
            .extend(roots[..n].iter().map(|r| self.root_transform(r)));
        if scratch.fk.n_frames() != tree.frame_count() || scratch.fk.n_poses() != n {
            scratch.fk = BatchPositions::new(tree.frame_count(), n);
        }
        let batch = PoseBatch {
            angles: &scratch.angles,
            lengths: BatchLengths::PerPose(&scratch.lengths),
            roots: BatchRoots::PerPose(&scratch.roots),
        };
        // Only non-finite input fails: then pose by pose, so that only the
        // poses with such input get NaN points.
        if tree.fk_batch(&batch, &mut scratch.fk).is_err() {
            let mut fk = Vec::new();
            for (i, pose) in points.chunks_exact_mut(per).enumerate() {
                self.points(&angles[i], &lengths[i], &roots[i], &mut fk, pose);
            }
            return;
        }
        let (xs, ys, zs) = scratch.fk.as_slices();
        for (i, (pose, tf)) in points.chunks_exact_mut(per).zip(&scratch.roots).enumerate() {
            for (p, &f) in pose.iter_mut().zip(&self.point_frames) {
                let k = f * n + i;
                *p = Vec3::new(xs[k], ys[k], zs[k]);
            }
            self.finish_points(tf, pose);
        }
    }

    /// Sizes `points` for `angles.len()` poses (NaN until written) and
    /// copies the angles into `scratch`; false when there are no poses.
    fn start_batch(
        &self,
        angles: &[[f32; N_ANGLES]],
        scratch: &mut PointsBatch,
        points: &mut Vec<Vec3>,
    ) -> bool {
        points.clear();
        points.resize(angles.len() * self.point_count(), Vec3::splat(f32::NAN));
        if angles.is_empty() {
            return false;
        }
        scratch.angles.clear();
        scratch.angles.extend(angles.iter().flatten());
        true
    }

    /// The fitted points that FK does not give directly: the rib points
    /// pulled in, then the fingertips and toes (`tf` is the root).
    fn finish_points(&self, tf: &Affine3A, points: &mut [Vec3]) {
        self.inset_ribs(points);
        let e = self.first_extra;
        let forward = forward_of(tf);
        let extra: [Vec3; 4] = std::array::from_fn(|k| extremity(k, forward, points));
        points[e..e + 4].copy_from_slice(&extra);
    }

    /// The 16 joints of the sequence format from a pose's fitted points
    /// ([`BodyModel::points`]): the joints as fitted, but the hands at the
    /// centre of the palm ([`PALM_ALONG_HAND`] of the way from the wrist to
    /// the fingertips), where the format puts `left_hand` and `right_hand`.
    #[must_use]
    pub fn skeleton_joints(&self, points: &[Vec3]) -> [Vec3; 16] {
        let mut out = [Vec3::splat(f32::NAN); 16];
        if points.len() < self.point_count() {
            return out;
        }
        out.copy_from_slice(&points[..16]);
        for (k, hand) in [Joint::LeftHand, Joint::RightHand].into_iter().enumerate() {
            let wrist = points[hand.index()];
            let tip = points[self.extremity_point(k)];
            out[hand.index()] = wrist.lerp(tip, PALM_ALONG_HAND);
        }
        out
    }

    /// The 16 fitted joints of a pose, the hands at the wrists (the DH
    /// chains' end joints; see [`BodyModel::skeleton_joints`] for the
    /// sequence format's joints).
    #[must_use]
    pub fn joints(
        &self,
        q: &[f32; N_ANGLES],
        lengths: &[f32; N_LENGTHS],
        root: &[f32; N_ROOT],
    ) -> [Vec3; 16] {
        let mut scratch = Vec::new();
        let mut pts = vec![Vec3::ZERO; self.point_count()];
        self.points(q, lengths, root, &mut scratch, &mut pts);
        let mut out = [Vec3::ZERO; 16];
        out.copy_from_slice(&pts[..16]);
        out
    }
}

/// The end and middle joints each extremity point extends (see
/// [`BodyModel::extremity_point`]): wrist and elbow, ankle and knee.
const EXTREMITY_JOINTS: [(Joint, Joint); 4] = [
    (Joint::LeftHand, Joint::LeftElbow),
    (Joint::RightHand, Joint::RightElbow),
    (Joint::LeftFoot, Joint::LeftKnee),
    (Joint::RightFoot, Joint::RightKnee),
];

/// The body's forward direction (camera frame) for root transform `tf`.
fn forward_of(tf: &Affine3A) -> Vec3 {
    Vec3::from(tf.matrix3 * glam::Vec3A::X)
}

/// Extremity `k` (0, 1 fingertips, 2, 3 toes) from the joints in `points`
/// and the body's `forward`: the hand continues the forearm, the foot
/// points forward of the shank.
fn extremity(k: usize, forward: Vec3, points: &[Vec3]) -> Vec3 {
    let (end, middle) = EXTREMITY_JOINTS[k];
    let (a, b) = (points[end.index()], points[middle.index()]);
    if k < 2 {
        a + (a - b) * HAND_PER_FOREARM
    } else {
        let shank = a - b;
        let s = shank.normalize_or(Vec3::NEG_Z);
        let f = (forward - s * forward.dot(s)).normalize_or(forward);
        a + f * (shank.length() * FOOT_PER_SHANK) + s * (shank.length() * TOE_DROP_PER_SHANK)
    }
}

/// The rotation taking the body frame (x forward, y left, z up) to a person
/// upright in a scene with up direction `up` (camera frame), facing the
/// camera. With the usual camera (y down) and `up = (0, -1, 0)` the body's
/// forward is the camera's -z and its left the image's +x.
#[must_use]
pub fn base_orientation(up: Vec3) -> Mat3 {
    let z = up.normalize_or(Vec3::NEG_Y);
    // Forward: towards the camera (-z of the camera), made horizontal.
    let toward_camera = Vec3::NEG_Z;
    let mut x = toward_camera - z * toward_camera.dot(z);
    if x.length_squared() < 1e-6 {
        // Camera looking straight down or up: pick any horizontal direction.
        x = Vec3::X - z * z.x;
    }
    let x = x.normalize();
    let y = z.cross(x);
    Mat3::from_cols(x, y, z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base_orientation_faces_the_camera() {
        let b = base_orientation(Vec3::NEG_Y);
        // body forward -> camera -z, body left -> image right (+x), up -> -y
        assert!((b * Vec3::X - Vec3::NEG_Z).length() < 1e-6);
        assert!((b * Vec3::Y - Vec3::X).length() < 1e-6);
        assert!((b * Vec3::Z - Vec3::NEG_Y).length() < 1e-6);
        // a tilted camera keeps the body upright along the given up
        let up = Vec3::new(0.0, -1.0, 0.3).normalize();
        let b = base_orientation(up);
        assert!((b * Vec3::Z - up).length() < 1e-6);
        assert!((b.determinant() - 1.0).abs() < 1e-5);
    }

    #[test]
    fn zero_pose_stands_upright_in_front_of_the_camera() {
        let body = BodyModel::new(Vec3::NEG_Y);
        let l = HumanModel::default_lengths().map(|v| v as f32);
        let j = body.joints(&[0.0; N_ANGLES], &l, &[0.0, 0.0, 3.0, 0.0, 0.0, 0.0]);
        let hip = j[Joint::CenterHip.index()];
        let head = j[Joint::Head.index()];
        let lh = j[Joint::LeftHand.index()];
        let rh = j[Joint::RightHand.index()];
        assert!((hip - Vec3::new(0.0, 0.0, 3.0)).length() < 1e-5);
        assert!(head.y < hip.y - 0.5, "head above hip (y down): {head:?}");
        assert!(lh.x > rh.x, "the left hand is on the image's right");
        assert!(j[Joint::LeftFoot.index()].y > hip.y + 0.6);
        assert!(body.links().len() >= 16);
    }

    #[test]
    fn batched_points_agree_with_one_pose_at_a_time() {
        let body = BodyModel::new(Vec3::NEG_Y);
        let base = HumanModel::default_lengths().map(|v| v as f32);
        // 11 poses: one group of eight and a partial one; varied angles,
        // lengths and roots from a fixed sequence.
        let mut state = 99u32;
        let mut next = || {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (state >> 8) as f32 / (1u32 << 24) as f32 - 0.5
        };
        let n = 11;
        let angles: Vec<[f32; N_ANGLES]> = (0..n)
            .map(|_| std::array::from_fn(|_| next() * 2.0))
            .collect();
        let lengths: Vec<[f32; N_LENGTHS]> = (0..n)
            .map(|_| std::array::from_fn(|k| base[k] * (1.0 + 0.3 * next())))
            .collect();
        let roots: Vec<[f32; N_ROOT]> = (0..n)
            .map(|_| {
                let r: [f32; N_ROOT] = std::array::from_fn(|_| next());
                [r[0], r[1], 3.0 + r[2], r[3] * 6.0, r[4], r[5]]
            })
            .collect();
        let mut scratch = PointsBatch::default();
        let mut all = Vec::new();
        body.points_batch(&angles, &lengths, &roots, &mut scratch, &mut all);
        let per = body.point_count();
        assert_eq!(all.len(), n * per);
        let mut fk = Vec::new();
        let mut one = vec![Vec3::ZERO; per];
        for i in 0..n {
            body.points(&angles[i], &lengths[i], &roots[i], &mut fk, &mut one);
            for (a, b) in all[i * per..(i + 1) * per].iter().zip(&one) {
                assert_eq!(
                    a.to_array().map(f32::to_bits),
                    b.to_array().map(f32::to_bits),
                    "pose {i}: {a} against {b}"
                );
            }
        }
        // A non-finite pose gets NaN points, the others theirs.
        let mut bad = angles.clone();
        bad[3][0] = f32::NAN;
        let good = all.clone();
        body.points_batch(&bad, &lengths, &roots, &mut scratch, &mut all);
        for i in 0..n {
            let pose = &all[i * per..(i + 1) * per];
            if i == 3 {
                assert!(pose.iter().all(|p| p.is_nan()));
            } else {
                assert!(pose
                    .iter()
                    .zip(&good[i * per..])
                    .all(|(a, b)| (*a - *b).length() < 1e-5));
            }
        }
        body.points_batch(&[], &[], &[], &mut scratch, &mut all);
        assert!(all.is_empty());
    }

    #[test]
    fn the_coverage_order_takes_every_link_once_extremities_first() {
        let body = BodyModel::new(Vec3::NEG_Y);
        let order = body.coverage_order();
        let mut sorted = order.to_vec();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..body.links().len()).collect::<Vec<_>>());
        let kind = |k: usize| body.links()[order[k]].kind;
        assert!(matches!(kind(0), LinkKind::Hand) && matches!(kind(1), LinkKind::Hand));
        let position = |k: LinkKind| (0..order.len()).position(|i| kind(i) == k).unwrap();
        assert!(position(LinkKind::Forearm) < position(LinkKind::UpperArm));
        assert!(position(LinkKind::Shank) < position(LinkKind::Thigh));
        let n = order.len();
        for k in [n - 3, n - 2, n - 1] {
            assert!(
                matches!(kind(k), LinkKind::Pelvis | LinkKind::Spine),
                "{:?}",
                kind(k)
            );
        }
    }
}
