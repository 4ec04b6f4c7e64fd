//! The hips' height in the initial step, from where the legs part. A
//! standing T-pose cannot show where along the straight trunk-and-leg line
//! the hip joints lie (the initial step scales torso, thigh and shank
//! together), but a person standing with the feet apart shows a gap
//! between the legs: below the hips, the body's midline leaves the
//! silhouette. The model's own pelvis reaches [`PELVIS_RADIUS`] of the
//! height below its hip joints there, so hip joints lower than the parting
//! plus that drop contradict the picture. Such hips are raised to it: the
//! torso is shortened and the thighs lengthened by the same distance, the
//! shoulders, knees and feet kept where they were.
//!
//! Legs that touch (close hips, thick thighs) or overlap in the view (the
//! person side-on) part lower or not at all; the measurement is then a
//! bound that the hips already meet, or none, and changes nothing. Sources
//! differ most exactly here: a Kinect's hip joints sit some 10 cm higher on
//! the trunk than a motion-capture rig's (see [`super::lengths`]).

use glam::Vec3;

use super::layout::{Full, ROOT, SCALES};
use super::lengths::SCALE_RANGE;
use super::search::Searcher;
use super::size::BodySize;
use crate::anthropometry::PELVIS_RADIUS;
use crate::fitness::Silhouette;
use crate::Joint;

/// Distance between the samples along the midline, metres.
const STEP: f32 = 0.01;

/// How far above the fitted hips (share of the height) the scan starts:
/// the hips may be fitted well below the parting.
const ABOVE: f32 = 0.12;

/// How far below the fitted hips (share of the height) the scan ends.
const BELOW: f32 = 0.2;

/// Samples after the parting that are looked at, and the share of them
/// that must be outside the silhouette: a gap between the legs, not a hole
/// of missing depth readings.
const GAP_SAMPLES: usize = 8;
const GAP_SHARE: f32 = 0.75;

/// Most the hips are raised, as a share of the height.
const MOST_RAISE: f32 = 0.08;

/// Length slots of the torso (l5) and the thigh (l7).
pub(super) const TORSO: usize = 4;
pub(super) const THIGH: usize = 6;

/// Where the midline from `from` to `to` first leaves the silhouette for a
/// gap (see [`GAP_SHARE`]): the distance from `from`, metres. `None` when
/// the start is not on the person, the line leaves the view, or no gap is
/// found.
fn parting(sil: &Silhouette, from: Vec3, to: Vec3) -> Option<f32> {
    let length = from.distance(to);
    let dir = (to - from).normalize_or_zero();
    let n = (length / STEP) as usize;
    if n < GAP_SAMPLES || dir == Vec3::ZERO {
        return None;
    }
    let out: Vec<bool> = (0..=n)
        .map(|k| sil.covers(from + dir * (k as f32 * STEP)).map(|c| !c))
        .collect::<Option<_>>()?;
    if out[0] {
        return None;
    }
    let need = (GAP_SHARE * GAP_SAMPLES as f32).ceil() as usize;
    (1..out.len().saturating_sub(GAP_SAMPLES))
        .find(|&k| out[k] && out[k..k + GAP_SAMPLES].iter().filter(|&&o| o).count() >= need)
        .map(|k| k as f32 * STEP)
}

