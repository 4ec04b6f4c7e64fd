//! `posture render`: a synthetic depth sequence from a BVH clip.

use std::path::Path;

use posture_synth::{
    render_joints_sequence, render_sequence, Bvh, GroundTruth, JointMotion, JointsFormat,
    NoiseModel, RenderConfig,
};

use crate::cli::{Args, CliError};

/// The render options of the command line applied to the default
/// configuration.
pub fn render_config(args: &Args) -> Result<RenderConfig, CliError> {
    let mut cfg = RenderConfig::default();
    cfg.width = args.parsed("width", cfg.width)?;
    cfg.height = args.parsed("height", cfg.height)?;
    cfg.focal = args.parsed("focal", cfg.focal)?;
    cfg.camera.distance = args.parsed("distance", cfg.camera.distance)?;
    cfg.camera.height = args.parsed("camera-height", cfg.camera.height)?;
    cfg.camera.yaw_deg = args.parsed("yaw", cfg.camera.yaw_deg)?;
    cfg.camera.pitch_deg = args.parsed("pitch", cfg.camera.pitch_deg)?;
    cfg.body.height_scale = args.parsed("body-scale", cfg.body.height_scale)?;
    cfg.body.girth_scale = args.parsed("girth-scale", cfg.body.girth_scale)?;
    cfg.seed = args.parsed("seed", cfg.seed)?;
    cfg.frame_step = args.parsed("step", cfg.frame_step)?;
    cfg.start_frame = args.parsed("start", cfg.start_frame)?;
    if let Some(n) = args.value("frames") {
        cfg.max_frames = Some(
            n.parse()
                .map_err(|_| CliError::Usage(format!("--frames: cannot parse {n:?}")))?,
        );
    }
    cfg.tpose_hold = args.parsed("hold", cfg.tpose_hold)?;
    cfg.tpose_blend = args.parsed("blend", cfg.tpose_blend)?;
    if let Some(w) = args.value("wall") {
        cfg.wall = Some(
            w.parse()
                .map_err(|_| CliError::Usage(format!("--wall: cannot parse {w:?}")))?,
        );
    }
    if args.flag("no-floor") {
        cfg.floor = false;
    }
    match args.value("truth") {
        None => {}
        Some("in-view") => cfg.truth = GroundTruth::InView,
        Some("all") => cfg.truth = GroundTruth::All,
        Some(other) => {
            return Err(CliError::Usage(format!(
                "--truth: expected in-view or all, got {other:?}"
            )))
        }
    }
    match args.value("noise") {
        None => {}
        Some("kinect") => cfg.noise = NoiseModel::kinect_v1(),
        Some("none") => cfg.noise = NoiseModel::none(),
        Some(other) => {
            return Err(CliError::Usage(format!(
                "--noise: expected kinect or none, got {other:?}"
            )))
        }
    }
    Ok(cfg)
}

/// `posture render <file.bvh> --out <dir> [options]`.
pub fn render_command(args: &Args) -> Result<(), CliError> {
    args.only(&[
        "out",
        "width",
        "height",
        "focal",
        "distance",
        "camera-height",
        "yaw",
        "pitch",
        "body-scale",
        "girth-scale",
        "noise",
        "seed",
        "step",
        "start",
        "frames",
        "hold",
        "blend",
        "wall",
        "no-floor",
        "truth",
        "sensor-camera",
    ])?;
    let motion_path = Path::new(args.single_positional("BVH or joints file")?);
    let out = args
        .value("out")
        .ok_or_else(|| CliError::Usage("render needs --out <sequence-dir>".into()))?;
    let mut cfg = render_config(args)?;
    let summary = if JointsFormat::from_path(motion_path).is_some() {
        // recorded skeletons: every recorded frame unless --step says otherwise
        cfg.frame_step = args.parsed("step", 1)?;
        if let Some(back) = args.value("sensor-camera") {
            cfg.recorded_camera = Some(back.parse().map_err(|_| {
                CliError::Usage(format!(
                    "--sensor-camera: cannot parse {back:?} (metres back)"
                ))
            })?);
        }
        let motion = JointMotion::load(motion_path)?;
        render_joints_sequence(&motion, &cfg, Path::new(out))?
    } else {
        let bvh = Bvh::load(motion_path)?;
        render_sequence(&bvh, &cfg, Path::new(out))?
    };
    println!(
        "{}",
        serde_json::json!({"frames": summary.frames, "out": out})
    );
    Ok(())
}
