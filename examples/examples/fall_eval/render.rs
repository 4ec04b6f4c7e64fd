//! Rendering a case into a sequence folder.

use std::error::Error;
use std::path::Path;

use posture::{Joint, Label, Sequence};
use posture_synth::{render_sequence, Bvh, RenderConfig, SyntheticScene};

use crate::cases::{Case, Motion};
use crate::motion::{self, tip_over, BvhText};

/// A case rendered into a sequence folder, with its labelled fall onset.
pub struct Rendered {
    pub seq: Sequence,
    /// Output frame of the labelled fall onset, when there is a fall.
    pub onset: Option<usize>,
    /// Output frame at which a synthetic tip-over reaches the floor.
    pub impact: Option<usize>,
    /// Frames with every joint inside the image (`None`: real data).
    pub in_view: Option<usize>,
}

/// The render settings of a case.
fn render_config(case: &Case, frame_step: usize) -> RenderConfig {
    RenderConfig {
        camera: case.camera,
        body: case.body,
        seed: case.seed,
        frame_step,
        // behind the farthest a body lies from its start; none for the
        // walks, which go 4 m away from the camera
        wall: if frame_step == 1 || case.name == "cmu-001_08" || case.name.starts_with("cmu-002_06")
        {
            Some(2.5)
        } else {
            None
        },
        ..RenderConfig::default()
    }
}

/// The lowest ankle's height above the floor in the first frame of motion.
fn ankle_height(bvh: &Bvh, cfg: &RenderConfig) -> Result<f32, Box<dyn Error>> {
    let scene = SyntheticScene::new(bvh, cfg)?;
    let j = scene.joints(scene.tpose_frames())?;
    let floor = scene.floor_plane();
    let h = [Joint::LeftFoot, Joint::RightFoot]
        .iter()
        .filter_map(|&k| j.get(k))
        .map(|p| floor.height(p))
        .fold(f32::INFINITY, f32::min);
    Ok(h)
}

/// Renders a case into `dir`.
pub fn render(case: &Case, data: &Path, dir: &Path) -> Result<Rendered, Box<dyn Error>> {
    let clip_path = |clip: &str| data.join("cmu-mocap").join(format!("{clip}.bvh"));
    match case.motion {
        Motion::UrFall => {
            let urfd = data.join("urfd");
            posture::convert_urfd_sequence(
                &urfd.join("fall-01"),
                Some(&urfd.join("fall-01-labels.csv")),
                dir,
            )?;
            let seq = Sequence::open(dir)?;
            let onset = seq
                .labels()
                .and_then(|l| l.iter().position(|l| *l == Some(Label::Falling)));
            Ok(Rendered {
                seq,
                onset,
                impact: None,
                in_view: None,
            })
        }
        Motion::Clip(clip) => {
            let bvh = Bvh::load(&clip_path(clip))?;
            let summary = render_sequence(&bvh, &render_config(case, 2), dir)?;
            Ok(Rendered {
                seq: Sequence::open(dir)?,
                onset: None,
                impact: None,
                in_view: Some(summary.frames_in_view),
            })
        }
        Motion::Tip(tip) => {
            let path = clip_path(tip.clip);
            let text = BvhText::parse(&std::fs::read_to_string(&path)?)?;
            let bvh = Bvh::load(&path)?;
            let cfg = render_config(case, 1);
            // The floor is about the lowest the body reaches: raise the falling
            // body (in proportion to its angle) until it no longer pushes the
            // floor under the standing feet; a few rounds, since the lowest
            // part may change (the toes during a forward fall).
            let standing = ankle_height(&Bvh::parse(&motion::hold(&text, &tip)?)?, &cfg)?;
            let mut lift = 0.0;
            let (mut synthetic, mut stand) = (None, 0);
            for _ in 0..6 {
                let (t, s) = tip_over(&text, &bvh, &tip, lift)?;
                let b = Bvh::parse(&t)?;
                let sunk = ankle_height(&b, &cfg)? - standing;
                (synthetic, stand) = (Some(b), s);
                if sunk <= 0.003 {
                    break;
                }
                lift += f64::from(sunk / case.body.height_scale);
            }
            let synthetic = synthetic.ok_or("no motion")?;
            let off = ankle_height(&synthetic, &cfg)? - standing;
            if off.abs() > 0.01 {
                eprintln!(
                    "WARNING: {}: the standing feet are {off:.3} m off the floor",
                    case.name
                );
            }
            let summary = render_sequence(&synthetic, &cfg, dir)?;
            let onset = summary.tpose_frames + stand;
            let moving = (tip.duration_s * motion::FPS).round() as usize;
            let labels: Vec<(usize, Label)> = (0..summary.frames)
                .map(|i| {
                    let l = if i <= onset {
                        Label::Standing
                    } else if i < onset + moving {
                        if case.fall_expected() {
                            Label::Falling
                        } else {
                            Label::Other
                        }
                    } else {
                        Label::Lying
                    };
                    (i, l)
                })
                .collect();
            posture::write_labels_csv(&dir.join("labels.csv"), &labels)?;
            Ok(Rendered {
                seq: Sequence::open(dir)?,
                onset: case.fall_expected().then_some(onset),
                impact: Some(onset + moving),
                in_view: Some(summary.frames_in_view),
            })
        }
    }
}
