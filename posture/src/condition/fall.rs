//! Fall detection: a state machine over time on the height of the top of the
//! body above the floor (see [`FallDetector`]).

use super::fall_types::{
    CheckedFallParams, FallConfirmation, FallEvent, FallParams, FallSource, FrameCounts,
};
use super::track::{Gate, Sample, Track};
use super::CloudSummary;
use crate::{Error, Label, Plane, Skeleton};

/// One frame's input to the [`FallDetector`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Observation {
    /// The tracked skeleton, `None` when the tracker has lost the person.
    pub skeleton: Option<Skeleton>,
    /// The person's foreground cloud summarised against the floor, `None`
    /// when there is no foreground.
    pub cloud: Option<CloudSummary>,
    /// The floor plane, needed to use the skeleton (the cloud summary already
    /// holds heights).
    pub floor: Option<Plane>,
}

/// The fall state machine. Feed it every frame in order with
/// [`FallDetector::update`].
///
///
/// A fall, as the depth-camera fall detectors define it (Rougier et al.
/// 2011; Mastorakis & Makris 2014; Kepski & Kwolek 2014; Stone & Skubic
/// 2015), is
///
/// 1. a **fast descent**: the downward speed of the top of the body (the
///    head joint, or the top of the foreground cloud) reaches
///    [`FallParams::fall_speed`]; the speed is the Theil–Sen slope over
///    [`FallParams::velocity_window_s`], so one or two jittery frames cannot
///    fake or hide it. The **onset** is traced back to the last frame before
///    the descent at which the body was still at its height (within
///    [`FallParams::onset_tolerance`]);
/// 2. that **ends on the floor**: within [`FallParams::max_fall_duration_s`]
///    of the onset, the body is low (a lying label or the hip joint below
///    [`FallParams::near_floor_hip`]; for the cloud, its top below
///    [`FallParams::near_floor_top`], its centroid below
///    [`FallParams::near_floor_centroid`], or a lying shape) having dropped
///    at least [`FallParams::min_drop`]; a descent that
///    slows below [`FallParams::stop_speed`] before that (sitting down, a
///    stoop, a squat) is no fall;
/// 3. **followed by staying down**: low, and not rising faster than
///    [`FallParams::rise_speed`], for [`FallParams::confirm_time_s`]. The
///    event is raised then ([`FallConfirmation::OnFloor`]).
///
/// Controlled lowering never raises it: sitting down moves the head at
/// 0.3–0.6 m/s and lying down slowly at less, below the fall speed, and
/// bending or squatting fast ends with the body above the floor.
///
/// The skeleton and the cloud feed two such machines; the first to confirm
/// raises the event, so a tracker that loses the person during the fall (the
/// usual failure) is covered by the cloud. Where there is a cloud, the
/// skeleton starts a descent only while the cloud's top is also coming down
/// at [`FallParams::skeleton_backing_speed`]: a tracker that jumps from a
/// wrong fit to a right one moves the head faster than the person moved. A skeleton is used only when it
/// is plausible (finite, a sane stature, inside the height range, and near
/// the cloud's top when there is one), and its fall is confirmed only when
/// the cloud, where there is one, is on the floor too. When both sources are lost for
/// [`FallParams::lost_time_s`] during a fall in progress, the event is
/// raised as [`FallConfirmation::Lost`]: the person vanished mid-fall (behind
/// furniture, out of the field of view). [`FallDetector::finish`] reports a
/// fall still in progress when a recording ends ([`FallConfirmation::EndOfStream`]).
///
/// Timing: the alert comes `confirm_time_s` after the body reaches the low
/// zone, which the head enters about 0.1 s before impact. A fall from
/// standing takes 0.5–1 s from onset to impact, so the default keeps the
/// alert within about 1 s of onset for most falls; a longer time gives
/// fewer alarms on someone who drops fast to the floor and gets straight up,
/// at the price of later alerts.
///
/// # Example
///
/// A box-shaped cloud stands for 1 s, falls in 0.5 s and lies still:
///
/// ```
/// use glam::Vec3;
/// use posture::{CloudSummary, FallConfirmation, FallDetector, FallParams, Observation, Plane};
///
/// // a level camera 1.2 m above the floor (y points down)
/// let floor = Plane::from_coefficients([0.0, -1.0, 0.0, 1.2])?;
/// // points of a box `width` wide and `top` tall standing 3 m ahead
/// let body = |top: f32, width: f32| -> Vec<Vec3> {
///     (0..=20)
///         .flat_map(|i| (0..=20).map(move |j| (i as f32 / 20.0, j as f32 / 20.0)))
///         .map(|(a, b)| Vec3::new((a - 0.5) * width, 1.2 - b * top, 3.0))
///         .collect()
/// };
/// let mut detector = FallDetector::new(FallParams::default())?;
/// let mut alerts = Vec::new();
/// for frame in 0..90 {
///     let t = frame as f32 / 30.0;
///     let s = ((t - 1.0) / 0.5).clamp(0.0, 1.0).powi(2);
///     let (top, width) = (1.75 - 1.45 * s, 0.5 + 1.2 * s);
///     let cloud = CloudSummary::from_points(&body(top, width), &floor);
///     let observation = Observation { skeleton: None, cloud, floor: Some(floor) };
///     alerts.extend(detector.update(frame, &observation));
/// }
/// assert_eq!(alerts.len(), 1);
/// let fall = alerts[0];
/// assert_eq!(fall.confirmation, FallConfirmation::OnFloor);
/// assert!((29..=36).contains(&fall.onset_frame));
/// assert!(fall.confirm_frame - fall.onset_frame <= 30, "alerted within 1 s");
/// # Ok::<(), posture::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct FallDetector {
    params: CheckedFallParams,
    frames: FrameCounts,
    skeleton: Track,
    cloud: Track,
    last_frame: Option<usize>,
    last_observed: Option<usize>,
}

