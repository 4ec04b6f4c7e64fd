//! A writer of BVH motion from 16-joint skeletons (the inverse of the
//! reader's joint mapping, `mapping.rs`): what `posture track --bvh` writes.
//!
//! The hierarchy uses the original CMU/MotionBuilder bone names, which the
//! reader and Blender's importer both know: `Hips` (the root, at
//! `center_hip`, six channels) with `LeftUpLeg`, `LeftLeg`, `LeftFoot` (hip,
//! knee, ankle) and the right side's, and `Spine` (at `center_hip`, aiming
//! at `center_shoulder`), `Spine1` (at `center_shoulder`), with `Neck` and
//! `Head` and `LeftArm`, `LeftForeArm`, `LeftHand` (shoulder, elbow,
//! wrist). Every other joint has three rotation channels, `Zrotation
//! Xrotation Yrotation` (`R = Rz Rx Ry`). Units are centimetres, Y up, the
//! person facing +Z in the rest pose (a T-pose with the measured lengths).
//!
//! Each bone's length is the median over the frames of the distance
//! between its two joints. A BVH holds one length per bone, and the
//! tracker refines the body's lengths while it tracks (by millimetres,
//! every few tracked frames), so a frame whose lengths differ from the
//! median is read back with its joints moved by up to the sum of those
//! differences; the bones' directions are kept. The rotations are found per frame: the
//! pelvis and the chest from their left-right line and the spine (two
//! directions make a whole rotation), every other bone by the least
//! rotation from where its parent carries it to where its joint is (so
//! bones do not twist about themselves). The hand bone lies along the
//! forearm, placed so that the reader's palm (`PALM_ALONG_HAND` of the way
//! from the wrist to the hand's tip) is the skeleton's hand joint; the head
//! bone is placed so that the reader's head centre (its
//! `HEAD_CENTRE_ABOVE_HEAD_BONE` along the head's up axis, taken from frame
//! 0) is the skeleton's head. Read back, skeletons whose lengths are the
//! medians give the joints written (to the file's six decimals).

use std::fmt::Write as _;

use glam::{DMat3, DQuat, DVec3, Vec3};
use posture::{Joint, Plane};

use crate::mapping::{HEAD_CENTRE_ABOVE_HEAD_BONE, PALM_ALONG_HAND};
use crate::Error;

/// Centimetres per metre: the file's unit.
const CM: f64 = 100.0;

/// The hand bone's length as a share of the elbow-to-palm distance.
const HAND_SHARE: f64 = 0.4;

/// The frame of an exported motion: Y up, centimetres. With a floor, Y is
/// the floor's normal, the floor is at Y = 0, the origin is below the
/// camera and +Z points from the scene towards the camera; without one,
/// the camera frame turned half a turn about its x axis (x right, y up, z
/// towards the viewer), the origin at the camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BvhWorld {
    rotation: DMat3,
    origin: DVec3,
}

impl BvhWorld {
    /// The world of a camera that sees `floor` (camera frame), if any.
    #[must_use]
    pub fn new(floor: Option<Plane>) -> Self {
        let Some(f) = floor else {
            return BvhWorld {
                rotation: DMat3::from_diagonal(DVec3::new(1.0, -1.0, -1.0)),
                origin: DVec3::ZERO,
            };
        };
        let up = f.normal().as_dvec3().normalize();
        let toward = DVec3::NEG_Z - up * up.dot(DVec3::NEG_Z);
        let z = toward
            .try_normalize()
            .unwrap_or_else(|| up.any_orthonormal_vector());
        let x = up.cross(z);
        BvhWorld {
            // rows x, y, z: camera to world
            rotation: DMat3::from_cols(x, up, z).transpose(),
            origin: -up * f64::from(f.height(Vec3::ZERO)),
        }
    }

    /// A camera-frame point (metres) in this world, metres.
    #[must_use]
    pub fn to_world(&self, p: Vec3) -> DVec3 {
        self.rotation * (p.as_dvec3() - self.origin)
    }
}

/// The bones of the hierarchy, in file order (a parent before its
/// children).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum B {
    Hips,
    LeftUpLeg,
    LeftLeg,
    LeftFoot,
    RightUpLeg,
    RightLeg,
    RightFoot,
    Spine,
    Spine1,
    Neck,
    Head,
    LeftArm,
    LeftForeArm,
    LeftHand,
    RightArm,
    RightForeArm,
    RightHand,
}

