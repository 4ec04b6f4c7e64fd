//! The BVH motion as data: the joint hierarchy, the channel values of every
//! frame, and forward kinematics over them. Below both the parser
//! (`bvh_parse.rs`, which builds a [`Motion`]) and the bone mapping
//! (`mapping.rs`, which reads one); [`Bvh`](crate::Bvh) puts them together.
//!
//! Forward kinematics follows the format's convention (Meredith & Maddock,
//! "Motion capture file formats explained", University of Sheffield, 2001):
//! a joint's local transform is the translation `OFFSET` (plus any position
//! channels) followed by the rotation channels applied in the order they are
//! listed, and a joint's world transform is its parent's world transform
//! times its local one.

use glam::{DMat3, DVec3};

use crate::Error;

/// One channel of a BVH joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Channel {
    /// Translation along x.
    XPosition,
    /// Translation along y.
    YPosition,
    /// Translation along z.
    ZPosition,
    /// Rotation about x, degrees.
    XRotation,
    /// Rotation about y, degrees.
    YRotation,
    /// Rotation about z, degrees.
    ZRotation,
}

impl Channel {
    /// The channel named `token` (ASCII case-insensitive).
    pub(crate) fn parse(token: &str) -> Option<Channel> {
        match token.to_ascii_lowercase().as_str() {
            "xposition" => Some(Channel::XPosition),
            "yposition" => Some(Channel::YPosition),
            "zposition" => Some(Channel::ZPosition),
            "xrotation" => Some(Channel::XRotation),
            "yrotation" => Some(Channel::YRotation),
            "zrotation" => Some(Channel::ZRotation),
            _ => None,
        }
    }
}

/// One joint of the hierarchy.
#[derive(Debug, Clone)]
pub(crate) struct BvhJoint {
    /// The joint's name.
    pub(crate) name: String,
    /// Index of the parent joint (`None` for a root).
    pub(crate) parent: Option<usize>,
    /// Offset from the parent joint, file units.
    pub(crate) offset: DVec3,
    /// The joint's channels, in file order.
    pub(crate) channels: Vec<Channel>,
    /// Index of the joint's first channel in a frame's values.
    pub(crate) first_channel: usize,
    /// Offset of the `End Site` leaf, when the joint has one.
    pub(crate) end_site: Option<DVec3>,
}

/// The world pose of every joint of a BVH hierarchy in one frame (file units).
#[derive(Debug, Clone)]
pub(crate) struct WorldPose {
    /// World position of each joint's origin (the bone's head).
    pub(crate) positions: Vec<DVec3>,
    /// World orientation of each joint's frame.
    pub(crate) rotations: Vec<DMat3>,
}

/// A BVH file's hierarchy and motion, in file units.
#[derive(Debug, Clone)]
pub(crate) struct Motion {
    /// The joints in hierarchy order (a parent before its children).
    pub(crate) joints: Vec<BvhJoint>,
    /// Channel values a frame.
    pub(crate) channel_count: usize,
    /// Frames of motion.
    pub(crate) frame_count: usize,
    /// Seconds per frame.
    pub(crate) frame_time: f64,
    /// `frame_count * channel_count` values, frame by frame.
    pub(crate) values: Vec<f64>,
}

impl Motion {
    /// World positions and orientations of every joint, file units.
    pub(crate) fn world_pose(&self, frame: usize) -> Result<WorldPose, Error> {
        if frame >= self.frame_count {
            return Err(Error::InvalidParameter {
                name: "frame",
                reason: format!(
                    "frame {frame} is past the last of {} frames",
                    self.frame_count
                ),
            });
        }
        let values = &self.values[frame * self.channel_count..(frame + 1) * self.channel_count];
        let n = self.joints.len();
        let mut positions = Vec::with_capacity(n);
        let mut rotations = Vec::with_capacity(n);
        for joint in &self.joints {
            let mut translation = joint.offset;
            let mut rotation = DMat3::IDENTITY;
            for (k, channel) in joint.channels.iter().enumerate() {
                let v = values[joint.first_channel + k];
                match channel {
                    Channel::XPosition => translation.x += v,
                    Channel::YPosition => translation.y += v,
                    Channel::ZPosition => translation.z += v,
                    Channel::XRotation => rotation *= DMat3::from_rotation_x(v.to_radians()),
                    Channel::YRotation => rotation *= DMat3::from_rotation_y(v.to_radians()),
                    Channel::ZRotation => rotation *= DMat3::from_rotation_z(v.to_radians()),
                }
            }
            let (p, r) = match joint.parent {
                Some(parent) => {
                    let pr = rotations[parent];
                    (positions[parent] + pr * translation, pr * rotation)
                }
                None => (translation, rotation),
            };
            positions.push(p);
            rotations.push(r);
        }
        Ok(WorldPose {
            positions,
            rotations,
        })
    }

    /// Index of the joint called `name` (ASCII case-insensitive; a
    /// `namespace:` prefix in the file is ignored).
    pub(crate) fn find(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| {
            let bare = j.name.rsplit(':').next().unwrap_or(&j.name);
            bare.eq_ignore_ascii_case(name)
        })
    }
}

#[cfg(test)]
pub(crate) mod fixtures {
    pub(crate) const TWO_BONES: &str = "HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  JOINT Chest
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Yrotation Xrotation
    End Site
    {
      OFFSET 0 5 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.5
1 2 3 0 0 0 0 0 0
0 0 0 90 0 0 0 0 90
";
}
