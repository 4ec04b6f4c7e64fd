//! The run's sink of `track` and `evaluate`: what happens to each frame as
//! it finishes (smoothing, the output files, the overlay, the scores, the
//! frames kept for `motion.bvh`, the progress bar).

use std::path::Path;

use glam::Vec3;
use posture::run::{track_sequence_with, RunEnd, RunParams, RunSink};
use posture::Accuracy;
use posture::{FallEvent, FrameOutput, Label, Sequence, Skeleton};

use super::outdir::{FrameRecord, OutputFiles};
use super::outputs::{FrameStatus, OutputOpts, RunInfo};
use super::overlay::overlay;
use super::smooth::JointSmoother;
use super::{CliError, Progress};

/// What the commands keep of a run: small per frame, so memory stays flat
/// over any length of recording (`motion.bvh`'s joints, 192 bytes a
/// frame, only with `--bvh`).
#[derive(Debug, Default)]
pub(crate) struct Record {
    pub(crate) frame_ms: Vec<f64>,
    /// Per frame looked at; `None` for a skipped frame.
    pub(crate) labels: Vec<Option<Label>>,
    pub(crate) falls: Vec<FallEvent>,
    pub(crate) tracked: usize,
    pub(crate) lost: usize,
    /// Scored against the ground truth (evaluate only).
    pub(crate) accuracy: Option<Accuracy>,
    /// The joints written for each frame looked at (with `--bvh`).
    pub(crate) motion: Vec<Option<[Vec3; 16]>>,
    /// What `run.json` says.
    pub(crate) info: RunInfo,
}

/// How one sequence is run: its outputs and how it reports.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Job<'a> {
    pub(crate) params: &'a RunParams,
    pub(crate) out: Option<&'a Path>,
    pub(crate) outputs: &'a OutputOpts,
    pub(crate) quiet: bool,
    pub(crate) skip: usize,
    /// Put before warnings (the sequence's name in a batch).
    pub(crate) prefix: &'a str,
}

struct ToolSink<'a> {
    seq: &'a Sequence,
    files: Option<OutputFiles>,
    record: Record,
    bar: Progress,
    skip: usize,
    smoother: Option<JointSmoother>,
    keep_motion: bool,
    prefix: &'a str,
    /// An error of our own (writing the outputs), kept with its type.
    failure: Option<CliError>,
}

impl ToolSink<'_> {
    fn keep(&mut self, r: Result<(), CliError>) -> Result<(), posture::Error> {
        r.map_err(|e| {
            let msg = e.to_string();
            self.failure = Some(e);
            posture::Error::InvalidParameter {
                name: "out",
                reason: msg,
            }
        })
    }

    fn time(&self, i: usize) -> f64 {
        i as f64 / self.record.info.fps
    }

    /// The joints written for a frame: the fit's, smoothed when asked.
    fn output_joints(&mut self, i: usize, out: &FrameOutput) -> Option<[Vec3; 16]> {
        let t = self.time(i);
        match (out.skeleton.as_ref(), self.smoother.as_mut()) {
            (Some(s), Some(f)) => Some(f.filter(&s.joints, t)),
            (Some(s), None) => Some(s.joints),
            (None, f) => {
                if let Some(f) = f {
                    f.reset();
                }
                None
            }
        }
    }

    fn write_frame(&mut self, rec: &FrameRecord<'_>) -> Result<(), CliError> {
        let Some(files) = self.files.as_mut() else {
            return Ok(());
        };
        files.frame(rec)?;
        if files.has_overlay() {
            let depth = self.seq.read_frame(rec.index)?;
            let pic = overlay(
                &depth,
                self.seq.intrinsics(),
                rec.joints,
                rec.confidence,
                rec.status,
            );
            files.overlay_frame(rec.index, &pic)?;
        }
        Ok(())
    }
}

