//! The named joints of the human model, in the order of the seed paper.

use std::fmt;
use std::str::FromStr;

/// One of the 15 joints of the paper's human model, plus the `head` point.
///
/// The order (and the discriminant, 0-based) is the order in which the paper
/// lists the joints; the names are those of the sequence format
/// (`joints.csv`). [`Joint::Head`] is the optional 16th point at the top of the
/// neck-to-head link.
///
/// ```
/// use dh_skeleton::Joint;
/// let j: Joint = "left_elbow".parse().unwrap();
/// assert_eq!(j, Joint::LeftElbow);
/// assert_eq!(j.to_string(), "left_elbow");
/// assert_eq!(Joint::ALL.len(), 16);
/// assert_eq!(Joint::SCORED.len(), 15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Joint {
    /// Midpoint of the two shoulders (paper joint 1).
    CenterShoulder = 0,
    /// Left shoulder (the person's own left).
    LeftShoulder = 1,
    /// Right shoulder.
    RightShoulder = 2,
    /// Left elbow.
    LeftElbow = 3,
    /// Left hand (end of the forearm).
    LeftHand = 4,
    /// Right elbow.
    RightElbow = 5,
    /// Right hand.
    RightHand = 6,
    /// Midpoint of `center_shoulder` and `center_hip`.
    CenterTorso = 7,
    /// Midpoint of the two hips; the origin of the body frame.
    CenterHip = 8,
    /// Left hip.
    LeftHip = 9,
    /// Left knee.
    LeftKnee = 10,
    /// Left foot (ankle).
    LeftFoot = 11,
    /// Right hip.
    RightHip = 12,
    /// Right knee.
    RightKnee = 13,
    /// Right foot (ankle).
    RightFoot = 14,
    /// Top of the neck-to-head link (not one of the paper's 15).
    Head = 15,
}

/// The error of parsing a [`Joint`] from a name that is not one of the 16.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown joint name {name:?} (expected one of center_shoulder, left_shoulder, ..., head)")]
pub struct ParseJointError {
    /// The name that was given.
    pub name: String,
}

impl Joint {
    /// All 16 points, the 15 joints in the paper's order followed by `head`.
    pub const ALL: [Joint; 16] = [
        Joint::CenterShoulder,
        Joint::LeftShoulder,
        Joint::RightShoulder,
        Joint::LeftElbow,
        Joint::LeftHand,
        Joint::RightElbow,
        Joint::RightHand,
        Joint::CenterTorso,
        Joint::CenterHip,
        Joint::LeftHip,
        Joint::LeftKnee,
        Joint::LeftFoot,
        Joint::RightHip,
        Joint::RightKnee,
        Joint::RightFoot,
        Joint::Head,
    ];

    /// The 15 joints that accuracy is scored on (all but `head`).
    pub const SCORED: [Joint; 15] = [
        Joint::CenterShoulder,
        Joint::LeftShoulder,
        Joint::RightShoulder,
        Joint::LeftElbow,
        Joint::LeftHand,
        Joint::RightElbow,
        Joint::RightHand,
        Joint::CenterTorso,
        Joint::CenterHip,
        Joint::LeftHip,
        Joint::LeftKnee,
        Joint::LeftFoot,
        Joint::RightHip,
        Joint::RightKnee,
        Joint::RightFoot,
    ];

    /// The 0-based index of this joint in [`Joint::ALL`].
    #[must_use]
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The joint at a 0-based index of [`Joint::ALL`], if in range.
    #[must_use]
    pub fn from_index(index: usize) -> Option<Joint> {
        Joint::ALL.get(index).copied()
    }

    /// The snake-case name used by the sequence format.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Joint::CenterShoulder => "center_shoulder",
            Joint::LeftShoulder => "left_shoulder",
            Joint::RightShoulder => "right_shoulder",
            Joint::LeftElbow => "left_elbow",
            Joint::LeftHand => "left_hand",
            Joint::RightElbow => "right_elbow",
            Joint::RightHand => "right_hand",
            Joint::CenterTorso => "center_torso",
            Joint::CenterHip => "center_hip",
            Joint::LeftHip => "left_hip",
            Joint::LeftKnee => "left_knee",
            Joint::LeftFoot => "left_foot",
            Joint::RightHip => "right_hip",
            Joint::RightKnee => "right_knee",
            Joint::RightFoot => "right_foot",
            Joint::Head => "head",
        }
    }

    /// The joint on the other side of the body (centre joints map to themselves).
    #[must_use]
    pub const fn mirrored(self) -> Joint {
        match self {
            Joint::LeftShoulder => Joint::RightShoulder,
            Joint::RightShoulder => Joint::LeftShoulder,
            Joint::LeftElbow => Joint::RightElbow,
            Joint::RightElbow => Joint::LeftElbow,
            Joint::LeftHand => Joint::RightHand,
            Joint::RightHand => Joint::LeftHand,
            Joint::LeftHip => Joint::RightHip,
            Joint::RightHip => Joint::LeftHip,
            Joint::LeftKnee => Joint::RightKnee,
            Joint::RightKnee => Joint::LeftKnee,
            Joint::LeftFoot => Joint::RightFoot,
            Joint::RightFoot => Joint::LeftFoot,
            other => other,
        }
    }
}

impl fmt::Display for Joint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Joint {
    type Err = ParseJointError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Joint::ALL
            .iter()
            .copied()
            .find(|j| j.name() == s)
            .ok_or_else(|| ParseJointError { name: s.to_owned() })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_indices_match() {
        for (i, j) in Joint::ALL.iter().enumerate() {
            assert_eq!(j.index(), i);
            assert_eq!(Joint::from_index(i), Some(*j));
            assert_eq!(j.name().parse::<Joint>(), Ok(*j));
            assert_eq!(j.mirrored().mirrored(), *j);
        }
        assert_eq!(Joint::from_index(16), None);
        assert!("neck".parse::<Joint>().is_err());
        assert!("Left_Elbow".parse::<Joint>().is_err());
    }
}
