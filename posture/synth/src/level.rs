//! Levelling a recorded skeleton sequence. A Kinect on its tilt motor looks
//! a few degrees down or up, and its skeletons are in its own frame, so the
//! floor they walk on is a slope in them: UTKinect's people walk from 5 m to
//! 3 m and their ankles drop 10-15 cm on the way. The renderer's floor is
//! level, so a person walking down that slope would float above it or sink
//! through it. The slope is measured from the lower ankle of each frame (a
//! person stands on at least one foot) and the skeletons are turned about
//! the sensor's x axis so that it is level.

use glam::DVec3;

/// Fewest frames a slope is measured from.
const MIN_FRAMES: usize = 30;

/// Least spread (standard deviation, metres) of the ankles' distance from
/// the sensor that shows a slope; a person standing in one place does not.
const MIN_DEPTH_SPREAD: f64 = 0.2;

/// An ankle this far (metres) above or below the fitted line is left out of
/// the next fit (a raised foot, a joint thrown by the tracker).
const INLIER: f64 = 0.05;

/// Slopes the levelling corrects (radians): from half a degree (below, the
/// floor is level enough) to 20 degrees (beyond, something else is wrong;
/// the Kinect's motor tilts at most 27 degrees and a subject in view keeps
/// it far less).
const SLOPE_RANGE: (f64, f64) = (
    0.5 * std::f64::consts::PI / 180.0,
    20.0 * std::f64::consts::PI / 180.0,
);

/// The tilt (radians, about the x axis) of the floor under the ankle points
/// `feet` (y up, z away from the sensor): the angle whose tangent is the
/// fitted `dy/dz`, when the points show one (see the constants).
pub(crate) fn floor_pitch(feet: &[DVec3]) -> Option<f64> {
    let mut used: Vec<DVec3> = feet.iter().copied().filter(|p| p.is_finite()).collect();
    let mut slope = None;
    for _ in 0..3 {
        if used.len() < MIN_FRAMES {
            return None;
        }
        let (b, c, spread) = line_fit(&used)?;
        if spread < MIN_DEPTH_SPREAD {
            return None;
        }
        slope = Some(b);
        used.retain(|p| (p.y - (b * p.z + c)).abs() <= INLIER);
    }
    let pitch = slope?.atan();
    (SLOPE_RANGE.0..=SLOPE_RANGE.1)
        .contains(&pitch.abs())
        .then_some(pitch)
}

/// Least-squares `y = b z + c` through `p`, and the standard deviation of z.
fn line_fit(p: &[DVec3]) -> Option<(f64, f64, f64)> {
    let n = p.len() as f64;
    let mz = p.iter().map(|q| q.z).sum::<f64>() / n;
    let my = p.iter().map(|q| q.y).sum::<f64>() / n;
    let szz = p.iter().map(|q| (q.z - mz).powi(2)).sum::<f64>();
    let szy = p.iter().map(|q| (q.z - mz) * (q.y - my)).sum::<f64>();
    if szz <= 0.0 {
        return None;
    }
    let b = szy / szz;
    Some((b, my - b * mz, (szz / n).sqrt()))
}

/// `p` turned about the x axis so that a floor of `pitch` (see
/// [`floor_pitch`]) becomes level: the line `y = z tan(pitch)` goes to
/// `y = 0`.
pub(crate) fn unpitch(p: DVec3, pitch: f64) -> DVec3 {
    let (s, c) = pitch.sin_cos();
    DVec3::new(p.x, p.y * c - p.z * s, p.y * s + p.z * c)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Ankles of a walk from 5 m to 3 m on a floor `pitch` radians steep,
    /// with every tenth foot raised 20 cm.
    fn walk(pitch: f64) -> Vec<DVec3> {
        (0..100)
            .map(|i| {
                let z = 5.0 - 0.02 * f64::from(i);
                let x = 0.3 * (f64::from(i) * 0.2).sin();
                let lift = if i % 10 == 0 { 0.2 } else { 0.0 };
                DVec3::new(x, -1.0 + z * pitch.tan() + lift, z)
            })
            .collect()
    }

    #[test]
    fn a_sloping_floor_is_measured_and_levelled() {
        let pitch = 4f64.to_radians();
        let feet = walk(pitch);
        let got = floor_pitch(&feet).expect("a slope");
        assert!((got - pitch).abs() < 1e-3, "{got} against {pitch}");
        let level: Vec<f64> = feet
            .iter()
            .enumerate()
            .filter(|(i, _)| i % 10 != 0)
            .map(|(_, &p)| unpitch(p, got).y)
            .collect();
        let (lo, hi) = level
            .iter()
            .fold((f64::MAX, f64::MIN), |(l, h), &y| (l.min(y), h.max(y)));
        assert!(hi - lo < 1e-3, "the levelled ankles span {} m", hi - lo);
    }

    #[test]
    fn a_level_floor_a_standing_person_or_too_few_frames_show_no_slope() {
        assert_eq!(floor_pitch(&walk(0.0)), None);
        let standing: Vec<DVec3> = (0..100)
            .map(|i| {
                DVec3::new(
                    0.0,
                    -1.0 + 0.001 * f64::from(i % 3),
                    3.0 + 0.01 * f64::from(i % 5),
                )
            })
            .collect();
        assert_eq!(floor_pitch(&standing), None);
        assert_eq!(floor_pitch(&walk(0.1)[..20]), None);
        assert_eq!(floor_pitch(&[]), None);
    }
}
