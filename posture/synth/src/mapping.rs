//! From BVH bones to the 16 joints of the sequence format.
//!
//! Bones are looked up by name, ASCII case-insensitively, with a
//! `namespace:` prefix ignored; each landmark accepts the Character Creator
//! names of the project's CMU re-exports (`CC_Base_*`) and the names of the
//! original CMU/MotionBuilder BVH files (`LeftArm`, `LeftUpLeg`, ...).
//!
//! The table is in [`Bvh`](crate::Bvh)'s docs.

use glam::{DVec3, Vec3};

use super::bvh_data::{Motion, WorldPose};
use posture::{Joint, JointSet};

/// Height of the centre of the head above the head bone's head (the skull
/// base), metres, along the head's up axis. The head spans the chin, at
/// 0.870 of the stature, to the crown at 1.0 (Winter, *Biomechanics and
/// Motor Control of Human Movement*, 4th ed., 2009, fig. 4.1), so its centre
/// is about 0.055 of the stature above the skull base, near the chin's
/// height: 0.10 m for the 1.87 m rig of the CMU clips.
pub const HEAD_CENTRE_ABOVE_HEAD_BONE: f64 = 0.10;

/// Where the sequence format's hand joint (the centre of the palm) lies on
/// the hand: this share of the way from the wrist to the middle finger's
/// second knuckle (the head of its middle phalanx). The
/// palm's centre is about 45 % of the way from the wrist to the tip of the
/// middle finger (the sequence format), and the second knuckle about 75 %:
/// 0.45 / 0.75 = 0.6, 9.4 cm from the wrist on the 1.87 m CMU rig.
pub const PALM_ALONG_HAND: f64 = 0.6;

/// Names accepted for each bone, Character Creator first.
mod names {
    pub(super) const HIP: &[&str] = &["CC_Base_Hip", "Hips", "Hip", "pelvis"];
    pub(super) const WAIST: &[&str] = &["CC_Base_Waist", "LowerBack", "Spine"];
    pub(super) const CHEST: &[&str] = &["CC_Base_Spine02", "Spine1", "Chest", "Spine2"];
    pub(super) const NECK: &[&str] = &["CC_Base_NeckTwist01", "Neck", "Neck1"];
    pub(super) const HEAD: &[&str] = &["CC_Base_Head", "Head"];
    /// Per side: `[left, right]` name lists.
    pub(super) const UPPER_ARM: [&[&str]; 2] = [
        &["CC_Base_L_Upperarm", "LeftArm"],
        &["CC_Base_R_Upperarm", "RightArm"],
    ];
    pub(super) const FOREARM: [&[&str]; 2] = [
        &["CC_Base_L_Forearm", "LeftForeArm"],
        &["CC_Base_R_Forearm", "RightForeArm"],
    ];
    pub(super) const HAND: [&[&str]; 2] = [
        &["CC_Base_L_Hand", "LeftHand"],
        &["CC_Base_R_Hand", "RightHand"],
    ];
    pub(super) const HAND_TIP: [&[&str]; 2] = [
        &[
            "CC_Base_L_Mid2",
            "CC_Base_L_Mid1",
            "LeftHandMiddle2",
            "LeftHandMiddle1",
            "LeftFingerBase",
        ],
        &[
            "CC_Base_R_Mid2",
            "CC_Base_R_Mid1",
            "RightHandMiddle2",
            "RightHandMiddle1",
            "RightFingerBase",
        ],
    ];
    pub(super) const THIGH: [&[&str]; 2] = [
        &["CC_Base_L_Thigh", "LeftUpLeg"],
        &["CC_Base_R_Thigh", "RightUpLeg"],
    ];
    pub(super) const CALF: [&[&str]; 2] = [
        &["CC_Base_L_Calf", "LeftLeg"],
        &["CC_Base_R_Calf", "RightLeg"],
    ];
    pub(super) const FOOT: [&[&str]; 2] = [
        &["CC_Base_L_Foot", "LeftFoot"],
        &["CC_Base_R_Foot", "RightFoot"],
    ];
    pub(super) const TOE: [&[&str]; 2] = [
        &["CC_Base_L_ToeBase", "LeftToeBase"],
        &["CC_Base_R_ToeBase", "RightToeBase"],
    ];
}

/// Indices of one side's bones (`None`: derived from the parent bone).
#[derive(Debug, Clone, Copy)]
struct Side {
    upper_arm: usize,
    forearm: usize,
    hand: usize,
    hand_tip: Option<usize>,
    thigh: usize,
    calf: usize,
    foot: usize,
    toe: Option<usize>,
}

