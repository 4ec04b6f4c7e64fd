//! A synthetic depth camera: BVH motion, a capsule body, a pinhole camera, a
//! floor and a wall, and a Kinect-like noise model, written as a sequence
//! folder with ground-truth joints.
//!
//! - [`Bvh`] reads a BVH file (`bvh.rs`) and maps its bones to the 16 joints
//!   of the sequence format (`mapping.rs`; the table is in
//!   [`Bvh`]'s docs); [`skeleton_bvh`] writes 16-joint skeletons as a BVH
//!   that it reads back to the same joints (`bvh_write.rs`).
//! - The body is a union of capsules along the bones (`body.rs`, radii per
//!   bone in [`BodyShape`]'s docs).
//! - [`CameraPlacement`] puts the camera relative to the subject's start
//!   position; [`SyntheticScene`] ray-casts the body, floor and wall per pixel
//!   (`render.rs`) and applies the [`NoiseModel`] (`noise.rs`).
//! - Because the tracker's initial step needs a T-pose and most CMU clips do
//!   not start with one, the scene starts with a T-pose built from the first
//!   frame of motion and blends it into the motion (`tpose.rs`).
//! - [`BodySurface::Mesh`] draws the MakeHuman mesh ([`MeshBody`],
//!   `mesh.rs`) instead of the capsules: posed from the same landmarks by
//!   linear blend skinning (`skin.rs`) and z-buffered (`raster.rs`).
//! - [`render_sequence`] writes it all as a sequence folder.
//!
//! Joint mapping (person's own left and right; the Character Creator `L`
//! bones are the left, checked on every clip):
//! shoulders = upper-arm bone heads, elbows = forearm heads, hands = the
//! centre of the palm, [`PALM_ALONG_HAND`] of the way from the wrist to the
//! middle finger's second knuckle, hips = thigh heads, knees = calf heads, feet = foot
//! (ankle) bone heads; `center_shoulder` and `center_hip` the midpoints of
//! left and right, `center_torso` the midpoint of those two; `head` the centre
//! of the head, [`HEAD_CENTRE_ABOVE_HEAD_BONE`] above the head bone's head
//! along the head's up axis.
//!
//! # Dependencies
//!
//! - `posture`: the sequence vocabulary (joints, intrinsics, floor) and the
//!   writer of the sequence folder.
//! - `glam`: the f32 vectors and quaternions of bones, capsules and rays.
//! - `rand`, `rand_pcg`: the noise's generator, a `Pcg64Mcg` seeded per
//!   frame from [`RenderConfig::seed`], so any frame renders alone to the
//!   same bytes.
//! - `rand_distr`: the standard normal deviates of the axial depth noise
//!   (`StandardNormal`, a ziggurat sampler), instead of a hand-written
//!   transform.
//! - `serde_json`: reading the MakeHuman rig and skin-weight files
//!   (`rig.cmu_mb.json`, `weights.cmu_mb.json`) of the mesh body; already
//!   the workspace's JSON library (`posture` writes its sequence files with it).
//! - `thiserror`: the error enum.

mod body;
mod bvh;
mod bvh_data;
mod bvh_parse;
mod bvh_write;
mod config;
mod error;
mod joints_motion;
mod level;
mod mapping;
mod mesh;
mod noise;
mod placement;
mod raster;
mod render;
mod scene;
mod skin;
mod surface;
mod tpose;

use std::path::Path;

pub use body::BodyShape;
pub use bvh::Bvh;
pub use bvh_parse::{MAX_BVH_DEPTH, MAX_BVH_FRAMES, MAX_BVH_JOINTS};
pub use bvh_write::{skeleton_bvh, BvhWorld};
pub use config::{GroundTruth, RenderConfig, DETACHED_FIRST_FRAME_JUMP};
pub use error::{BvhLimit, Error};
pub use joints_motion::{JointMotion, JointsFormat, MSR_ACTION3D_FPS, UTKINECT_ID_RATE};
pub use mapping::{HEAD_CENTRE_ABOVE_HEAD_BONE, PALM_ALONG_HAND};
pub use mesh::{MeshBody, MESH_OBJ, MESH_RIG, MESH_UNIT, MESH_WEIGHTS};
pub use noise::NoiseModel;
pub use placement::CameraPlacement;
pub use scene::{RenderedFrame, SyntheticScene, BELOW_FLOOR_SHARE};
pub use surface::BodySurface;

use posture::{SequenceMeta, SequenceWriter};

/// A tiny humanoid BVH for examples and tests: 21 joints with the original
/// CMU/MotionBuilder names (`Hips`, `LeftUpLeg`, `LeftArm`, ...),
/// centimetres, Y up, facing +Z; 3 frames at 30 fps: a T-pose, then the arms
/// lowering and the legs opening while the root moves forward.
pub const EXAMPLE_BVH: &str = include_str!("example.bvh");

/// What [`render_sequence`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderSummary {
    /// Frames written (`depth/000000.png` ..).
    pub frames: usize,
    /// Leading frames that are the T-pose and its blend into the motion.
    pub tpose_frames: usize,
    /// Frames per second.
    pub fps: f64,
    /// The BVH frame of the first frame of motion.
    pub first_source_frame: Option<usize>,
    /// Frames whose 16 joints all project inside the image.
    pub frames_in_view: usize,
    /// Nearest and farthest depth of `center_hip` over the frames, metres.
    pub hip_depth_range: (f32, f32),
}