const BONES: [B; 17] = [
    B::Hips,
    B::LeftUpLeg,
    B::LeftLeg,
    B::LeftFoot,
    B::RightUpLeg,
    B::RightLeg,
    B::RightFoot,
    B::Spine,
    B::Spine1,
    B::Neck,
    B::Head,
    B::LeftArm,
    B::LeftForeArm,
    B::LeftHand,
    B::RightArm,
    B::RightForeArm,
    B::RightHand,
];

impl B {
    fn parent(self) -> Option<B> {
        Some(match self {
            B::Hips => return None,
            B::LeftUpLeg | B::RightUpLeg | B::Spine => B::Hips,
            B::LeftLeg => B::LeftUpLeg,
            B::LeftFoot => B::LeftLeg,
            B::RightLeg => B::RightUpLeg,
            B::RightFoot => B::RightLeg,
            B::Spine1 => B::Spine,
            B::Neck | B::LeftArm | B::RightArm => B::Spine1,
            B::Head => B::Neck,
            B::LeftForeArm => B::LeftArm,
            B::LeftHand => B::LeftForeArm,
            B::RightForeArm => B::RightArm,
            B::RightHand => B::RightForeArm,
        })
    }

    fn name(self) -> String {
        format!("{self:?}")
    }
}

/// One frame's points in the BVH world, centimetres: the skeleton's
/// joints, and the wrist and hand tip of each side.
#[derive(Debug, Clone, Copy)]
struct Posed {
    j: [DVec3; 16],
    /// Wrist, hand tip; left then right.
    hand: [(DVec3, DVec3); 2],
}

impl Posed {
    fn at(&self, j: Joint) -> DVec3 {
        self.j[j.index()]
    }
}

/// The sides: shoulder, elbow, palm, hip, knee, ankle.
const SIDES: [[Joint; 6]; 2] = [
    [
        Joint::LeftShoulder,
        Joint::LeftElbow,
        Joint::LeftHand,
        Joint::LeftHip,
        Joint::LeftKnee,
        Joint::LeftFoot,
    ],
    [
        Joint::RightShoulder,
        Joint::RightElbow,
        Joint::RightHand,
        Joint::RightHip,
        Joint::RightKnee,
        Joint::RightFoot,
    ],
];

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

/// The rest pose: each bone's offset from its parent and the end sites.
#[derive(Debug, Clone)]
struct Rest {
    offset: [DVec3; 17],
    /// The length of each side's hand bone (wrist to tip), centimetres.
    hand: [f64; 2],
    /// Frame 0's neck-to-head vector (the neck's reference direction).
    neck: DVec3,
}

impl Rest {
    fn measure(frames: &[[DVec3; 16]]) -> Rest {
        let len = |a: Joint, b: Joint| {
            median(
                frames
                    .iter()
                    .map(|f| (f[a.index()] - f[b.index()]).length())
                    .collect(),
            )
        };
        let mut offset = [DVec3::ZERO; 17];
        let mut hand = [0.0; 2];
        for (s, side) in SIDES.iter().enumerate() {
            let [sh, el, palm, hip, knee, ankle] = *side;
            let sign = if s == 0 { 1.0 } else { -1.0 };
            let arm = len(el, palm);
            hand[s] = HAND_SHARE * arm;
            let (up_leg, leg, foot, shoulder, fore, hnd) = if s == 0 {
                (
                    B::LeftUpLeg,
                    B::LeftLeg,
                    B::LeftFoot,
                    B::LeftArm,
                    B::LeftForeArm,
                    B::LeftHand,
                )
            } else {
                (
                    B::RightUpLeg,
                    B::RightLeg,
                    B::RightFoot,
                    B::RightArm,
                    B::RightForeArm,
                    B::RightHand,
                )
            };
            offset[up_leg as usize] = DVec3::X * sign * len(hip, Joint::CenterHip);
            offset[leg as usize] = DVec3::NEG_Y * len(hip, knee);
            offset[foot as usize] = DVec3::NEG_Y * len(knee, ankle);
            offset[shoulder as usize] = DVec3::X * sign * len(sh, Joint::CenterShoulder);
            offset[fore as usize] = DVec3::X * sign * len(sh, el);
            offset[hnd as usize] = DVec3::X * sign * (arm - PALM_ALONG_HAND * hand[s]);
        }
        offset[B::Spine1 as usize] = DVec3::Y * len(Joint::CenterShoulder, Joint::CenterHip);
        let n0 = frames[0][Joint::Head.index()] - frames[0][Joint::CenterShoulder.index()];
        let neck = n0.normalize_or(DVec3::Y) * len(Joint::Head, Joint::CenterShoulder);
        offset[B::Head as usize] = neck - DVec3::Y * HEAD_CENTRE_ABOVE_HEAD_BONE * CM;
        Rest { offset, hand, neck }
    }

