//! Skeletons in the camera frame: estimates and ground truth.

use dh_skeleton::Joint;
use glam::Vec3;

/// A full skeleton estimate: the 15 joints plus `head`, camera frame, metres,
/// indexed by [`Joint::index`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Skeleton {
    /// Positions indexed by [`Joint::index`].
    pub joints: [Vec3; 16],
}

impl Skeleton {
    /// The position of one joint.
    #[must_use]
    pub fn get(&self, joint: Joint) -> Vec3 {
        self.joints[joint.index()]
    }
}

/// A possibly partial set of joint positions (ground truth from `joints.csv`):
/// a joint without a row is `None` and is not scored.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointSet {
    /// Positions indexed by [`Joint::index`].
    pub joints: [Option<Vec3>; 16],
}

impl JointSet {
    /// The position of one joint, if present.
    #[must_use]
    pub fn get(&self, joint: Joint) -> Option<Vec3> {
        self.joints[joint.index()]
    }

    /// Sets one joint.
    pub fn set(&mut self, joint: Joint, p: Vec3) {
        self.joints[joint.index()] = Some(p);
    }
}

impl From<&Skeleton> for JointSet {
    fn from(s: &Skeleton) -> Self {
        let mut out = JointSet::default();
        for j in Joint::ALL {
            out.set(j, s.get(j));
        }
        out
    }
}
