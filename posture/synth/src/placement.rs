//! Where the synthetic camera stands and where it looks.

use glam::{DMat3, DVec3, Vec3};

use super::body::check_range;
use crate::Error;
use posture::Plane;

/// The camera's place relative to the subject's start position: the pelvis
/// of the first rendered frame, on the floor, and the direction the subject
/// faces there.
///
/// The camera stands `distance` metres from that point horizontally, in the
/// direction the subject faces turned by `yaw_deg` about the vertical
/// (positive towards the subject's left: 0 is in front, 90 on the subject's
/// left side, 180 behind), `height` metres above the floor. It looks
/// horizontally at the start point, tilted down by `pitch_deg`, with no roll.
///
/// The camera is fixed, so a subject who travels may leave the view: the
/// default (3 m in front) suits motions in place, such as CMU 002_06 (bend
/// and scoop), but the CMU walks (002_01, 002_02, 007_01, 007_12) travel 3.8
/// to 4.6 m forward, into the camera. For them a camera behind and to the
/// side, `yaw_deg: 150.0, distance: 2.5`, keeps every joint in view while
/// the hips go from 2.5 m to 5.4-6.6 m (with no wall, or one farther than
/// the walk). [`RenderSummary::frames_in_view`](crate::RenderSummary) counts
/// the frames whose joints all project inside the image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraPlacement {
    /// Horizontal distance from the subject's start position, metres (0.5 to 20).
    pub distance: f32,
    /// Height of the optical centre above the floor, metres (0.05 to 10).
    pub height: f32,
    /// Direction of the camera from the subject, degrees from the subject's
    /// forward direction, positive towards the subject's left.
    pub yaw_deg: f32,
    /// Downward tilt of the optical axis, degrees (-89 to 89; negative looks up).
    pub pitch_deg: f32,
}

impl Default for CameraPlacement {
    /// 3 m in front of the subject, 1 m high, tilted 3 degrees down.
    fn default() -> Self {
        CameraPlacement {
            distance: 3.0,
            height: 1.0,
            yaw_deg: 0.0,
            pitch_deg: 3.0,
        }
    }
}

impl CameraPlacement {
    /// Checks every value is finite and in range.
    pub fn validate(&self) -> Result<(), Error> {
        check_range("camera.distance", self.distance, 0.5, 20.0)?;
        check_range("camera.height", self.height, 0.05, 10.0)?;
        check_range("camera.yaw_deg", self.yaw_deg, -720.0, 720.0)?;
        check_range("camera.pitch_deg", self.pitch_deg, -89.0, 89.0)
    }

    /// The camera pose for a subject at `start` (on the floor, world frame,
    /// Y up) facing the horizontal unit vector `forward`.
    pub(crate) fn pose(&self, start: DVec3, forward: DVec3) -> CameraPose {
        let yaw = f64::from(self.yaw_deg).to_radians();
        let out = DMat3::from_rotation_y(yaw) * forward;
        let position = start + out * f64::from(self.distance) + DVec3::Y * f64::from(self.height);
        let towards = -out;
        let pitch = f64::from(self.pitch_deg).to_radians();
        let look = towards * pitch.cos() - DVec3::Y * pitch.sin();
        // OpenCV axes: x right, y down, z forward, with right x down = forward
        let right = look.cross(DVec3::Y).normalize();
        let down = look.cross(right);
        CameraPose {
            position,
            rows: DMat3::from_cols(right, down, look).transpose(),
        }
    }
}

/// The camera of a Kinect recording: at the origin of the skeleton space
/// (metres, y up, z away from the sensor, x to the sensor's left), looking
/// along +z, moved `back` metres backwards (to -z).
pub(crate) fn recorded_sensor(back: f64) -> CameraPose {
    CameraPose {
        position: DVec3::new(0.0, 0.0, -back),
        rows: DMat3::from_cols(DVec3::NEG_X, DVec3::NEG_Y, DVec3::Z).transpose(),
    }
}

/// A rigid camera pose: world point `p` is `rows * (p - position)` in the
/// camera frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CameraPose {
    pub(crate) position: DVec3,
    pub(crate) rows: DMat3,
}

impl CameraPose {
    /// A world point in the camera frame.
    pub(crate) fn point(&self, p: DVec3) -> DVec3 {
        self.rows * (p - self.position)
    }

    /// A world direction in the camera frame.
    pub(crate) fn direction(&self, d: DVec3) -> DVec3 {
        self.rows * d
    }

    /// The plane through world point `p` with world normal `n`, camera frame.
    pub(crate) fn plane(&self, p: DVec3, n: DVec3) -> Result<Plane, Error> {
        let v = |d: DVec3| Vec3::new(d.x as f32, d.y as f32, d.z as f32);
        Plane::from_point_normal(v(self.point(p)), v(self.direction(n))).map_err(Error::from)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn camera_in_front_looks_at_the_subject() {
        let c = CameraPlacement {
            distance: 3.0,
            height: 1.0,
            yaw_deg: 0.0,
            pitch_deg: 0.0,
        };
        // subject at the origin facing +z, left at +x
        let pose = c.pose(DVec3::ZERO, DVec3::Z);
        assert!((pose.position - DVec3::new(0.0, 1.0, 3.0)).length() < 1e-12);
        // the subject's chest at 1 m is straight ahead at 3 m depth
        let p = pose.point(DVec3::new(0.0, 1.0, 0.0));
        assert!((p - DVec3::new(0.0, 0.0, 3.0)).length() < 1e-12, "{p:?}");
        // the subject's left (+x) is on the image's right (+x), up is -y
        let l = pose.point(DVec3::new(0.3, 1.5, 0.0));
        assert!(l.x > 0.29 && l.y < -0.49);
        // yaw 90: the camera on the subject's left (+x), seeing the subject's
        // front (+z) on the image's left
        let pose = CameraPlacement { yaw_deg: 90.0, ..c }.pose(DVec3::ZERO, DVec3::Z);
        assert!(
            (pose.position - DVec3::new(3.0, 1.0, 0.0)).length() < 1e-9,
            "{:?}",
            pose.position
        );
        assert!(pose.point(DVec3::new(0.0, 1.0, 0.5)).x < -0.49);
        // pitch down: a point at camera height ahead appears above the centre
        let pose = CameraPlacement {
            pitch_deg: 10.0,
            ..c
        }
        .pose(DVec3::ZERO, DVec3::Z);
        assert!(pose.point(DVec3::new(0.0, 1.0, 0.0)).y < 0.0);
    }

    #[test]
    fn placements_are_validated() {
        assert!(CameraPlacement::default().validate().is_ok());
        for bad in [
            CameraPlacement {
                distance: 0.1,
                ..Default::default()
            },
            CameraPlacement {
                height: f32::NAN,
                ..Default::default()
            },
            CameraPlacement {
                pitch_deg: 90.0,
                ..Default::default()
            },
        ] {
            assert!(matches!(
                bad.validate(),
                Err(Error::InvalidParameter { .. })
            ));
        }
    }
}
