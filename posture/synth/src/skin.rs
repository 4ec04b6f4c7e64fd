//! Posing the MakeHuman mesh from body landmarks by linear blend skinning
//! (Magnenat-Thalmann, Laperrière and Thalmann, "Joint-dependent local
//! deformations for hand animation and object grasping", Graphics
//! Interface 1988): each posed vertex is the weighted sum of its rest
//! position moved by the transforms of the bones that weight it.
//!
//! The motion sources give landmarks, not bone rotations, so each bone's
//! transform maps a rest landmark segment `a -> b` (the mesh's own
//! landmarks, see [`crate::BodySurface`]) onto the same posed segment: a
//! rotation taking the rest frame of the segment to the posed one, after a
//! scale along the rest segment to the posed length (girth is kept). The
//! frame of a segment is its direction and a reference direction across
//! it, which fixes the twist:
//!
//! | part (rig bones) | segment | reference across it |
//! |---|---|---|
//! | pelvis (Hips, LHipJoint, RHipJoint) | pelvis -> chest | hip axis (left hip - right hip) |
//! | waist (LowerBack, Spine) | pelvis -> chest | mean of the hip and shoulder axes |
//! | chest (Spine1) | chest -> neck | shoulder axis |
//! | neck (Neck) | neck -> skull base | shoulder axis |
//! | upper neck (Neck1) | neck -> skull base | the head's left (up x forward) |
//! | head (Head) | skull base -> head centre, rigid, the centre on the head joint | the head's forward axis |
//! | clavicle (LeftShoulder) | neck -> shoulder | the chest's forward axis |
//! | upper arm (LeftArm) | shoulder -> elbow | the elbow's hinge axis |
//! | forearm (LeftForeArm) | elbow -> wrist | the elbow's hinge axis |
//! | hand (LeftHand, LeftFingerBase, LeftHandFinger1, LThumb) | wrist -> hand tip | the elbow's hinge axis |
//! | thigh (LeftUpLeg) | hip -> knee | the knee's hinge axis |
//! | shank (LeftLeg) | knee -> ankle | the knee's hinge axis |
//! | foot (LeftFoot, LeftToeBase) | ankle -> ball of the foot | the knee's hinge axis |
//!
//! (and the same on the right). A hinge axis is the normal of the plane of
//! the limb's two segments when the limb is bent (the rest arm is bent 45
//! degrees at the elbow; the rest knee's hinge is the body's left, +X);
//! when the limb is straight the plane is undefined, and the axis is the
//! rest axis carried by the trunk's rotation and then by the minimal
//! rotation onto the posed upper segment. Between 10 and 35 degrees of bend
//! the two are blended, so the twist never jumps.
//!
//! The head is not stretched: the sources put the skull base anywhere
//! from 4 to 15 cm below the head centre (a Kinect skeleton's is 0.4 of the
//! way from the neck to the head joint), and a stretched head looks like no
//! head; its centre is put on the head joint and the neck stretches.
//!
//! Before the bones, the whole mesh is scaled by the subject's size (the
//! ratio of the posed leg + trunk length to the rest one), so its girth is
//! in proportion; the per-bone scales along the bones then fit each
//! segment's length.

use glam::{DMat3, DQuat, DVec3, Vec3};

use super::mapping::{lm, Landmarks};
use super::mesh::MeshBody;

/// Bend of a limb (radians) below which its hinge comes from the trunk
/// alone, and above which from the limb's plane alone.
const BEND_FROM: f64 = 10.0 * std::f64::consts::PI / 180.0;
const BEND_TO: f64 = 35.0 * std::f64::consts::PI / 180.0;
/// Limits of a bone's scale along its axis.
const STRETCH: (f64, f64) = (0.25, 4.0);

