//! `posture track` and `posture evaluate`.

use std::path::{Path, PathBuf};

use clap::Args;
use posture::run::{
    quantile, score, track_sequence, track_sequence_with, RunEnd, RunParams, RunSink,
    TrackedSequence,
};
use posture::Accuracy;
use posture::{FallEvent, FrameOutput, JointSet, Label, Sequence};

use super::outdir::{check_out_dir, OutputFiles};
use super::{run_params, CliError, Outcome, Progress, RunOpts};

/// Options of `posture track`.
#[derive(Debug, Clone, Args)]
pub struct TrackArgs {
    /// The sequence folder (intrinsics.json, depth/NNNNNN.png, ...).
    #[arg(value_name = "SEQUENCE_DIR")]
    pub sequence: PathBuf,
    /// Folder for joints.csv, labels.csv and events.csv (created if needed;
    /// see "Outputs" below).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Replace the outputs of an earlier run in --out (all together, once
    /// the new ones are complete).
    #[arg(long)]
    pub force: bool,
    /// Tracker settings.
    #[command(flatten)]
    pub run: RunOpts,
}

/// Options of `posture evaluate`.
#[derive(Debug, Clone, Args)]
pub struct EvaluateArgs {
    /// The sequence folder; it needs a joints.csv or a labels.csv.
    #[arg(value_name = "SEQUENCE_DIR")]
    pub sequence: PathBuf,
    /// Also write joints.csv, labels.csv and events.csv into this folder
    /// (see "Outputs" below).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Replace the outputs of an earlier run in --out.
    #[arg(long)]
    pub force: bool,
    /// Frames at the start left out of the scores.
    #[arg(long, default_value_t = 0)]
    pub skip: usize,
    /// Tracker settings.
    #[command(flatten)]
    pub run: RunOpts,
}

/// Tracks with a progress bar on stderr, keeping the whole run in memory
/// (the first unreadable frame ends it; the commands skip such frames).
pub fn track_with_progress(
    seq: &Sequence,
    params: &RunParams,
    quiet: bool,
) -> Result<TrackedSequence, CliError> {
    let bar = Progress::new(seq.frame_count(), quiet);
    let tracked = track_sequence(seq, params, |done, _| bar.set(done))?;
    bar.finish();
    Ok(tracked)
}

/// What the commands keep of a run: small per frame, so memory stays flat
/// over any length of recording.
#[derive(Debug, Default)]
struct Record {
    frame_ms: Vec<f64>,
    /// Per frame looked at; `None` for a skipped frame.
    labels: Vec<Option<Label>>,
    falls: Vec<FallEvent>,
    tracked: usize,
    /// Scored against the ground truth (evaluate only).
    accuracy: Option<Accuracy>,
}

/// The run's sink: the output files, the record, the progress bar.
struct ToolSink<'a> {
    files: Option<OutputFiles>,
    record: Record,
    bar: Progress,
    truth: Option<&'a [JointSet]>,
    skip: usize,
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
}

