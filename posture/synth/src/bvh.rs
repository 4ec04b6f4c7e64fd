//! A reader for Biovision Hierarchy (BVH) motion files.
//!
//! BVH (Biovision, 1990s; described by Meredith & Maddock, "Motion capture
//! file formats explained", University of Sheffield, 2001) holds a joint
//! hierarchy (`HIERARCHY`: `ROOT`/`JOINT` blocks with an `OFFSET` from the
//! parent, a `CHANNELS` list and optional `End Site` leaves) followed by the
//! motion (`MOTION`: `Frames:`, `Frame Time:` and one line of channel values a
//! frame, in hierarchy order).
//!
//! The parts, one way: `bvh_data.rs` holds the hierarchy, the channel values
//! and forward kinematics (the rotation channels applied in the order they
//! are listed: `Zrotation Yrotation Xrotation` is `Rz * Ry * Rx`, degrees);
//! `bvh_parse.rs` reads the text into it; `mapping.rs` finds the bones of the
//! 16 joints in it; [`Bvh`] here holds the three together.

use std::path::{Path, PathBuf};

use super::bvh_data::Motion;
use super::bvh_parse::parse;
use super::mapping::{BoneMap, Landmarks};
use crate::Error;
use posture::JointSet;

/// A parsed BVH motion: hierarchy, frame time and channel values.
///
/// The positions it reports ([`Bvh::world_joints`]) are in metres, in the
/// file's own world frame (Y up for the CMU clips of this project); the file
/// units are centimetres unless [`Bvh::set_metres_per_unit`] says otherwise.
///
/// Bones are found by name, ASCII case-insensitively with a `namespace:`
/// prefix ignored, under the Character Creator names of the project's CMU
/// re-exports (`CC_Base_*`) or the original CMU/MotionBuilder names
/// (`LeftArm`, `LeftUpLeg`, ...); a hierarchy without them parses, but
/// [`Bvh::world_joints`] gives [`Error::BvhBones`]. The 16 joints:
///
/// | joint | point |
/// |---|---|
/// | `left_shoulder` / `right_shoulder` | head of the upper-arm bone (`CC_Base_L_Upperarm`, `LeftArm`) |
/// | `left_elbow` / `right_elbow` | head of the forearm bone (`CC_Base_L_Forearm`, `LeftForeArm`) |
/// | `left_hand` / `right_hand` | the centre of the palm: [`PALM_ALONG_HAND`](super::mapping::PALM_ALONG_HAND) of the way from the wrist (head of `CC_Base_L_Hand`, `LeftHand`) to the middle finger's second knuckle (`CC_Base_L_Mid2`, `LeftHandMiddle2`, ...; without finger bones, the hand bone's tip) |
/// | `left_hip` / `right_hip` | head of the thigh bone (`CC_Base_L_Thigh`, `LeftUpLeg`) |
/// | `left_knee` / `right_knee` | head of the calf bone (`CC_Base_L_Calf`, `LeftLeg`) |
/// | `left_foot` / `right_foot` | head of the foot bone, the ankle (`CC_Base_L_Foot`, `LeftFoot`) |
/// | `center_shoulder`, `center_hip` | midpoints of the left and right shoulders, hips |
/// | `center_torso` | midpoint of `center_shoulder` and `center_hip` |
/// | `head` | the centre of the head: [`HEAD_CENTRE_ABOVE_HEAD_BONE`](crate::HEAD_CENTRE_ABOVE_HEAD_BONE) metres from the head bone's head (`CC_Base_Head`, `Head`, at the base of the skull) along the head's up axis |
///
/// The head's up axis is the head bone's local direction that points up
/// (world +Y) in frame 0, where the clips stand upright; it turns with the
/// head. The centre of
/// the head is the point a Kinect-style tracker reports as "head", the top of
/// the neck-to-head link.
///
/// "Left" is the person's own left: the Character Creator `L` bones. This is
/// checked on every clip in `tests/synth.rs`: `forward = (left_hip -
/// right_hip) x up` points the way the toes point and the way the walkers
/// walk.
#[derive(Debug, Clone)]
pub struct Bvh {
    path: PathBuf,
    motion: Motion,
    metres_per_unit: f64,
    bones: Result<BoneMap, String>,
}

impl Bvh {
    /// Parses BVH text. Errors name the 1-based line (the path is `<memory>`).
    pub fn parse(text: &str) -> Result<Bvh, Error> {
        Self::parse_named(text, Path::new("<memory>"))
    }

