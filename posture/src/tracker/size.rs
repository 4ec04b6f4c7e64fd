//! The body's size as the tracker assumes it before the lengths are
//! measured: the height and an average adult's link lengths for it.

use dh_skeleton::HumanModel;

use crate::body::N_LENGTHS;

/// Shoulder joint half-distance as a share of body height. Winter's 0.259 H
/// shoulder width (the `dh-skeleton` default for `l2`) is a breadth across
/// the deltoids; the glenohumeral joint centres lie about 4 cm inside each
/// side, about 0.21 H apart.
pub const SHOULDER_HALF_WIDTH: f32 = 0.105;

/// Hip joint half-distance as a share of body height. Winter's 0.191 H hip
/// width (the `dh-skeleton` default for `l6`) is the breadth across the
/// greater trochanters; the hip joint centres sit about 6-7 cm inside them,
/// about 0.11 H apart.
pub const HIP_HALF_WIDTH: f32 = 0.055;

/// Hip-joint-centre to shoulder-joint-centre distance (`l5`, the torso) as
/// a share of body height. Winter's 0.288 H (the `dh-skeleton` default) runs
/// from the greater trochanter (0.530 H) to the acromion (0.818 H); the
/// glenohumeral joint centres lie about 4-5 cm below the acromion, so the
/// joint centres are about 0.26 H apart. The initial step cannot tell the
/// torso from the legs (they share one scale), so this split is what places
/// the hips: measured in `benches/BENCHMARKS.md`.
pub const TORSO_LENGTH: f32 = 0.26;

/// The heights (metres) the tracker accepts; a hint outside is clamped.
const HEIGHTS: (f32, f32) = (1.0, 2.2);

/// The height assumed before a frame gives one (metres).
pub(super) const DEFAULT_HEIGHT: f32 = 1.7;

/// A body height and the base link lengths for it: the length scales of
/// the parameter vector multiply these.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct BodySize {
    /// Metres, within [`HEIGHTS`].
    pub height: f32,
    /// Average-adult lengths `l1..l8` for the height (metres), with
    /// joint-centre widths and torso (see the constants).
    pub base_lengths: [f32; N_LENGTHS],
}

impl BodySize {
    /// The size of an average adult of height `h` (clamped to [`HEIGHTS`]).
    pub fn of_height(h: f32) -> Self {
        let height = h.clamp(HEIGHTS.0, HEIGHTS.1);
        let l = HumanModel::average_adult_lengths(f64::from(height));
        let mut base_lengths = [0.0; N_LENGTHS];
        for i in 0..N_LENGTHS {
            base_lengths[i] = l[i] as f32;
        }
        // Joint-centre widths and torso rather than body breadths and
        // landmark heights (see the constants).
        base_lengths[1] = SHOULDER_HALF_WIDTH * height;
        base_lengths[4] = TORSO_LENGTH * height;
        base_lengths[5] = HIP_HALF_WIDTH * height;
        BodySize {
            height,
            base_lengths,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_size_scales_with_the_height_within_its_range() {
        let a = BodySize::of_height(1.5);
        let b = BodySize::of_height(1.8);
        assert_eq!(a.height, 1.5);
        for (x, y) in a.base_lengths.iter().zip(&b.base_lengths) {
            assert!((y / x - 1.8 / 1.5).abs() < 1e-5, "{x} {y}");
        }
        assert_eq!(b.base_lengths[1], SHOULDER_HALF_WIDTH * 1.8);
        assert_eq!(BodySize::of_height(0.3).height, HEIGHTS.0);
        assert_eq!(BodySize::of_height(5.0), BodySize::of_height(HEIGHTS.1));
    }
}
