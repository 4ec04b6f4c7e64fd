//! A T-pose built from a posed body, and blending between two poses.
//!
//! The tracker's initial step needs the person in a T-pose (arms straight out
//! sideways, legs straight down). Most CMU clips do not start with one, so
//! the renderer builds it from the first frame of motion: the same bone
//! lengths, the trunk upright with its own shape, arms along the body's
//! left-right axis, legs vertical, feet forward. [`blend`] then moves the
//! body from the T-pose into the motion along the landmark tree: the root
//! moves linearly and every bone turns by spherical linear interpolation
//! (Shoemake, "Animating rotation with quaternion curves", SIGGRAPH 1985), so
//! bone lengths stay constant throughout.

use glam::{DMat3, DQuat, DVec3};

use super::mapping::{lm, Landmarks};

/// Downward pitch of the foot (ankle to ball) in the T-pose, degrees: the ball
/// of the foot about 5 cm below the ankle over 13 cm.
const FOOT_PITCH_DEG: f64 = 20.0;

/// The body's forward, left and up axes: up is world +Y, left the horizontal
/// part of the hip line, forward `left x up`. `None` when the hip line is
/// vertical.
pub(crate) fn facing(pose: &Landmarks) -> Option<(DVec3, DVec3, DVec3)> {
    let hips = pose.p[lm::HIP] - pose.p[lm::HIP + 1];
    let left = DVec3::new(hips.x, 0.0, hips.z).try_normalize()?;
    let up = DVec3::Y;
    Some((left.cross(up), left, up))
}

/// The trunk's own forward, left and up axes in a posed frame: up from the
/// pelvis to the neck, left the hip line made perpendicular to it.
fn trunk_axes(pose: &Landmarks) -> Option<DMat3> {
    let up = (pose.p[lm::NECK] - pose.p[lm::PELVIS]).try_normalize()?;
    let hips = pose.p[lm::HIP] - pose.p[lm::HIP + 1];
    let left = (hips - up * hips.dot(up)).try_normalize()?;
    Some(DMat3::from_cols(left.cross(up), left, up))
}

/// A T-pose with the bone lengths of `pose`, standing where `pose` stands
/// (same pelvis x and z), facing its horizontal facing direction, with its
/// lowest foot landmark at height `foot_y`. `None` for a degenerate pose.
pub(crate) fn t_pose(pose: &Landmarks, foot_y: f64) -> Option<Landmarks> {
    let (forward, left, up) = facing(pose)?;
    let trunk = trunk_axes(pose)?;
    // rotation taking the trunk's axes to the upright body axes
    let upright = DMat3::from_cols(forward, left, up) * trunk.transpose();
    let pitch = FOOT_PITCH_DEG.to_radians();
    let foot_dir = forward * pitch.cos() - up * pitch.sin();
    let mut out = [DVec3::ZERO; lm::COUNT];
    out[lm::PELVIS] = pose.p[lm::PELVIS];
    for i in 1..lm::COUNT {
        let parent = lm::PARENT[i];
        let bone = pose.p[i] - pose.p[parent];
        let length = bone.length();
        let dir = if (lm::ELBOW..lm::HIP).contains(&i) {
            // arms straight out sideways; even indices are the left side
            if i % 2 == 0 {
                left
            } else {
                -left
            }
        } else if (lm::KNEE..lm::TOE).contains(&i) {
            -up
        } else if i >= lm::TOE {
            foot_dir
        } else {
            // the trunk, head, shoulders and hips keep their shape, upright
            upright * bone / length.max(1e-12)
        };
        out[i] = out[parent] + dir * length;
    }
    let lowest = (lm::ANKLE..lm::COUNT)
        .map(|i| out[i].y)
        .fold(f64::INFINITY, f64::min);
    let lift = DVec3::new(0.0, foot_y - lowest, 0.0);
    for p in &mut out {
        *p += lift;
    }
    Some(Landmarks {
        p: out,
        head_up: upright * pose.head_up,
        head_forward: upright * pose.head_forward,
    })
}

/// Turns unit vector `a` towards unit vector `b` by the fraction `t` of the
/// angle between them (spherical linear interpolation).
fn slerp_dir(a: DVec3, b: DVec3, t: f64) -> DVec3 {
    let q = DQuat::from_rotation_arc(a, b);
    DQuat::IDENTITY.slerp(q, t) * a
}

