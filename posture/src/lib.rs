//! Unsupervised human posture recognition from depth cameras.
//!
//! Each frame's foreground point cloud is compressed into a graph by GNG-U2
//! (Toda et al. 2016, crate [`gng`]), and a 15-joint Denavit–Hartenberg human
//! model (crate [`dh_skeleton`]) is fitted to the graph by particle swarm
//! optimisation (crate [`pso`]).

mod camera;
mod depth;
mod error;
mod label;
mod plane;
mod skeleton;

pub use camera::Intrinsics;
pub use depth::DepthImage;
pub use dh_skeleton::Joint;
pub use error::Error;
pub use label::{Label, ParseLabelError};
pub use plane::Plane;
pub use skeleton::{JointSet, Skeleton};
