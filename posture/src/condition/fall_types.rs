//! The fall detector's vocabulary: its parameters (and their durations in
//! frames), the sources and confirmations of a fall, and the event. Both the
//! per-source state machine (`track.rs`) and the detector over them
//! (`fall.rs`) build on these.

use super::PostureRules;
use crate::Error;

/// Parameters of the [`FallDetector`](super::FallDetector); times in seconds, heights in metres,
/// speeds in metres a second.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FallParams {
    /// Frame rate of the frame numbers given to [`FallDetector::update`](super::FallDetector::update)
    /// (default 30, Kinect).
    pub fps: f32,
    /// Window of the vertical speed estimate (default 0.2 s, 7 frames at 30
    /// fps): short against the 0.3–0.5 s a fall takes to gain speed, long
    /// enough for a robust slope.
    pub velocity_window_s: f32,
    /// Downward speed of the top of the body that starts a fall (default 1.6
    /// m/s): Bourke et al. (2008) separated falls from all daily activities
    /// with a 1.3 m/s threshold on the vertical trunk velocity, reached on
    /// average 323 ms before impact; Wu (2000) found fall velocities 2–3 times
    /// those of sitting down or lying down (0.3–0.6 m/s). The head (or the
    /// cloud's top) moves faster than the trunk and a tracked head jitters,
    /// so the default is higher: at 1.3 m/s a 3 s lying-down raised an alarm
    /// from the skeleton (`fall_eval`, benches/BENCHMARKS.md).
    pub fall_speed: f32,
    /// Downward speed below which a descent that has not reached the floor
    /// counts as ended (default 0.3 m/s).
    pub stop_speed: f32,
    /// The onset is the last frame with the top within this of its level
    /// before the descent, the median over the preceding
    /// `max_fall_duration_s` (default 0.05 m, above depth noise at 4 m).
    pub onset_tolerance: f32,
    /// Longest time from onset to reaching the floor (default 1.5 s; falls
    /// from standing reach the floor in 0.5–1 s).
    pub max_fall_duration_s: f32,
    /// Least drop of the top from onset to the floor phase (default 0.4 m):
    /// someone already on the floor who rolls over does not "fall".
    pub min_drop: f32,
    /// Cloud top at or below which the body is on the floor (default 0.6 m:
    /// lying on the side, the shoulder is at most about 0.45 m up; lying on a
    /// bed (mattress at 0.45–0.5 m) puts the top above 0.65 m; a squat or a
    /// deep stoop keeps it above 0.9 m).
    pub near_floor_top: f32,
    /// Hip joint height at or below which the skeleton is on the floor
    /// (default 0.2 m: sitting or lying on the floor, the hip joint centre is
    /// about 0.1 m up; in a deep squat it stays above 0.25 m, on a chair
    /// about 0.5 m).
    pub near_floor_hip: f32,
    /// Cloud centroid height at or below which the body is on the floor
    /// (default 0.35 m: about 0.3 m sitting on the floor with the legs out,
    /// 0.15–0.25 m lying, 0.5 m squatting, 0.9 m standing).
    pub near_floor_centroid: f32,
    /// Cloud aspect (horizontal over vertical extent) at or above which the
    /// cloud is lying-shaped (default 1.5; standing 0.3–0.6, lying above 2).
    pub lying_aspect: f32,
    /// Highest cloud centroid for which a lying-shaped cloud counts as on the
    /// floor (default 0.5 m): half-lying on the floor against furniture, with
    /// the top up to about 0.9 m, has the centroid at 0.35–0.45 m; lying on a
    /// bed puts it at 0.6 m or more.
    pub lying_max_centroid: f32,
    /// Time on the floor, not rising, that confirms a fall, beyond the one
    /// frame after the body is first seen down (default 0: the body counts
    /// as down when two of the last three frames are, so one low frame
    /// cannot raise it). Falls from standing take up to about 1 s to reach
    /// the floor, so any wait here puts the slow ones past 1 s from onset
    /// (`fall_eval`: with 0.1 s, a 1 s tip-over was alerted at 1.03 s); a
    /// longer time trades later alerts for fewer alarms on someone who drops
    /// fast to the floor and gets straight up.
    pub confirm_time_s: f32,
    /// Upward speed of the top that counts as getting up: such frames do not
    /// count towards the confirmation (default 0.3 m/s).
    pub rise_speed: f32,
    /// Time without any observation after which a fall in progress is raised
    /// as [`FallConfirmation::Lost`], and a source's floor phase is dropped
    /// (default 0.5 s).
    pub lost_time_s: f32,
    /// Largest gap between the skeleton's head height and the cloud's top for
    /// the skeleton to count as plausible, when both are given (default 0.6
    /// m: an arm raised above the head, or a knee above a lying head).
    pub skeleton_cloud_tolerance: f32,
    /// Least downward speed of the cloud's top, over the last
    /// `velocity_window_s`, for the skeleton to start a fall when there is a
    /// cloud (default 1.3 m/s, Bourke et al.'s trunk threshold). A tracker
    /// that jumps (a wrong fit replaced by a right one) moves the head
    /// faster than the body moved; the cloud's top is measured, not fitted,
    /// and in a fall it descends at 3-6 m/s. Without a cloud the skeleton
    /// needs no backing.
    pub skeleton_backing_speed: f32,
    /// The posture rules; a skeleton labelled [`Label::Lying`](crate::Label::Lying) is on the floor.
    pub rules: PostureRules,
}