/// The pose a fraction `t` in `[0, 1]` of the way from `a` to `b`: the pelvis
/// linearly, every bone's direction by slerp and its length linearly.
pub(crate) fn blend(a: &Landmarks, b: &Landmarks, t: f64) -> Landmarks {
    let t = t.clamp(0.0, 1.0);
    let mut out = [DVec3::ZERO; lm::COUNT];
    out[lm::PELVIS] = a.p[lm::PELVIS].lerp(b.p[lm::PELVIS], t);
    for i in 1..lm::COUNT {
        let parent = lm::PARENT[i];
        let va = a.p[i] - a.p[parent];
        let vb = b.p[i] - b.p[parent];
        let (la, lb) = (va.length(), vb.length());
        let dir = match (va.try_normalize(), vb.try_normalize()) {
            (Some(da), Some(db)) => slerp_dir(da, db, t),
            (Some(d), None) | (None, Some(d)) => d,
            (None, None) => DVec3::ZERO,
        };
        out[i] = out[parent] + dir * (la + (lb - la) * t);
    }
    Landmarks {
        p: out,
        head_up: slerp_dir(a.head_up, b.head_up, t),
        head_forward: slerp_dir(a.head_forward, b.head_forward, t),
    }
}

/// The smoothstep ease `3t^2 - 2t^3`: zero speed at both ends of a blend.
pub(crate) fn ease(t: f64) -> f64 {
    let t = t.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A standing pose with arms hanging, facing +z, left at +x.
    pub(crate) fn standing() -> Landmarks {
        let mut p = [DVec3::ZERO; lm::COUNT];
        let v = DVec3::new;
        p[lm::PELVIS] = v(0.0, 1.0, 0.0);
        p[lm::WAIST] = v(0.0, 1.1, 0.0);
        p[lm::CHEST] = v(0.0, 1.3, 0.0);
        p[lm::NECK] = v(0.0, 1.5, 0.0);
        p[lm::HEAD_BASE] = v(0.0, 1.6, 0.0);
        p[lm::HEAD] = v(0.0, 1.7, 0.0);
        for (s, x) in [(0, 1.0), (1, -1.0)] {
            p[lm::SHOULDER + s] = v(0.18 * x, 1.5, 0.0);
            p[lm::ELBOW + s] = v(0.2 * x, 1.22, 0.0);
            p[lm::WRIST + s] = v(0.2 * x, 0.97, 0.0);
            p[lm::HAND_TIP + s] = v(0.2 * x, 0.87, 0.0);
            p[lm::HIP + s] = v(0.1 * x, 0.98, 0.0);
            p[lm::KNEE + s] = v(0.1 * x, 0.55, 0.05);
            p[lm::ANKLE + s] = v(0.1 * x, 0.08, 0.0);
            p[lm::TOE + s] = v(0.1 * x, 0.02, 0.13);
        }
        Landmarks {
            p,
            head_up: DVec3::Y,
            head_forward: DVec3::Z,
        }
    }

    fn lengths(l: &Landmarks) -> Vec<f64> {
        (1..lm::COUNT)
            .map(|i| (l.p[i] - l.p[lm::PARENT[i]]).length())
            .collect()
    }

    #[test]
    fn t_pose_keeps_lengths_and_spreads_the_arms() {
        let s = standing();
        let (forward, left, _) = facing(&s).unwrap();
        assert!((forward - DVec3::Z).length() < 1e-12 && (left - DVec3::X).length() < 1e-12);
        let t = t_pose(&s, 0.02).unwrap();
        for (a, b) in lengths(&s).iter().zip(lengths(&t)) {
            assert!((a - b).abs() < 1e-9);
        }
        // arms out sideways at shoulder height, left hand at +x
        assert!(t.p[lm::WRIST].x > 0.6 && t.p[lm::WRIST + 1].x < -0.6);
        assert!((t.p[lm::WRIST].y - t.p[lm::SHOULDER].y).abs() < 1e-9);
        // the lowest foot point stands at the requested height; legs vertical
        let lowest = (lm::ANKLE..lm::COUNT)
            .map(|i| t.p[i].y)
            .fold(f64::INFINITY, f64::min);
        assert!((lowest - 0.02).abs() < 1e-9);
        assert!((t.p[lm::ANKLE].x - t.p[lm::HIP].x).abs() < 1e-9);
    }

    #[test]
    fn blend_runs_from_one_pose_to_the_other_keeping_lengths() {
        let s = standing();
        let t = t_pose(&s, 0.02).unwrap();
        let at = |x: f64| blend(&t, &s, x);
        for i in 0..lm::COUNT {
            assert!((at(0.0).p[i] - t.p[i]).length() < 1e-9);
            assert!((at(1.0).p[i] - s.p[i]).length() < 1e-9);
        }
        let mid = at(0.5);
        for (a, b) in lengths(&s).iter().zip(lengths(&mid)) {
            assert!((a - b).abs() < 1e-9);
        }
        // halfway, the arm is about 45 degrees down from horizontal
        let arm = (mid.p[lm::WRIST] - mid.p[lm::SHOULDER]).normalize();
        assert!(
            (arm.y + std::f64::consts::FRAC_1_SQRT_2).abs() < 0.1,
            "{arm:?}"
        );
        assert!(ease(0.0) == 0.0 && ease(1.0) == 1.0 && (ease(0.5) - 0.5).abs() < 1e-12);
    }
}
