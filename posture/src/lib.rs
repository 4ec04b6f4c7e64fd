//! Unsupervised human posture recognition from depth cameras.
//!
//! Each frame's foreground point cloud is compressed into a graph by GNG-U2
//! (Toda et al. 2016, crate [`gng`]), and a 15-joint Denavit–Hartenberg human
//! model (crate [`dh_skeleton`]) is fitted to the graph by particle swarm
//! optimisation (crate [`pso`]).

pub mod anthropometry;
pub mod body;
mod camera;
pub mod condition;
mod depth;
mod error;
pub mod eval;
pub mod fitness;
pub mod foreground;
mod label;
pub mod pipeline;
mod plane;
pub mod run;
mod sequence;
mod skeleton;
pub mod tracker;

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
pub use foreground::{
    median_filter, median_filter_reference, BackgroundModel, CheckedForegroundParams, Foreground,
    ForegroundExtractor, ForegroundParams, ForegroundParamsError, RunningBackground,
};
pub use label::{Label, ParseLabelError};
pub use pipeline::{
    CheckedPipelineParams, FrameOutput, Pipeline, PipelineParams, PipelineParamsError, StageTimings,
};
pub use plane::Plane;
pub use sequence::{
    convert_raw_frames, convert_raw_frames_with, convert_urfd_sequence, frame_file_name,
    list_raw_frames, read_depth_png, read_intrinsics, read_joints_csv, read_labels_csv, read_meta,
    read_urfd_labels, urfd_intrinsics, write_depth_png, write_intrinsics, write_joints_csv,
    write_labels_csv, write_meta, ConvertOptions, ConvertSummary, RawFrame, Sequence, SequenceMeta,
    SequenceWriter, JOINTS_HEADER, LABELS_HEADER,
};
pub use sequence::{
    push_joint_rows, push_label_row, read_depth_png_sized, FPS_RANGE, MAX_COORDINATE,
    MAX_PNG_PIXELS, MAX_PNG_SIDE,
};
pub use skeleton::{JointSet, Skeleton};
pub use tracker::{
    CheckedTrackerParams, Fit, TrackStatus, Tracker, TrackerParams, TrackerParamsError,
};

/// The README's example, run as a doctest (so the README cannot go stale).
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
