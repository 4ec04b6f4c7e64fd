//! `posture render`: a synthetic depth sequence from a BVH clip. Only the
//! command line is here; the renderer is the library's.

use std::path::PathBuf;
use std::sync::Arc;

use clap::{Args, ValueEnum};
use posture_synth::{
    render_joints_sequence_with_surface, render_sequence_with_surface, BodySurface, Bvh,
    GroundTruth, JointMotion, JointsFormat, MeshBody, NoiseModel, RenderConfig,
};

use crate::cli::CliError;

/// At most this many frames of T-pose hold or blend: a longer still pose
/// says nothing more, and the renderer keeps the poses in memory.
pub const MAX_TPOSE_FRAMES: usize = 100_000;
/// At most this many output frames (`--frames`).
pub const MAX_FRAMES: usize = 1_000_000;
/// At most this many BVH frames per output frame, or to start at.
pub const MAX_STEP: usize = 1_000_000;

fn count(max: usize) -> clap::builder::RangedU64ValueParser<usize> {
    clap::builder::RangedU64ValueParser::<usize>::new().range(0..=max as u64)
}

fn positive(max: usize) -> clap::builder::RangedU64ValueParser<usize> {
    clap::builder::RangedU64ValueParser::<usize>::new().range(1..=max as u64)
}

/// The sensor noise of `--noise`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum NoiseArg {
    /// Kinect v1: depth-dependent noise, quantisation, dropouts at edges.
    Kinect,
    /// Exact depth.
    None,
}

/// The ground truth of `--truth`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TruthArg {
    /// Only the joints that project inside the image.
    InView,
    /// All 16 joints in every frame.
    All,
}

/// The body surface of `--body`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BodyArg {
    /// 20 capsules along the bones.
    Capsule,
    /// The MakeHuman mesh (read from --mesh-dir), skinned to the motion.
    Mesh,
}

/// Options of `posture render`.
#[derive(Debug, Clone, Args)]
pub struct RenderArgs {
    /// The motion: a BVH clip, or recorded Kinect skeletons (MSR Action3D
    /// `*_skeleton3D.txt`, UTKinect-Action3D `joints_*.txt`), which drive
    /// the body with the recording's own proportions.
    #[arg(value_name = "MOTION_FILE")]
    pub bvh: PathBuf,
    /// The sequence folder to write (must not hold a sequence yet).
    #[arg(long, value_name = "SEQUENCE_DIR")]
    pub out: PathBuf,
    /// Image width, pixels (16 to 4096).
    #[arg(long, default_value_t = RenderConfig::default().width)]
    pub width: u32,
    /// Image height, pixels (16 to 4096).
    #[arg(long, default_value_t = RenderConfig::default().height)]
    pub height: u32,
    /// Focal length, pixels (fx = fy; principal point at the centre).
    #[arg(long, default_value_t = RenderConfig::default().focal)]
    pub focal: f64,
    /// Camera distance from the subject's start, metres.
    #[arg(long, default_value_t = RenderConfig::default().camera.distance)]
    pub distance: f32,
    /// Camera height above the floor, metres.
    #[arg(long, default_value_t = RenderConfig::default().camera.height)]
    pub camera_height: f32,
    /// Camera yaw about the subject, degrees (negative: to the subject's right).
    #[arg(long, default_value_t = RenderConfig::default().camera.yaw_deg, allow_negative_numbers = true)]
    pub yaw: f32,
    /// Camera tilt down, degrees.
    #[arg(long, default_value_t = RenderConfig::default().camera.pitch_deg, allow_negative_numbers = true)]
    pub pitch: f32,
    /// Body height scale (0.5 to 1.5; 1 is the clip's rig).
    #[arg(long, default_value_t = RenderConfig::default().body.height_scale)]
    pub body_scale: f32,
    /// Body girth scale (0.5 to 2).
    #[arg(long, default_value_t = RenderConfig::default().body.girth_scale)]
    pub girth_scale: f32,
    /// Sensor noise.
    #[arg(long, value_enum, default_value_t = NoiseArg::Kinect)]
    pub noise: NoiseArg,
    /// Seed of the noise; the same seed gives bit-identical frames.
    #[arg(long, default_value_t = RenderConfig::default().seed)]
    pub seed: u64,
    /// Motion frames per output frame [default: 2 for a BVH (60 fps clips
    /// into 30 fps), 1 for recorded skeletons].
    #[arg(long, value_parser = positive(MAX_STEP))]
    pub step: Option<usize>,
    /// Recorded skeletons only: the camera where the recording's sensor was,
    /// looking the same way but level (a tilted recording is levelled),
    /// moved this many metres back along its axis
    /// (0 to 10), instead of the placement options (--distance, --yaw, ...).
    #[arg(long, value_name = "METRES_BACK")]
    pub sensor_camera: Option<f64>,
    /// The first BVH frame of motion.
    #[arg(long, default_value_t = RenderConfig::default().start_frame, value_parser = count(MAX_STEP))]
    pub start: usize,
    /// At most this many output frames, T-pose included [default: the whole clip].
    #[arg(long, value_parser = positive(MAX_FRAMES))]
    pub frames: Option<usize>,
    /// Output frames of T-pose before the motion (at most 100000).
    #[arg(long, default_value_t = RenderConfig::default().tpose_hold, value_parser = count(MAX_TPOSE_FRAMES))]
    pub hold: usize,
    /// Output frames of the blend from the T-pose into the motion (at most 100000).
    #[arg(long, default_value_t = RenderConfig::default().tpose_blend, value_parser = count(MAX_TPOSE_FRAMES))]
    pub blend: usize,
    /// A wall this many metres behind the subject's start [default: 1.5].
    #[arg(long)]
    pub wall: Option<f32>,
    /// Render no floor.
    #[arg(long)]
    pub no_floor: bool,
    /// Which joints joints.csv holds.
    #[arg(long, value_enum, default_value_t = TruthArg::InView)]
    pub truth: TruthArg,
    /// The body drawn around the motion's joints (the ground truth is the
    /// same either way).
    #[arg(long, value_enum, default_value_t = BodyArg::Capsule)]
    pub body: BodyArg,
    /// The MakeHuman mesh folder for --body mesh (base.obj, rig.cmu_mb.json,
    /// weights.cmu_mb.json) [default: $POSTURE_DATA_DIR/makehuman, else
    /// ../shared/data/makehuman].
    #[arg(long, value_name = "DIR")]
    pub mesh_dir: Option<PathBuf>,
}

