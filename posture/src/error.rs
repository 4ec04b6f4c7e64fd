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
    /// An argument outside its valid range (a frame given twice, an image
    /// of the wrong size, ...). A parameter struct that breaks an invariant
    /// is its own variant ([`Error::ForegroundParams`],
    /// [`Error::TrackerParams`], ...).
    #[error("invalid parameter {name}: {reason}")]
    InvalidParameter {
        /// The parameter's name.
        name: &'static str,
        /// What was wrong.
        reason: String,
    },
    /// A depth image (file or frame to write) whose size is not the required one.
    #[error("{path}: image is {width}x{height}, expected {expected_width}x{expected_height}")]
    FrameSize {
        /// The PNG file (read or to be written).
        path: PathBuf,
        /// Its width.
        width: u32,
        /// Its height.
        height: u32,
        /// The required width (from the intrinsics).
        expected_width: u32,
        /// The required height.
        expected_height: u32,
    },
    /// A file or folder that breaks the sequence format in a way not covered
    /// by a more specific variant (invalid intrinsics values, a misnamed
    /// frame, an output folder that already holds a sequence, ...).
    #[error("{path}: {reason}")]
    Format {
        /// The file or folder.
        path: PathBuf,
        /// What was wrong.
        reason: String,
    },
    /// A frame index past the end of a sequence.
    #[error("frame {index} out of range: the sequence has {frame_count} frames")]
    FrameIndex {
        /// The index asked for.
        index: usize,
        /// The number of frames.
        frame_count: usize,
    },
    /// Fewer input points than an estimator needs (e.g. an empty frame).
    #[error("{what}: {got} points, at least {needed} needed")]
    TooFewPoints {
        /// What the points were for.
        what: &'static str,
        /// How many (finite) points were given.
        got: usize,
        /// How many are needed.
        needed: usize,
    },
    /// No plane in the cloud qualifies as the floor: none is both near the
    /// expected up direction and large enough.
    #[error(
        "no floor visible: the largest plane within {max_tilt_deg} deg of up holds \
         {best_share:.3} of the points, at least {required_share:.3} needed"
    )]
    NoFloor {
        /// Share of the points on the largest horizontal-ish plane found (0 if none).
        best_share: f32,
        /// The required share (`FloorParams::min_inlier_share`).
        required_share: f32,
        /// The allowed tilt from the expected up direction, degrees.
        max_tilt_deg: f32,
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
    /// A tracker setting that breaks its invariant.
    #[error(transparent)]
    TrackerParams(#[from] crate::tracker::TrackerParamsError),
    /// A fitness constant out of its range.
    #[error(transparent)]
    Fitness(#[from] crate::fitness::FitnessParamsError),
    /// A foreground setting that breaks its invariant.
    #[error(transparent)]
    ForegroundParams(#[from] crate::foreground::ForegroundParamsError),
    /// A floor-estimation setting that breaks its invariant.
    #[error(transparent)]
    FloorParams(#[from] crate::condition::FloorParamsError),
    /// A posture-rule threshold that breaks its invariant.
    #[error(transparent)]
    PostureRules(#[from] crate::condition::PostureRulesError),
    /// A fall-detector setting that breaks its invariant.
    #[error(transparent)]
    FallParams(#[from] crate::condition::FallParamsError),
    /// A pipeline setting that breaks its invariant.
    #[error(transparent)]
    PipelineParams(#[from] crate::pipeline::PipelineParamsError),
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
