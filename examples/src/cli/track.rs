//! `posture track` and `posture evaluate`: the options, one sequence's
//! run and its JSON line (several sequences: `batch.rs`).

use std::path::PathBuf;

use clap::Args;
use posture::run::{quantile, score, track_sequence, RunEnd, RunParams, TrackedSequence};
use posture::Accuracy;
use posture::{FallEvent, Label, Sequence};

use super::outdir::check_out_dir;
use super::outputs::OutputOpts;
use super::sink::{run_tool, Job, Record};
use super::{run_params, CliError, Outcome, Progress, RunOpts};

/// Options of `posture track`.
#[derive(Debug, Clone, Args)]
pub struct TrackArgs {
    /// The sequence folders (intrinsics.json, depth/NNNNNN.png, ...). With
    /// several, they are tracked in parallel, each into
    /// DIR/NAME/ (NAME: the folder's own name), each exactly as if it
    /// were tracked alone.
    #[arg(value_name = "SEQUENCE_DIR", required = true, num_args = 1..)]
    pub sequences: Vec<PathBuf>,
    /// Folder for joints.csv, labels.csv, events.csv, frames.csv and
    /// run.json (created if needed; see "Outputs" below).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Replace the outputs of an earlier run in --out (all together, once
    /// the new ones are complete).
    #[arg(long)]
    pub force: bool,
    /// Tracker settings.
    #[command(flatten)]
    pub run: RunOpts,
    /// Extra outputs and smoothing.
    #[command(flatten)]
    pub outputs: OutputOpts,
}

/// Options of `posture evaluate`.
#[derive(Debug, Clone, Args)]
pub struct EvaluateArgs {
    /// The sequence folders; each needs a joints.csv or a labels.csv. With
    /// several, they are run in parallel, each as if alone, with a line
    /// each and a total.
    #[arg(value_name = "SEQUENCE_DIR", required = true, num_args = 1..)]
    pub sequences: Vec<PathBuf>,
    /// Also write the outputs of `track` into this folder (one sub-folder
    /// per sequence with several; see "Outputs" below).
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
    /// Extra outputs and smoothing.
    #[command(flatten)]
    pub outputs: OutputOpts,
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

/// The fields every command's JSON line has about how the run went.
fn run_fields(end: &RunEnd) -> serde_json::Value {
    serde_json::json!({
        "skipped_frames": end.skipped,
        "interrupted": end.interrupted,
        "frames_done": end.done,
        "frames_total": end.total,
    })
}

/// The time fields of `track`'s and `evaluate`'s JSON lines: the median
/// and the 95th percentile of the wall-clock time each frame took through
/// the pipeline (reading its file excluded), milliseconds; 0 without
/// frames. The median is the
/// typical frame; the 95th percentile shows the slow ones (the initial
/// step, recovery searches after a lost fit).
fn time_fields(frame_ms: &[f64]) -> serde_json::Value {
    serde_json::json!({
        "ms_per_frame_median": round3(quantile(frame_ms, 0.5)),
        "ms_per_frame_p95": round3(quantile(frame_ms, 0.95)),
    })
}

pub(crate) fn extend(line: &mut serde_json::Value, extra: serde_json::Value) {
    if let (Some(obj), serde_json::Value::Object(extra)) = (line.as_object_mut(), extra) {
        obj.extend(extra);
    }
}

pub(crate) fn outcome(end: &RunEnd) -> Outcome {
    if end.interrupted {
        Outcome::Interrupted
    } else {
        Outcome::Complete
    }
}

fn fall_onsets(falls: &[FallEvent]) -> Vec<usize> {
    falls.iter().map(|f| f.onset_frame).collect()
}

/// The settings and checks shared by `track` and `evaluate`, before any
/// work: the tracker's settings, the smoothing, and outputs that need an
/// `--out`.
pub(crate) fn checked_params(
    run: &RunOpts,
    outputs: &OutputOpts,
    has_out: bool,
) -> Result<RunParams, CliError> {
    let params = run_params(run)?;
    outputs
        .smoothing()
        .map_err(|e| CliError::Usage(e.to_string()))?;
    if outputs.needs_out() && !has_out {
        return Err(CliError::Usage(
            "--overlay and --bvh write into --out: give --out DIR".into(),
        ));
    }
    Ok(params)
}

/// `posture track`.
pub fn track(args: &TrackArgs, quiet: bool) -> Result<Outcome, CliError> {
    let params = checked_params(&args.run, &args.outputs, true)?;
    if args.sequences.len() > 1 {
        return super::batch::track_batch(args, &params, quiet);
    }
    let input = &args.sequences[0];
    let seq = Sequence::open(input)?;
    check_out_dir(&args.out, input, args.force)?;
    let job = Job {
        params: &params,
        out: Some(&args.out),
        outputs: &args.outputs,
        quiet,
        skip: 0,
        prefix: "",
    };
    let (rec, end) = run_tool(&seq, &job)?;
    println!("{}", track_line(&rec, &end));
    Ok(outcome(&end))
}

/// The JSON line of one tracked sequence.
pub(crate) fn track_line(rec: &Record, end: &RunEnd) -> serde_json::Value {
    let mut line = serde_json::json!({
        "frames": rec.labels.len(),
        "tracked_frames": rec.tracked,
        "lost_frames": rec.lost,
        "falls": fall_onsets(&rec.falls),
    });
    extend(&mut line, time_fields(&rec.frame_ms));
    extend(&mut line, run_fields(end));
    line
}

pub(crate) fn round3(v: f64) -> f64 {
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
        &tracked.frame_ms,
    ))
}