impl FallDetector {
    /// A detector with validated parameters.
    pub fn new(params: FallParams) -> Result<Self, Error> {
        let params = params.check()?;
        let velocity_window = params.frames(params.velocity_window_s);
        let max_fall = params.frames(params.max_fall_duration_s);
        let frames = FrameCounts {
            velocity_window,
            max_fall,
            confirm: params.frames(params.confirm_time_s),
            lost: params.frames(params.lost_time_s).max(1),
            history: max_fall + velocity_window + 5,
        };
        Ok(FallDetector {
            params,
            frames,
            skeleton: Track::new(FallSource::Skeleton),
            cloud: Track::new(FallSource::Cloud),
            last_frame: None,
            last_observed: None,
        })
    }

    /// The parameters.
    #[must_use]
    pub fn params(&self) -> &FallParams {
        &self.params
    }

    /// Whether a fall is in progress: a fast descent seen and neither
    /// confirmed nor cleared yet.
    #[must_use]
    pub fn in_progress(&self) -> bool {
        self.skeleton.active() || self.cloud.active()
    }

    /// Processes one frame. Frame numbers must increase (gaps are fine: a
    /// dropped frame); a frame not after the previous one is ignored. Returns
    /// the fall confirmed at this frame, if any. After an event, a new one
    /// needs the body to be seen getting up first: off the floor and
    /// [`FallParams::min_drop`] above its lowest since the event, so the
    /// source that lags behind (the skeleton still descending when the cloud
    /// confirms) does not raise the same fall twice.
    pub fn update(&mut self, frame: usize, observation: &Observation) -> Option<FallEvent> {
        if self.last_frame.is_some_and(|last| frame <= last) {
            return None;
        }
        self.last_frame = Some(frame);
        let skeleton = self.skeleton_sample(frame, observation);
        let cloud = observation
            .cloud
            .filter(|c| c.top_height.is_finite())
            .map(|c| Sample {
                frame,
                top: c.top_height,
                low: self.cloud_low(&c),
                speed: None,
            });
        if skeleton.is_none() && cloud.is_none() {
            let lost = self
                .last_observed
                .is_some_and(|l| frame - l >= self.frames.lost);
            if lost && self.in_progress() {
                let event = self.earliest_pending(frame, FallConfirmation::Lost);
                self.skeleton.reset_after_event(frame, &self.frames);
                self.cloud.reset_after_event(frame, &self.frames);
                return event;
            }
            self.skeleton.expire(frame, &self.frames);
            self.cloud.expire(frame, &self.frames);
            return None;
        }
        self.last_observed = Some(frame);
        // The cloud first: its speed backs the skeleton's descents.
        let cloud_event = match cloud {
            Some(s) => self.cloud.push(s, &self.params, &self.frames, Gate::OPEN),
            None => {
                self.cloud.expire(frame, &self.frames);
                None
            }
        };
        let backed = cloud.is_none()
            || self
                .cloud
                .peak_speed_since(frame.saturating_sub(self.frames.velocity_window))
                .is_none_or(|v| v >= self.params.skeleton_backing_speed);
        // A skeleton that says the body is on the floor while the cloud,
        // in view, says it is not is a wrong fit of a deep bend or squat
        // (CMU 02_06's scoop from a high camera): the cloud's heights are
        // measured, the skeleton's fitted. The skeleton's fall is then held
        // back until the cloud is low too.
        let gate = Gate {
            may_start: backed,
            may_confirm: cloud.is_none() || self.cloud.low_at(frame),
        };
        let skeleton_event = match skeleton {
            Some(s) => self.skeleton.push(s, &self.params, &self.frames, gate),
            None => {
                self.skeleton.expire(frame, &self.frames);
                None
            }
        };
        let event = skeleton_event.or(cloud_event);
        if event.is_some() {
            self.skeleton.reset_after_event(frame, &self.frames);
            self.cloud.reset_after_event(frame, &self.frames);
        }
        event
    }