impl RunSink for ToolSink<'_> {
    fn frame(
        &mut self,
        i: usize,
        out: &FrameOutput,
        label: Label,
        ms: f64,
    ) -> Result<(), posture::Error> {
        let status = FrameStatus::from(out.status);
        let joints = self.output_joints(i, out);
        let r = &mut self.record;
        r.frame_ms.push(ms);
        r.labels.push(Some(label));
        r.info.count(status);
        r.tracked += usize::from(status == FrameStatus::Tracked);
        r.lost += usize::from(status == FrameStatus::Lost);
        if let (Some(acc), Some(t)) = (r.accuracy.as_mut(), self.seq.ground_truth()) {
            if let (true, Some(t)) = (i >= self.skip, t.get(i)) {
                let s = joints.map(|joints| Skeleton { joints });
                acc.add(s.as_ref(), t);
            }
        }
        if self.keep_motion {
            r.motion.push(joints);
        }
        self.bar.set(i + 1);
        let rec = FrameRecord {
            index: i,
            time: self.time(i),
            status,
            cost: out.skeleton.as_ref().map(|_| out.fitness),
            joints: joints.as_ref(),
            confidence: &out.confidence,
            label: Some(label),
        };
        let res = self.write_frame(&rec);
        self.keep(res)
    }

    fn skipped(&mut self, i: usize, error: &posture::Error) -> Result<(), posture::Error> {
        self.bar.warn(&format!(
            "posture: warning: {}frame {i} skipped: {error}",
            self.prefix
        ));
        if let Some(f) = self.smoother.as_mut() {
            f.reset();
        }
        let r = &mut self.record;
        r.labels.push(None);
        r.info.count(FrameStatus::Skipped);
        if self.keep_motion {
            r.motion.push(None);
        }
        self.bar.set(i + 1);
        let rec = FrameRecord {
            index: i,
            time: self.time(i),
            status: FrameStatus::Skipped,
            cost: None,
            joints: None,
            confidence: &[0.0; 16],
            label: None,
        };
        let res = match self.files.as_mut() {
            Some(f) => f.frame(&rec),
            None => Ok(()),
        };
        self.keep(res)
    }

    fn fall(&mut self, ev: &FallEvent) -> Result<(), posture::Error> {
        self.record.falls.push(*ev);
        let res = match self.files.as_mut() {
            Some(f) => f.fall(ev),
            None => Ok(()),
        };
        self.keep(res)
    }

    fn stop(&self) -> bool {
        super::interrupted()
    }
}

/// The frame rate a run of `seq` uses for times (the same rule as
/// [`posture::run::track_sequence_with`]).
fn fps_of(seq: &Sequence) -> f64 {
    seq.meta()
        .fps
        .filter(|f| f.is_finite() && *f > 0.0)
        .unwrap_or(posture::run::DEFAULT_FPS)
}

/// Runs the tracker over `seq` as `job` says, with warnings and a progress
/// bar; the outputs are made whole also when interrupted.
pub(crate) fn run_tool(seq: &Sequence, job: &Job<'_>) -> Result<(Record, RunEnd), CliError> {
    for w in seq.warnings() {
        eprintln!("posture: warning: {}{w}", job.prefix);
    }
    let smoothing = job
        .outputs
        .smoothing()
        .map_err(|e| CliError::Usage(e.to_string()))?;
    let files = job
        .out
        .map(|o| OutputFiles::create(o, job.outputs.overlay))
        .transpose()?;
    let mut sink = ToolSink {
        seq,
        files,
        record: Record {
            accuracy: seq.ground_truth().map(|_| Accuracy::default()),
            info: RunInfo {
                fps: fps_of(seq),
                smoothing,
                ..RunInfo::default()
            },
            ..Record::default()
        },
        bar: Progress::new(seq.frame_count(), job.quiet),
        skip: job.skip,
        smoother: smoothing.map(JointSmoother::new),
        keep_motion: job.outputs.bvh && job.out.is_some(),
        prefix: job.prefix,
        failure: None,
    };
    let end = match track_sequence_with(seq, job.params, &mut sink) {
        Ok(end) => end,
        Err(e) => return Err(sink.failure.take().unwrap_or(CliError::Posture(e))),
    };
    sink.bar.finish();
    let mut record = sink.record;
    record.info.fps = end.fps;
    record.info.floor = end.floor.map(|p| (p, seq.meta().floor.is_none()));
    record.info.lengths = end.lengths;
    if let Some(f) = sink.files.take() {
        let mut whole = vec![("run.json", record.info.json())];
        if sink.keep_motion {
            match posture_synth::skeleton_bvh(&record.motion, 1.0 / end.fps, end.floor) {
                Ok(text) => whole.push(("motion.bvh", text)),
                Err(e) => eprintln!(
                    "posture: warning: {}motion.bvh not written: {e}",
                    job.prefix
                ),
            }
        }
        f.commit(&whole)?;
    }
    if end.interrupted {
        eprintln!(
            "posture: {}interrupted after {} of {} frames; the outputs hold those frames",
            job.prefix, end.done, end.total
        );
    }
    Ok((record, end))
}
