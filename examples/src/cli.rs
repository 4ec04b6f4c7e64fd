//! The subcommands of the `posture` tool, kept in the library so that the
//! examples and tests can call them.

use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};

use posture::{
    run::{score, track_sequence, RunParams, TrackedSequence},
    Intrinsics, Label, Sequence,
};

/// What can go wrong in the tool.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad command line.
    #[error("{0}")]
    Usage(String),
    /// The library failed.
    #[error(transparent)]
    Posture(#[from] posture::Error),
    /// The synthetic depth camera failed.
    #[error(transparent)]
    Synth(#[from] posture_synth::Error),
    /// Writing output failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
}

/// Parsed `--key value` options and positional arguments.
#[derive(Debug, Clone, Default)]
pub struct Args {
    positional: Vec<String>,
    options: HashMap<String, String>,
    flags: Vec<String>,
}

/// Options that take no value.
const FLAGS: &[&str] = &["no-floor", "quiet"];

impl Args {
    /// Parses the arguments after the subcommand.
    pub fn parse(raw: &[String]) -> Result<Args, CliError> {
        let mut args = Args::default();
        let mut it = raw.iter();
        while let Some(a) = it.next() {
            if let Some(name) = a.strip_prefix("--") {
                if FLAGS.contains(&name) {
                    args.flags.push(name.to_owned());
                    continue;
                }
                let value = it
                    .next()
                    .ok_or_else(|| CliError::Usage(format!("option --{name} needs a value")))?;
                if args
                    .options
                    .insert(name.to_owned(), value.clone())
                    .is_some()
                {
                    return Err(CliError::Usage(format!("option --{name} given twice")));
                }
            } else {
                args.positional.push(a.clone());
            }
        }
        Ok(args)
    }

    /// The value of `--name`.
    #[must_use]
    pub fn value(&self, name: &str) -> Option<&str> {
        self.options.get(name).map(String::as_str)
    }

    /// Whether the flag `--name` was given.
    #[must_use]
    pub fn flag(&self, name: &str) -> bool {
        self.flags.iter().any(|f| f == name)
    }

    /// The value of `--name` parsed, or `default`.
    pub fn parsed<T: std::str::FromStr>(&self, name: &str, default: T) -> Result<T, CliError> {
        match self.value(name) {
            None => Ok(default),
            Some(v) => v
                .parse()
                .map_err(|_| CliError::Usage(format!("--{name}: cannot parse {v:?}"))),
        }
    }

    /// The one positional argument.
    pub fn single_positional(&self, what: &str) -> Result<&str, CliError> {
        match self.positional.as_slice() {
            [one] => Ok(one),
            [] => Err(CliError::Usage(format!("missing {what}"))),
            more => Err(CliError::Usage(format!(
                "expected one {what}, got {}",
                more.len()
            ))),
        }
    }

    /// Rejects options not in `known`.
    pub fn only(&self, known: &[&str]) -> Result<(), CliError> {
        for k in self.options.keys().chain(self.flags.iter()) {
            if !known.contains(&k.as_str()) {
                return Err(CliError::Usage(format!("unknown option --{k}")));
            }
        }
        Ok(())
    }
}

/// The run settings from the common options.
pub fn run_params(args: &Args) -> Result<RunParams, CliError> {
    let mut r = RunParams::default();
    let p = &mut r.pipeline;
    let seed: u64 = args.parsed("seed", p.tracker.seed)?;
    p.tracker.seed = seed;
    p.seed = seed.wrapping_add(1);
    p.tracker.particles = args.parsed("particles", p.tracker.particles)?;
    p.tracker.iterations = args.parsed("iterations", p.tracker.iterations)?;
    p.tracker.prediction_starts = args.parsed("starts", p.tracker.prediction_starts)?;
    if !(1..=2).contains(&p.tracker.prediction_starts) {
        return Err(CliError::Usage(format!(
            "--starts must be 1 (the velocity prediction) or 2 (also the previous pose; the default), got {}",
            p.tracker.prediction_starts
        )));
    }
    Ok(r)
}

fn open_sequence(dir: &str) -> Result<Sequence, CliError> {
    Ok(Sequence::open(Path::new(dir))?)
}

/// Tracks with a progress bar on stderr.
pub fn track_with_progress(
    seq: &Sequence,
    params: &RunParams,
    quiet: bool,
) -> Result<TrackedSequence, CliError> {
    let mut last = 0usize;
    let tracked = track_sequence(seq, params, |done, total| {
        if quiet || total < 20 {
            return;
        }
        let pct = done * 100 / total;
        if pct != last || done == total {
            last = pct;
            let bar = pct / 5;
            eprint!(
                "\r[{}{}] {done}/{total} frames",
                "#".repeat(bar),
                " ".repeat(20 - bar)
            );
            if done == total {
                eprintln!();
            }
            let _ = std::io::stderr().flush();
        }
    })?;
    Ok(tracked)
}

fn create_dir(dir: &Path) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).map_err(|source| CliError::Io {
        path: dir.to_path_buf(),
        source,
    })
}

