//! The 15-joint human model of the seed paper (plus `head` and four rib
//! points), as the consistent DH table of `docs/human-model.md`.
//!
//! # The table
//!
//! Standard DH (eq. 19), `theta = sign * q + offset`. Body frame: x forward,
//! y to the person's left, z up, origin `center_hip`. Lengths (0-based slots):
//! `l[0]` = l1 neck to head, `l[1]` = l2 half shoulder width, `l[2]` = l3 upper
//! arm, `l[3]` = l4 forearm, `l[4]` = l5 torso (`center_hip` to
//! `center_shoulder`), `l[5]` = l6 half hip width, `l[6]` = l7 thigh,
//! `l[7]` = l8 shank. Angles `q[0..20]` are the paper's `q1..q20`:
//!
//! | angles | chain | motions (+) |
//! |---|---|---|
//! | q1–q4 | left arm, from `center_shoulder` at `+l2` along y | shoulder flexion (forward), abduction (away), internal rotation; elbow flexion |
//! | q5–q8 | right arm, at `-l2` | the same, mirrored |
//! | q9–q10 | head, from `center_shoulder` | neck flexion (forward), lateral bend (to the left) |
//! | q11–q12 | torso, from `center_hip` | trunk flexion (forward), lateral bend (to the left) |
//! | q13–q16 | left leg, from `center_hip` at `+l6` | hip flexion (forward), abduction, internal rotation; knee flexion |
//! | q17–q20 | right leg, at `-l6` | the same, mirrored |
//!
//! Each limb is the template of `docs/human-model.md`: a fixed base frame at the
//! shoulder or hip with z along the body's -y and x down the limb, then
//!
//! | row | motion | sign left / right | offset | d | a | alpha |
//! |---|---|---|---|---|---|---|
//! | 1 | flexion | +1 / +1 | 0 | 0 | 0 | -90° |
//! | 2 | abduction | +1 / -1 | +90° | 0 | 0 | +90° |
//! | 3 | internal rotation | +1 / -1 | +90° | upper | 0 | -90° |
//! | 4 | elbow / knee flexion | +1 elbow, -1 knee | -90° | 0 | lower | 0 |
//!
//! The torso and the neck use one two-row template of this crate's own (the
//! document leaves it open): a fixed base frame with x up, y forward, z to
//! the left; row 1 flexion (`alpha = +90°`), row 2 lateral bend with
//! `a = l5 / 2` (torso, its origin is `center_torso`) or `a = l1` (neck, its
//! origin is `head`). Both torso angles act at `center_hip`, so the torso is
//! rigid and `center_torso` stays the midpoint of `center_hip` and
//! `center_shoulder`, as the sequence format defines it. A fixed frame at
//! `l5 / 2` beyond `center_torso` re-aligns `center_shoulder` with the body
//! axes so the arms and neck hang from it as from the body frame.
//!
//! Frames, in table order: 0 `center_hip`; 1 torso base; 2 trunk flexion;
//! 3 `center_torso`; 4 `center_shoulder`; 5 neck base; 6 neck flexion;
//! 7 `head`; 8–12 left arm (8 `left_shoulder`, 11 `left_elbow`,
//! 12 `left_hand`); 13–17 right arm; 18–22 left leg (18 `left_hip`,
//! 21 `left_knee`, 22 `left_foot`); 23–27 right leg; 28–31 rib points.
//!
//! # Rib points (ERRATA item 11)
//!
//! Auxiliary torso points for the fitness only (not output joints), so that
//! GNG nodes on the torso's surface are covered: `left_chest` / `right_chest`
//! at `±0.75 l2` sideways and `0.25 l5` below `center_shoulder`, and
//! `left_waist` / `right_waist` at `±l6` sideways of `center_torso`. They
//! move with the torso.

use glam::{Affine3A, Vec3, Vec3A};
use std::f64::consts::FRAC_PI_2;
use std::ops::Range;

use crate::joint::Joint;
use crate::spec::{DhRow, FrameSpec, Param, IDENTITY_ROTATION};
use crate::tree::KinematicTree;

