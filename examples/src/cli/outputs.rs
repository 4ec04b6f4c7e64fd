//! What `track` and `evaluate` write beside the joints and labels: the
//! options that ask for more (`--overlay`, `--bvh`, `--smooth`), each
//! frame's row of `frames.csv`, and `run.json` (`docs/sequence-format.md`,
//! "What `posture track` writes").

use std::fmt::Write as _;

use clap::Args;
use posture::Plane;
use posture::TrackStatus;

use super::smooth::{OneEuroParams, SmoothError};

/// The header of `frames.csv`.
pub const FRAMES_HEADER: &str = "frame,time_s,status,cost,confidence";

/// The header of the tool's `joints.csv`: the sequence format's, plus each
/// joint's confidence.
pub const TRACKED_JOINTS_HEADER: &str = "frame,joint,x,y,z,confidence";

/// Names of the body's link lengths `l1..l8` in `run.json`, in the order of
/// [`dh_skeleton::HumanModel`]'s table.
pub const LENGTH_NAMES: [&str; 8] = [
    "neck_to_head",
    "half_shoulder_width",
    "upper_arm",
    "forearm",
    "torso",
    "half_hip_width",
    "thigh",
    "shank",
];

/// Options of `track` and `evaluate` that add outputs or change the joints.
#[derive(Debug, Clone, Args, Default)]
pub struct OutputOpts {
    /// Also draw every frame as overlay/NNNNNN.png in --out: the depth in
    /// grey, the skeleton in blue (person's left) and orange (right), each
    /// joint's disc the larger the more confident; frames marked lost drawn
    /// hollow.
    #[arg(long)]
    pub overlay: bool,
    /// Also write motion.bvh in --out: the fitted skeleton's motion with
    /// its measured lengths (Y up on the floor, centimetres, ZXY rotations,
    /// CMU bone names), which Blender imports and `posture render` reads.
    /// Frames without a skeleton hold the pose before them.
    #[arg(long)]
    pub bvh: bool,
    /// Smooth the output joints over time with the One-Euro filter (Casiez
    /// et al. 2012); off by default. It changes joints.csv, the overlay,
    /// motion.bvh and the scores, not the tracker.
    #[arg(long)]
    pub smooth: bool,
    /// Cutoff of the One-Euro filter for a joint at rest, Hz (lower: less
    /// jitter, more lag).
    #[arg(long, value_name = "HZ", default_value_t = OneEuroParams::MIN_CUTOFF)]
    pub smooth_min_cutoff: f64,
    /// How fast the cutoff rises with a joint's speed, Hz per m/s (higher:
    /// less lag in fast moves).
    #[arg(long, value_name = "HZ_PER_M_S", default_value_t = OneEuroParams::BETA)]
    pub smooth_beta: f64,
    /// Cutoff of the filter of the joints' speed, Hz.
    #[arg(long, value_name = "HZ", default_value_t = OneEuroParams::D_CUTOFF)]
    pub smooth_d_cutoff: f64,
}

impl OutputOpts {
    /// The smoothing asked for, checked; `None` without `--smooth`.
    pub fn smoothing(&self) -> Result<Option<OneEuroParams>, SmoothError> {
        if !self.smooth {
            return Ok(None);
        }
        OneEuroParams::new(
            self.smooth_min_cutoff,
            self.smooth_beta,
            self.smooth_d_cutoff,
        )
        .map(Some)
    }

    /// Whether an output needs an `--out` folder.
    #[must_use]
    pub fn needs_out(&self) -> bool {
        self.overlay || self.bvh
    }
}

/// A frame's status in `frames.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameStatus {
    /// A trusted fit (initial step, predicted, or found again).
    Tracked,
    /// The fit failed: the joints are the tracker's best guess, their
    /// confidence halved.
    Lost,
    /// Nobody in view: no joints.
    NoPerson,
    /// The frame could not be read: no joints, no label.
    Skipped,
}

impl FrameStatus {
    /// The word written in `frames.csv`.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            FrameStatus::Tracked => "tracked",
            FrameStatus::Lost => "lost",
            FrameStatus::NoPerson => "no_person",
            FrameStatus::Skipped => "skipped",
        }
    }
}

impl From<TrackStatus> for FrameStatus {
    fn from(s: TrackStatus) -> Self {
        match s {
            TrackStatus::Lost => FrameStatus::Lost,
            TrackStatus::NoPerson => FrameStatus::NoPerson,
            // Initialised, Tracked, Reacquired
            _ if s.is_tracked() => FrameStatus::Tracked,
            _ => FrameStatus::Lost,
        }
    }
}

/// Appends the `frames.csv` row of frame `index` at `time` seconds: its
/// status, the fit's cost (empty without a fit) and the mean confidence of
/// its joints (empty without joints).
pub fn push_frame_row(
    text: &mut String,
    index: usize,
    time: f64,
    status: FrameStatus,
    cost: Option<f32>,
    confidence: Option<f32>,
) {
    let field = |v: Option<f32>| v.filter(|v| v.is_finite()).map(|v| v.to_string());
    // Writing to a String cannot fail.
    let _ = writeln!(
        text,
        "{index},{},{},{},{}",
        round6(time),
        status.as_str(),
        field(cost).unwrap_or_default(),
        field(confidence).unwrap_or_default(),
    );
}

