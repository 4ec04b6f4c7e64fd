//! The error type of the crate.

/// Everything that can go wrong in `dh-skeleton`.
///
/// The table variants (from [`KinematicTree::new`](crate::KinematicTree::new))
/// name the offending frame by its index in the table; the evaluation
/// variants say which input had the wrong size or a non-finite value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The table has no frame at all.
    #[error("a kinematic tree needs at least one frame")]
    NoFrames,
    /// A frame's parent does not come before it in the table (the table must
    /// be in topological order: parents first).
    #[error("frame {frame}: parent {parent} does not precede it (parents must come first)")]
    ParentNotBefore {
        /// Index of the frame.
        frame: usize,
        /// The parent index it names.
        parent: usize,
    },
    /// A DH row is driven by an angle index that the tree does not have.
    #[error("frame {frame}: angle index {angle} is out of range (the tree has {n_angles} angles)")]
    AngleOutOfRange {
        /// Index of the frame.
        frame: usize,
        /// The angle index it names.
        angle: usize,
        /// The number of angles of the tree.
        n_angles: usize,
    },
    /// A `d`, `a` or translation entry refers to a length slot that the tree
    /// does not have.
    #[error(
        "frame {frame}: length slot {slot} is out of range (the tree has {n_lengths} lengths)"
    )]
    LengthOutOfRange {
        /// Index of the frame.
        frame: usize,
        /// The length slot it names.
        slot: usize,
        /// The number of length slots of the tree.
        n_lengths: usize,
    },
    /// A constant of the table (sign, offset, alpha, scale, rotation entry,
    /// translation) is NaN or infinite.
    #[error("frame {frame}: {field} is not finite ({value})")]
    NonFiniteValue {
        /// Index of the frame.
        frame: usize,
        /// Which constant: `"sign"`, `"offset"`, `"alpha"`, `"d"`, `"a"`,
        /// `"rotation"` or `"translation"`.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A fixed frame's rotation is not a proper rotation matrix (orthonormal
    /// within 1e-9, determinant +1).
    #[error("frame {frame}: the fixed rotation is not a proper rotation (orthonormal, det +1)")]
    NotARotation {
        /// Index of the frame.
        frame: usize,
    },
    /// The fast paths keep the transforms of frames that still have children
    /// to come in a fixed-size stack buffer; this table would need more of
    /// them at once. Ordering the frames depth-first keeps the number small.
    #[error(
        "frame {frame}: more than {max} transforms would be live at once in the fast paths \
         (order the frames depth-first)"
    )]
    TooManyLiveTransforms {
        /// The frame at which the limit was exceeded.
        frame: usize,
        /// The limit, [`MAX_LIVE_TRANSFORMS`](crate::MAX_LIVE_TRANSFORMS).
        max: usize,
    },
    /// A frame index passed to a query is out of range.
    #[error("frame index {frame} is out of range (the tree has {frame_count} frames)")]
    FrameOutOfRange {
        /// The index given.
        frame: usize,
        /// The number of frames.
        frame_count: usize,
    },
    /// An input or output slice has the wrong length.
    #[error("{what}: expected length {expected}, got {got}")]
    WrongLength {
        /// Which slice: `"angles"`, `"lengths"`, `"output"`, `"roots"`.
        what: &'static str,
        /// The length the tree needs.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// An angle index given to a query is out of range.
    #[error("angle index {angle} is out of range (the tree has {n_angles} angles)")]
    AngleIndexOutOfRange {
        /// The index given.
        angle: usize,
        /// The number of angles of the tree.
        n_angles: usize,
    },
    /// A [`MovingFrames`](crate::MovingFrames) or
    /// [`FrameTransforms`](crate::FrameTransforms) was made for a tree of
    /// another shape (frame, angle or length count).
    #[error("{what}: made for a tree of another shape")]
    TreeMismatch {
        /// Which input: `"moving frames"` or `"reference"`.
        what: &'static str,
    },
    /// A pose given to
    /// [`fk_batch_moving`](crate::KinematicTree::fk_batch_moving) differs
    /// from the reference in an angle that drives a frame that does not
    /// move (whose reference transform would then be wrong for it).
    #[error(
        "pose {pose}: angle {angle} drives frames that do not move and differs from the reference"
    )]
    DiffersFromReference {
        /// Index of the pose in the batch.
        pose: usize,
        /// The angle index.
        angle: usize,
    },
    /// An input value (angle, length, root transform entry) is NaN or infinite.
    #[error("{what}[{index}] is not finite")]
    NonFiniteInput {
        /// Which input: `"angles"`, `"lengths"` or `"root"`.
        what: &'static str,
        /// Index of the first non-finite value in that input.
        index: usize,
    },
}