    /// The end site of a bone that has one.
    fn end_site(&self, b: B) -> Option<DVec3> {
        match b {
            B::LeftFoot | B::RightFoot => Some(DVec3::new(0.0, -4.0, 13.0)),
            B::Head => Some(DVec3::Y * 2.0 * HEAD_CENTRE_ABOVE_HEAD_BONE * CM),
            B::LeftHand => Some(DVec3::X * self.hand[0]),
            B::RightHand => Some(DVec3::NEG_X * self.hand[1]),
            _ => None,
        }
    }
}

/// The least rotation taking direction `from` to direction `to`.
fn arc(from: DVec3, to: DVec3) -> DMat3 {
    match (from.try_normalize(), to.try_normalize()) {
        (Some(a), Some(b)) => DMat3::from_quat(DQuat::from_rotation_arc(a, b)),
        _ => DMat3::IDENTITY,
    }
}

/// The rotation taking X to `x` and Y to `y` made perpendicular to it.
fn frame_from(x: DVec3, y: DVec3) -> DMat3 {
    let xh = x.normalize_or(DVec3::X);
    let yh = (y - xh * xh.dot(y))
        .try_normalize()
        .unwrap_or_else(|| xh.any_orthonormal_vector());
    DMat3::from_cols(xh, yh, xh.cross(yh))
}

/// Every bone's world rotation in one frame.
fn world_rotations(p: &Posed, rest: &Rest) -> [DMat3; 17] {
    let mut r = [DMat3::IDENTITY; 17];
    let (ch, cs) = (p.at(Joint::CenterHip), p.at(Joint::CenterShoulder));
    let spine = cs - ch;
    r[B::Hips as usize] = frame_from(p.at(Joint::LeftHip) - p.at(Joint::RightHip), spine);
    r[B::Spine as usize] = arc(r[0] * DVec3::Y, spine) * r[0];
    r[B::Spine1 as usize] = frame_from(
        p.at(Joint::LeftShoulder) - p.at(Joint::RightShoulder),
        spine,
    );
    r[B::Neck as usize] = arc(rest.neck, p.at(Joint::Head) - cs);
    r[B::Head as usize] = r[B::Neck as usize];
    // a bone aimed from its parent's rotation; `dir` its rest direction
    let aim =
        |parent: DMat3, dir: DVec3, from: DVec3, to: DVec3| arc(parent * dir, to - from) * parent;
    for (s, side) in SIDES.iter().enumerate() {
        let [sh, el, _, hip, knee, ankle] = side.map(|j| p.at(j));
        let x = if s == 0 { DVec3::X } else { DVec3::NEG_X };
        let (wrist, tip) = p.hand[s];
        let k = 6 * s;
        let up_leg = aim(r[0], DVec3::NEG_Y, hip, knee);
        let leg = aim(up_leg, DVec3::NEG_Y, knee, ankle);
        r[1 + 3 * s] = up_leg;
        r[2 + 3 * s] = leg;
        r[3 + 3 * s] = leg;
        let arm = aim(r[B::Spine1 as usize], x, sh, el);
        let fore = aim(arm, x, el, wrist);
        r[11 + k / 2] = arm;
        r[12 + k / 2] = fore;
        r[13 + k / 2] = aim(fore, x, wrist, tip);
    }
    r
}

/// ZXY Euler angles (degrees) of `m = Rz(z) Rx(x) Ry(y)`: `(z, x, y)`.
fn euler_zxy(m: DMat3) -> (f64, f64, f64) {
    // m.col(c)[r] is row r, column c
    let at = |r: usize, c: usize| m.col(c)[r];
    let x = at(2, 1).clamp(-1.0, 1.0).asin();
    let (z, y) = if x.cos().abs() > 1e-9 {
        ((-at(0, 1)).atan2(at(1, 1)), (-at(2, 0)).atan2(at(2, 2)))
    } else {
        (at(1, 0).atan2(at(0, 0)), 0.0)
    };
    (z.to_degrees(), x.to_degrees(), y.to_degrees())
}