    /// Reads and parses a BVH file.
    pub fn load(path: &Path) -> Result<Bvh, Error> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::parse_named(&text, path)
    }

    fn parse_named(text: &str, path: &Path) -> Result<Bvh, Error> {
        let motion = parse(text, path)?;
        let bones = BoneMap::resolve(&motion);
        Ok(Bvh {
            path: path.to_path_buf(),
            motion,
            metres_per_unit: 0.01,
            bones,
        })
    }

    /// The number of frames of motion.
    #[must_use]
    pub fn frame_count(&self) -> usize {
        self.motion.frame_count
    }

    /// Seconds per frame (`Frame Time:`).
    #[must_use]
    pub fn frame_time(&self) -> f64 {
        self.motion.frame_time
    }

    /// The number of joints in the hierarchy (`ROOT` and `JOINT` blocks).
    #[must_use]
    pub fn joint_count(&self) -> usize {
        self.motion.joints.len()
    }

    /// The number of channel values a frame.
    #[must_use]
    pub fn channel_count(&self) -> usize {
        self.motion.channel_count
    }

    /// The joints' names, in hierarchy order.
    pub fn joint_names(&self) -> impl Iterator<Item = &str> {
        self.motion.joints.iter().map(|j| j.name.as_str())
    }

    /// Metres per file unit (0.01 by default: the CMU clips are in centimetres).
    #[must_use]
    pub fn metres_per_unit(&self) -> f64 {
        self.metres_per_unit
    }

    /// Sets the metres per file unit (e.g. 0.0254 for inches); must be finite
    /// and positive.
    pub fn set_metres_per_unit(&mut self, metres_per_unit: f64) -> Result<(), Error> {
        if !metres_per_unit.is_finite() || metres_per_unit <= 0.0 {
            return Err(Error::InvalidParameter {
                name: "metres_per_unit",
                reason: format!("must be finite and positive, got {metres_per_unit}"),
            });
        }
        self.metres_per_unit = metres_per_unit;
        Ok(())
    }

    /// The file this motion was read from (`<memory>` for [`Bvh::parse`]).
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The 16 joints of the sequence format in frame `frame`, in the BVH
    /// world frame (metres, Y up for the CMU clips), mapped from the bones as
    /// the table in [`Bvh`]'s docs says.
    pub fn world_joints(&self, frame: usize) -> Result<JointSet, Error> {
        Ok(self.landmarks(frame)?.joints())
    }

    /// The body landmarks of frame `frame`, world frame, metres.
    pub(crate) fn landmarks(&self, frame: usize) -> Result<Landmarks, Error> {
        let bones = self.bones.as_ref().map_err(|reason| Error::BvhBones {
            path: self.path.clone(),
            reason: reason.clone(),
        })?;
        let pose = self.motion.world_pose(frame)?;
        Ok(bones.landmarks(&self.motion, self.metres_per_unit, &pose))
    }

    /// World positions and orientations of every joint, file units.
    #[cfg(test)]
    fn world_pose(&self, frame: usize) -> Result<super::bvh_data::WorldPose, Error> {
        self.motion.world_pose(frame)
    }
}

#[cfg(test)]
mod tests {
    use super::super::bvh_data::fixtures::TWO_BONES;
    use super::*;
    use glam::{DMat3, DVec3};

    #[test]
    fn parses_a_small_hierarchy_and_runs_fk() {
        let b = Bvh::parse(TWO_BONES).unwrap();
        assert_eq!(b.joint_count(), 2);
        assert_eq!(b.channel_count(), 9);
        assert_eq!(b.frame_count(), 2);
        assert!((b.frame_time() - 0.5).abs() < 1e-12);
        let p = b.world_pose(0).unwrap();
        assert!((p.positions[0] - DVec3::new(1.0, 2.0, 3.0)).length() < 1e-12);
        assert!((p.positions[1] - DVec3::new(1.0, 12.0, 3.0)).length() < 1e-12);
        // frame 1: the root turns +90 degrees about z, so its +y offset goes to -x
        let p = b.world_pose(1).unwrap();
        assert!(
            (p.positions[1] - DVec3::new(-10.0, 0.0, 0.0)).length() < 1e-9,
            "{:?}",
            p.positions
        );
        assert!(b.world_pose(2).is_err());
        // a two-bone file is not a human: the mapping error is typed
        assert!(matches!(b.world_joints(0), Err(Error::BvhBones { .. })));
    }

    #[test]
    fn rotation_order_follows_the_channel_list() {
        // Zrotation Yrotation Xrotation = Rz * Ry * Rx applied to the child's offset
        let text = TWO_BONES.replace("0 0 0 90 0 0 0 0 90", "0 0 0 0 0 0 90 90 0");
        let b = Bvh::parse(&text).unwrap();
        let p = b.world_pose(1).unwrap();
        let r =
            DMat3::from_rotation_z(90f64.to_radians()) * DMat3::from_rotation_y(90f64.to_radians());
        let expect = r * DVec3::new(0.0, 5.0, 0.0) + DVec3::new(0.0, 10.0, 0.0);
        let got = p.rotations[1] * DVec3::new(0.0, 5.0, 0.0) + p.positions[1];
        assert!((got - expect).length() < 1e-9, "{got:?} {expect:?}");
    }

    #[test]
    fn units_are_validated() {
        let mut b = Bvh::parse(TWO_BONES).unwrap();
        assert!(b.set_metres_per_unit(0.0).is_err());
        assert!(b.set_metres_per_unit(f64::NAN).is_err());
        assert!(b.set_metres_per_unit(0.0254).is_ok());
        assert!((b.metres_per_unit() - 0.0254).abs() < 1e-15);
    }
}
