//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong in the synthetic depth camera. Each variant
/// says what was wrong and, for files, which file (and line) it was.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A BVH file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// A BVH motion file that cannot be parsed.
    #[error("{path}:{line}: bad BVH: {reason}")]
    Bvh {
        /// The BVH file (or `<memory>`).
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What was wrong.
        reason: String,
    },
    /// A recorded skeleton file (MSR Action3D, UTKinect) that cannot be
    /// read as one.
    #[error("{path}{}: bad skeleton file: {reason}", .line.map(|l| format!(":{l}")).unwrap_or_default())]
    Joints {
        /// The file.
        path: PathBuf,
        /// 1-based line number, where one line is at fault.
        line: Option<usize>,
        /// What was wrong.
        reason: String,
    },
    /// A BVH hierarchy that lacks a bone the 16-joint mapping needs.
    #[error("{path}: BVH skeleton cannot be mapped to the 16 joints: {reason}")]
    BvhBones {
        /// The BVH file (or `<memory>`).
        path: PathBuf,
        /// Which bone is missing or unusable.
        reason: String,
    },
    /// A BVH file past one of the parser's limits.
    #[error("{path}:{line}: bad BVH: {what} over the limit of {limit}")]
    BvhLimit {
        /// The BVH file (or `<memory>`).
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// Which limit.
        what: BvhLimit,
        /// The limit.
        limit: usize,
    },
    /// A MakeHuman mesh folder's file (OBJ, rig or weights) that cannot be
    /// used.
    #[error("{path}: bad body mesh file: {reason}")]
    Mesh {
        /// The file.
        path: PathBuf,
        /// What was wrong.
        reason: String,
    },
    /// A render parameter outside its valid range.
    #[error("invalid parameter {name}: {reason}")]
    InvalidParameter {
        /// The parameter's name.
        name: &'static str,
        /// What was wrong.
        reason: String,
    },
    /// The `posture` library failed: writing the sequence folder, or a
    /// depth image or intrinsics it rejected.
    #[error(transparent)]
    Posture(#[from] posture::Error),
}

impl Error {
    /// An [`Error::Io`] for a path.
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// The bounded quantities of a BVH file ([`Error::BvhLimit`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BvhLimit {
    /// The nesting depth of `JOINT` blocks ([`MAX_BVH_DEPTH`](crate::MAX_BVH_DEPTH)).
    Depth,
    /// The number of joints ([`MAX_BVH_JOINTS`](crate::MAX_BVH_JOINTS)).
    Joints,
    /// The declared frame count ([`MAX_BVH_FRAMES`](crate::MAX_BVH_FRAMES)).
    Frames,
}

impl std::fmt::Display for BvhLimit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            BvhLimit::Depth => "joint nesting depth",
            BvhLimit::Joints => "joint count",
            BvhLimit::Frames => "frame count",
        })
    }
}