impl Searcher<'_> {
    /// `full` (a straight standing fit of the initial step: its T-pose,
    /// or its standing start) with its hips raised to
    /// where the legs part in the silhouette, when they sit below it (see
    /// the module docs); otherwise `full` unchanged.
    pub fn hips_to_parting(&self, size: &BodySize, full: &Full) -> Full {
        let body = &self.engine.body;
        let up = body.base() * Vec3::Z;
        let joints = body.skeleton_joints(&self.engine.points_of(size, full));
        let j = |joint: Joint| joints[joint.index()];
        let hip = j(Joint::CenterHip);
        let feet = 0.5 * (j(Joint::LeftFoot) + j(Joint::RightFoot));
        let h = size.height;
        let down = (feet - hip).normalize_or_zero();
        if down.dot(-up) < 0.9 {
            // not standing straight: the midline is not the legs' gap
            return *full;
        }
        let from = hip - down * (ABOVE * h);
        let to = hip + down * (BELOW * h);
        let Some(at) = parting(&self.ev.silhouette, from, to) else {
            return *full;
        };
        let lowest_hip = (from + down * at).dot(up) + PELVIS_RADIUS * h;
        // no more than the scales' range allows: the torso no shorter, the
        // thigh no longer than the length measurement keeps them
        let (torso, thigh) = (size.base_lengths[TORSO], size.base_lengths[THIGH]);
        let room = ((full[SCALES + TORSO] - SCALE_RANGE.0 as f32) * torso)
            .min((SCALE_RANGE.1 as f32 - full[SCALES + THIGH]) * thigh);
        let raise = (lowest_hip - hip.dot(up)).min(MOST_RAISE * h).min(room);
        if raise.is_nan() || raise <= 0.0 {
            return *full;
        }
        self.hips_raised(size, full, raise)
    }

    /// `full` with its hip joints `raise` metres higher along the
    /// trunk-and-leg line (lower for a negative `raise`): the torso that
    /// much shorter, the thighs that much longer, and the root moved so
    /// that the shoulders stay where they were.
    pub(super) fn hips_raised(&self, size: &BodySize, full: &Full, raise: f32) -> Full {
        let body = &self.engine.body;
        let shoulders = |f: &Full| {
            body.skeleton_joints(&self.engine.points_of(size, f))[Joint::CenterShoulder.index()]
        };
        let mut out = *full;
        out[SCALES + TORSO] -= raise / size.base_lengths[TORSO];
        out[SCALES + THIGH] += raise / size.base_lengths[THIGH];
        let shift = shoulders(full) - shoulders(&out);
        for (k, d) in shift.to_array().into_iter().enumerate() {
            out[ROOT + k] += d;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Intrinsics;

    /// A silhouette of a column of pixels `u0..u1` wide from the image's
    /// top down to row `gap_from`, and two legs below it either side of
    /// the column's middle, `gap` pixels apart.
    fn legs(gap_from: u32, gap: u32) -> (Intrinsics, Silhouette) {
        let k = Intrinsics {
            width: 160,
            height: 120,
            fx: 142.0,
            fy: 142.0,
            cx: 80.0,
            cy: 60.0,
            depth_scale: 0.001,
        };
        let mut px = Vec::new();
        for v in 0..120u32 {
            for u in 60..100u32 {
                let mid = u.abs_diff(80);
                if v < gap_from || mid * 2 >= gap {
                    px.push((u, v));
                }
            }
        }
        let pts: Vec<Vec3> = px.iter().map(|_| Vec3::new(0.0, 0.0, 3.0)).collect();
        (k, Silhouette::new(&k, &px, &pts, 1).unwrap())
    }

    #[test]
    fn the_parting_is_where_the_midline_meets_the_gap() {
        let (k, sil) = legs(70, 10);
        // a vertical line at the image's centre column, 3 m away
        let at_row = |v: f32| Vec3::new(0.0, (v - k.cy as f32) * 3.0 / k.fy as f32, 3.0);
        let (from, to) = (at_row(30.0), at_row(110.0));
        let d = parting(&sil, from, to).expect("a gap");
        let row = k.cy as f32 + (from.y + d) * k.fy as f32 / 3.0;
        assert!((row - 70.0).abs() <= 1.5, "parting at row {row}");
        // legs together: no gap
        let (_, sil) = legs(70, 0);
        assert_eq!(parting(&sil, from, to), None);
        // a start off the person: nothing measured
        let (_, sil) = legs(20, 10);
        assert_eq!(parting(&sil, from, to), None);
    }
}
