//! Synthetic fall motions written as BVH text: a CMU frame tipped over about
//! the feet.
//!
//! The motion keeps one CMU frame's pose (every joint's channels) and only
//! rewrites the root: a world rotation `Q(t)` about a horizontal axis
//! through a pivot under the ankles, `T' = p + Q (T - p)` for the root's
//! translation `T` and `R' = Q R` for its rotation, so the whole body turns
//! rigidly about the pivot like a plank (an inverted pendulum, the usual
//! model of a fall from standing: Hsiao & Robinovitch 1998, "Common
//! protective movements govern unexpected falls from standing height",
//! J. Biomechanics 31). The angle goes from 0 to 90 degrees; a fall
//! accelerates from rest (`theta = 90 s^2`), a slow lying-down eases in and
//! out (`theta = 90 (3 s^2 - 2 s^3)`).

use std::error::Error;

use glam::{DMat3, DQuat, DVec3, EulerRot};
use posture::Joint;
use posture_synth::Bvh;

/// How the angle of a tip-over grows with the phase `s` in `[0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Profile {
    /// From rest, accelerating until the impact: `s^2`.
    Fall,
    /// Easing in and out, as when lying down on purpose: `3 s^2 - 2 s^3`.
    Controlled,
}

impl Profile {
    fn at(self, s: f64) -> f64 {
        let s = s.clamp(0.0, 1.0);
        match self {
            Profile::Fall => s * s,
            Profile::Controlled => s * s * (3.0 - 2.0 * s),
        }
    }
}

/// A tip-over of one CMU frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tip {
    /// CMU clip holding the pose (`002_06`).
    pub clip: &'static str,
    /// Its BVH frame.
    pub frame: usize,
    /// Direction of the fall, degrees from the subject's forward direction,
    /// positive towards the subject's left (as [`posture_synth::CameraPlacement`]'s yaw).
    pub direction_deg: f64,
    /// Time from the start of the tip-over to lying flat, seconds.
    pub duration_s: f64,
    /// The angle's profile.
    pub profile: Profile,
    /// Time standing still before it, seconds.
    pub stand_s: f64,
    /// Time lying still after it, seconds.
    pub lie_s: f64,
}

/// Frame rate of the generated motions.
pub const FPS: f64 = 30.0;

/// A BVH file split into its hierarchy and its frames of channel values.
#[derive(Debug, Clone)]
pub struct BvhText {
    hierarchy: String,
    root_offset: DVec3,
    position: [usize; 3],
    rotation: [(usize, DVec3); 3],
    order: EulerRot,
    frames: Vec<Vec<f64>>,
}

impl BvhText {
    /// Splits BVH text; the root's first `CHANNELS` line must hold the three
    /// position and three rotation channels.
    pub fn parse(text: &str) -> Result<BvhText, Box<dyn Error>> {
        let motion = text.find("\nMOTION").ok_or("no MOTION section")?;
        let hierarchy = text[..motion + 1].to_owned();
        let mut lines = hierarchy.lines().map(str::trim);
        let offset = lines
            .find(|l| l.starts_with("OFFSET"))
            .ok_or("no root OFFSET")?;
        let o: Vec<f64> = numbers(&offset["OFFSET".len()..])?;
        let channels = lines
            .find(|l| l.starts_with("CHANNELS"))
            .ok_or("no root CHANNELS")?;
        let names: Vec<&str> = channels.split_whitespace().skip(2).collect();
        let mut position = [usize::MAX; 3];
        let mut rotation = Vec::new();
        for (i, n) in names.iter().enumerate() {
            match n.to_ascii_lowercase().as_str() {
                "xposition" => position[0] = i,
                "yposition" => position[1] = i,
                "zposition" => position[2] = i,
                "xrotation" => rotation.push((i, DVec3::X)),
                "yrotation" => rotation.push((i, DVec3::Y)),
                "zrotation" => rotation.push((i, DVec3::Z)),
                other => return Err(format!("unknown channel {other}").into()),
            }
        }
        if position.contains(&usize::MAX) || rotation.len() != 3 {
            return Err("the root needs 3 position and 3 rotation channels".into());
        }
        let rotation = [rotation[0], rotation[1], rotation[2]];
        let letter = |a: DVec3| {
            if a == DVec3::X {
                'X'
            } else if a == DVec3::Y {
                'Y'
            } else {
                'Z'
            }
        };
        let order = match rotation.map(|r| letter(r.1)) {
            ['X', 'Y', 'Z'] => EulerRot::XYZ,
            ['X', 'Z', 'Y'] => EulerRot::XZY,
            ['Y', 'X', 'Z'] => EulerRot::YXZ,
            ['Y', 'Z', 'X'] => EulerRot::YZX,
            ['Z', 'X', 'Y'] => EulerRot::ZXY,
            ['Z', 'Y', 'X'] => EulerRot::ZYX,
            other => return Err(format!("rotation order {other:?} repeats an axis").into()),
        };
        let rest = &text[motion + 1..];
        let start = rest.find("Frame Time:").ok_or("no Frame Time")?;
        let frames = rest[start..]
            .lines()
            .skip(1)
            .filter(|l| !l.trim().is_empty())
            .map(numbers)
            .collect::<Result<Vec<_>, _>>()?;
        Ok(BvhText {
            hierarchy,
            root_offset: DVec3::new(o[0], o[1], o[2]),
            position,
            rotation,
            order,
            frames,
        })
    }