/// The bones of a BVH hierarchy that the joints and the body surface use.
#[derive(Debug, Clone)]
pub(crate) struct BoneMap {
    hip: usize,
    waist: Option<usize>,
    chest: Option<usize>,
    neck: usize,
    head: usize,
    /// The head bone's local axis that points up in frame 0.
    head_up_local: DVec3,
    /// The head bone's local axis that points forward in frame 0.
    head_forward_local: DVec3,
    sides: [Side; 2],
}

/// Indices of the body landmarks in [`Landmarks::p`]; per-side landmarks
/// add the side, 0 for the person's left and 1 for the right.
pub(crate) mod lm {
    /// The root hip bone's head (pelvis centre).
    pub(crate) const PELVIS: usize = 0;
    /// Lower spine (waist bone head).
    pub(crate) const WAIST: usize = 1;
    /// Upper spine (chest bone head).
    pub(crate) const CHEST: usize = 2;
    /// Base of the neck.
    pub(crate) const NECK: usize = 3;
    /// Base of the skull (head bone head).
    pub(crate) const HEAD_BASE: usize = 4;
    /// Centre of the head: the `head` joint.
    pub(crate) const HEAD: usize = 5;
    /// Shoulder (upper-arm head), + side.
    pub(crate) const SHOULDER: usize = 6;
    /// Elbow, + side.
    pub(crate) const ELBOW: usize = 8;
    /// Wrist (hand bone head), + side.
    pub(crate) const WRIST: usize = 10;
    /// The middle finger's second knuckle (head of its middle phalanx), +
    /// side.
    pub(crate) const HAND_TIP: usize = 12;
    /// Hip (thigh head), + side.
    pub(crate) const HIP: usize = 14;
    /// Knee, + side.
    pub(crate) const KNEE: usize = 16;
    /// Ankle (foot bone head), + side.
    pub(crate) const ANKLE: usize = 18;
    /// Ball of the foot (toe bone head), + side.
    pub(crate) const TOE: usize = 20;
    /// Number of landmarks.
    pub(crate) const COUNT: usize = 22;
    /// The parent of each landmark in the body tree (the pelvis is its own).
    pub(crate) const PARENT: [usize; COUNT] = [
        PELVIS,
        PELVIS,
        WAIST,
        CHEST,
        NECK,
        HEAD_BASE, // spine and head
        CHEST,
        CHEST,
        SHOULDER,
        SHOULDER + 1,
        ELBOW,
        ELBOW + 1,
        WRIST,
        WRIST + 1, // arms
        PELVIS,
        PELVIS,
        HIP,
        HIP + 1,
        KNEE,
        KNEE + 1,
        ANKLE,
        ANKLE + 1, // legs
    ];
}

/// The points of one posed body, metres, indexed by [`lm`], plus the
/// head's axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Landmarks {
    /// The points, indexed by the constants of [`lm`].
    pub(crate) p: [DVec3; lm::COUNT],
    /// The head's up axis (unit).
    pub(crate) head_up: DVec3,
    /// The head's forward axis (unit).
    pub(crate) head_forward: DVec3,
}

impl BoneMap {
    /// Finds the bones by name; the error says which one is missing.
    pub(crate) fn resolve(bvh: &Motion) -> Result<BoneMap, String> {
        let find = |list: &[&str]| list.iter().find_map(|n| bvh.find(n));
        let need =
            |list: &[&str]| find(list).ok_or_else(|| format!("no bone named any of {list:?}"));
        let side = |s: usize| -> Result<Side, String> {
            Ok(Side {
                upper_arm: need(names::UPPER_ARM[s])?,
                forearm: need(names::FOREARM[s])?,
                hand: need(names::HAND[s])?,
                hand_tip: find(names::HAND_TIP[s]),
                thigh: need(names::THIGH[s])?,
                calf: need(names::CALF[s])?,
                foot: need(names::FOOT[s])?,
                toe: find(names::TOE[s]),
            })
        };
        let mut map = BoneMap {
            hip: need(names::HIP)?,
            waist: find(names::WAIST),
            chest: find(names::CHEST),
            neck: need(names::NECK)?,
            head: need(names::HEAD)?,
            head_up_local: DVec3::Y,
            head_forward_local: DVec3::Z,
            sides: [side(0)?, side(1)?],
        };
        if bvh.frame_count == 0 {
            return Err("the motion has no frames".into());
        }
        // the head's axes from frame 0 (the T-pose): up is world +Y, forward
        // is the horizontal direction (left hip - right hip) x up
        let pose = bvh.world_pose(0).map_err(|e| e.to_string())?;
        let r = pose.rotations[map.head];
        let left = pose.positions[map.sides[0].thigh] - pose.positions[map.sides[1].thigh];
        let forward = left.cross(DVec3::Y).normalize_or_zero();
        if forward == DVec3::ZERO {
            return Err("the hips coincide in frame 0".into());
        }
        map.head_up_local = (r.transpose() * DVec3::Y).normalize();
        map.head_forward_local = (r.transpose() * forward).normalize();
        Ok(map)
    }