/// Base of the torso and neck templates: x up, y forward, z to the left
/// (row-major, columns are the new axes in the parent frame).
const R_SPINE: [[f64; 3]; 3] = [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]];
/// From the torso's last DH frame (x up, y left, z back) back to body axes.
const R_UNSPINE: [[f64; 3]; 3] = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]];
/// Base of the limb template: x down the limb, y forward, z along the body's -y.
const R_LIMB: [[f64; 3]; 3] = [[0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [-1.0, 0.0, 0.0]];

const FRAME_COUNT: usize = 32;

/// Frame of each joint, indexed by [`Joint::index`].
const JOINT_FRAMES: [usize; 16] = [4, 8, 13, 11, 12, 16, 17, 3, 0, 18, 21, 22, 23, 26, 27, 7];

/// The rib frames: left chest, right chest, left waist, right waist.
const RIB_FRAMES: [usize; 4] = [28, 29, 30, 31];

const fn deg(lo: f64, hi: f64) -> (f64, f64) {
    (
        lo * std::f64::consts::PI / 180.0,
        hi * std::f64::consts::PI / 180.0,
    )
}

/// Anatomical ranges of `docs/human-model.md` (VA 38 CFR 4.71a; Soucie et al. 2011).
const ARM_LIMITS: [(f64, f64); 4] = [
    deg(-50.0, 180.0),
    deg(-30.0, 180.0),
    deg(-90.0, 90.0),
    deg(-5.0, 145.0),
];
const LEG_LIMITS: [(f64, f64); 4] = [
    deg(-30.0, 125.0),
    deg(-25.0, 45.0),
    deg(-60.0, 40.0),
    deg(-5.0, 140.0),
];
const ANGLE_LIMITS: [(f64, f64); 20] = [
    ARM_LIMITS[0],
    ARM_LIMITS[1],
    ARM_LIMITS[2],
    ARM_LIMITS[3],
    ARM_LIMITS[0],
    ARM_LIMITS[1],
    ARM_LIMITS[2],
    ARM_LIMITS[3],
    deg(-50.0, 60.0),
    deg(-45.0, 45.0),
    deg(-30.0, 90.0),
    deg(-30.0, 30.0),
    LEG_LIMITS[0],
    LEG_LIMITS[1],
    LEG_LIMITS[2],
    LEG_LIMITS[3],
    LEG_LIMITS[0],
    LEG_LIMITS[1],
    LEG_LIMITS[2],
    LEG_LIMITS[3],
];

/// The human model: the DH table, which frame is which joint, the rib
/// points and the anatomical angle limits. Immutable, `Clone`,
/// `Send + Sync`.
///
/// ```
/// use dh_skeleton::{HumanModel, Joint, RootPose};
/// let model = HumanModel::new();
/// let l = HumanModel::default_lengths().map(|v| v as f32);
/// let mut q = [0.0f32; 20];
/// q[0] = std::f32::consts::FRAC_PI_2; // left shoulder flexion: arm forward
/// let j = model.joints(&q, &l, &RootPose::IDENTITY.affine());
/// let (shoulder, hand) = (j[Joint::LeftShoulder.index()], j[Joint::LeftHand.index()]);
/// assert!((hand.x - shoulder.x - (l[2] + l[3])).abs() < 1e-5);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct HumanModel {
    tree: KinematicTree,
}

impl Default for HumanModel {
    fn default() -> Self {
        HumanModel::new()
    }
}

/// One limb of the template: base frame `base` (a child of `parent` at
/// `side` along the body's y), then four DH rows.
fn limb(
    frames: &mut Vec<FrameSpec>,
    parent: usize,
    side: Param,
    first_angle: usize,
    mirror: f64,
    distal_sign: f64,
    upper: usize,
    lower: usize,
) {
    let base = frames.len();
    frames.push(FrameSpec::fixed(
        Some(parent),
        R_LIMB,
        [Param::ZERO, side, Param::ZERO],
    ));
    let z = Param::ZERO;
    let rows = [
        DhRow::revolute(first_angle, 1.0, 0.0, z, z, -FRAC_PI_2),
        DhRow::revolute(first_angle + 1, mirror, FRAC_PI_2, z, z, FRAC_PI_2),
        DhRow::revolute(
            first_angle + 2,
            mirror,
            FRAC_PI_2,
            Param::length(upper),
            z,
            -FRAC_PI_2,
        ),
        DhRow::revolute(
            first_angle + 3,
            distal_sign,
            -FRAC_PI_2,
            z,
            Param::length(lower),
            0.0,
        ),
    ];
    for (i, row) in rows.into_iter().enumerate() {
        frames.push(FrameSpec::dh(Some(base + i), row));
    }
}