/// The skeletons with every gap filled: a frame without one holds the
/// last one before it (the first one, before any).
fn filled(frames: &[Option<[Vec3; 16]>]) -> Result<Vec<[Vec3; 16]>, Error> {
    let first = frames
        .iter()
        .flatten()
        .find(|j| j.iter().all(|p| p.is_finite()))
        .ok_or_else(|| Error::InvalidParameter {
            name: "frames",
            reason: "no frame has a whole skeleton to export".into(),
        })?;
    let mut last = *first;
    Ok(frames
        .iter()
        .map(|f| {
            if let Some(j) = f.filter(|j| j.iter().all(|p| p.is_finite())) {
                last = j;
            }
            last
        })
        .collect())
}

/// Writes the motion of 16-joint skeletons (camera frame, metres; `None`
/// for a frame without one, which holds the pose before it) as BVH text,
/// in the world of [`BvhWorld::new`]`(floor)`, `frame_time` seconds a
/// frame. Read back with [`crate::Bvh`], its joints are the skeletons'
/// mapped into that world. An error when no frame has a skeleton or the
/// frame time is not finite and positive.
pub fn skeleton_bvh(
    frames: &[Option<[Vec3; 16]>],
    frame_time: f64,
    floor: Option<Plane>,
) -> Result<String, Error> {
    if !(frame_time.is_finite() && frame_time > 0.0) {
        return Err(Error::InvalidParameter {
            name: "frame_time",
            reason: format!("must be finite and positive, got {frame_time}"),
        });
    }
    let world = BvhWorld::new(floor);
    let joints: Vec<[DVec3; 16]> = filled(frames)?
        .iter()
        .map(|f| f.map(|p| world.to_world(p) * CM))
        .collect();
    let rest = Rest::measure(&joints);
    let mut text = hierarchy(&rest);
    let _ = writeln!(
        text,
        "MOTION\nFrames: {}\nFrame Time: {frame_time:.8}",
        joints.len()
    );
    for j in &joints {
        let posed = posed(j, &rest);
        motion_line(&mut text, &posed, &rest);
    }
    Ok(text)
}

/// A frame's points with each side's wrist and hand tip placed along the
/// forearm so that the reader's palm is the skeleton's hand.
fn posed(j: &[DVec3; 16], rest: &Rest) -> Posed {
    let hand = std::array::from_fn(|s| {
        let [_, el, palm, ..] = SIDES[s].map(|k| j[k.index()]);
        let u = (palm - el).normalize_or(DVec3::X);
        let h = rest.hand[s];
        (
            palm - u * (PALM_ALONG_HAND * h),
            palm + u * ((1.0 - PALM_ALONG_HAND) * h),
        )
    });
    Posed { j: *j, hand }
}

/// One line of channel values: the root's position and every bone's
/// local rotation.
fn motion_line(text: &mut String, p: &Posed, rest: &Rest) {
    let r = world_rotations(p, rest);
    let root = p.at(Joint::CenterHip);
    let _ = write!(text, "{:.6} {:.6} {:.6}", root.x, root.y, root.z);
    for b in BONES {
        let local = match b.parent() {
            Some(parent) => r[parent as usize].transpose() * r[b as usize],
            None => r[b as usize],
        };
        let (z, x, y) = euler_zxy(local);
        let _ = write!(text, " {z:.6} {x:.6} {y:.6}");
    }
    text.push('\n');
}

/// The `HIERARCHY` section.
fn hierarchy(rest: &Rest) -> String {
    let mut t = String::from("HIERARCHY\n");
    write_bone(&mut t, rest, B::Hips, 0);
    t
}