    /// The landmarks of one posed frame, metres.
    /// `k` is the motion's metres per file unit.
    pub(crate) fn landmarks(&self, bvh: &Motion, k: f64, pose: &WorldPose) -> Landmarks {
        let p = |i: usize| pose.positions[i] * k;
        let joints = &bvh.joints;
        // a bone's tip: the named child, else the End Site, else the first
        // child, else the bone extended by `fraction` of its parent bone
        let tip = |bone: usize, named: Option<usize>, parent: usize, fraction: f64| -> DVec3 {
            if let Some(i) = named {
                return p(i);
            }
            if let Some(end) = joints[bone].end_site.filter(|e| e.length() > 1e-9) {
                return (pose.positions[bone] + pose.rotations[bone] * end) * k;
            }
            if let Some(child) = joints.iter().position(|j| j.parent == Some(bone)) {
                if (p(child) - p(bone)).length() > 1e-6 {
                    return p(child);
                }
            }
            p(bone) + (p(bone) - p(parent)) * fraction
        };
        let r_head = pose.rotations[self.head];
        let mut out = [DVec3::ZERO; lm::COUNT];
        for (s, side) in self.sides.iter().enumerate() {
            out[lm::SHOULDER + s] = p(side.upper_arm);
            out[lm::ELBOW + s] = p(side.forearm);
            out[lm::WRIST + s] = p(side.hand);
            out[lm::HAND_TIP + s] = tip(side.hand, side.hand_tip, side.forearm, 0.4);
            out[lm::HIP + s] = p(side.thigh);
            out[lm::KNEE + s] = p(side.calf);
            out[lm::ANKLE + s] = p(side.foot);
            out[lm::TOE + s] = tip(side.foot, side.toe, side.calf, 0.3);
        }
        let pelvis = p(self.hip);
        let neck = p(self.neck);
        let head_up = (r_head * self.head_up_local).normalize();
        out[lm::PELVIS] = pelvis;
        out[lm::WAIST] = self.waist.map_or((pelvis * 2.0 + neck) / 3.0, p);
        out[lm::CHEST] = self.chest.map_or((pelvis + neck * 2.0) / 3.0, p);
        out[lm::NECK] = neck;
        out[lm::HEAD_BASE] = p(self.head);
        out[lm::HEAD] = p(self.head) + head_up * HEAD_CENTRE_ABOVE_HEAD_BONE;
        Landmarks {
            p: out,
            head_up,
            head_forward: (r_head * self.head_forward_local).normalize(),
        }
    }
}

impl Landmarks {
    /// The 16 joints of the sequence format, as `f32`.
    pub(crate) fn joints(&self) -> JointSet {
        let v = |d: DVec3| Vec3::new(d.x as f32, d.y as f32, d.z as f32);
        let p = &self.p;
        let mut out = JointSet::default();
        let center_shoulder = (p[lm::SHOULDER] + p[lm::SHOULDER + 1]) * 0.5;
        let center_hip = (p[lm::HIP] + p[lm::HIP + 1]) * 0.5;
        out.set(Joint::CenterShoulder, v(center_shoulder));
        out.set(Joint::CenterTorso, v((center_shoulder + center_hip) * 0.5));
        out.set(Joint::CenterHip, v(center_hip));
        out.set(Joint::Head, v(p[lm::HEAD]));
        let sided = [
            (Joint::LeftShoulder, Joint::RightShoulder, lm::SHOULDER),
            (Joint::LeftElbow, Joint::RightElbow, lm::ELBOW),
            (Joint::LeftHip, Joint::RightHip, lm::HIP),
            (Joint::LeftKnee, Joint::RightKnee, lm::KNEE),
            (Joint::LeftFoot, Joint::RightFoot, lm::ANKLE),
        ];
        for (left, right, i) in sided {
            out.set(left, v(p[i]));
            out.set(right, v(p[i + 1]));
        }
        let palm = |s: usize| p[lm::WRIST + s].lerp(p[lm::HAND_TIP + s], PALM_ALONG_HAND);
        out.set(Joint::LeftHand, v(palm(0)));
        out.set(Joint::RightHand, v(palm(1)));
        out
    }

    /// Every point mapped by `f`, the head axes by the linear part `r`.
    pub(crate) fn map(&self, f: impl Fn(DVec3) -> DVec3, r: impl Fn(DVec3) -> DVec3) -> Landmarks {
        Landmarks {
            p: self.p.map(f),
            head_up: r(self.head_up),
            head_forward: r(self.head_forward),
        }
    }
}
