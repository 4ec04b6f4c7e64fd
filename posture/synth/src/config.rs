//! What to render: image size, camera, body, noise, frames and scene.

use super::body::BodyShape;
use super::noise::NoiseModel;
use super::placement::CameraPlacement;
use crate::Error;

/// Everything [`SyntheticScene`](super::SyntheticScene) needs besides the
/// motion. Build it with `..RenderConfig::default()`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderConfig {
    /// Image width, pixels (16 to 4096).
    pub width: u32,
    /// Image height, pixels (16 to 4096).
    pub height: u32,
    /// Focal length, pixels (`fx = fy`; the principal point is the image
    /// centre as in [`Intrinsics::centered`](posture::Intrinsics::centered)).
    pub focal: f64,
    /// Where the camera stands.
    pub camera: CameraPlacement,
    /// For a recorded joint motion (Kinect skeletons, in the sensor's own
    /// coordinates): `Some(back)` puts the camera where the recording's
    /// sensor was, looking the same way but level (a tilted sensor's
    /// skeletons are levelled first, see `level.rs`), moved `back` metres
    /// backwards along
    /// its optical axis (0 to 10; a wider view of a person who comes close),
    /// and ignores [`RenderConfig::camera`]. A BVH has no sensor; set for
    /// one, it is an error.
    pub recorded_camera: Option<f64>,
    /// Body size.
    pub body: BodyShape,
    /// Sensor noise.
    pub noise: NoiseModel,
    /// Seed of the noise; the same seed gives bit-identical images.
    pub seed: u64,
    /// BVH frames per output frame (2 turns the 60 fps CMU clips into 30 fps).
    pub frame_step: usize,
    /// At most this many output frames in all (T-pose prefix included).
    pub max_frames: Option<usize>,
    /// The first BVH frame of motion. A frame 0 disconnected from frame 1
    /// (the root jumps more than [`DETACHED_FIRST_FRAME_JUMP`] metres, as in
    /// the re-exports that store a T-pose as frame 0) is skipped when this is 0.
    pub start_frame: usize,
    /// Render the floor (the plane the body reaches down to in all but a
    /// tenth of the frames, see [`crate::BELOW_FLOOR_SHARE`]).
    pub floor: bool,
    /// Render a wall this many metres behind the subject's start position,
    /// facing the camera.
    pub wall: Option<f32>,
    /// Output frames of the T-pose before the motion (0: none).
    pub tpose_hold: usize,
    /// Output frames of the blend from the T-pose into the first frame of
    /// motion (0: the motion follows the T-pose at once).
    pub tpose_blend: usize,
    /// Which joints `joints.csv` holds (default [`GroundTruth::InView`]).
    pub truth: GroundTruth,
}

/// Which ground-truth joints a rendered sequence's `joints.csv` holds.
///
/// The CMU walks travel 4-5 m and leave a fixed camera's view; a joint no
/// depth camera could see there says nothing about a tracker, and the
/// format does not score a joint without a row.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GroundTruth {
    /// Only the joints that project inside the image, in front of the
    /// camera (a frame with the person wholly out of view has no rows).
    #[default]
    InView,
    /// All 16 joints in every frame, seen or not.
    All,
}

/// Root displacement (metres) between BVH frames 0 and 1 above which frame
/// 0 is taken to be a separately stored rest pose and skipped.
pub const DETACHED_FIRST_FRAME_JUMP: f64 = 0.3;

impl Default for RenderConfig {
    /// 320x240, focal 285.71 px (a Kinect v1's field of view at half
    /// resolution), the default camera 3 m in front at 1 m height tilted 3
    /// degrees down, the rig's own body, Kinect v1 noise, seed 0, 60 fps to
    /// 30 fps, a floor and a wall 1.5 m behind the subject, a T-pose held for
    /// 10 frames and blended into the motion over 20, ground truth for the
    /// joints in view.
    fn default() -> Self {
        RenderConfig {
            width: 320,
            height: 240,
            focal: 285.71,
            camera: CameraPlacement::default(),
            recorded_camera: None,
            body: BodyShape::default(),
            noise: NoiseModel::kinect_v1(),
            seed: 0,
            frame_step: 2,
            max_frames: None,
            start_frame: 0,
            floor: true,
            wall: Some(1.5),
            tpose_hold: 10,
            tpose_blend: 20,
            truth: GroundTruth::InView,
        }
    }
}

impl RenderConfig {
    /// Checks every field (frame ranges are checked against the motion by
    /// [`SyntheticScene::new`](super::SyntheticScene::new)).
    pub fn validate(&self) -> Result<(), Error> {
        let bad =
            |name: &'static str, reason: String| Err(Error::InvalidParameter { name, reason });
        for (name, v) in [("width", self.width), ("height", self.height)] {
            if !(16..=4096).contains(&v) {
                return bad(name, format!("must be 16 to 4096 pixels, got {v}"));
            }
        }
        if !self.focal.is_finite() || self.focal <= 0.0 {
            return bad(
                "focal",
                format!("must be finite and positive, got {}", self.focal),
            );
        }
        if self.frame_step == 0 {
            return bad("frame_step", "must be at least 1".into());
        }
        if self.max_frames == Some(0) {
            return bad("max_frames", "must be at least 1".into());
        }
        if let Some(w) = self.wall {
            if !(w > 0.0 && w <= 50.0) {
                return bad("wall", format!("must be in (0, 50] metres, got {w}"));
            }
        }
        if let Some(back) = self.recorded_camera {
            if !(0.0..=10.0).contains(&back) {
                return bad(
                    "recorded_camera",
                    format!("must move the camera back 0 to 10 metres, got {back}"),
                );
            }
        }
        self.camera.validate()?;
        self.body.validate()?;
        self.noise.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn configs_are_validated() {
        assert!(RenderConfig::default().validate().is_ok());
        let d = RenderConfig::default();
        for bad in [
            RenderConfig { width: 0, ..d },
            RenderConfig {
                focal: f64::NAN,
                ..d
            },
            RenderConfig { frame_step: 0, ..d },
            RenderConfig {
                max_frames: Some(0),
                ..d
            },
            RenderConfig {
                wall: Some(-1.0),
                ..d
            },
            RenderConfig {
                body: BodyShape {
                    height_scale: 3.0,
                    girth_scale: 1.0,
                },
                ..d
            },
        ] {
            assert!(
                matches!(bad.validate(), Err(Error::InvalidParameter { .. })),
                "{bad:?}"
            );
        }
    }
}