/// The table of the module docs.
fn human_table() -> Vec<FrameSpec> {
    let z = Param::ZERO;
    let mut f = Vec::with_capacity(FRAME_COUNT);
    // 0 center_hip, 1 torso base, 2 trunk flexion (q11), 3 center_torso (q12)
    f.push(FrameSpec::fixed(None, IDENTITY_ROTATION, [z; 3]));
    f.push(FrameSpec::fixed(Some(0), R_SPINE, [z; 3]));
    let torso = HumanModel::TORSO_ANGLES.start;
    f.push(FrameSpec::dh(
        Some(1),
        DhRow::revolute(torso, 1.0, 0.0, z, z, FRAC_PI_2),
    ));
    f.push(FrameSpec::dh(
        Some(2),
        DhRow::revolute(torso + 1, 1.0, 0.0, z, Param::scaled(4, 0.5), 0.0),
    ));
    // 4 center_shoulder, body-aligned
    f.push(FrameSpec::fixed(
        Some(3),
        R_UNSPINE,
        [Param::scaled(4, 0.5), z, z],
    ));
    // 5 neck base, 6 neck flexion (q9), 7 head (q10)
    f.push(FrameSpec::fixed(Some(4), R_SPINE, [z; 3]));
    let neck = HumanModel::NECK_ANGLES.start;
    f.push(FrameSpec::dh(
        Some(5),
        DhRow::revolute(neck, 1.0, 0.0, z, z, FRAC_PI_2),
    ));
    f.push(FrameSpec::dh(
        Some(6),
        DhRow::revolute(neck + 1, 1.0, 0.0, z, Param::length(0), 0.0),
    ));
    // 8..12 left arm, 13..17 right arm, 18..22 left leg, 23..27 right leg
    let first = HumanModel::LIMB_ANGLES.map(|r| r.start);
    limb(&mut f, 4, Param::length(1), first[0], 1.0, 1.0, 2, 3);
    limb(&mut f, 4, Param::scaled(1, -1.0), first[1], -1.0, 1.0, 2, 3);
    limb(&mut f, 0, Param::length(5), first[2], 1.0, -1.0, 6, 7);
    limb(
        &mut f,
        0,
        Param::scaled(5, -1.0),
        first[3],
        -1.0,
        -1.0,
        6,
        7,
    );
    // 28..31 rib points
    let chest = |s: f64| [z, Param::scaled(1, 0.75 * s), Param::scaled(4, -0.25)];
    f.push(FrameSpec::fixed(Some(4), IDENTITY_ROTATION, chest(1.0)));
    f.push(FrameSpec::fixed(Some(4), IDENTITY_ROTATION, chest(-1.0)));
    // frame 3's axes: x up, y left, z back
    f.push(FrameSpec::fixed(
        Some(3),
        IDENTITY_ROTATION,
        [z, Param::length(5), z],
    ));
    f.push(FrameSpec::fixed(
        Some(3),
        IDENTITY_ROTATION,
        [z, Param::scaled(5, -1.0), z],
    ));
    f
}