impl Default for FallParams {
    fn default() -> Self {
        FallParams {
            fps: 30.0,
            velocity_window_s: 0.2,
            fall_speed: 1.6,
            stop_speed: 0.3,
            onset_tolerance: 0.05,
            max_fall_duration_s: 1.5,
            min_drop: 0.4,
            near_floor_top: 0.6,
            near_floor_hip: 0.2,
            near_floor_centroid: 0.35,
            lying_aspect: 1.5,
            lying_max_centroid: 0.5,
            confirm_time_s: 0.0,
            rise_speed: 0.3,
            lost_time_s: 0.5,
            skeleton_cloud_tolerance: 0.6,
            skeleton_backing_speed: 1.3,
            rules: PostureRules::default(),
        }
    }
}

/// A [`FallParams`] setting that breaks one of its invariants (the posture
/// rules' own are [`PostureRulesError`](super::PostureRulesError)s).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FallParamsError {
    /// A rate, time, speed, height or ratio that is not finite and positive.
    #[error("fall setting {name} must be finite and positive, got {value}")]
    NotPositive {
        /// The setting.
        name: &'static str,
        /// The value given.
        value: f32,
    },
    /// [`FallParams::confirm_time_s`] negative or not finite.
    #[error("fall setting confirm_time_s must be finite and non-negative, got {0}")]
    ConfirmTime(f32),
    /// [`FallParams::stop_speed`] not below [`FallParams::fall_speed`].
    #[error("fall setting stop_speed must be below fall_speed ({fall_speed}), got {stop_speed}")]
    StopSpeed {
        /// The speed that ends a descent, as given.
        stop_speed: f32,
        /// The speed that starts a fall.
        fall_speed: f32,
    },
    /// [`FallParams::velocity_window_s`] shorter than 2 frames at
    /// [`FallParams::fps`].
    #[error(
        "fall setting velocity_window_s must span at least 2 frames at {fps} fps, got {seconds} s"
    )]
    VelocityWindow {
        /// The window given, seconds.
        seconds: f32,
        /// The frame rate.
        fps: f32,
    },
}

/// Fall-detector settings whose invariants hold, the posture rules' too
/// (made by [`FallParams::check`]); they read as the [`FallParams`] they were
/// checked from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckedFallParams(FallParams);

impl std::ops::Deref for CheckedFallParams {
    type Target = FallParams;