impl RunSink for ToolSink<'_> {
    fn frame(
        &mut self,
        i: usize,
        out: &FrameOutput,
        label: Label,
        ms: f64,
    ) -> Result<(), posture::Error> {
        let r = &mut self.record;
        r.frame_ms.push(ms);
        r.labels.push(Some(label));
        r.tracked += usize::from(out.status.is_tracked());
        if let (Some(acc), Some(t)) = (r.accuracy.as_mut(), self.truth.and_then(|t| t.get(i))) {
            if i >= self.skip {
                acc.add(out.skeleton.as_ref(), t);
            }
        }
        self.bar.set(i + 1);
        let res = match self.files.as_mut() {
            Some(f) => f.frame(i, out.skeleton.as_ref(), Some(label)),
            None => Ok(()),
        };
        self.keep(res)
    }

    fn skipped(&mut self, i: usize, error: &posture::Error) -> Result<(), posture::Error> {
        self.bar
            .warn(&format!("posture: warning: frame {i} skipped: {error}"));
        self.record.labels.push(None);
        self.bar.set(i + 1);
        Ok(())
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

/// Runs the tracker over `seq` into `out` (when given), with warnings and
/// a progress bar; the outputs are made whole also when interrupted.
fn run_tool(
    seq: &Sequence,
    params: &RunParams,
    out: Option<&Path>,
    quiet: bool,
    skip: usize,
) -> Result<(Record, RunEnd), CliError> {
    for w in seq.warnings() {
        eprintln!("posture: warning: {w}");
    }
    let files = out.map(OutputFiles::create).transpose()?;
    let mut sink = ToolSink {
        files,
        record: Record {
            accuracy: seq.ground_truth().map(|_| Accuracy::default()),
            ..Record::default()
        },
        bar: Progress::new(seq.frame_count(), quiet),
        truth: seq.ground_truth(),
        skip,
        failure: None,
    };
    let end = match track_sequence_with(seq, params, &mut sink) {
        Ok(end) => end,
        Err(e) => return Err(sink.failure.take().unwrap_or(CliError::Posture(e))),
    };
    sink.bar.finish();
    if let Some(f) = sink.files.take() {
        f.commit()?;
    }
    if end.interrupted {
        eprintln!(
            "posture: interrupted after {} of {} frames; the outputs hold those frames",
            end.done, end.total
        );
    }
    Ok((sink.record, end))
}

/// The fields every command's JSON line has about how the run went.
fn run_fields(end: &RunEnd) -> serde_json::Value {
    serde_json::json!({
        "skipped_frames": end.skipped,
        "interrupted": end.interrupted,
        "frames_done": end.done,
        "frames_total": end.total,
    })
}

fn extend(line: &mut serde_json::Value, extra: serde_json::Value) {
    if let (Some(obj), serde_json::Value::Object(extra)) = (line.as_object_mut(), extra) {
        obj.extend(extra);
    }
}

fn outcome(end: &RunEnd) -> Outcome {
    if end.interrupted {
        Outcome::Interrupted
    } else {
        Outcome::Complete
    }
}

fn fall_onsets(falls: &[FallEvent]) -> Vec<usize> {
    falls.iter().map(|f| f.onset_frame).collect()
}

/// `posture track`.
pub fn track(args: &TrackArgs, quiet: bool) -> Result<Outcome, CliError> {
    let params = run_params(&args.run)?;
    let seq = Sequence::open(&args.sequence)?;
    check_out_dir(&args.out, &args.sequence, args.force)?;
    let (rec, end) = run_tool(&seq, &params, Some(&args.out), quiet, 0)?;
    let mut line = serde_json::json!({
        "frames": rec.labels.len(),
        "tracked_frames": rec.tracked,
        "ms_per_frame_median": round3(quantile(&rec.frame_ms, 0.5)),
        "ms_per_frame_p95": round3(quantile(&rec.frame_ms, 0.95)),
        "falls": fall_onsets(&rec.falls),
    });
    extend(&mut line, run_fields(&end));
    println!("{line}");
    Ok(outcome(&end))
}

fn round3(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

/// The evaluation of a tracked sequence as the tool's JSON object.
pub fn evaluation_json(
    seq: &Sequence,
    tracked: &TrackedSequence,
    skip: usize,
) -> Result<serde_json::Value, CliError> {
    let acc = score(seq, tracked, skip).unwrap_or_default();
    let labels: Vec<Option<Label>> = tracked.labels.iter().copied().map(Some).collect();
    Ok(scores_json(
        seq,
        &acc,
        &labels,
        &tracked.falls,
        tracked.ms_quantile(0.5),
    ))
}

fn scores_json(
    seq: &Sequence,
    acc: &Accuracy,
    labels: &[Option<Label>],
    falls: &[FallEvent],
    ms_median: f64,
) -> serde_json::Value {
    let per_joint: serde_json::Map<String, serde_json::Value> = acc
        .per_joint()
        .into_iter()
        .map(|(j, e)| {
            (
                j.to_string(),
                e.map_or(serde_json::Value::Null, |v| {
                    serde_json::json!(round3(v * 100.0))
                }),
            )
        })
        .collect();
    let mut line = serde_json::json!({
        "frames": acc.frames(),
        "mpjpe_cm": acc.mpjpe().map(|v| round3(v * 100.0)),
        "pck10": acc.pck().map(round3),
        "per_joint_cm": per_joint,
        "ms_per_frame_median": round3(ms_median),
        "falls": fall_onsets(falls),
    });
    if let Some(cond) = condition_fields(seq, labels, falls) {
        extend(&mut line, cond);
    }
    line
}

/// Label accuracy and fall detection against the folder's `labels.csv`.
pub fn condition_json(seq: &Sequence, tracked: &TrackedSequence) -> Option<serde_json::Value> {
    let labels: Vec<Option<Label>> = tracked.labels.iter().copied().map(Some).collect();
    condition_fields(seq, &labels, &tracked.falls)
}

/// [`condition_json`] from per-frame labels (`None`: a skipped frame, not
/// scored) and the falls.
fn condition_fields(
    seq: &Sequence,
    labels: &[Option<Label>],
    falls: &[FallEvent],
) -> Option<serde_json::Value> {
    let truth = seq.labels()?;
    let (mut scored, mut correct) = (0usize, 0usize);
    for (t, l) in truth.iter().zip(labels) {
        // "falling" is a transition the tracker reports as an event, not a label
        if let (Some(t), Some(l)) = (t.filter(|t| *t != Label::Falling), l) {
            scored += 1;
            correct += usize::from(t == *l);
        }
    }
    let onset = truth.iter().position(|t| *t == Some(Label::Falling));
    let fps = seq.meta().fps.unwrap_or(posture::run::DEFAULT_FPS);
    let fall = onset.map(|o| {
        // the first event whose onset is no more than a second before the labelled one
        let early = o.saturating_sub(fps.round() as usize);
        let hit = falls.iter().find(|f| f.onset_frame >= early);
        serde_json::json!({
            "labelled_onset": o,
            "detected": hit.is_some(),
            "delay_frames": hit.map(|f| f.confirm_frame as i64 - o as i64),
            "false_alarms": falls.iter().filter(|f| f.onset_frame < early).count(),
        })
    });
    let false_alarms = if onset.is_none() { falls.len() } else { 0 };
    Some(serde_json::json!({
        "label_accuracy": (scored > 0).then(|| round3(correct as f64 / scored as f64)),
        "fall": fall,
        "false_alarms": if onset.is_none() { Some(false_alarms) } else { None },
    }))
}

/// `posture evaluate`.
pub fn evaluate(args: &EvaluateArgs, quiet: bool) -> Result<Outcome, CliError> {
    let params = run_params(&args.run)?;
    let seq = Sequence::open(&args.sequence)?;
    if seq.ground_truth().is_none() && seq.labels().is_none() {
        return Err(CliError::Usage(format!(
            "{}: no joints.csv or labels.csv to evaluate against",
            args.sequence.display()
        )));
    }
    if let Some(out) = &args.out {
        check_out_dir(out, &args.sequence, args.force)?;
    }
    let (rec, end) = run_tool(&seq, &params, args.out.as_deref(), quiet, args.skip)?;
    let acc = rec.accuracy.clone().unwrap_or_default();
    let mut line = scores_json(
        &seq,
        &acc,
        &rec.labels,
        &rec.falls,
        quantile(&rec.frame_ms, 0.5),
    );
    extend(&mut line, run_fields(&end));
    println!("{line}");
    Ok(outcome(&end))
}
