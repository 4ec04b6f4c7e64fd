//! The posed body surface: capsules along the bones.

use glam::{DVec3, Vec3};

use super::mapping::{lm, Landmarks};
use crate::Error;

/// Lateral distance of each trunk capsule's axis from the spine, metres.
pub(crate) const TRUNK_HALF_SPACING: f64 = 0.055;
/// Number of capsules of the body.
pub(crate) const CAPSULE_COUNT: usize = 20;

const R_TRUNK: f64 = 0.100;
const R_SHOULDERS: f64 = 0.050;
const R_PELVIS: f64 = 0.090;
const R_NECK: f64 = 0.055;
const R_HEAD: f64 = 0.085;
const R_UPPER_ARM: f64 = 0.045;
const R_FOREARM: f64 = 0.037;
const R_HAND: f64 = 0.035;
const R_THIGH: f64 = 0.075;
const R_SHANK: f64 = 0.052;
const R_FOOT: f64 = 0.040;
/// The top of the trunk capsules' axes below the shoulder line, metres.
const TRUNK_TOP_BELOW_SHOULDERS: f64 = 0.06;
/// Half length of the head capsule along the head's up axis, metres.
const HEAD_HALF_LENGTH: f64 = 0.03;
/// Forward shift of the head capsule from the head centre, metres.
const HEAD_FORWARD: f64 = 0.01;
/// Extension of the foot capsule behind the ankle (the heel), metres.
const HEEL: f64 = 0.03;

/// The size of the rendered body relative to the BVH skeleton.
///
/// The body is the union of the 20 capsules below (a capsule: the points
/// within a radius of a segment), whose radii (for [`BodyShape::default`])
/// approximate an adult of the CMU rig's size (1.87 m)
/// from anthropometric breadths and girths (Winter, *Biomechanics and Motor
/// Control of Human Movement*, 4th ed., 2009, ch. 4; ANSUR II 2012 means).
///
/// | part | segment | radius (m) |
/// |---|---|---|
/// | trunk, 2 per side | pelvis → chest → 6 cm below the shoulder line, each 5.5 cm to its side | 0.100 |
/// | shoulder girdle | left shoulder → right shoulder | 0.050 |
/// | pelvis | left hip → right hip | 0.090 |
/// | neck | neck base → skull base | 0.055 |
/// | head | head centre ± 3 cm along the head's up axis, 1 cm forward | 0.085 |
/// | upper arm | shoulder → elbow | 0.045 |
/// | forearm | elbow → wrist | 0.037 |
/// | hand | wrist → middle-finger knuckles | 0.035 |
/// | thigh | hip → knee | 0.075 |
/// | shank | knee → ankle | 0.052 |
/// | foot | 3 cm behind the ankle → ball of the foot | 0.040 |
///
/// With `girth_scale = 1` the trunk is 0.31 m wide and 0.20 m deep, the hips
/// 0.37 m wide and the shoulders (deltoids) 0.47 m. `height_scale` scales
/// the skeleton, its motion and the radii; `girth_scale` the radii only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyShape {
    /// Uniform scale of the skeleton and its motion (bone lengths, stride and
    /// capsule radii); 1.0 is the BVH rig's own size. Valid: 0.5 to 1.5.
    pub height_scale: f32,
    /// Extra scale of the capsule radii only (a heavier or slimmer body).
    /// Valid: 0.5 to 2.0.
    pub girth_scale: f32,
}

impl Default for BodyShape {
    /// The rig's own size and the documented radii.
    fn default() -> Self {
        BodyShape {
            height_scale: 1.0,
            girth_scale: 1.0,
        }
    }
}

impl BodyShape {
    /// Checks both scales are finite and in range.
    pub fn validate(&self) -> Result<(), Error> {
        check_range("body.height_scale", self.height_scale, 0.5, 1.5)?;
        check_range("body.girth_scale", self.girth_scale, 0.5, 2.0)
    }
}

/// `Err(InvalidParameter)` unless `lo <= v <= hi` (NaN fails).
pub(crate) fn check_range(name: &'static str, v: f32, lo: f32, hi: f32) -> Result<(), Error> {
    if v >= lo && v <= hi {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name,
            reason: format!("must be in [{lo}, {hi}], got {v}"),
        })
    }
}

/// A capsule: the points within `r` of the segment `a`–`b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Capsule {
    pub(crate) a: DVec3,
    pub(crate) b: DVec3,
    pub(crate) r: f64,
}