    /// The person is only partly in the picture at `frame` (cut by its left
    /// or right border, see [`crate::FrameOutput::truncated`]): neither the
    /// skeleton's nor the cloud's heights mean anything then (someone
    /// walking out of the picture looks like a fast drop), so nothing is
    /// judged. A fall in progress is dropped rather than confirmed, and both
    /// sources start afresh once the person is wholly in view. The cost: a
    /// fall that ends with the person partly out of the picture at a side is
    /// missed.
    pub fn out_of_view(&mut self, frame: usize) {
        if self.last_frame.is_some_and(|last| frame <= last) {
            return;
        }
        self.forget();
        self.last_frame = Some(frame);
    }

    /// Both sources back to their first state, nothing seen.
    fn forget(&mut self) {
        self.skeleton = Track::new(FallSource::Skeleton);
        self.cloud = Track::new(FallSource::Cloud);
        self.last_frame = None;
        self.last_observed = None;
    }

    /// Ends the recording: a fall still in progress (fast descent seen, not
    /// yet confirmed or cleared) is reported as [`FallConfirmation::EndOfStream`]
    /// at the last frame given, if the body is on the floor already or still
    /// coming down at half [`FallParams::fall_speed`] or more (a descent
    /// slowing down above the floor is the end of a bend as likely as a fall
    /// cut short). The skeleton's fall in progress counts only when the
    /// cloud, if it was seen in the last frame, is low too or would count by
    /// the same rule (on the floor, or still coming down at half the fall
    /// speed). The detector then starts afresh.
    pub fn finish(&mut self) -> Option<FallEvent> {
        let frame = self.last_frame?;
        // As for a confirmation, the cloud in view must agree with the
        // skeleton: a fit that collapses in the last frames of a bend looks
        // like a fall cut short (MSR Action3D's pick-up, a20_s02), while the
        // cloud of a real one comes down too, and fast. A cloud whose
        // descent is slowing above the floor is a bend (a fast deep one
        // cut off, `benches/scripts/robustness.sh`'s back view).
        let cloud_agrees = self
            .cloud
            .pending_event(frame, FallConfirmation::EndOfStream, &self.params)
            .is_some();
        if self.cloud.seen_at(frame) && !cloud_agrees && !self.cloud.low_at(frame) {
            self.skeleton = Track::new(FallSource::Skeleton);
        }
        let event = self.earliest_pending(frame, FallConfirmation::EndOfStream);
        self.forget();
        event
    }

    /// The pending event of the fall in progress with the earliest onset.
    fn earliest_pending(&self, frame: usize, confirmation: FallConfirmation) -> Option<FallEvent> {
        let a = self
            .skeleton
            .pending_event(frame, confirmation, &self.params);
        let b = self.cloud.pending_event(frame, confirmation, &self.params);
        match (a, b) {
            (Some(a), Some(b)) => Some(if b.onset_frame < a.onset_frame { b } else { a }),
            (a, b) => a.or(b),
        }
    }

    /// The skeleton's sample, if the skeleton is given, the floor known and
    /// the skeleton plausible.
    fn skeleton_sample(&self, frame: usize, obs: &Observation) -> Option<Sample> {
        let (s, floor) = (obs.skeleton.as_ref()?, obs.floor.as_ref()?);
        if !s.joints.iter().all(|j| j.is_finite()) {
            return None;
        }
        let f = self.params.rules.features(s, floor);
        if !f.body_height_measured {
            return None; // segment lengths no human has
        }
        let heights_ok = s.joints.iter().all(|j| {
            let h = floor.height(*j);
            (-0.3..=f.body_height + 0.5).contains(&h)
        });
        let near_cloud = obs.cloud.is_none_or(|c| {
            (f.head_height - c.top_height).abs() <= self.params.skeleton_cloud_tolerance
        });
        if !(heights_ok && near_cloud) {
            return None;
        }
        let p = &self.params;
        let low = f.hip_height <= p.near_floor_hip || p.rules.label(&f) == Label::Lying;
        Some(Sample {
            frame,
            top: f.head_height,
            low,
            speed: None,
        })
    }