fn write_outputs(out: &Path, tracked: &TrackedSequence) -> Result<(), CliError> {
    create_dir(out)?;
    posture::write_joints_csv(&out.join("joints.csv"), &tracked.joint_rows())?;
    let labels: Vec<(usize, Label)> = tracked.labels.iter().copied().enumerate().collect();
    posture::write_labels_csv(&out.join("labels.csv"), &labels)?;
    let path = out.join("events.csv");
    let mut text = String::from("frame,event,onset_frame\n");
    for f in &tracked.falls {
        text.push_str(&format!("{},fall,{}\n", f.confirm_frame, f.onset_frame));
    }
    std::fs::write(&path, text).map_err(|source| CliError::Io { path, source })?;
    Ok(())
}

fn fall_onsets(tracked: &TrackedSequence) -> Vec<usize> {
    tracked.falls.iter().map(|f| f.onset_frame).collect()
}

/// `posture track`.
pub fn track(args: &Args) -> Result<(), CliError> {
    args.only(&["out", "seed", "particles", "iterations", "starts", "quiet"])?;
    let dir = args.single_positional("sequence folder")?;
    let out = args
        .value("out")
        .ok_or_else(|| CliError::Usage("track needs --out <dir>".into()))?;
    let params = run_params(args)?;
    let seq = open_sequence(dir)?;
    let tracked = track_with_progress(&seq, &params, args.flag("quiet"))?;
    write_outputs(Path::new(out), &tracked)?;
    let line = serde_json::json!({
        "frames": tracked.frames.len(),
        "tracked_frames": tracked.tracked_frames(),
        "ms_per_frame_median": round3(tracked.ms_quantile(0.5)),
        "ms_per_frame_p95": round3(tracked.ms_quantile(0.95)),
        "falls": fall_onsets(&tracked),
    });
    println!("{line}");
    Ok(())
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
        "ms_per_frame_median": round3(tracked.ms_quantile(0.5)),
        "falls": fall_onsets(tracked),
    });
    if let Some(cond) = condition_json(seq, tracked) {
        if let (Some(obj), serde_json::Value::Object(extra)) = (line.as_object_mut(), cond) {
            obj.extend(extra);
        }
    }
    Ok(line)
}

/// Label accuracy and fall detection against the folder's `labels.csv`.
pub fn condition_json(seq: &Sequence, tracked: &TrackedSequence) -> Option<serde_json::Value> {
    let truth = seq.labels()?;
    let (mut scored, mut correct) = (0usize, 0usize);
    for (t, l) in truth.iter().zip(&tracked.labels) {
        // "falling" is a transition the tracker reports as an event, not a label
        if let Some(t) = t.filter(|t| *t != Label::Falling) {
            scored += 1;
            correct += usize::from(t == *l);
        }
    }
    let onset = truth.iter().position(|t| *t == Some(Label::Falling));
    let fps = seq.meta().fps.unwrap_or(posture::run::DEFAULT_FPS);
    let fall = onset.map(|o| {
        // the first event whose onset is no more than a second before the labelled one
        let early = o.saturating_sub(fps.round() as usize);
        let hit = tracked.falls.iter().find(|f| f.onset_frame >= early);
        serde_json::json!({
            "labelled_onset": o,
            "detected": hit.is_some(),
            "delay_frames": hit.map(|f| f.confirm_frame as i64 - o as i64),
            "false_alarms": tracked.falls.iter().filter(|f| f.onset_frame < early).count(),
        })
    });
    let false_alarms = if onset.is_none() {
        tracked.falls.len()
    } else {
        0
    };
    Some(serde_json::json!({
        "label_accuracy": (scored > 0).then(|| round3(correct as f64 / scored as f64)),
        "fall": fall,
        "false_alarms": if onset.is_none() { Some(false_alarms) } else { None },
    }))
}