/// The parts that move the mesh, as in the module's table; sided parts add
/// the side (0 left, 1 right).
mod part {
    pub(super) const PELVIS: usize = 0;
    pub(super) const WAIST: usize = 1;
    pub(super) const CHEST: usize = 2;
    pub(super) const NECK: usize = 3;
    pub(super) const NECK1: usize = 4;
    pub(super) const HEAD: usize = 5;
    pub(super) const CLAVICLE: usize = 6;
    pub(super) const UPPER_ARM: usize = 8;
    pub(super) const FOREARM: usize = 10;
    pub(super) const HAND: usize = 12;
    pub(super) const THIGH: usize = 14;
    pub(super) const SHANK: usize = 16;
    pub(super) const FOOT: usize = 18;
    pub(super) const COUNT: usize = 20;
}

/// The part that moves rig bone `name` (`None`: not a bone of the table).
pub(crate) fn bone_part(name: &str) -> Option<usize> {
    let (side, rest) = if let Some(r) = name.strip_prefix("Left") {
        (0, r)
    } else if let Some(r) = name.strip_prefix("Right") {
        (1, r)
    } else {
        return match name {
            "Hips" | "LHipJoint" | "RHipJoint" => Some(part::PELVIS),
            "LowerBack" | "Spine" => Some(part::WAIST),
            "Spine1" => Some(part::CHEST),
            "Neck" => Some(part::NECK),
            "Neck1" => Some(part::NECK1),
            "Head" => Some(part::HEAD),
            "LThumb" => Some(part::HAND),
            "RThumb" => Some(part::HAND + 1),
            _ => None,
        };
    };
    let p = match rest {
        "Shoulder" => part::CLAVICLE,
        "Arm" => part::UPPER_ARM,
        "ForeArm" => part::FOREARM,
        "Hand" | "FingerBase" | "HandFinger1" => part::HAND,
        "UpLeg" => part::THIGH,
        "Leg" => part::SHANK,
        "Foot" | "ToeBase" => part::FOOT,
        _ => return None,
    };
    Some(p + side)
}

/// The leg + trunk length of a body: mean leg (hip -> knee -> ankle) plus
/// pelvis -> neck. [`pose`]'s `scale` is the posed one over the rest one.
pub(crate) fn size(l: &Landmarks) -> f64 {
    let p = &l.p;
    let leg = |s: usize| {
        (p[lm::KNEE + s] - p[lm::HIP + s]).length() + (p[lm::ANKLE + s] - p[lm::KNEE + s]).length()
    };
    0.5 * (leg(0) + leg(1)) + (p[lm::NECK] - p[lm::PELVIS]).length()
}

/// An affine map `x -> m x + t`.
#[derive(Debug, Clone, Copy)]
struct Affine {
    m: DMat3,
    t: DVec3,
}

/// The posed vertices of `mesh` for landmarks `l` (any frame: the result is
/// in the landmarks' frame), the rest mesh first scaled by `scale`.
pub(crate) fn pose(mesh: &MeshBody, l: &Landmarks, scale: f64) -> Vec<Vec3> {
    let parts = part_transforms(&mesh.rest_landmarks, l, scale);
    let bones: Vec<Affine> = mesh
        .bones
        .iter()
        .map(|b| parts[bone_part(&b.name).unwrap_or(part::PELVIS)])
        .collect();
    mesh.rest
        .iter()
        .zip(&mesh.weights)
        .map(|(v, w)| {
            let mut out = DVec3::ZERO;
            for &(b, x) in w {
                let a = &bones[usize::from(b)];
                out += (a.m * *v + a.t) * x;
            }
            out.as_vec3()
        })
        .collect()
}

/// A rotation-and-stretch of one segment: maps rest `a0 -> b0` (with rest
/// reference `r0`) onto posed `a1 -> b1` (reference `r1`); `fallback` is
/// the rotation used when a frame is degenerate. Returns the map (of raw
/// rest coordinates, `scale` applied) and its rotation.
struct Seg {
    a0: DVec3,
    b0: DVec3,
    r0: DVec3,
    a1: DVec3,
    b1: DVec3,
    r1: DVec3,
}

