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

/// What [`track_sequence_with`] tells its caller as the run goes, frame by
/// frame, so that outputs can be written as frames finish.
pub trait RunSink {
    /// Frame `index` was tracked and labelled in `ms` milliseconds (file
    /// reading excluded).
    fn frame(
        &mut self,
        index: usize,
        out: &FrameOutput,
        label: Label,
        ms: f64,
    ) -> Result<(), Error>;
    /// Frame `index` could not be read (`error` says why) and is skipped.
    fn skipped(&mut self, index: usize, error: &Error) -> Result<(), Error>;
    /// A fall was detected.
    fn fall(&mut self, event: &FallEvent) -> Result<(), Error>;
    /// Asked before each frame: `true` stops the run there (Ctrl-C).
    fn stop(&self) -> bool {
        false
    }
}

/// How a run of [`track_sequence_with`] ended.
#[derive(Debug, Clone, PartialEq)]
pub struct RunEnd {
    /// Frames of the sequence.
    pub total: usize,
    /// Frames looked at (tracked or skipped): `total` unless interrupted.
    pub done: usize,
    /// Frames that could not be read, in order.
    pub skipped: Vec<usize>,
    /// The run was stopped by [`RunSink::stop`] before the last frame.
    pub interrupted: bool,
    /// The floor used (from `sequence.json` or estimated).
    pub floor: Option<Plane>,
    /// The frame rate the run used: the sequence's, else [`DEFAULT_FPS`].
    pub fps: f64,
    /// The body's link lengths `l1..l8` (metres, in the order of
    /// [`dh_skeleton::HumanModel`]'s table) as the tracker held them at the
    /// end: measured by the initial step, or an average adult's of the
    /// observed height when the first fit was not a T-pose. `None` when no
    /// person was ever fitted.
    pub lengths: Option<[f32; crate::body::N_LENGTHS]>,
}

/// Whether a frame-reading error is the frame's own (skip it) rather than
/// the run's.
fn frame_is_bad(e: &Error) -> bool {
    matches!(
        e,
        Error::Io { .. } | Error::Png { .. } | Error::FrameSize { .. } | Error::ImageSize { .. }
    )
}

/// Tracks every frame of a sequence into `sink`: each frame is tracked,
/// its posture labelled and falls detected, and the sink told at once.
///
/// A frame that cannot be read (missing, truncated, not a 16-bit PNG, the
/// wrong size) is skipped: the sink hears of it, the fall detector sees a
/// gap, and the run goes on. A sequence none of whose frames can be read is
/// an [`Error::Format`] naming its folder (the last frame's error is in the
/// message). [`RunSink::stop`] ends the run early; the fall in progress is
/// still reported as at the end of a recording.
pub fn track_sequence_with(
    seq: &Sequence,
    params: &RunParams,
    sink: &mut impl RunSink,
) -> Result<RunEnd, Error> {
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
    let mut end = RunEnd {
        total: n,
        done: 0,
        skipped: Vec::new(),
        interrupted: false,
        floor,
        fps,
        lengths: None,
    };
    let mut last_error = None;
    for i in 0..n {
        if sink.stop() {
            end.interrupted = true;
            break;
        }
        end.done = i + 1;
        let depth = match seq.read_frame(i) {
            Ok(d) => d,
            Err(e) if frame_is_bad(&e) => {
                sink.skipped(i, &e)?;
                end.skipped.push(i);
                last_error = Some(e);
                continue;
            }
            Err(e) => return Err(e),
        };
        let t = Instant::now();
        let out = pipeline.process(&depth)?;
        let tracked = out.skeleton.as_ref().filter(|_| out.status.is_tracked());
        let label = match (tracked, floor.as_ref()) {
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
                skeleton: tracked.copied(),
                cloud,
                floor,
            };
            if let Some(ev) = detector.update(i, &obs) {
                sink.fall(&ev)?;
            }
        }
        let ms = t.elapsed().as_secs_f64() * 1e3;
        if out.status != crate::tracker::TrackStatus::NoPerson {
            end.lengths = Some(pipeline.tracker().lengths());
        }
        sink.frame(i, &out, label, ms)?;
    }
    if end.done > 0 && end.skipped.len() == end.done && !end.interrupted {
        let reason = last_error.map_or_else(String::new, |e| format!(" (last: {e})"));
        return Err(Error::Format {
            path: seq.dir().to_path_buf(),
            reason: format!("none of the sequence's {n} frames could be read{reason}"),
        });
    }
    // A fall still under way when the recording ends is reported too.
    if let Some(ev) = detector.finish() {
        sink.fall(&ev)?;
    }
    Ok(end)
}

/// Collects a whole run in memory ([`track_sequence`]).
struct Collect<F> {
    tracked: TrackedSequence,
    progress: F,
    total: usize,
}

impl<F: FnMut(usize, usize)> RunSink for Collect<F> {
    fn frame(&mut self, i: usize, out: &FrameOutput, label: Label, ms: f64) -> Result<(), Error> {
        self.tracked.frame_ms.push(ms);
        self.tracked.frames.push(out.clone());
        self.tracked.labels.push(label);
        (self.progress)(i + 1, self.total);
        Ok(())
    }

    fn skipped(&mut self, _: usize, error: &Error) -> Result<(), Error> {
        // the in-memory result is indexed by frame: no gaps
        Err(clone_error(error))
    }

    fn fall(&mut self, event: &FallEvent) -> Result<(), Error> {
        self.tracked.falls.push(*event);
        Ok(())
    }
}

/// The frame-reading errors again (they hold an `io::Error`, which is not
/// `Clone`).
fn clone_error(e: &Error) -> Error {
    match e {
        Error::Io { path, source } => Error::Io {
            path: path.clone(),
            source: std::io::Error::new(source.kind(), source.to_string()),
        },
        other => Error::Format {
            path: std::path::PathBuf::new(),
            reason: other.to_string(),
        },
    }
}

/// Tracks every frame of a sequence, labels each frame's posture and
/// detects falls, keeping everything in memory. `progress(done, total)` is
/// called after each frame. The first frame that cannot be read ends the
/// run with its error (the result is indexed by frame); see
/// [`track_sequence_with`] to skip such frames and write as the run goes.
pub fn track_sequence(
    seq: &Sequence,
    params: &RunParams,
    progress: impl FnMut(usize, usize),
) -> Result<TrackedSequence, Error> {
    let n = seq.frame_count();
    let mut sink = Collect {
        tracked: TrackedSequence {
            frames: Vec::with_capacity(n),
            frame_ms: Vec::with_capacity(n),
            labels: Vec::with_capacity(n),
            falls: Vec::new(),
            floor: None,
        },
        progress,
        total: n,
    };
    let end = track_sequence_with(seq, params, &mut sink)?;
    sink.tracked.floor = end.floor;
    Ok(sink.tracked)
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
