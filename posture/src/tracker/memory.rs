//! The tracker's memory of past frames, and the candidate fits that would
//! replace it. A search reads a [`Memory`] and returns a [`Candidate`] that
//! carries the memory the frame leaves if that candidate is kept; the
//! tracker commits the kept candidate's memory once, at the end of the
//! frame. A candidate that is not kept leaves nothing behind.

use std::collections::VecDeque;

use glam::Vec3;

use super::layout::{standing, Full, HEADING, ROOT, SCALES};
use super::size::{BodySize, DEFAULT_HEIGHT};
use super::TrackStatus;
use crate::body::{N_ANGLES, N_LENGTHS, N_ROOT};
use crate::fitness::LinkSupport;
use crate::Error;

/// What the tracker remembers from frame to frame.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Memory {
    /// The body height in use and the base lengths for it.
    pub size: BodySize,
    /// Estimated length scales (after the initial step).
    pub scales: Option<[f32; N_LENGTHS]>,
    /// The last frame's fit.
    pub prev: Option<Full>,
    /// The fit of the frame before, while tracking (the velocity of the
    /// prediction).
    pub prev2: Option<Full>,
    /// Whether the person is lost (found again by a fresh search).
    pub lost: bool,
    /// Frames since the last fresh search of a poor fit.
    pub since_recovery: usize,
    /// Running mean of the cost of recent good tracked frames.
    pub typical_cost: Option<f32>,
    /// Heading of the last trusted fit.
    pub last_heading: Option<f32>,
    /// Frames since the last trusted fit.
    pub since_trusted: usize,
    /// Root positions of the recent tracked frames (walking direction).
    pub walk: VecDeque<Vec3>,
    /// Frames since a tracked fit turned away was last refitted facing the
    /// camera (see `front.rs`).
    pub since_front: usize,
    /// Frames since the arms were last refitted from typical poses (see
    /// `arms.rs`).
    pub since_rescue: usize,
    /// Frames since the lengths were last measured (see `lengths.rs`).
    pub since_lengths: usize,
    /// Measurements left that are made every frame rather than every
    /// [`super::TrackerParams::length_every`]: after a start with an average
    /// adult's lengths (no T-pose measured them). Counts down on the frames
    /// measured (tracked fits).
    pub eager_lengths: usize,
    /// Frames running whose graph stood taller than the body can (see
    /// `outgrown.rs`).
    pub outgrown: usize,
    /// The nodes' centroid of the last frame, when it showed a person (the
    /// shift of the constant-position start, see
    /// [`super::TrackerParams::centroid_start`]).
    pub centroid: Option<Vec3>,
}

impl Default for Memory {
    fn default() -> Self {
        Memory {
            size: BodySize::of_height(DEFAULT_HEIGHT),
            scales: None,
            prev: None,
            prev2: None,
            lost: false,
            since_recovery: 0,
            typical_cost: None,
            last_heading: None,
            since_trusted: 0,
            walk: VecDeque::new(),
            since_front: 0,
            since_rescue: 0,
            since_lengths: 0,
            eager_lengths: 0,
            outgrown: 0,
            centroid: None,
        }
    }
}

/// A fit a search found, and the memory the frame leaves if it is kept.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Candidate {
    /// The full parameter vector.
    pub full: Full,
    /// Its fitness (without the motion prior).
    pub cost: f32,
    /// What it is (lost when it costs too much).
    pub status: TrackStatus,
    /// Fitness evaluations spent on it (and on the candidates it beat).
    pub evaluations: usize,
    /// The memory after it.
    pub memory: Memory,
    /// The per-link support of a parameter vector against this frame's
    /// evidence, when a search computed it (see [`Candidate::support_of`]).
    pub support: Option<Box<(Full, LinkSupport)>>,
}

impl Candidate {
    /// The support stored with the candidate, if it was computed for its
    /// own parameter vector.
    pub fn support_of(&self) -> Option<&LinkSupport> {
        self.support
            .as_deref()
            .filter(|(full, _)| *full == self.full)
            .map(|(_, s)| s)
    }
}

impl Memory {
    /// The memory at the start of a frame: one frame more since the last
    /// trusted fit.
    pub fn next_frame(&self) -> Memory {
        Memory {
            since_trusted: self.since_trusted.saturating_add(1),
            since_front: self.since_front.saturating_add(1),
            since_rescue: self.since_rescue.saturating_add(1),
            since_lengths: self.since_lengths.saturating_add(1),
            ..self.clone()
        }
    }

    /// The memory after a frame without a person: no velocity, and a person
    /// seen before is lost.
    pub fn without_person(&self) -> Memory {
        Memory {
            prev2: None,
            lost: self.prev.is_some() || self.lost,
            ..self.clone()
        }
    }

    /// The memory after adopting `full` as the frame's fit of `status`
    /// (already judged, see [`super::policy::judge`]): the last pose, lost
    /// or not, and a trusted fit's heading. The velocity (`prev2`) is the
    /// caller's.
    pub fn adopted(&self, full: &Full, status: TrackStatus) -> Memory {
        let mut m = self.clone();
        m.lost = status == TrackStatus::Lost;
        if status.is_tracked() {
            m.last_heading = Some(full[HEADING]);
            m.since_trusted = 0;
        }
        m.prev = Some(*full);
        m
    }

    /// A candidate of this memory's fit `full` (this memory as it is).
    pub fn candidate(
        self,
        full: Full,
        cost: f32,
        status: TrackStatus,
        evaluations: usize,
    ) -> Candidate {
        Candidate {
            full,
            cost,
            status,
            evaluations,
            memory: self,
            support: None,
        }
    }

