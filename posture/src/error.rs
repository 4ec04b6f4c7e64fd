//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong in the `posture` crate. Each variant says what
/// was wrong and, for files, which file (and line) it was.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file or folder could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// A PNG could not be decoded or is not a 16-bit greyscale image.
    #[error("{path}: {reason}")]
    Png {
        /// The PNG file.
        path: PathBuf,
        /// What was wrong with it.
        reason: String,
    },
    /// A JSON file is malformed or misses a field.
    #[error("{path}: bad JSON: {reason}")]
    Json {
        /// The JSON file.
        path: PathBuf,
        /// What was wrong (serde's message includes line and column).
        reason: String,
    },
    /// A CSV file has a bad header or row.
    #[error("{path}:{line}: {reason}")]
    Csv {
        /// The CSV file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What was wrong with that line.
        reason: String,
    },
    /// Intrinsics with a zero size or a non-finite or non-positive value.
    #[error("invalid intrinsics: {reason}")]
    InvalidIntrinsics {
        /// What was wrong.
        reason: String,
    },
    /// An image whose pixel count does not match its declared size.
    #[error("image size mismatch: expected {expected_width}x{expected_height}, got {got} pixels")]
    ImageSize {
        /// Expected width.
        expected_width: u32,
        /// Expected height.
        expected_height: u32,
        /// Number of pixels given.
        got: usize,
    },
    /// A sequence folder whose frames are not numbered 000000.. without gaps.
    #[error("{path}: frame numbers must run from 000000 without gaps; {reason}")]
    FrameNumbering {
        /// The depth folder.
        path: PathBuf,
        /// What was wrong.
        reason: String,
    },
    /// A point, pose or parameter that is NaN or infinite.
    #[error("non-finite value in {what}")]
    NonFinite {
        /// Where it was.
        what: String,
    },
    /// A parameter outside its valid range.
    #[error("invalid parameter {name}: {reason}")]
    InvalidParameter {
        /// The parameter's name.
        name: &'static str,
        /// What was wrong.
        reason: String,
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
    /// The kinematic model was rejected.
    #[error(transparent)]
    Skeleton(#[from] dh_skeleton::Error),
    /// The GNG was given bad parameters or input.
    #[error(transparent)]
    Gng(#[from] gng::GngError),
    /// The swarm optimiser was given bad parameters or input.
    #[error(transparent)]
    Pso(#[from] pso::PsoError),
}

impl Error {
    /// An [`Error::Io`] for a path.
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io { path: path.into(), source }
    }
}
