//! The body's size as the tracker assumes it before the lengths are
//! measured: the height and an average adult's link lengths for it.

use dh_skeleton::HumanModel;

use crate::body::N_LENGTHS;

pub(super) use crate::anthropometry::DEFAULT_HEIGHT;
use crate::anthropometry::{
    HEIGHT_RANGE as HEIGHTS, HIP_HALF_WIDTH, SHOULDER_HALF_WIDTH, TORSO_LENGTH,
    UPPER_ARM_FROM_JOINT_CENTRE,
};

/// A body height and the base link lengths for it: the length scales of
/// the parameter vector multiply these.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct BodySize {
    /// Metres, within [`HEIGHTS`].
    pub height: f32,
    /// Average-adult lengths `l1..l8` for the height (metres), with
    /// joint-centre widths, torso and upper arm (see the constants).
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
        // Joint-centre widths, torso and upper arm rather than body
        // breadths and landmark heights and lengths (see the constants).
        base_lengths[1] = SHOULDER_HALF_WIDTH * height;
        base_lengths[2] *= UPPER_ARM_FROM_JOINT_CENTRE;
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