    fn deref(&self) -> &FallParams {
        &self.0
    }
}

impl FallParams {
    /// Checks every setting, then the posture rules, into the checked form.
    ///
    /// # Errors
    /// [`Error::FallParams`] naming the first setting that breaks its
    /// invariant, else the rules' [`Error::PostureRules`].
    pub fn check(self) -> Result<CheckedFallParams, Error> {
        self.invariants()?;
        self.rules.validate()?;
        Ok(CheckedFallParams(self))
    }

    /// Checks every setting; see [`FallParams::check`].
    ///
    /// # Errors
    /// As [`FallParams::check`].
    pub fn validate(&self) -> Result<(), Error> {
        self.check().map(|_| ())
    }

    /// The detector's own invariants (not the rules').
    fn invariants(&self) -> Result<(), FallParamsError> {
        let positive = [
            ("fps", self.fps),
            ("velocity_window_s", self.velocity_window_s),
            ("fall_speed", self.fall_speed),
            ("stop_speed", self.stop_speed),
            ("onset_tolerance", self.onset_tolerance),
            ("max_fall_duration_s", self.max_fall_duration_s),
            ("min_drop", self.min_drop),
            ("near_floor_top", self.near_floor_top),
            ("near_floor_hip", self.near_floor_hip),
            ("near_floor_centroid", self.near_floor_centroid),
            ("lying_aspect", self.lying_aspect),
            ("lying_max_centroid", self.lying_max_centroid),
            ("rise_speed", self.rise_speed),
            ("lost_time_s", self.lost_time_s),
            ("skeleton_cloud_tolerance", self.skeleton_cloud_tolerance),
            ("skeleton_backing_speed", self.skeleton_backing_speed),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(FallParamsError::NotPositive { name, value });
            }
        }
        if !(self.confirm_time_s.is_finite() && self.confirm_time_s >= 0.0) {
            return Err(FallParamsError::ConfirmTime(self.confirm_time_s));
        }
        if self.stop_speed >= self.fall_speed {
            return Err(FallParamsError::StopSpeed {
                stop_speed: self.stop_speed,
                fall_speed: self.fall_speed,
            });
        }
        if self.frames(self.velocity_window_s) < 2 {
            return Err(FallParamsError::VelocityWindow {
                seconds: self.velocity_window_s,
                fps: self.fps,
            });
        }
        Ok(())
    }

    /// A duration in whole frames (rounded).
    pub(super) fn frames(&self, seconds: f32) -> usize {
        (seconds * self.fps).round() as usize
    }
}

/// The parameters' durations in frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct FrameCounts {
    pub velocity_window: usize,
    pub max_fall: usize,
    pub confirm: usize,
    pub lost: usize,
    /// Samples older than this many frames are dropped.
    pub history: usize,
}

/// Which source raised a fall event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FallSource {
    /// The tracked skeleton (head height, hip height, posture label).
    Skeleton,
    /// The foreground cloud summary (top, centroid, aspect).
    Cloud,
}

/// What confirmed a fall event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FallConfirmation {
    /// Fast descent, then on the floor for the confirmation time: the normal
    /// case.
    OnFloor,
    /// Fast descent, then the person was lost (no skeleton, no cloud) for
    /// [`FallParams::lost_time_s`].
    Lost,
    /// The recording ended during a fall in progress ([`FallDetector::finish`](super::FallDetector::finish)).
    EndOfStream,
}

/// A detected fall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FallEvent {
    /// The frame at which the fast descent started.
    pub onset_frame: usize,
    /// The frame at which the fall was confirmed (the alert).
    pub confirm_frame: usize,
    /// What confirmed it.
    pub confirmation: FallConfirmation,
    /// The source whose measurements raised it.
    pub source: FallSource,
    /// Highest downward speed of the top of the body seen, m/s.
    pub peak_speed: f32,
    /// Drop of the top of the body from onset, metres.
    pub drop: f32,
}
