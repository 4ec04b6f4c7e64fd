//! Body condition: the floor, a posture label per frame, and fall alerts.
//!
//! - [`estimate_floor`]: the floor plane by sequential RANSAC, the lowest
//!   large plane near the expected up direction ([`FloorParams`]).
//! - [`PostureRules::classify`]: `standing`, `sitting`, `bending`, `lying` or
//!   `other` from a skeleton and the floor, by documented thresholds on the
//!   torso inclination, hip and head heights relative to the stature, and
//!   knee flexion; no training.
//! - [`FallDetector`]: a state machine over frames raising a [`FallEvent`]
//!   (onset and confirmation frames) on a fast descent of the top of the body
//!   that ends on the floor and stays there; it uses the skeleton when it is
//!   plausible and the foreground cloud's [`CloudSummary`] otherwise.
//!
//! Every threshold is a documented field with its source; the defaults are
//! for adults seen by a Kinect-class camera at 30 fps.

mod cloud;
mod fall;
mod fall_types;
mod floor;
mod rules;
mod track;

pub use cloud::CloudSummary;
pub use fall::{FallDetector, Observation};
pub use fall_types::{
    CheckedFallParams, FallConfirmation, FallEvent, FallParams, FallParamsError, FallSource,
};
pub use floor::{
    estimate_floor, estimate_floor_seeded, CheckedFloorParams, FloorEstimate, FloorParams,
    FloorParamsError,
};
pub use rules::{
    CheckedPostureRules, Classification, PostureFeatures, PostureRules, PostureRulesError,
};