fn write_bone(t: &mut String, rest: &Rest, b: B, depth: usize) {
    let pad = "  ".repeat(depth);
    // `+ 0.0` writes a negative zero as 0
    let o = rest.offset[b as usize] + DVec3::ZERO;
    let (kind, channels) = match b {
        B::Hips => (
            "ROOT",
            "6 Xposition Yposition Zposition Zrotation Xrotation Yrotation",
        ),
        _ => ("JOINT", "3 Zrotation Xrotation Yrotation"),
    };
    let _ = writeln!(t, "{pad}{kind} {}\n{pad}{{", b.name());
    let _ = writeln!(t, "{pad}  OFFSET {:.6} {:.6} {:.6}", o.x, o.y, o.z);
    let _ = writeln!(t, "{pad}  CHANNELS {channels}");
    for child in BONES.iter().filter(|c| c.parent() == Some(b)) {
        write_bone(t, rest, *child, depth + 1);
    }
    if let Some(e) = rest.end_site(b).map(|e| e + DVec3::ZERO) {
        let _ = writeln!(
            t,
            "{pad}  End Site\n{pad}  {{\n{pad}    OFFSET {:.6} {:.6} {:.6}\n{pad}  }}",
            e.x, e.y, e.z
        );
    }
    let _ = writeln!(t, "{pad}}}");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Bvh;
    use posture::body::{BodyModel, N_ANGLES, N_ROOT};
    use rand::{Rng, SeedableRng};

    /// Skeletons of the tracker's body model in random poses.
    fn skeletons(n: usize, seed: u64) -> Vec<Option<[Vec3; 16]>> {
        let body = BodyModel::new(Vec3::NEG_Y);
        let lengths = [0.23, 0.17, 0.29, 0.24, 0.52, 0.10, 0.46, 0.44];
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
        let (mut scratch, mut pts) = (Vec::new(), vec![Vec3::ZERO; body.point_count()]);
        (0..n)
            .map(|i| {
                let q: [f32; N_ANGLES] = std::array::from_fn(|_| rng.random_range(-0.6..0.6));
                let mut root = [0.0f32; N_ROOT];
                root[0] = 0.1 * i as f32;
                root[1] = 0.1;
                root[2] = 3.0;
                for r in &mut root[3..] {
                    *r = rng.random_range(-0.4..0.4);
                }
                body.points(&q, &lengths, &root, &mut scratch, &mut pts);
                (i != 2).then(|| body.skeleton_joints(&pts))
            })
            .collect()
    }

    #[test]
    fn read_back_the_joints_are_those_written() {
        let floor = Plane::from_coefficients([0.0, -0.995, -0.0998, 1.1]).ok();
        for floor in [floor, None] {
            let frames = skeletons(6, 3);
            let text = skeleton_bvh(&frames, 1.0 / 30.0, floor).unwrap();
            let bvh = Bvh::parse(&text).unwrap();
            assert_eq!(bvh.frame_count(), 6);
            let world = BvhWorld::new(floor);
            let mut worst = 0.0f64;
            for (i, f) in frames.iter().enumerate() {
                // frame 2 has no skeleton: it holds frame 1's
                let want = f.or(frames[1]).unwrap();
                let got = bvh.world_joints(i).unwrap();
                for j in Joint::ALL {
                    let g = got.get(j).unwrap().as_dvec3();
                    worst = worst.max((g - world.to_world(want[j.index()])).length());
                }
            }
            // f32 joints and six decimals of cm and degrees: well under a mm
            assert!(worst < 2e-4, "{worst} m");
        }
    }

    #[test]
    fn the_world_stands_on_the_floor_with_y_up() {
        let floor = Plane::from_coefficients([0.0, -1.0, 0.0, 1.2]).unwrap();
        let w = BvhWorld::new(Some(floor));
        // a point on the floor, 3 m in front of the camera
        let p = w.to_world(Vec3::new(0.5, 1.2, 3.0));
        assert!(
            p.y.abs() < 1e-9 && (p.x - 0.5).abs() < 1e-9 && (p.z + 3.0).abs() < 1e-9,
            "{p}"
        );
        assert!((w.to_world(Vec3::ZERO).y - 1.2).abs() < 1e-6);
    }

    #[test]
    fn zxy_angles_rebuild_the_rotation() {
        let m = DMat3::from_rotation_z(0.3)
            * DMat3::from_rotation_x(-0.7)
            * DMat3::from_rotation_y(1.1);
        let (z, x, y) = euler_zxy(m);
        let back = DMat3::from_rotation_z(z.to_radians())
            * DMat3::from_rotation_x(x.to_radians())
            * DMat3::from_rotation_y(y.to_radians());
        assert!((back - m).abs().to_cols_array().iter().all(|v| *v < 1e-12));
    }

    #[test]
    fn nothing_to_export_is_an_error() {
        assert!(skeleton_bvh(&[None, None], 0.1, None).is_err());
        assert!(skeleton_bvh(&skeletons(1, 0), 0.0, None).is_err());
    }
}