pub(crate) fn scores_json(
    seq: &Sequence,
    acc: &Accuracy,
    labels: &[Option<Label>],
    falls: &[FallEvent],
    frame_ms: &[f64],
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
        "falls": fall_onsets(falls),
    });
    extend(&mut line, time_fields(frame_ms));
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
    let params = checked_params(&args.run, &args.outputs, args.out.is_some())?;
    if args.sequences.len() > 1 {
        return super::batch::evaluate_batch(args, &params, quiet);
    }
    let input = &args.sequences[0];
    let seq = open_with_truth(input)?;
    if let Some(out) = &args.out {
        check_out_dir(out, input, args.force)?;
    }
    let job = Job {
        params: &params,
        out: args.out.as_deref(),
        outputs: &args.outputs,
        quiet,
        skip: args.skip,
        prefix: "",
    };
    let (rec, end) = run_tool(&seq, &job)?;
    println!("{}", evaluate_line(&seq, &rec, &end));
    Ok(outcome(&end))
}

/// Opens a sequence that has something to evaluate against.
pub(crate) fn open_with_truth(input: &std::path::Path) -> Result<Sequence, CliError> {
    let seq = Sequence::open(input)?;
    if seq.ground_truth().is_none() && seq.labels().is_none() {
        return Err(CliError::Usage(format!(
            "{}: no joints.csv or labels.csv to evaluate against",
            input.display()
        )));
    }
    Ok(seq)
}

/// The JSON line of one evaluated sequence.
pub(crate) fn evaluate_line(seq: &Sequence, rec: &Record, end: &RunEnd) -> serde_json::Value {
    let acc = rec.accuracy.clone().unwrap_or_default();
    let mut line = scores_json(seq, &acc, &rec.labels, &rec.falls, &rec.frame_ms);
    extend(&mut line, serde_json::json!({ "lost_frames": rec.lost }));
    extend(&mut line, run_fields(end));
    line
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_fields_are_the_median_and_the_95th_percentile() {
        // 1..=100 ms in shuffled order: nearest-rank quantiles 51 and 95
        let ms: Vec<f64> = (0..100).map(|i| f64::from((i * 37) % 100 + 1)).collect();
        let t = time_fields(&ms);
        assert_eq!(t["ms_per_frame_median"], 51.0);
        assert_eq!(t["ms_per_frame_p95"], 95.0);
        let none = time_fields(&[]);
        assert_eq!(none["ms_per_frame_p95"], 0.0);
    }
}
