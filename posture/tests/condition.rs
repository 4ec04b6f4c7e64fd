//! Integration tests of the body-condition module: posture rules on
//! hand-built skeletons, the floor estimator on synthetic scenes, the fall
//! detector on synthetic motions (skeleton and cloud), and the real UR Fall
//! recording when the shared data is present.

#[path = "condition/body.rs"]
mod body;
#[path = "condition/fall.rs"]
mod fall;
#[path = "condition/floor.rs"]
mod floor;
#[path = "condition/rules.rs"]
mod rules;
#[path = "condition/urfd.rs"]
mod urfd;
