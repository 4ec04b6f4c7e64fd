//! Unsupervised human posture recognition from depth cameras.
//!
//! Each frame's foreground point cloud is compressed into a graph by GNG-U2
//! (Toda et al. 2016, crate [`gng`]), and a 15-joint Denavit–Hartenberg human
//! model (crate [`dh_skeleton`]) is fitted to the graph by particle swarm
//! optimisation (crate [`pso`]).
//!
//! Every item has one path. The stages' types (sequence files, foreground,
//! pipeline, tracker, condition, evaluation) are at the crate root; four
//! namespaces hold what has many parts: [`body`] (the fitted body model),
//! [`fitness`] (its terms and the cost model), [`anthropometry`] (the body
//! proportions, each with its source) and [`run`] (whole sequences). Every
//! parameter struct is checked into a checked form, with an error variant
//! per broken invariant ([`Error::ForegroundParams`],
//! [`Error::TrackerParams`], ...).

pub mod anthropometry;
pub mod body;
mod camera;
mod condition;
mod depth;
mod error;
mod eval;
pub mod fitness;
mod foreground;
mod label;
mod pipeline;
mod plane;
pub mod run;
mod sequence;
mod skeleton;
mod tracker;

// One path per item: the stages' types, re-exported from private modules.
// The four public namespaces above are not repeated here.

pub use camera::{Intrinsics, MAX_IMAGE_SIDE};
pub use condition::{
    estimate_floor, estimate_floor_seeded, CheckedFallParams, CheckedFloorParams,
    CheckedPostureRules, Classification, CloudSummary, FallConfirmation, FallDetector, FallEvent,
    FallParams, FallParamsError, FallSource, FloorEstimate, FloorParams, FloorParamsError,
    Observation, PostureFeatures, PostureRules, PostureRulesError,
};
pub use depth::DepthImage;
pub use dh_skeleton::Joint;
pub use error::Error;
pub use eval::{Accuracy, PCK_THRESHOLD};
pub use foreground::{
    median_filter, median_filter_reference, BackgroundModel, CheckedForegroundParams, Foreground,
    ForegroundExtractor, ForegroundParams, ForegroundParamsError, RunningBackground,
};
pub use label::{Label, ParseLabelError};
pub use pipeline::{
    depth_points, CheckedPipelineParams, FrameOutput, Pipeline, PipelineParams,
    PipelineParamsError, StageTimings,
};
pub use plane::Plane;
pub use sequence::{
    convert_raw_frames, convert_raw_frames_with, convert_urfd_sequence, frame_file_name,
    list_raw_frames, push_joint_rows, push_label_row, read_depth_png, read_depth_png_sized,
    read_intrinsics, read_joints_csv, read_labels_csv, read_meta, read_urfd_labels,
    urfd_intrinsics, write_depth_png, write_intrinsics, write_joints_csv, write_labels_csv,
    write_meta, ConvertOptions, ConvertSummary, RawFrame, Sequence, SequenceMeta, SequenceWriter,
    FPS_RANGE, JOINTS_HEADER, LABELS_HEADER, MAX_COORDINATE, MAX_PNG_PIXELS, MAX_PNG_SIDE,
};
pub use skeleton::{JointSet, Skeleton};
pub use tracker::{
    tpose_angles, CheckedTrackerParams, Fit, TrackStatus, Tracker, TrackerParams,
    TrackerParamsError, MAX_POLISH_ROUNDS,
};

/// The README's example, run as a doctest (so the README cannot go stale).
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
