//! Running the pipeline over a whole sequence folder, and scoring it.

use std::time::Instant;

use crate::condition::{
    CloudSummary, FallDetector, FallEvent, FallParams, Observation, PostureRules,
};
use crate::eval::Accuracy;
use crate::pipeline::{FrameOutput, Pipeline, PipelineParams};
use crate::{Error, JointSet, Label, Plane, Sequence};

/// Frame rate assumed when `sequence.json` gives none.
pub const DEFAULT_FPS: f64 = 30.0;

/// Settings of a whole run: the pipeline and the body-condition stage.
#[derive(Debug, Clone, Default)]
pub struct RunParams {
    /// Depth frames to skeletons.
    pub pipeline: PipelineParams,
    /// Posture rules.
    pub rules: PostureRules,
    /// Fall detection; its `fps` is replaced by the sequence's.
    pub fall: FallParams,
}

/// The result of tracking a whole sequence.
#[derive(Debug, Clone)]
pub struct TrackedSequence {
    /// One output per frame, in frame order.
    pub frames: Vec<FrameOutput>,
    /// Processing time per frame (milliseconds, excluding file reading).
    pub frame_ms: Vec<f64>,
    /// Posture label per frame (`Other` without a skeleton or floor).
    pub labels: Vec<Label>,
    /// Falls detected, in order.
    pub falls: Vec<FallEvent>,
    /// The floor used (from `sequence.json` or estimated).
    pub floor: Option<Plane>,
}

impl TrackedSequence {
    /// Frames with a trusted skeleton.
    #[must_use]
    pub fn tracked_frames(&self) -> usize {
        self.frames.iter().filter(|f| f.status.is_tracked()).count()
    }

    /// The `p`-quantile (0..=1) of the processing time per frame.
    #[must_use]
    pub fn ms_quantile(&self, p: f64) -> f64 {
        quantile(&self.frame_ms, p)
    }

    /// Rows for `joints.csv`: every frame that has a skeleton.
    #[must_use]
    pub fn joint_rows(&self) -> Vec<(usize, JointSet)> {
        self.frames
            .iter()
            .enumerate()
            .filter_map(|(i, f)| f.skeleton.as_ref().map(|s| (i, JointSet::from(s))))
            .collect()
    }
}

/// The `p`-quantile of a set of values (nearest rank); 0 for no values.
#[must_use]
pub fn quantile(values: &[f64], p: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let idx = ((v.len() - 1) as f64 * p.clamp(0.0, 1.0)).round() as usize;
    v[idx]
}

/// Tracks every frame of a sequence, labels each frame's posture and
/// detects falls. `progress(done, total)` is called after each frame.
pub fn track_sequence(
    seq: &Sequence,
    params: &RunParams,
    mut progress: impl FnMut(usize, usize),
) -> Result<TrackedSequence, Error> {
    let mut pipeline = Pipeline::for_sequence(seq, params.pipeline.clone())?;
    params.rules.validate()?;
    let fps = seq
        .meta()
        .fps
        .filter(|f| f.is_finite() && *f > 0.0)
        .unwrap_or(DEFAULT_FPS);
    // A slow sequence (5 fps) still measures the velocity over two frames.
    let mut detector = FallDetector::new(FallParams {
        fps: fps as f32,
        velocity_window_s: params.fall.velocity_window_s.max(2.0 / fps as f32),
        ..params.fall
    })?;
    let floor = pipeline.floor();
    let n = seq.frame_count();
    let mut frames = Vec::with_capacity(n);
    let mut frame_ms = Vec::with_capacity(n);
    let mut labels = Vec::with_capacity(n);
    let mut falls = Vec::new();
    for i in 0..n {
        let depth = seq.read_frame(i)?;
        let t = Instant::now();
        let out = pipeline.process(&depth)?;
        let tracked = out.skeleton.filter(|_| out.status.is_tracked());
        let label = match (tracked.as_ref(), floor.as_ref()) {
            (Some(s), Some(f)) => params.rules.classify(s, f).label,
            _ => Label::Other,
        };
        if out.truncated {
            detector.out_of_view(i);
        } else {
            let cloud = match (pipeline.last_foreground(), floor.as_ref()) {
                (Some(fg), Some(f)) => CloudSummary::from_points(&fg.points, f),
                _ => None,
            };
            let obs = Observation {
                skeleton: tracked,
                cloud,
                floor,
            };
            if let Some(ev) = detector.update(i, &obs) {
                falls.push(ev);
            }
        }
        frame_ms.push(t.elapsed().as_secs_f64() * 1e3);
        frames.push(out);
        labels.push(label);
        progress(i + 1, n);
    }
    // A fall still under way when the recording ends is reported too.
    if let Some(ev) = detector.finish() {
        falls.push(ev);
    }
    Ok(TrackedSequence {
        frames,
        frame_ms,
        labels,
        falls,
        floor,
    })
}

/// Scores a tracked sequence against the folder's ground truth, from frame
/// `skip` on. `None` when the folder has no `joints.csv`.
#[must_use]
pub fn score(seq: &Sequence, tracked: &TrackedSequence, skip: usize) -> Option<Accuracy> {
    let truth = seq.ground_truth()?;
    let mut acc = Accuracy::default();
    for (out, t) in tracked.frames.iter().zip(truth).skip(skip) {
        acc.add(out.skeleton.as_ref(), t);
    }
    Some(acc)
}