    /// Whether a cloud is on the floor.
    fn cloud_low(&self, c: &CloudSummary) -> bool {
        let p = &self.params;
        c.top_height <= p.near_floor_top
            || c.centroid_height <= p.near_floor_centroid
            || (c.aspect >= p.lying_aspect && c.centroid_height <= p.lying_max_centroid)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cloud(top: f32) -> Observation {
        let centroid_height = top * 0.55;
        Observation {
            skeleton: None,
            cloud: Some(CloudSummary {
                point_count: 1000,
                top_height: top,
                bottom_height: 0.0,
                centroid_height,
                centroid: glam::Vec3::ZERO,
                vertical_extent: top,
                horizontal_extent: 0.5,
                aspect: 0.5 / top.max(0.05),
            }),
            floor: None,
        }
    }

    #[test]
    fn invalid_params_are_rejected() {
        assert!(FallDetector::new(FallParams::default()).is_ok());
        for bad in [
            FallParams {
                fps: 0.0,
                ..FallParams::default()
            },
            FallParams {
                fall_speed: f32::NAN,
                ..FallParams::default()
            },
            FallParams {
                stop_speed: 2.0,
                ..FallParams::default()
            },
            FallParams {
                confirm_time_s: -1.0,
                ..FallParams::default()
            },
            FallParams {
                velocity_window_s: 0.01,
                ..FallParams::default()
            },
        ] {
            assert!(
                matches!(FallDetector::new(bad), Err(Error::FallParams(_))),
                "{bad:?}"
            );
        }
        use super::super::FallParamsError as E;
        let with = |f: &dyn Fn(&mut FallParams)| {
            let mut p = FallParams::default();
            f(&mut p);
            match p.check() {
                Ok(_) => None,
                Err(Error::FallParams(e)) => Some(e),
                Err(other) => panic!("{other:?}"),
            }
        };
        assert_eq!(
            with(&|p| p.fps = 0.0),
            Some(E::NotPositive {
                name: "fps",
                value: 0.0
            })
        );
        assert_eq!(
            with(&|p| p.confirm_time_s = -1.0),
            Some(E::ConfirmTime(-1.0))
        );
        assert_eq!(
            with(&|p| p.stop_speed = 2.0),
            Some(E::StopSpeed {
                stop_speed: 2.0,
                fall_speed: 1.6
            })
        );
        assert_eq!(
            with(&|p| p.velocity_window_s = 0.01),
            Some(E::VelocityWindow {
                seconds: 0.01,
                fps: 30.0
            })
        );
        // the rules' invariants are the rules' error
        let mut p = FallParams::default();
        p.rules.lying_max_hip = 0.0;
        assert!(matches!(p.check(), Err(Error::PostureRules(_))));
    }

    #[test]
    fn repeated_frames_are_ignored_and_finish_resets() {
        let mut d = FallDetector::new(FallParams::default()).unwrap();
        assert!(d.finish().is_none(), "nothing seen");
        for f in 0..10 {
            assert!(d.update(f, &cloud(1.7)).is_none());
        }
        assert!(d.update(5, &cloud(0.2)).is_none());
        assert!(!d.in_progress());
        assert!(d.finish().is_none());
    }

    #[test]
    fn leaving_the_picture_drops_a_fall_in_progress() {
        // The same fast descent as `lost_during_a_fall_raises_it`, but the
        // person is cut by the image border before vanishing.
        let mut d = descending_at_frame_40();
        d.out_of_view(40);
        assert!(!d.in_progress());
        d.out_of_view(40); // not after the previous frame: ignored
        for f in 41..60 {
            assert!(d.update(f, &Observation::default()).is_none(), "frame {f}");
        }
        assert!(d.finish().is_none());
        // Back in view and standing: a new fall is detected as usual.
        for f in 60..90 {
            assert!(d.update(f, &cloud(1.7)).is_none());
        }
        let mut event = None;
        for f in 90..130 {
            let top = (1.7 - 0.08 * (f - 89) as f32).max(0.3);
            event = event.or(d.update(f, &cloud(top)));
        }
        assert!(
            event.is_some_and(|e| (88..=92).contains(&e.onset_frame)),
            "{event:?}"
        );
    }

    /// A detector that saw a person stand for 30 frames, then the top drop
    /// at 2.4 m/s for 10 frames (a fall in progress at frame 40).
    fn descending_at_frame_40() -> FallDetector {
        let mut d = FallDetector::new(FallParams::default()).unwrap();
        for f in 0..30 {
            assert!(d.update(f, &cloud(1.7)).is_none());
        }
        for f in 30..40 {
            assert!(d.update(f, &cloud(1.7 - 0.08 * (f - 29) as f32)).is_none());
        }
        assert!(d.in_progress());
        d
    }

    #[test]
    fn lost_during_a_fall_raises_it() {
        // A fast descent, then nothing is seen.
        let mut d = descending_at_frame_40();
        let mut event = None;
        for f in 40..60 {
            if let Some(e) = d.update(f, &Observation::default()) {
                event = Some((f, e));
                break;
            }
        }
        let (f, e) = event.expect("a lost-during-fall event");
        assert_eq!(e.confirmation, FallConfirmation::Lost);
        assert_eq!(f, 39 + 15, "0.5 s at 30 fps after the last observation");
        assert_eq!(e.onset_frame, 29);
    }
}