/// `posture evaluate`.
pub fn evaluate(args: &Args) -> Result<(), CliError> {
    args.only(&[
        "out",
        "seed",
        "skip",
        "particles",
        "iterations",
        "starts",
        "quiet",
    ])?;
    let dir = args.single_positional("sequence folder")?;
    let params = run_params(args)?;
    let skip: usize = args.parsed("skip", 0)?;
    let seq = open_sequence(dir)?;
    if seq.ground_truth().is_none() && seq.labels().is_none() {
        return Err(CliError::Usage(format!(
            "{dir}: no joints.csv or labels.csv to evaluate against"
        )));
    }
    let tracked = track_with_progress(&seq, &params, args.flag("quiet"))?;
    if let Some(out) = args.value("out") {
        write_outputs(Path::new(out), &tracked)?;
    }
    println!("{}", evaluation_json(&seq, &tracked, skip)?);
    Ok(())
}

/// `posture convert`: a folder of raw 16-bit PNG frames to a sequence folder.
pub fn convert(args: &Args) -> Result<(), CliError> {
    args.only(&[
        "out",
        "fx",
        "fy",
        "cx",
        "cy",
        "depth-scale",
        "width",
        "height",
    ])?;
    let src = args.single_positional("frames folder")?;
    let out = args
        .value("out")
        .ok_or_else(|| CliError::Usage("convert needs --out <dir>".into()))?;
    let frames = posture::list_raw_frames(Path::new(src))?;
    let first = frames
        .first()
        .ok_or_else(|| CliError::Usage(format!("{src}: no numbered PNG frames")))?;
    let img = posture::read_depth_png(&first.path)?;
    let fx: f64 = args
        .value("fx")
        .ok_or_else(|| CliError::Usage("convert needs --fx (focal length in pixels)".into()))?
        .parse()
        .map_err(|_| CliError::Usage("--fx: not a number".into()))?;
    let k = Intrinsics {
        width: img.width(),
        height: img.height(),
        fx,
        fy: args.parsed("fy", fx)?,
        cx: args.parsed("cx", f64::from(img.width()) / 2.0 - 0.5)?,
        cy: args.parsed("cy", f64::from(img.height()) / 2.0 - 0.5)?,
        depth_scale: args.parsed("depth-scale", 0.001)?,
    };
    k.validate()?;
    let n = posture::convert_raw_frames(Path::new(src), &k, Path::new(out))?;
    println!("{}", serde_json::json!({"frames": n, "out": out}));
    Ok(())
}

/// `posture render`.
pub fn render(args: &Args) -> Result<(), CliError> {
    crate::render::render_command(args)
}

/// `posture demo`.
pub fn demo(args: &Args, out: &Path) -> Result<(), CliError> {
    args.only(&["out", "seed"])?;
    crate::demo::run(out, args.parsed("seed", 0x5eed)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(list: &[&str]) -> Args {
        let raw: Vec<String> = list.iter().map(|s| (*s).to_owned()).collect();
        Args::parse(&raw).unwrap()
    }

    #[test]
    fn starts_sets_the_tracker_and_rejects_other_counts() {
        let r = run_params(&args(&["seq", "--starts", "1"])).unwrap();
        assert_eq!(r.pipeline.tracker.prediction_starts, 1);
        let r = run_params(&args(&["seq"])).unwrap();
        assert_eq!(r.pipeline.tracker.prediction_starts, 2);
        for bad in ["0", "3", "two"] {
            let e = run_params(&args(&["seq", "--starts", bad])).unwrap_err();
            assert!(e.to_string().contains("starts"), "--starts {bad}: {e}");
        }
    }
}
