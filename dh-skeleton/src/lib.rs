//! Denavit–Hartenberg kinematic trees (Denavit & Hartenberg 1955) and the
//! 15-joint human model of the seed paper.

mod joint;

pub use joint::{Joint, ParseJointError};

/// Errors of the `dh-skeleton` crate (placeholder until the tree lands).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {}
