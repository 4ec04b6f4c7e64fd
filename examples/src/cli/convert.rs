//! `posture convert`: a folder of raw 16-bit PNG frames to a sequence folder.

use std::fs;
use std::path::{Path, PathBuf};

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
    /// The sequence folder to write: a new or empty folder (or one holding
    /// a sequence, with --force). It is written under a temporary name
    /// beside it and renamed at the end, so a failed conversion leaves
    /// nothing behind.
    #[arg(long, value_name = "SEQUENCE_DIR")]
    pub out: PathBuf,
    /// Replace the sequence already in --out (once the new one is complete).
    #[arg(long)]
    pub force: bool,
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
    k.check_plausible()?;
    let opts = ConvertOptions {
        meta: SequenceMeta {
            fps: args.fps,
            ..SequenceMeta::default()
        },
        ..ConvertOptions::default()
    };
    let target = Target::check(&args.out, src, args.force)?;
    let n = match posture::convert_raw_frames_with(src, &k, &target.tmp, &opts) {
        Ok(summary) => summary.frames,
        Err(e) => {
            target.abandon();
            return Err(e.into());
        }
    };
    target.commit()?;
    println!(
        "{}",
        serde_json::json!({"frames": n, "out": args.out.to_string_lossy()})
    );
    Ok(())
}

/// Where `convert` writes: a temporary folder beside `--out`, renamed to it
/// at the end.
struct Target {
    out: PathBuf,
    tmp: PathBuf,
    /// `--out` holds a sequence that the new one replaces.
    replace: bool,
}

impl Target {
    fn check(out: &Path, src: &Path, force: bool) -> Result<Target, CliError> {
        let shown = out.display();
        let (o, s) = (
            std::path::absolute(out).map_err(|e| CliError::io(out, e))?,
            src.canonicalize().map_err(|e| CliError::io(src, e))?,
        );
        let o = o.canonicalize().unwrap_or(o);
        if o == s || o.starts_with(&s) {
            return Err(CliError::Usage(format!(
                "--out {shown}: is the frames folder {} or inside it (choose a folder outside it)",
                src.display()
            )));
        }
        let mut replace = false;
        if out.exists() {
            if !out.is_dir() {
                return Err(CliError::Usage(format!(
                    "--out {shown}: is a file, not a folder"
                )));
            }
            let empty = fs::read_dir(out)
                .map_err(|e| CliError::io(out, e))?
                .next()
                .is_none();
            let sequence = out.join("intrinsics.json").exists() || out.join("depth").is_dir();
            match (empty, sequence, force) {
                (true, _, _) => {}
                (false, true, true) => replace = true,
                (false, true, false) => {
                    return Err(CliError::Usage(format!(
                        "--out {shown}: already holds a sequence; give --force to replace it \
                         (once the new one is complete) or choose another folder"
                    )))
                }
                (false, false, _) => {
                    return Err(CliError::Usage(format!(
                        "--out {shown}: is a folder with other files in it; choose a new or \
                         empty folder"
                    )))
                }
            }
        }
        let name = o
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "sequence".into());
        let parent = o
            .parent()
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
        fs::create_dir_all(&parent).map_err(|e| CliError::io(&parent, e))?;
        let tmp = parent.join(format!(".{name}.partial-{}", std::process::id()));
        if tmp.exists() {
            fs::remove_dir_all(&tmp).map_err(|e| CliError::io(&tmp, e))?;
        }
        Ok(Target {
            out: o,
            tmp,
            replace,
        })
    }

    fn abandon(&self) {
        let _ = fs::remove_dir_all(&self.tmp);
    }

    fn commit(self) -> Result<(), CliError> {
        let old = self.tmp.with_extension("old");
        if self.replace {
            fs::rename(&self.out, &old).map_err(|e| CliError::io(&self.out, e))?;
        } else if self.out.is_dir() {
            // an empty folder: rename cannot replace it everywhere
            fs::remove_dir(&self.out).map_err(|e| CliError::io(&self.out, e))?;
        }
        if let Err(e) = fs::rename(&self.tmp, &self.out) {
            if self.replace {
                let _ = fs::rename(&old, &self.out);
            }
            self.abandon();
            return Err(CliError::io(&self.out, e));
        }
        if self.replace {
            fs::remove_dir_all(&old).map_err(|e| CliError::io(&old, e))?;
        }
        Ok(())
    }
}
