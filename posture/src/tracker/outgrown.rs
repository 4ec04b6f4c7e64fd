//! A body too small for its evidence. The initial step measures the body
//! once, from a T-pose; a first frame that shows less of the person than
//! is there (legs cut short by the segmentation, a recorded skeleton whose
//! first frame is squashed) leaves a body that no pose can stretch to the
//! graph, and the length measurement, a quarter step every ten frames
//! (in session 19, when this was measured, on good fits only), does not
//! recover it in time: the fits stay poor. A
//! UTKinect recording whose first skeleton stood 1.2 m tall was tracked as
//! a 1.1 m person for 600 frames, the shoulders 15 cm and more too low in
//! half of them.
//!
//! So each frame with a person compares the graph's extent along the up
//! direction with the stature the body's trunk and legs give. A graph
//! taller than [`OUTGROWN_RATIO`] times that stature in
//! [`OUTGROWN_FRAMES`] frames running means the body is too small: its
//! lengths are forgotten, and the next search starts over as the first
//! frame did, with the height of the cloud. Raised arms reach about 1.25
//! statures and a jump adds to that for a few frames only, so a body of the
//! right size does not trip it (`benches/BENCHMARKS.md`, session 19).

use glam::Vec3;

use super::memory::Memory;
use super::size::BodySize;
use crate::body::N_LENGTHS;
use crate::fitness::Evidence;

/// How much taller than the body's stature the graph must reach (see the
/// module docs): beyond arms held overhead (fingertips at about 1.25
/// statures, Drillis & Contini's proportions; the graph's nodes lie inside
/// the cloud). On the suite's T-pose runs the graph's extent is 0.8-1.0
/// statures and passed 1.1 in single frames only (at most 1.21), while the
/// body measured a quarter too short reached 1.39.
pub(super) const OUTGROWN_RATIO: f32 = 1.3;

/// Frames running that the graph must reach that far.
pub(super) const OUTGROWN_FRAMES: usize = 10;

/// The length slots of the trunk and legs: torso (l5), thigh (l7), shank
/// (l8).
const TRUNK_AND_LEGS: [usize; 3] = [4, 6, 7];

/// The stature of a body of `size` with length `scales`: its height
/// scaled as its torso and legs together are.
pub(super) fn stature(size: &BodySize, scales: &[f32; N_LENGTHS]) -> f32 {
    let (base, scaled) = TRUNK_AND_LEGS.iter().fold((0.0, 0.0), |(b, s), &i| {
        let l = size.base_lengths[i];
        (b + l, s + l * scales[i])
    });
    size.height * scaled / base.max(f32::EPSILON)
}

/// The extent of the graph's nodes along `up` (metres); 0 without nodes.
pub(super) fn extent(ev: &Evidence, up: Vec3) -> f32 {
    let (lo, hi) = ev.span_along(up);
    (hi - lo).max(0.0)
}

impl Memory {
    /// The memory with this frame's graph extent (`extent`, metres) counted
    /// against its body's stature; a body outgrown for
    /// [`OUTGROWN_FRAMES`] frames running is forgotten, the person with it
    /// (the size stays until the next height hint; the search is an
    /// initial step).
    pub fn counting_outgrown(mut self, extent: f32) -> Memory {
        let Some(scales) = self.scales else {
            self.outgrown = 0;
            return self;
        };
        if extent > OUTGROWN_RATIO * stature(&self.size, &scales) {
            self.outgrown += 1;
        } else {
            self.outgrown = 0;
        }
        if self.outgrown >= OUTGROWN_FRAMES {
            return self.forgotten();
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stature_follows_the_trunk_and_legs_scales() {
        let size = BodySize::of_height(1.6);
        let mut scales = [1.0; N_LENGTHS];
        assert!((stature(&size, &scales) - 1.6).abs() < 1e-5);
        scales[0] = 2.0;
        scales[2] = 0.5;
        assert!((stature(&size, &scales) - 1.6).abs() < 1e-5, "head and arm");
        for i in TRUNK_AND_LEGS {
            scales[i] = 0.75;
        }
        assert!((stature(&size, &scales) - 1.2).abs() < 1e-5);
    }

    #[test]
    fn a_body_is_forgotten_after_enough_frames_too_tall_in_a_row() {
        let mut m = Memory {
            scales: Some([1.0; N_LENGTHS]),
            ..Memory::default()
        };
        let tall = OUTGROWN_RATIO * m.size.height * 1.01;
        for _ in 0..OUTGROWN_FRAMES - 1 {
            m = m.counting_outgrown(tall);
        }
        // one frame that fits starts the count again
        let fits = m.size.height;
        m = m.counting_outgrown(fits);
        assert_eq!(m.outgrown, 0);
        for k in 1..OUTGROWN_FRAMES {
            m = m.counting_outgrown(tall);
            assert!(m.scales.is_some(), "forgotten after {k} frames");
        }
        m = m.counting_outgrown(tall);
        assert!(m.scales.is_none());
        assert_eq!(m.outgrown, 0);
    }
}
