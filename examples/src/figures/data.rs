//! Where the data and the pictures live, the motion clips, and depth
//! recordings ready for the pipeline.

use std::path::{Path, PathBuf};

use posture::Accuracy;
use posture::{
    estimate_floor_seeded, BackgroundModel, DepthImage, FloorParams, ForegroundExtractor,
    ForegroundParams, Intrinsics, JointSet, Plane, RunningBackground, Skeleton,
};
use posture_synth::{Bvh, RenderConfig, SyntheticScene};

/// The shared data folder: `$POSTURE_DATA_DIR`, else
/// `<workspace>/../shared/data`.
#[must_use]
pub fn data_dir() -> PathBuf {
    std::env::var_os("POSTURE_DATA_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"))
}

/// The `--out <dir>` option every figure example takes (clap; flatten it
/// into the example's own command line).
#[derive(Debug, Clone, clap::Args)]
pub struct OutArg {
    /// Folder for the picture and its table.
    #[arg(long, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
}

/// The command line of a figure example that takes only `--out`.
#[derive(Debug, Clone, clap::Parser)]
pub struct FigureCli {
    /// Where to write.
    #[command(flatten)]
    pub out: OutArg,
}

/// The options of the examples that track one sequence folder against
/// its ground truth (`tracker_sweep`, `oracle_probe`).
#[derive(Debug, Clone, clap::Args)]
pub struct SequenceProbe {
    /// The sequence folder (with a joints.csv).
    #[arg(value_name = "SEQUENCE_DIR")]
    pub sequence: PathBuf,
    /// Frames at the start left out of the scores.
    #[arg(long, default_value_t = 30)]
    pub skip: usize,
    /// One line per frame on stderr.
    #[arg(long)]
    pub verbose: bool,
}

/// The output folder of a figure example that takes only `--out <dir>`
/// (default `out`); `--help` and a bad option exit as clap does.
#[must_use]
pub fn out_dir() -> PathBuf {
    <FigureCli as clap::Parser>::parse().out.out
}

/// A motion clip: the CMU clip `name` (for example `"002_06"`) from
/// `<data>/cmu-mocap/`, or `None` when it is not there.
pub fn cmu_clip(name: &str) -> Result<Option<Bvh>, posture_synth::Error> {
    let path = data_dir().join("cmu-mocap").join(format!("{name}.bvh"));
    if path.is_file() {
        Bvh::load(&path).map(Some)
    } else {
        Ok(None)
    }
}

/// The clip bundled with the examples (CMU subject 2, trial 1: a walk).
pub fn bundled_clip() -> Result<Bvh, posture_synth::Error> {
    Bvh::parse(crate::demo::BUNDLED_CLIP)
}

/// The UR Fall sequence `fall-01` frames folder, when present.
#[must_use]
pub fn urfd_fall01() -> Option<PathBuf> {
    let dir = data_dir().join("urfd").join("fall-01");
    dir.is_dir().then_some(dir)
}

/// The render configuration of the walk 02_01 in the accuracy table of
/// `benches/BENCHMARKS.md` (`benches/scripts/accuracy.sh`): the defaults
/// with the camera 4.5 m from the start, 30 degrees to the walker's right
/// (`yaw -30`), so that the walker comes towards it at an angle; only the
/// first 86 frames (the T-pose prefix and 56 frames of walking), after which
/// the walker passes beside the camera and out of view.
#[must_use]
pub fn walk_config() -> RenderConfig {
    let mut cfg = RenderConfig {
        max_frames: Some(86),
        ..RenderConfig::default()
    };
    cfg.camera.yaw_deg = -30.0;
    cfg.camera.distance = 4.5;
    cfg
}

/// The UR Fall recording `fall-01` made ready for the pipeline: its frames,
/// a background learned from frames sampled over the recording, and the
/// floor found by RANSAC in that background.
#[derive(Debug, Clone)]
pub struct UrFall {
    /// The camera ([`posture::urfd_intrinsics`]).
    pub intrinsics: Intrinsics,
    /// `(source frame number, depth)` in order.
    pub frames: Vec<(u64, DepthImage)>,
    /// The learned background.
    pub background: RunningBackground,
    /// The floor, when RANSAC found one.
    pub floor: Option<Plane>,
}