impl Seg {
    fn map(&self, scale: f64, fallback: DMat3) -> (Affine, DMat3) {
        let d0 = (self.b0 - self.a0).normalize_or_zero();
        let len0 = (self.b0 - self.a0).length() * scale;
        let len1 = (self.b1 - self.a1).length();
        let rot = match (
            frame(d0, self.r0),
            frame((self.b1 - self.a1).normalize_or_zero(), self.r1),
        ) {
            (Some(f0), Some(f1)) => f1 * f0.transpose(),
            _ => {
                let d1 = (self.b1 - self.a1).try_normalize();
                match d1 {
                    Some(d1) if d0 != DVec3::ZERO => {
                        DMat3::from_quat(DQuat::from_rotation_arc((fallback * d0).normalize(), d1))
                            * fallback
                    }
                    _ => fallback,
                }
            }
        };
        let s = if len0 > 1e-9 && len1 > 1e-9 {
            (len1 / len0).clamp(STRETCH.0, STRETCH.1)
        } else {
            1.0
        };
        let stretch = DMat3::IDENTITY + (s - 1.0) * outer(d0, d0);
        let m = rot * stretch * scale;
        (
            Affine {
                m,
                t: self.a1 - m * self.a0,
            },
            rot,
        )
    }

    /// As [`Seg::map`] but rigid (only the mesh's `scale`, no stretch) and
    /// anchored at the segment's end: the head, whose centre goes where the
    /// head joint is whatever the neck's length.
    fn map_rigid_at_end(&self, scale: f64, fallback: DMat3) -> Affine {
        let (_, rot) = self.map(scale, fallback);
        let m = rot * scale;
        Affine {
            m,
            t: self.b1 - m * self.b0,
        }
    }
}

fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

/// The orthonormal frame `(d, u, d x u)` with `u` the part of `r` across
/// the unit `d`; `None` when `d` is zero or `r` nearly along it.
fn frame(d: DVec3, r: DVec3) -> Option<DMat3> {
    if d == DVec3::ZERO {
        return None;
    }
    let u = (r - d * r.dot(d)).try_normalize()?;
    if (r.length() < 1e-9) || u.dot(r) < 0.05 * r.length() {
        return None;
    }
    Some(DMat3::from_cols(d, u, d.cross(u)))
}

