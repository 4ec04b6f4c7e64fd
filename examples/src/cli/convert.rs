//! `posture convert`: a folder of raw 16-bit PNG frames to a sequence folder.

use std::path::PathBuf;

use clap::Args;
use posture::{ConvertOptions, Intrinsics, SequenceMeta};

use super::CliError;

/// Options of `posture convert`.
#[derive(Debug, Clone, Args)]
pub struct ConvertArgs {
    /// The folder of raw frames: 16-bit greyscale PNGs whose names end in
    /// their frame number.
    #[arg(value_name = "FRAMES_DIR")]
    pub frames: PathBuf,
    /// The sequence folder to write (must not hold a sequence yet).
    #[arg(long, value_name = "SEQUENCE_DIR")]
    pub out: PathBuf,
    /// Focal length along x, pixels.
    #[arg(long)]
    pub fx: f64,
    /// Focal length along y, pixels [default: --fx].
    #[arg(long)]
    pub fy: Option<f64>,
    /// Principal point x, pixels [default: width / 2 - 0.5].
    #[arg(long)]
    pub cx: Option<f64>,
    /// Principal point y, pixels [default: height / 2 - 0.5].
    #[arg(long)]
    pub cy: Option<f64>,
    /// Metres per depth unit (0.001: the PNGs hold millimetres).
    #[arg(long, default_value_t = 0.001)]
    pub depth_scale: f64,
    /// The frames' width in pixels: checked against the first frame
    /// [default: the first frame's].
    #[arg(long)]
    pub width: Option<u32>,
    /// The frames' height in pixels: checked against the first frame
    /// [default: the first frame's].
    #[arg(long)]
    pub height: Option<u32>,
    /// Frames per second, written to sequence.json [default: none written;
    /// the tools then assume 30].
    #[arg(long)]
    pub fps: Option<f64>,
}

/// `posture convert`.
pub fn convert(args: &ConvertArgs) -> Result<(), CliError> {
    let src = &args.frames;
    let frames = posture::list_raw_frames(src)?;
    let first = frames
        .first()
        .ok_or_else(|| CliError::Usage(format!("{}: no numbered PNG frames", src.display())))?;
    let img = posture::read_depth_png(&first.path)?;
    for (name, given, got) in [
        ("width", args.width, img.width()),
        ("height", args.height, img.height()),
    ] {
        if let Some(g) = given.filter(|&g| g != got) {
            return Err(CliError::Usage(format!(
                "--{name} {g}: the first frame {} is {}x{}",
                first.path.display(),
                img.width(),
                img.height()
            )));
        }
    }
    let k = Intrinsics {
        width: img.width(),
        height: img.height(),
        fx: args.fx,
        fy: args.fy.unwrap_or(args.fx),
        cx: args.cx.unwrap_or(f64::from(img.width()) / 2.0 - 0.5),
        cy: args.cy.unwrap_or(f64::from(img.height()) / 2.0 - 0.5),
        depth_scale: args.depth_scale,
    };
    k.validate()?;
    let opts = ConvertOptions {
        meta: SequenceMeta {
            fps: args.fps,
            ..SequenceMeta::default()
        },
        ..ConvertOptions::default()
    };
    let n = posture::convert_raw_frames_with(src, &k, &args.out, &opts)?.frames;
    println!(
        "{}",
        serde_json::json!({"frames": n, "out": args.out.to_string_lossy()})
    );
    Ok(())
}