/// Renders every frame of `bvh` with `cfg` into a new sequence folder
/// `out_dir`: `intrinsics.json`, `depth/NNNNNN.png`, `background.png`,
/// `joints.csv` (camera frame; the joints in view, or all 16 every frame,
/// as [`RenderConfig::truth`] says) and
/// `sequence.json` (fps, floor plane, provenance). A folder that already
/// holds a sequence is refused ([`SequenceWriter::create`]); see
/// [`rerender_sequence`] to replace it.
pub fn render_sequence(
    bvh: &Bvh,
    cfg: &RenderConfig,
    out_dir: &Path,
) -> Result<RenderSummary, Error> {
    render_into(bvh, cfg, BodySurface::Capsules, out_dir, false)
}

/// [`render_sequence`] drawing the body as `surface` (the capsules or the
/// MakeHuman mesh); the ground truth is the same.
pub fn render_sequence_with_surface(
    bvh: &Bvh,
    cfg: &RenderConfig,
    surface: BodySurface,
    out_dir: &Path,
) -> Result<RenderSummary, Error> {
    render_into(bvh, cfg, surface, out_dir, false)
}

/// [`render_sequence`] into a folder that may hold a sequence already: its
/// files are replaced ([`SequenceWriter::replace`]; other files are left
/// alone).
pub fn rerender_sequence(
    bvh: &Bvh,
    cfg: &RenderConfig,
    out_dir: &Path,
) -> Result<RenderSummary, Error> {
    render_into(bvh, cfg, BodySurface::Capsules, out_dir, true)
}

/// Renders a recorded joint motion ([`JointMotion`]: MSR Action3D or
/// UTKinect skeletons) with `cfg` into a new sequence folder, as
/// [`render_sequence`] renders a BVH. The body's proportions are the
/// recording's; its frames are the recording's (set
/// [`RenderConfig::frame_step`] to 1 to keep every one).
pub fn render_joints_sequence(
    motion: &JointMotion,
    cfg: &RenderConfig,
    out_dir: &Path,
) -> Result<RenderSummary, Error> {
    render_joints_sequence_with_surface(motion, cfg, BodySurface::Capsules, out_dir)
}

/// [`render_joints_sequence`] drawing the body as `surface`.
pub fn render_joints_sequence_with_surface(
    motion: &JointMotion,
    cfg: &RenderConfig,
    surface: BodySurface,
    out_dir: &Path,
) -> Result<RenderSummary, Error> {
    let scene = SyntheticScene::from_joints_with_surface(motion, cfg, surface)?;
    let what = format!(
        "{} ({} frames without a skeleton left out)",
        motion.path().display(),
        motion.skipped_frames()
    );
    write_scene(&scene, &what, "recorded frames", cfg, out_dir, false)
}

fn render_into(
    bvh: &Bvh,
    cfg: &RenderConfig,
    surface: BodySurface,
    out_dir: &Path,
    replace: bool,
) -> Result<RenderSummary, Error> {
    let scene = SyntheticScene::with_surface(bvh, cfg, surface)?;
    let what = bvh.path().display().to_string();
    write_scene(&scene, &what, "BVH frames", cfg, out_dir, replace)
}

fn write_scene(
    scene: &SyntheticScene,
    what: &str,
    frames_are: &str,
    cfg: &RenderConfig,
    out_dir: &Path,
    replace: bool,
) -> Result<RenderSummary, Error> {
    let source = format!(
        "synthetic: {} rendered by posture::synth ({}, height x{}, girth x{}; camera {} m \
         away, {} m high, yaw {} deg, pitch {} deg; seed {}); frames 0-{} are a T-pose and its \
         blend into the motion, then {frames_are} {}.. every {}; joints.csv: {}",
        what,
        scene.surface().describe(),
        cfg.body.height_scale,
        cfg.body.girth_scale,
        cfg.camera.distance,
        cfg.camera.height,
        cfg.camera.yaw_deg,
        cfg.camera.pitch_deg,
        cfg.seed,
        scene.tpose_frames().saturating_sub(1),
        scene.source_frame(scene.tpose_frames()).unwrap_or(0),
        cfg.frame_step,
        match cfg.truth {
            GroundTruth::InView => "the joints in view",
            GroundTruth::All => "every joint",
        },
    );
    let meta = SequenceMeta {
        fps: Some(scene.fps()),
        floor: Some(scene.floor_plane().coefficients()),
        source: Some(source),
    };
    let mut writer = if replace {
        SequenceWriter::replace(out_dir, &scene.intrinsics(), &meta)?
    } else {
        SequenceWriter::create(out_dir, &scene.intrinsics(), &meta)?
    };
    writer.write_background(&scene.background())?;
    let mut joints = Vec::with_capacity(scene.frame_count());
    let mut in_view = 0;
    let mut range = (f32::INFINITY, f32::NEG_INFINITY);
    for i in 0..scene.frame_count() {
        let frame = scene.render(i)?;
        let n = writer.write_frame(&frame.depth)?;
        if let Some(hip) = frame.joints.get(posture::Joint::CenterHip) {
            range = (range.0.min(hip.z), range.1.max(hip.z));
        }
        in_view += usize::from(scene.joints_in_view(i)?);
        joints.push((n, scene.truth(i)?));
    }
    writer.finish(Some(&joints), None)?;
    Ok(RenderSummary {
        frames: scene.frame_count(),
        tpose_frames: scene.tpose_frames(),
        fps: scene.fps(),
        first_source_frame: scene.source_frame(scene.tpose_frames()),
        frames_in_view: in_view,
        hip_depth_range: range,
    })
}
