//! Denavit–Hartenberg kinematic trees (Denavit & Hartenberg 1955) and the
//! 15-joint human model of the seed paper, with forward kinematics (FK) that
//! is provably right and fast.
//!
//! - [`dh_transform`]: the standard (distal) DH transform of the paper's
//!   eq. 19, `A = Rz(theta) Tz(d) Tx(a) Rx(alpha)` (ERRATA item 10).
//! - [`KinematicTree`]: a validated, immutable table of frames
//!   ([`FrameSpec`]): fixed transforms or DH rows ([`DhRow`]) with
//!   `theta = sign * q[k] + offset` and distances that may be length slots
//!   ([`Param`]). Three FK paths that agree: [`KinematicTree::fk_reference`]
//!   (f64, nalgebra), [`KinematicTree::fk_fast`] (f32, glam) and
//!   [`KinematicTree::fk_batch`] (f32, 8 poses per SIMD group,
//!   structure-of-arrays: [`PoseBatch`] in, [`BatchPositions`] out).
//!   For poses that differ from a reference pose only in some angles (one
//!   limb searched at a time), [`KinematicTree::fk_batch_moving`] computes
//!   only the frames that depend on them ([`MovingFrames`]), from the
//!   reference's [`FrameTransforms`], bit for bit as `fk_batch` does.
//! - [`RootPose`]: the rigid transform from the body frame to the camera.
//! - [`HumanModel`]: the table of `docs/human-model.md` (20 angles, 8
//!   lengths, 15 joints plus `head`, rib points, anatomical limits, Winter's
//!   average-adult lengths); [`Joint`] names its joints.
//!
//! The model's table, conventions and sources are in the workspace's
//! `docs/human-model.md`; "ERRATA item n" is item n of `docs/errata.md`.
//!
//! FK writes into the caller's buffer: no allocation, no locks, no state in
//! the model.
//!
//! ```
//! use dh_skeleton::{HumanModel, Joint, RootPose};
//! use nalgebra::Matrix4;
//!
//! let model = HumanModel::new();
//! let tree = model.tree();
//! let l = HumanModel::default_lengths();
//! let q = [0.0; HumanModel::N_ANGLES];
//! let root = RootPose { translation: [0.0, 0.0, 2.5], rotation: [0.0; 3] };
//! let mut out = vec![Matrix4::zeros(); tree.frame_count()];
//! tree.fk_reference(&q, &l, &root.matrix(), &mut out).unwrap();
//!
//! // zero angles: standing, arms hanging; the left hand is l3 + l4 below the
//! // left shoulder
//! let at = |j: Joint| out[model.joint_frame(j)].column(3).xyz();
//! let drop = at(Joint::LeftShoulder) - at(Joint::LeftHand);
//! assert!((drop.z - (l[2] + l[3])).abs() < 1e-12 && drop.x.abs() < 1e-12);
//! assert!((at(Joint::CenterHip).z - 2.5).abs() < 1e-12);
//! ```
//!
//! # Dependencies
//! `nalgebra` (f64 reference matrices), `glam` (f32 SIMD vectors of the fast
//! path), `thiserror` (the error enum), `serde` (optional: the `serde`
//! feature makes the table round-trip through JSON).

mod batch;
mod compiled;
mod dh;
mod error;
mod fast;
mod human;
mod joint;
mod partial;
mod root;
#[cfg(feature = "serde")]
mod serde_impl;
mod spec;
mod tree;
mod trig;

/// The `glam` this crate's fast paths take and return (re-exported so callers
/// use the same version).
pub use glam;
/// The `nalgebra` of the reference path (re-exported likewise).
pub use nalgebra;

pub use batch::{BatchLengths, BatchPositions, BatchRoots, FrameColumn, PoseBatch, LANES};
pub use compiled::MAX_LIVE_TRANSFORMS;
pub use dh::dh_transform;
pub use error::Error;
pub use human::HumanModel;
pub use joint::{Joint, ParseJointError};
pub use partial::{FrameTransforms, MovingFrames};
pub use root::RootPose;
pub use spec::{DhRow, FrameKind, FrameSpec, Param, IDENTITY_ROTATION};
pub use tree::{KinematicTree, ResolvedFrame};
pub use trig::sin_cos;

/// The README's example, run as a doctest (so the README cannot go stale).
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