impl UrFall {
    /// Reads `fall-01` from the data folder; `None` when it is absent.
    pub fn load() -> Result<Option<Self>, posture::Error> {
        let Some(dir) = urfd_fall01() else {
            return Ok(None);
        };
        let k = posture::urfd_intrinsics();
        let mut frames = Vec::new();
        for f in posture::list_raw_frames(&dir)? {
            frames.push((f.number, posture::read_depth_png(&f.path)?));
        }
        let p = ForegroundParams::default();
        let step = frames.len().div_ceil(p.learn_frames).max(1);
        let sample: Vec<DepthImage> = frames.iter().step_by(step).map(|f| f.1.clone()).collect();
        let background = RunningBackground::learn(&sample, &k, &p)?;
        let img = background.to_image(k.depth_scale)?;
        let scene = posture::depth_points(&k, &img, 2);
        let floor = estimate_floor_seeded(&scene, &FloorParams::default())
            .ok()
            .map(|e| e.plane);
        Ok(Some(UrFall {
            intrinsics: k,
            frames,
            background,
            floor,
        }))
    }

    /// The frame with source number `number`.
    #[must_use]
    pub fn frame(&self, number: u64) -> Option<&DepthImage> {
        self.frames
            .iter()
            .find(|(n, _)| *n == number)
            .map(|(_, d)| d)
    }
}

/// The mean distance between estimated and true joints over the 15 scored
/// joints of one frame (metres); `None` without an estimate or truth.
#[must_use]
pub fn frame_mpjpe(estimate: Option<&Skeleton>, truth: &JointSet) -> Option<f64> {
    let mut acc = Accuracy::default();
    estimate?;
    acc.add(estimate, truth);
    acc.mpjpe()
}

/// Depth frames of one recording with what the foreground extraction
/// needs, real or rendered.
#[derive(Debug, Clone)]
pub struct Clip {
    /// What the frames are (for titles).
    pub source: String,
    /// The camera.
    pub intrinsics: Intrinsics,
    /// The frames, in order.
    pub frames: Vec<DepthImage>,
    /// The frame number to print for each frame.
    pub numbers: Vec<u64>,
    /// Ground-truth joints per frame (rendered clips).
    pub truth: Option<Vec<JointSet>>,
    /// The background model.
    pub background: BackgroundModel,
    /// The floor, when known.
    pub floor: Option<Plane>,
    /// Leading frames that are the rendered T-pose and its blend (0 for real
    /// recordings).
    pub tpose_frames: usize,
}

impl Clip {
    /// The first `count` frames (all when `None`) of `bvh` rendered with
    /// `cfg`.
    pub fn rendered(
        bvh: &Bvh,
        cfg: &RenderConfig,
        count: Option<usize>,
        source: &str,
    ) -> Result<Self, posture_synth::Error> {
        let scene = SyntheticScene::new(bvh, cfg)?;
        let n = count.map_or(scene.frame_count(), |c| c.min(scene.frame_count()));
        let mut frames = Vec::with_capacity(n);
        let mut truth = Vec::with_capacity(n);
        for i in 0..n {
            let f = scene.render(i)?;
            frames.push(f.depth);
            truth.push(f.joints);
        }
        Ok(Clip {
            source: source.to_string(),
            intrinsics: scene.intrinsics(),
            frames,
            numbers: (0..n as u64).collect(),
            truth: Some(truth),
            background: BackgroundModel::Image(scene.background()),
            floor: Some(scene.floor_plane()),
            tpose_frames: scene.tpose_frames().min(n),
        })
    }

    /// The UR Fall recording as a clip (no ground truth).
    #[must_use]
    pub fn from_ur_fall(ur: &UrFall) -> Self {
        Clip {
            source: "UR Fall fall-01 (real Kinect v1, 640x480)".to_string(),
            intrinsics: ur.intrinsics,
            frames: ur.frames.iter().map(|f| f.1.clone()).collect(),
            numbers: ur.frames.iter().map(|f| f.0).collect(),
            truth: None,
            background: BackgroundModel::Running(ur.background.clone()),
            floor: ur.floor,
            tpose_frames: 0,
        }
    }

    /// A foreground extractor for this clip (default parameters).
    pub fn extractor(&self) -> Result<ForegroundExtractor, posture::Error> {
        ForegroundExtractor::new(
            ForegroundParams::default(),
            self.intrinsics,
            self.background.clone(),
        )
    }
}