/// The mesh folder: `--mesh-dir`, else `$POSTURE_DATA_DIR/makehuman`, else
/// `../shared/data/makehuman` from the current directory.
pub fn mesh_dir(args: &RenderArgs) -> PathBuf {
    args.mesh_dir.clone().unwrap_or_else(|| {
        std::env::var_os("POSTURE_DATA_DIR")
            .map_or_else(|| PathBuf::from("../shared/data"), PathBuf::from)
            .join("makehuman")
    })
}

/// The body surface the options ask for (loading the mesh for `mesh`).
pub fn body_surface(args: &RenderArgs) -> Result<BodySurface, CliError> {
    Ok(match args.body {
        BodyArg::Capsule => BodySurface::Capsules,
        BodyArg::Mesh => BodySurface::Mesh(Arc::new(MeshBody::load(&mesh_dir(args))?)),
    })
}

/// The render options of the command line applied to the default
/// configuration.
pub fn render_config(args: &RenderArgs) -> Result<RenderConfig, CliError> {
    let mut cfg = RenderConfig {
        width: args.width,
        height: args.height,
        focal: args.focal,
        seed: args.seed,
        frame_step: args.step.unwrap_or(RenderConfig::default().frame_step),
        recorded_camera: args.sensor_camera,
        start_frame: args.start,
        tpose_hold: args.hold,
        tpose_blend: args.blend,
        ..RenderConfig::default()
    };
    cfg.camera.distance = args.distance;
    cfg.camera.height = args.camera_height;
    cfg.camera.yaw_deg = args.yaw;
    cfg.camera.pitch_deg = args.pitch;
    cfg.body.height_scale = args.body_scale;
    cfg.body.girth_scale = args.girth_scale;
    if args.frames.is_some() {
        cfg.max_frames = args.frames;
    }
    if args.wall.is_some() {
        cfg.wall = args.wall;
    }
    if args.no_floor {
        cfg.floor = false;
    }
    cfg.truth = match args.truth {
        TruthArg::InView => GroundTruth::InView,
        TruthArg::All => GroundTruth::All,
    };
    cfg.noise = match args.noise {
        NoiseArg::Kinect => NoiseModel::kinect_v1(),
        NoiseArg::None => NoiseModel::none(),
    };
    Ok(cfg)
}

/// `posture render <motion-file> --out <dir> [options]`.
pub fn render_command(args: &RenderArgs) -> Result<(), CliError> {
    let mut cfg = render_config(args)?;
    let surface = body_surface(args)?;
    let body = surface.describe();
    let summary = if JointsFormat::from_path(&args.bvh).is_some() {
        // recorded skeletons: every recorded frame unless --step says otherwise
        cfg.frame_step = args.step.unwrap_or(1);
        let motion = JointMotion::load(&args.bvh)?;
        render_joints_sequence_with_surface(&motion, &cfg, surface, &args.out)?
    } else {
        let bvh = Bvh::load(&args.bvh)?;
        render_sequence_with_surface(&bvh, &cfg, surface, &args.out)?
    };
    println!(
        "{}",
        serde_json::json!({"frames": summary.frames, "out": args.out.to_string_lossy(), "body": body})
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct T {
        #[command(flatten)]
        r: RenderArgs,
    }

    fn parse(list: &[&str]) -> RenderArgs {
        T::try_parse_from(["render", "clip.bvh", "--out", "o"].iter().chain(list))
            .unwrap()
            .r
    }

    #[test]
    fn the_body_is_the_capsules_unless_asked_and_a_missing_mesh_is_named() {
        let a = parse(&[]);
        assert_eq!(a.body, BodyArg::Capsule);
        assert!(matches!(body_surface(&a), Ok(BodySurface::Capsules)));
        let a = parse(&["--body", "mesh", "--mesh-dir", "/nonexistent/mh"]);
        assert_eq!(mesh_dir(&a), PathBuf::from("/nonexistent/mh"));
        let e = body_surface(&a).unwrap_err().to_string();
        assert!(e.contains("/nonexistent/mh/base.obj"), "{e}");
        assert!(T::try_parse_from(["render", "c.bvh", "--out", "o", "--body", "cube"]).is_err());
    }
}