impl HumanModel {
    /// Number of angles, `q1..q20`.
    pub const N_ANGLES: usize = 20;
    /// Number of link lengths, `l1..l8`.
    pub const N_LENGTHS: usize = 8;
    /// Names of the rib points, in the order of [`rib_frames`](Self::rib_frames).
    pub const RIB_NAMES: [&'static str; 4] =
        ["left_chest", "right_chest", "left_waist", "right_waist"];
    /// The angles of each limb, in the order left arm (`q1..q4`), right
    /// arm (`q5..q8`), left leg (`q13..q16`), right leg (`q17..q20`): for
    /// each, flexion, abduction and internal rotation at the shoulder or
    /// hip, then the elbow or knee (the table of the module docs).
    pub const LIMB_ANGLES: [Range<usize>; 4] = [0..4, 4..8, 12..16, 16..20];
    /// The neck's angles (`q9`, `q10`): flexion, lateral bend.
    pub const NECK_ANGLES: Range<usize> = 8..10;
    /// The torso's angles (`q11`, `q12`): trunk flexion, lateral bend.
    pub const TORSO_ANGLES: Range<usize> = 10..12;

    /// The model. Infallible: the table is fixed (and tested).
    #[must_use]
    pub fn new() -> Self {
        match KinematicTree::new(human_table(), Self::N_ANGLES, Self::N_LENGTHS) {
            Ok(tree) => HumanModel { tree },
            // The fixed table is valid (pinned by `tests::table_is_valid`).
            Err(e) => unreachable!("the human table is invalid: {e}"),
        }
    }

    /// The kinematic tree.
    #[must_use]
    pub fn tree(&self) -> &KinematicTree {
        &self.tree
    }

    /// The frame whose origin is joint `j` (all 16, `head` included).
    #[must_use]
    pub fn joint_frame(&self, j: Joint) -> usize {
        JOINT_FRAMES[j.index()]
    }

    /// The frame of every joint, indexed by [`Joint::index`].
    #[must_use]
    pub fn joint_frames(&self) -> &[usize; 16] {
        &JOINT_FRAMES
    }

    /// The auxiliary torso points (ERRATA item 11), named by
    /// [`RIB_NAMES`](Self::RIB_NAMES): left and right at chest level and at
    /// waist level.
    #[must_use]
    pub fn rib_frames(&self) -> &[usize] {
        &RIB_FRAMES
    }

    /// Per-angle anatomical limits `(min, max)` in radians, for `q1..q20`,
    /// from `docs/human-model.md` (US VA 38 CFR 4.71a; Soucie et al. 2011). These
    /// are the anatomical ranges, not relaxed: an optimiser should widen each
    /// bound by 5–10° to absorb sensor noise.
    #[must_use]
    pub fn angle_limits(&self) -> &[(f64, f64); 20] {
        &ANGLE_LIMITS
    }

    /// Link lengths `l1..l8` (metres) of an average adult of height
    /// `height_m`, from Winter's anthropometric segment ratios (Winter,
    /// *Biomechanics and Motor Control of Human Movement*, fig. 4.1):
    /// l1 = 0.118 H (shoulder height 0.818 H to eye level, taken as the head
    /// point, 0.936 H); l2 = 0.259 H / 2; l3 = 0.186 H; l4 = 0.146 H;
    /// l5 = 0.288 H (hip joint 0.530 H to shoulder 0.818 H); l6 = 0.191 H / 2;
    /// l7 = 0.245 H; l8 = 0.246 H. A non-finite height gives non-finite
    /// lengths.
    #[must_use]
    pub fn average_adult_lengths(height_m: f64) -> [f64; 8] {
        [
            0.118,
            0.259 / 2.0,
            0.186,
            0.146,
            0.288,
            0.191 / 2.0,
            0.245,
            0.246,
        ]
        .map(|r| r * height_m)
    }

    /// [`average_adult_lengths`](Self::average_adult_lengths) of a 1.70 m adult.
    #[must_use]
    pub fn default_lengths() -> [f64; 8] {
        Self::average_adult_lengths(1.70)
    }

    /// The 16 joint positions in the camera frame, indexed by
    /// [`Joint::index`], through the fast f32 path; no allocation. A
    /// non-finite input gives non-finite positions (use
    /// [`KinematicTree::fk_fast`] for a checked call).
    #[must_use]
    pub fn joints(&self, q: &[f32; 20], l: &[f32; 8], root: &Affine3A) -> [Vec3; 16] {
        let mut buf = [Vec3A::ZERO; FRAME_COUNT];
        self.tree.fk_fast_unchecked(q, l, root, &mut buf);
        JOINT_FRAMES.map(|f| Vec3::from(buf[f]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_valid() {
        let t = KinematicTree::new(human_table(), 20, 8);
        assert!(t.is_ok(), "{t:?}");
        assert_eq!(human_table().len(), FRAME_COUNT);
        let limits = HumanModel::new().angle_limits().to_owned();
        assert!(limits
            .iter()
            .all(|(lo, hi)| lo < hi && *lo <= 0.0 && *hi >= 0.0));
    }

    #[test]
    fn the_angle_ranges_split_the_angles_and_each_moves_its_own_frames() {
        let model = HumanModel::new();
        let tree = model.tree();
        let mut ranges: Vec<Range<usize>> = HumanModel::LIMB_ANGLES.to_vec();
        ranges.push(HumanModel::NECK_ANGLES);
        ranges.push(HumanModel::TORSO_ANGLES);
        // Every angle in exactly one range.
        let mut owner = [0usize; HumanModel::N_ANGLES];
        for r in &ranges {
            for i in r.clone() {
                owner[i] += 1;
            }
        }
        assert_eq!(owner, [1; HumanModel::N_ANGLES]);
        // A limb's angles move its chain's frames (from the shoulder or
        // hip's first DH row to the hand or foot) and nothing else.
        let ends = [
            (Joint::LeftShoulder, Joint::LeftHand),
            (Joint::RightShoulder, Joint::RightHand),
            (Joint::LeftHip, Joint::LeftFoot),
            (Joint::RightHip, Joint::RightFoot),
        ];
        for (r, (base, end)) in HumanModel::LIMB_ANGLES.iter().zip(ends) {
            let angles: Vec<usize> = r.clone().collect();
            let moving = tree.moving_frames(&angles).expect("valid angles");
            let (b, e) = (model.joint_frame(base), model.joint_frame(end));
            assert_eq!(moving.frames(), &((b + 1)..=e).collect::<Vec<_>>(), "{r:?}");
        }
        // The neck's angles move the head and nothing else.
        let neck: Vec<usize> = HumanModel::NECK_ANGLES.collect();
        let moving = tree.moving_frames(&neck).expect("valid angles");
        assert!(moving.contains(model.joint_frame(Joint::Head)));
        assert!(!moving.contains(model.joint_frame(Joint::LeftShoulder)));
    }
}