impl Capsule {
    /// The capsule with both ends mapped by the rigid motion `f`.
    pub(crate) fn map(&self, f: impl Fn(DVec3) -> DVec3) -> CapsuleF {
        let v = |d: DVec3| Vec3::new(d.x as f32, d.y as f32, d.z as f32);
        CapsuleF {
            a: v(f(self.a)),
            b: v(f(self.b)),
            r: self.r as f32,
        }
    }

    /// The lowest y of the capsule's surface.
    pub(crate) fn lowest_y(&self) -> f64 {
        self.a.y.min(self.b.y) - self.r
    }
}

/// A capsule in the camera frame, `f32` for rendering.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CapsuleF {
    pub(crate) a: Vec3,
    pub(crate) b: Vec3,
    pub(crate) r: f32,
}

/// The body's capsules for a posed set of landmarks; radii multiplied by
/// `radius_scale`.
pub(crate) fn capsules(l: &Landmarks, radius_scale: f64) -> [Capsule; CAPSULE_COUNT] {
    let p = &l.p;
    let k = radius_scale;
    let cap = |a: DVec3, b: DVec3, r: f64| Capsule { a, b, r: r * k };
    let lateral = |left: usize, right: usize, fallback: DVec3| {
        (p[left] - p[right]).try_normalize().unwrap_or(fallback)
    };
    let hip_axis = lateral(lm::HIP, lm::HIP + 1, DVec3::X);
    let shoulder_axis = lateral(lm::SHOULDER, lm::SHOULDER + 1, hip_axis);
    let chest_axis = (hip_axis + shoulder_axis)
        .try_normalize()
        .unwrap_or(shoulder_axis);
    let center_shoulder = (p[lm::SHOULDER] + p[lm::SHOULDER + 1]) * 0.5;
    let trunk_up = (p[lm::NECK] - p[lm::PELVIS])
        .try_normalize()
        .unwrap_or(DVec3::Y);
    let trunk_top = center_shoulder - trunk_up * TRUNK_TOP_BELOW_SHOULDERS * k;
    let w = TRUNK_HALF_SPACING * k;
    let head_axis = l.head_up * HEAD_HALF_LENGTH * k;
    let head_mid = p[lm::HEAD] + l.head_forward * HEAD_FORWARD * k;
    let mut out = [cap(DVec3::ZERO, DVec3::ZERO, 0.0); CAPSULE_COUNT];
    let mut n = 0;
    let mut push = |c: Capsule| {
        out[n] = c;
        n += 1;
    };
    for s in [1.0, -1.0] {
        let pelvis = p[lm::PELVIS] + hip_axis * (s * w);
        let chest = p[lm::CHEST] + chest_axis * (s * w);
        let top = trunk_top + shoulder_axis * (s * w);
        push(cap(pelvis, chest, R_TRUNK));
        push(cap(chest, top, R_TRUNK));
    }
    push(cap(p[lm::SHOULDER], p[lm::SHOULDER + 1], R_SHOULDERS));
    push(cap(p[lm::HIP], p[lm::HIP + 1], R_PELVIS));
    push(cap(p[lm::NECK], p[lm::HEAD_BASE], R_NECK));
    push(cap(head_mid - head_axis, head_mid + head_axis, R_HEAD));
    for s in 0..2 {
        push(cap(p[lm::SHOULDER + s], p[lm::ELBOW + s], R_UPPER_ARM));
        push(cap(p[lm::ELBOW + s], p[lm::WRIST + s], R_FOREARM));
        push(cap(p[lm::WRIST + s], p[lm::HAND_TIP + s], R_HAND));
        push(cap(p[lm::HIP + s], p[lm::KNEE + s], R_THIGH));
        push(cap(p[lm::KNEE + s], p[lm::ANKLE + s], R_SHANK));
        let foot = (p[lm::TOE + s] - p[lm::ANKLE + s])
            .try_normalize()
            .unwrap_or(DVec3::ZERO);
        push(cap(
            p[lm::ANKLE + s] - foot * HEEL * k,
            p[lm::TOE + s],
            R_FOOT,
        ));
    }
    debug_assert_eq!(n, CAPSULE_COUNT);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_are_validated() {
        assert!(BodyShape::default().validate().is_ok());
        for (h, g) in [
            (0.4, 1.0),
            (1.6, 1.0),
            (1.0, 0.3),
            (1.0, 2.5),
            (f32::NAN, 1.0),
        ] {
            let b = BodyShape {
                height_scale: h,
                girth_scale: g,
            };
            assert!(
                matches!(b.validate(), Err(Error::InvalidParameter { .. })),
                "{b:?}"
            );
        }
    }
}