    /// The length scales in use (1 before the initial step).
    pub fn scales_or_one(&self) -> [f32; N_LENGTHS] {
        self.scales.unwrap_or([1.0; N_LENGTHS])
    }

    /// The link lengths in use (metres).
    pub fn lengths(&self) -> [f32; N_LENGTHS] {
        let s = self.scales_or_one();
        std::array::from_fn(|i| self.size.base_lengths[i] * s[i])
    }

    /// A standing pose at `root_pos` with the lengths in use.
    pub fn standing(&self, root_pos: Vec3) -> Full {
        standing(root_pos, &self.scales_or_one())
    }

    /// The full parameter vector of a pose with the lengths in use.
    pub fn pose_vector(
        &self,
        angles: &[f32; N_ANGLES],
        root: &[f32; N_ROOT],
    ) -> Result<Full, Error> {
        if !angles.iter().chain(root).all(|v| v.is_finite()) {
            return Err(Error::NonFinite {
                what: "pose (angles or root)".into(),
            });
        }
        let mut full = self.standing(Vec3::ZERO);
        full[..N_ANGLES].copy_from_slice(angles);
        full[ROOT..SCALES].copy_from_slice(root);
        Ok(full)
    }

    /// The heading and half-width (radians) a fresh search covers: around
    /// the last trusted heading while it is at most `frames` frames old,
    /// else `None` (every heading).
    pub fn heading_window(&self, frames: usize, half_width: f32) -> Option<(f32, f32)> {
        let heading = self.last_heading?;
        (self.since_trusted <= frames).then_some((heading, half_width))
    }

    /// The memory of a person just seen in `full`, trusted (see
    /// [`super::Tracker::set_pose`]).
    pub fn posed(&self, full: &Full) -> Memory {
        Memory {
            scales: Some(self.scales_or_one()),
            prev: Some(*full),
            last_heading: Some(full[HEADING]),
            typical_cost: self.typical_cost,
            ..self.forgotten()
        }
    }

    /// The memory without the person: a new tracker's, the size kept (the
    /// schedules of recovery, facing refits and length measurements start
    /// over too).
    pub fn forgotten(&self) -> Memory {
        Memory {
            size: self.size,
            ..Memory::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(heading: f32) -> Full {
        let mut f = standing(Vec3::new(0.0, 0.0, 2.0), &[1.0; N_LENGTHS]);
        f[HEADING] = heading;
        f
    }

    #[test]
    fn a_forgotten_memory_is_a_new_trackers_of_the_same_size() {
        let size = BodySize::of_height(1.9);
        let mut m = Memory {
            size,
            eager_lengths: 7,
            ..Memory::default()
        };
        for _ in 0..5 {
            m = m.next_frame().adopted(&pose(0.3), TrackStatus::Tracked);
        }
        assert_ne!(
            m,
            Memory {
                size,
                ..Memory::default()
            }
        );
        assert_eq!(
            m.forgotten(),
            Memory {
                size,
                ..Memory::default()
            }
        );
        let posed = m.posed(&pose(0.2));
        assert_eq!(
            (posed.since_front, posed.since_lengths, posed.eager_lengths),
            (0, 0, 0)
        );
        assert_eq!(
            (posed.prev, posed.last_heading),
            (Some(pose(0.2)), Some(0.2))
        );
    }

    #[test]
    fn adopting_a_trusted_fit_trusts_its_heading_and_a_lost_one_does_not() {
        let m = Memory::default().next_frame().next_frame();
        assert_eq!(m.since_trusted, 2);
        let tracked = m.adopted(&pose(0.5), TrackStatus::Tracked);
        assert_eq!(
            (tracked.last_heading, tracked.since_trusted, tracked.lost),
            (Some(0.5), 0, false)
        );
        assert_eq!(tracked.prev, Some(pose(0.5)));
        let lost = tracked.adopted(&pose(1.0), TrackStatus::Lost);
        assert_eq!((lost.last_heading, lost.lost), (Some(0.5), true));
        assert_eq!(lost.prev, Some(pose(1.0)));
        // The memory adopted from is unchanged.
        assert_eq!(m.prev, None);
        assert_eq!(m.since_trusted, 2);
    }

    #[test]
    fn the_heading_window_lasts_its_frames() {
        let mut m = Memory::default().adopted(&pose(0.25), TrackStatus::Tracked);
        for _ in 0..3 {
            m = m.next_frame();
        }
        assert_eq!(m.heading_window(3, 1.0), Some((0.25, 1.0)));
        assert_eq!(m.heading_window(2, 1.0), None);
        assert_eq!(Memory::default().heading_window(100, 1.0), None);
    }

    #[test]
    fn a_frame_without_a_person_loses_a_person_seen_before() {
        assert!(!Memory::default().without_person().lost);
        let mut m = Memory::default().adopted(&pose(0.0), TrackStatus::Tracked);
        m.prev2 = Some(pose(0.1));
        let gone = m.without_person();
        assert!(gone.lost);
        assert_eq!(gone.prev2, None);
        assert_eq!(gone.prev, m.prev);
    }

    #[test]
    fn a_pose_vector_takes_the_lengths_in_use_and_rejects_nan() {
        let m = Memory {
            scales: Some([1.25; N_LENGTHS]),
            ..Memory::default()
        };
        let mut q = [0.0; N_ANGLES];
        q[3] = 0.7;
        let root = [0.1, 0.2, 2.0, 0.3, 0.0, 0.0];
        let full = m.pose_vector(&q, &root).expect("finite");
        assert_eq!(full[3], 0.7);
        assert_eq!(full[ROOT..SCALES], root);
        assert_eq!(full[SCALES..], [1.25; N_LENGTHS]);
        q[0] = f32::NAN;
        assert!(m.pose_vector(&q, &root).is_err());
    }
}