fn round6(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}

/// Appends the tool's `joints.csv` rows of one frame: every joint, with
/// its confidence (the tracker's `Fit` confidence, in `[0, 1]`).
pub fn push_tracked_joint_rows(
    text: &mut String,
    index: usize,
    joints: &[glam::Vec3; 16],
    confidence: &[f32; 16],
) -> Result<(), posture::Error> {
    if let Some(j) = posture::Joint::ALL
        .into_iter()
        .find(|j| !joints[j.index()].is_finite())
    {
        return Err(posture::Error::NonFinite {
            what: format!("joint {j} of frame {index}"),
        });
    }
    for j in posture::Joint::ALL {
        let (p, c) = (joints[j.index()], confidence[j.index()].clamp(0.0, 1.0));
        // Writing to a String cannot fail.
        let _ = writeln!(text, "{index},{j},{},{},{},{c}", p.x, p.y, p.z);
    }
    Ok(())
}

/// What `run.json` records of a run.
#[derive(Debug, Clone, Default)]
pub struct RunInfo {
    /// Frames per second used for `time_s`.
    pub fps: f64,
    /// The floor plane, and whether it was estimated (not in `sequence.json`).
    pub floor: Option<(Plane, bool)>,
    /// The body's link lengths `l1..l8`, metres.
    pub lengths: Option<[f32; 8]>,
    /// Frames per status: tracked, lost, no person, skipped.
    pub counts: [usize; 4],
    /// The smoothing, when asked for.
    pub smoothing: Option<OneEuroParams>,
}

impl RunInfo {
    /// Counts one frame.
    pub fn count(&mut self, s: FrameStatus) {
        self.counts[s as usize] += 1;
    }

    /// `run.json`'s text (one JSON object, pretty-printed).
    #[must_use]
    pub fn json(&self) -> String {
        let floor = self.floor.map(|(p, estimated)| {
            let c = p.coefficients();
            serde_json::json!({
                "coefficients": c,
                "source": if estimated { "estimated" } else { "sequence.json" },
            })
        });
        let lengths = self.lengths.map(|l| {
            LENGTH_NAMES
                .iter()
                .zip(l)
                .map(|(n, v)| ((*n).to_string(), serde_json::json!(round6(f64::from(v)))))
                .collect::<serde_json::Map<_, _>>()
        });
        let smoothing = self.smoothing.map(|p| serde_json::json!(p.describe()));
        let [tracked, lost, no_person, skipped] = self.counts;
        let v = serde_json::json!({
            "fps": self.fps,
            "floor": floor,
            "link_lengths_m": lengths,
            "frames": {
                "tracked": tracked, "lost": lost, "no_person": no_person, "skipped": skipped,
            },
            "smoothing": smoothing,
        });
        // A JSON value always serialises.
        let mut s = serde_json::to_string_pretty(&v).unwrap_or_default();
        s.push('\n');
        s
    }
}

impl OneEuroParams {
    /// The settings as `run.json` records them.
    #[must_use]
    pub fn describe(&self) -> serde_json::Value {
        let (min_cutoff, beta, d_cutoff) = self.values();
        serde_json::json!({
            "filter": "one-euro (Casiez et al. 2012)",
            "min_cutoff_hz": min_cutoff,
            "beta": beta,
            "d_cutoff_hz": d_cutoff,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_rows_leave_what_is_missing_empty() {
        let mut t = String::new();
        push_frame_row(&mut t, 3, 0.1, FrameStatus::Tracked, Some(1.5), Some(0.25));
        push_frame_row(
            &mut t,
            4,
            4.0 / 30.0,
            FrameStatus::NoPerson,
            Some(f32::INFINITY),
            None,
        );
        push_frame_row(&mut t, 5, 5.0 / 30.0, FrameStatus::Skipped, None, None);
        assert_eq!(
            t,
            "3,0.1,tracked,1.5,0.25\n4,0.133333,no_person,,\n5,0.166667,skipped,,\n"
        );
    }

    #[test]
    fn statuses_map_as_documented() {
        assert_eq!(
            FrameStatus::from(TrackStatus::Initialised),
            FrameStatus::Tracked
        );
        assert_eq!(
            FrameStatus::from(TrackStatus::Reacquired),
            FrameStatus::Tracked
        );
        assert_eq!(FrameStatus::from(TrackStatus::Lost), FrameStatus::Lost);
        assert_eq!(
            FrameStatus::from(TrackStatus::NoPerson),
            FrameStatus::NoPerson
        );
    }

    #[test]
    fn run_json_names_the_lengths_and_the_floor() {
        let mut info = RunInfo {
            fps: 30.0,
            floor: Some((
                Plane::from_coefficients([0.0, -1.0, 0.0, 1.2]).unwrap(),
                true,
            )),
            lengths: Some([0.2, 0.18, 0.3, 0.27, 0.5, 0.1, 0.45, 0.43]),
            ..RunInfo::default()
        };
        info.count(FrameStatus::Lost);
        let v: serde_json::Value = serde_json::from_str(&info.json()).unwrap();
        assert_eq!(v["link_lengths_m"]["thigh"], 0.45);
        assert_eq!(v["floor"]["source"], "estimated");
        assert_eq!(v["frames"]["lost"], 1);
        assert!(v["smoothing"].is_null());
    }
}