/// `smoothstep` of `x` between `a` and `b`.
fn smooth(x: f64, a: f64, b: f64) -> f64 {
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// The posed hinge axis of a limb with joints `p0 -> p1 -> p2`, rest
/// hinge `n0` across the rest upper segment `u0`, and `carry` the rotation
/// of its trunk part.
fn hinge(p: [DVec3; 3], u0: DVec3, n0: DVec3, carry: DMat3) -> DVec3 {
    let d1 = (p[1] - p[0]).normalize_or_zero();
    let d2 = (p[2] - p[1]).normalize_or_zero();
    let carried = carry * n0;
    let from_trunk = match ((carry * u0).try_normalize(), d1 == DVec3::ZERO) {
        (Some(c), false) => DQuat::from_rotation_arc(c, d1) * carried,
        _ => carried,
    };
    let bend = d1.angle_between(d2);
    let w = if bend.is_finite() {
        smooth(bend, BEND_FROM, BEND_TO)
    } else {
        0.0
    };
    let plane = d1.cross(d2).normalize_or_zero();
    (from_trunk * (1.0 - w) + plane * w)
        .try_normalize()
        .unwrap_or(from_trunk)
}

/// The transform of every part for rest landmarks `r` (raw, unscaled) and
/// posed landmarks `l`.
fn part_transforms(r: &Landmarks, l: &Landmarks, scale: f64) -> [Affine; part::COUNT] {
    let (q, p) = (&r.p, &l.p);
    let axis = |x: &[DVec3; lm::COUNT], a: usize| (x[a] - x[a + 1]).normalize_or_zero();
    let (hip0, hip1) = (axis(q, lm::HIP), axis(p, lm::HIP));
    let (sh0, sh1) = (axis(q, lm::SHOULDER), axis(p, lm::SHOULDER));
    let seg = |a: usize, b: usize, r0: DVec3, r1: DVec3| Seg {
        a0: q[a],
        b0: q[b],
        r0,
        a1: p[a],
        b1: p[b],
        r1,
    };
    let id = DMat3::IDENTITY;
    let mut out = [Affine {
        m: id,
        t: DVec3::ZERO,
    }; part::COUNT];
    let (pelvis, rp) = seg(lm::PELVIS, lm::CHEST, hip0, hip1).map(scale, id);
    let (waist, _) = seg(lm::PELVIS, lm::CHEST, hip0 + sh0, hip1 + sh1).map(scale, rp);
    let (chest, rc) = seg(lm::CHEST, lm::NECK, sh0, sh1).map(scale, rp);
    let (neck, _) = seg(lm::NECK, lm::HEAD_BASE, sh0, sh1).map(scale, rc);
    let left = |x: &Landmarks| x.head_up.cross(x.head_forward);
    let (neck1, _) = seg(lm::NECK, lm::HEAD_BASE, left(r), left(l)).map(scale, rc);
    let head =
        seg(lm::HEAD_BASE, lm::HEAD, r.head_forward, l.head_forward).map_rigid_at_end(scale, rc);
    out[part::PELVIS] = pelvis;
    out[part::WAIST] = waist;
    out[part::CHEST] = chest;
    out[part::NECK] = neck;
    out[part::NECK1] = neck1;
    out[part::HEAD] = head;
    for s in 0..2 {
        let (clav, _) = seg(lm::NECK, lm::SHOULDER + s, DVec3::Z, rc * DVec3::Z).map(scale, rc);
        out[part::CLAVICLE + s] = clav;
        let arm = [
            lm::SHOULDER + s,
            lm::ELBOW + s,
            lm::WRIST + s,
            lm::HAND_TIP + s,
        ];
        let bend0 = (q[arm[1]] - q[arm[0]]).cross(q[arm[2]] - q[arm[1]]);
        let [ua, fa, hand] = limb(r, l, arm, bend0.normalize_or_zero(), rc, scale);
        out[part::UPPER_ARM + s] = ua;
        out[part::FOREARM + s] = fa;
        out[part::HAND + s] = hand;
        let leg = [lm::HIP + s, lm::KNEE + s, lm::ANKLE + s, lm::TOE + s];
        let [th, sk, ft] = limb(r, l, leg, DVec3::X, rp, scale);
        out[part::THIGH + s] = th;
        out[part::SHANK + s] = sk;
        out[part::FOOT + s] = ft;
    }
    out
}

/// The three parts of a limb with landmarks `j` (shoulder, elbow, wrist,
/// hand tip; or hip, knee, ankle, toe): each segment framed by the limb's
/// hinge axis, rest `n0`, posed from [`hinge`] with the trunk rotation
/// `carry`; each part's fallback rotation is its parent's.
fn limb(
    r: &Landmarks,
    l: &Landmarks,
    j: [usize; 4],
    n0: DVec3,
    carry: DMat3,
    scale: f64,
) -> [Affine; 3] {
    let (q, p) = (&r.p, &l.p);
    let upper0 = (q[j[1]] - q[j[0]]).normalize_or_zero();
    let n1 = hinge([p[j[0]], p[j[1]], p[j[2]]], upper0, n0, carry);
    let seg = |a: usize, b: usize| Seg {
        a0: q[a],
        b0: q[b],
        r0: n0,
        a1: p[a],
        b1: p[b],
        r1: n1,
    };
    let (upper, ru) = seg(j[0], j[1]).map(scale, carry);
    let (middle, rm) = seg(j[1], j[2]).map(scale, ru);
    let (end, _) = seg(j[2], j[3]).map(scale, rm);
    [upper, middle, end]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_mesh;
    use crate::{Bvh, JointMotion, EXAMPLE_BVH};

    /// How many posed triangles the ray from `o` along `d` crosses
    /// (Möller and Trumbore 1997).
    fn crossings(v: &[Vec3], tris: &[[u32; 3]], o: Vec3, d: Vec3) -> usize {
        let crosses = |t: &[u32; 3]| {
            let [a, b, c] = t.map(|i| v[i as usize]);
            let (e1, e2) = (b - a, c - a);
            let p = d.cross(e2);
            let det = e1.dot(p);
            if det.abs() < 1e-12 {
                return false;
            }
            let s = o - a;
            let (u, q) = (s.dot(p) / det, s.cross(e1));
            let w = d.dot(q) / det;
            u >= 0.0 && w >= 0.0 && u + w <= 1.0 && e2.dot(q) / det > 0.0
        };
        tris.iter().filter(|t| crosses(t)).count()
    }

    /// Every joint of `l` is inside the posed mesh (an odd number of
    /// crossings along at least four of six oblique rays: the surface is
    /// closed but for small openings) or within 6 cm of one of its vertices (a
    /// Kinect shoulder centre lies up to 5 cm out of the neck's base).
    fn joints_in_mesh(mesh: &MeshBody, l: &Landmarks, what: &str) {
        let v = pose(mesh, l, size(l) / size(&mesh.rest_landmarks));
        assert!(v.iter().all(|p| p.is_finite()), "{what}");
        let dirs = [
            Vec3::new(1.0, 0.13, 0.07),
            Vec3::new(-1.0, 0.11, -0.05),
            Vec3::new(0.09, 1.0, 0.12),
            Vec3::new(-0.1, -1.0, 0.08),
            Vec3::new(0.06, 0.1, 1.0),
            Vec3::new(-0.07, 0.05, -1.0),
        ];
        for (j, p) in l.joints().joints.iter().enumerate() {
            let p = p.unwrap();
            let odd = dirs
                .iter()
                .filter(|d| crossings(&v, &mesh.triangles, p, d.normalize()) % 2 == 1)
                .count();
            let near = v.iter().map(|q| (*q - p).length()).fold(f32::MAX, f32::min);
            assert!(
                odd >= 4 || near < 0.06,
                "{what}: joint {j} at {p} outside ({odd} of 6 odd), {near} m from a vertex"
            );
        }
    }

    #[test]
    fn the_rest_landmarks_give_the_rest_mesh() {
        let Some(m) = test_mesh() else { return };
        let v = pose(&m, &m.rest_landmarks, 1.0);
        for (a, b) in v.iter().zip(&m.rest) {
            assert!((*a - b.as_vec3()).length() < 1e-5, "{a} {b}");
        }
    }

    #[test]
    fn posing_commutes_with_a_rigid_motion() {
        let Some(m) = test_mesh() else { return };
        let bvh = Bvh::parse(EXAMPLE_BVH).unwrap();
        let l = bvh.landmarks(2).unwrap();
        let r = DQuat::from_euler(glam::EulerRot::YXZ, 0.7, -0.3, 0.2);
        let t = DVec3::new(0.4, -1.0, 3.0);
        let moved = l.map(|p| r * p + t, |d| r * d);
        let s = size(&l) / size(&m.rest_landmarks);
        let (a, b) = (pose(&m, &l, s), pose(&m, &moved, s));
        for (p, q) in a.iter().zip(&b) {
            let p = (r * p.as_dvec3() + t).as_vec3();
            assert!((p - *q).length() < 1e-4, "{p} {q}");
        }
    }

    #[test]
    fn the_joints_lie_inside_the_posed_mesh() {
        let Some(m) = test_mesh() else { return };
        let bvh = Bvh::parse(EXAMPLE_BVH).unwrap();
        for i in 0..bvh.frame_count() {
            joints_in_mesh(&m, &bvh.landmarks(i).unwrap(), &format!("BVH frame {i}"));
        }
        let t = crate::tpose::t_pose(&bvh.landmarks(2).unwrap(), 0.0).unwrap();
        joints_in_mesh(&m, &t, "T-pose");
        // recorded Kinect skeletons: other proportions, bent arms
        let dir = m.dir().join("..");
        for f in [
            "msr-action3d/a04_s01_e01_skeleton3D.txt",
            "utkinect/joints_s01_e01.txt",
        ] {
            let Ok(motion) = JointMotion::load(&dir.join(f)) else {
                eprintln!("NOTICE: no {f}; that pose not tested");
                continue;
            };
            for i in (0..motion.frame_count()).step_by(motion.frame_count() / 4 + 1) {
                joints_in_mesh(&m, motion.landmarks(i).unwrap(), &format!("{f} frame {i}"));
            }
        }
    }
}