    /// The root's rotation in frame values `v`: the channels' rotations
    /// multiplied in the order listed.
    fn root_rotation(&self, v: &[f64]) -> DMat3 {
        self.rotation.iter().fold(DMat3::IDENTITY, |m, &(i, axis)| {
            m * DMat3::from_axis_angle(axis, v[i].to_radians())
        })
    }

    /// Writes rotation `r` into the root's channels of `v`.
    fn set_root_rotation(&self, v: &mut [f64], r: DMat3) -> Result<(), Box<dyn Error>> {
        let (a, b, c) = DQuat::from_mat3(&r).to_euler(self.order);
        for (&(i, _), angle) in self.rotation.iter().zip([a, b, c]) {
            v[i] = angle.to_degrees();
        }
        let back = self.root_rotation(v);
        let err = (back - r)
            .to_cols_array()
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()));
        if err > 1e-9 {
            return Err(format!("Euler decomposition is off by {err}").into());
        }
        Ok(())
    }

    /// BVH text of `frames` (channel values) at [`FPS`].
    fn write(&self, frames: &[Vec<f64>]) -> String {
        let mut s = self.hierarchy.clone();
        s.push_str(&format!(
            "MOTION\nFrames: {}\nFrame Time: {:.6}\n",
            frames.len(),
            1.0 / FPS
        ));
        for f in frames {
            let line: Vec<String> = f.iter().map(|x| format!("{x:.5}")).collect();
            s.push_str(&line.join(" "));
            s.push('\n');
        }
        s
    }
}

fn numbers(s: &str) -> Result<Vec<f64>, Box<dyn Error>> {
    Ok(s.split_whitespace()
        .map(str::parse)
        .collect::<Result<Vec<f64>, _>>()?)
}

/// The BVH text of `tip.frame` of the clip held still for `tip.stand_s`.
pub fn hold(text: &BvhText, tip: &Tip) -> Result<String, Box<dyn Error>> {
    let base = text
        .frames
        .get(tip.frame)
        .ok_or_else(|| format!("{} has no frame {}", tip.clip, tip.frame))?;
    let n = ((tip.stand_s * FPS).round() as usize).max(2);
    Ok(text.write(&vec![base.clone(); n]))
}

/// The BVH text of a tip-over of `tip.frame` of the clip (`text` its file,
/// `bvh` the same parsed), with the lying body raised by `lift` metres at
/// the end (the raise grows with the angle), and the output frame (0-based
/// in the motion) at which the tip-over starts.
pub fn tip_over(
    text: &BvhText,
    bvh: &Bvh,
    tip: &Tip,
    lift: f64,
) -> Result<(String, usize), Box<dyn Error>> {
    let base = text
        .frames
        .get(tip.frame)
        .ok_or_else(|| format!("{} has no frame {}", tip.clip, tip.frame))?;
    let j = bvh.world_joints(tip.frame)?;
    let get = |joint: Joint| -> Result<DVec3, Box<dyn Error>> {
        let p = j
            .get(joint)
            .ok_or_else(|| format!("no {joint} in {}", tip.clip))?;
        Ok(DVec3::new(f64::from(p.x), f64::from(p.y), f64::from(p.z)))
    };
    let units = bvh.metres_per_unit();
    let hips = get(Joint::LeftHip)? - get(Joint::RightHip)?;
    let forward = DVec3::new(hips.x, 0.0, hips.z).normalize().cross(DVec3::Y);
    let dir = DMat3::from_rotation_y(tip.direction_deg.to_radians()) * forward;
    let axis = DVec3::Y.cross(dir).normalize();
    let (lf, rf) = (get(Joint::LeftFoot)?, get(Joint::RightFoot)?);
    // under the ankles, about at the sole
    let pivot = DVec3::new(
        (lf.x + rf.x) / 2.0,
        lf.y.min(rf.y) - 0.08,
        (lf.z + rf.z) / 2.0,
    ) / units;
    let p = text.position;
    let t0 = DVec3::new(base[p[0]], base[p[1]], base[p[2]]) + text.root_offset;
    let r0 = text.root_rotation(base);
    let stand = (tip.stand_s * FPS).round() as usize;
    let moving = (tip.duration_s * FPS).round().max(1.0) as usize;
    let lie = (tip.lie_s * FPS).round() as usize;
    let mut frames = Vec::with_capacity(stand + moving + lie + 1);
    for i in 0..=stand + moving + lie {
        let s = (i.saturating_sub(stand)) as f64 / moving as f64;
        let progress = tip.profile.at(s);
        let q = DMat3::from_axis_angle(axis, progress * std::f64::consts::FRAC_PI_2);
        let t = pivot + q * (t0 - pivot) + DVec3::Y * (progress * lift / units);
        let mut v = base.clone();
        let pos = t - text.root_offset;
        for (k, &idx) in p.iter().enumerate() {
            v[idx] = pos[k];
        }
        text.set_root_rotation(&mut v, q * r0)?;
        frames.push(v);
    }
    Ok((text.write(&frames), stand))
}
