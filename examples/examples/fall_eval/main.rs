//! Fall detection over rendered depth sequences and the real UR Fall
//! recording: per sequence, whether a fall was expected and detected, the
//! alert's delay from the labelled onset, and the false alarms; then
//! sensitivity and specificity.
//!
//! ```text
//! cargo run --release -p posture-examples --example fall_eval
//! ```
//!
//! Options: `--data DIR` (the shared data folder; default
//! `$POSTURE_DATA_DIR`, else `<workspace>/../shared/data`), `--keep DIR`
//! (keep the rendered sequence folders there, with `labels.csv` for the
//! synthetic motions, so that `posture evaluate` can be run on them),
//! `--only TEXT` (the sequences whose name contains it), `--confirm-s S`
//! ([`posture::FallParams::confirm_time_s`]) and `--seed N` (the tracker's
//! and the GNG's seeds, as the `posture` tool's `--seed`) and `--starts N`
//! ([`posture::TrackerParams::prediction_starts`]). It prints the
//! table as Markdown on stdout, timings on stderr.
//!
//! The set (see [`cases`]):
//! - **no fall**: the CMU clips 001_08 (walk, climb, sit, rock back, lower
//!   self to the ground; the climbing frame is not rendered, so the body
//!   floats where it stood on it), 002_06 (bend over, scoop, rise; two
//!   cameras) and the walks 002_01, 002_02, 007_01, 007_12 (cameras behind
//!   and to the side so that the 4 m walks stay in view), and synthetic slow
//!   lying-down (a standing CMU frame lowered to the floor over 3 or 4 s,
//!   easing in and out);
//! - **falls**: synthetic tip-overs of standing and walking CMU frames
//!   (`motion.rs`) forwards, backwards and sideways, towards and away from
//!   the camera, over 0.6 to 1.0 s from rest to lying, then lying still; and
//!   UR Fall fall-01 (real Kinect v1 data, when `--data` holds it).
//!
//! Each is rendered by [`posture_synth::render_sequence`] (320x240 Kinect v1
//! noise, floor and wall, with a T-pose prefix for the tracker's initial
//! step) into a temporary folder, with `labels.csv` for the synthetic
//! motions, and run by [`posture::run::track_sequence`] with
//! [`RunParams::default`]. Body sizes (height 0.85-1.1 of the 1.87 m CMU
//! rig, girth 0.85-1.25), camera distance (2.5-5 m), height (0.9-2.2 m),
//! yaw and pitch vary across the set.
//!
//! Scoring: the labelled onset is the last frame at rest before a synthetic
//! tip-over starts (for UR Fall the first `falling` label); the detection is
//! the first event whose onset is at most 1 s before it, its delay is
//! `confirm_frame - labelled onset`; every other event is a false alarm.
//! Sensitivity = falls detected / falls; specificity = sequences without a
//! fall that raised no alarm / sequences without a fall.

mod cases;
mod motion;
mod render;

use std::error::Error;
use std::path::{Path, PathBuf};
use std::time::Instant;

use cases::{cases, Motion};
use posture::run::{track_sequence, RunParams};
use posture::{Joint, Label, Sequence};
use render::render;

/// The fastest descent of the true head (metres a second over 0.2 s, the
/// detector's speed window) from `joints.csv` and the floor of
/// `sequence.json`; `None` for real data.
fn true_peak_speed(seq: &Sequence, fps: f64) -> Option<f64> {
    let floor = posture::Plane::from_coefficients(seq.meta().floor?).ok()?;
    let heads: Vec<f64> = seq
        .ground_truth()?
        .iter()
        .map(|j| {
            j.get(Joint::Head)
                .map_or(f64::NAN, |p| f64::from(floor.height(p)))
        })
        .collect();
    let w = 6;
    heads
        .windows(w + 1)
        .map(|h| (h[0] - h[w]) * fps / w as f64)
        .filter(|v| v.is_finite())
        .reduce(f64::max)
}

/// One row of the result table.
struct Row {
    fall: bool,
    detected: Option<bool>,
    delay: Option<i64>,
    after_impact: Option<i64>,
    false_alarms: usize,
    line: String,
}

fn evaluate(
    case: &cases::Case,
    data: &Path,
    root: &Path,
    params: &RunParams,
) -> Result<Row, Box<dyn Error>> {
    let dir = root.join(case.name);
    let t = Instant::now();
    let r = render(case, data, &dir)?;
    let render_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let tracked = track_sequence(&r.seq, params, |_, _| {})?;
    let track_s = t.elapsed().as_secs_f64();
    let fps = r.seq.meta().fps.unwrap_or(posture::run::DEFAULT_FPS);
    let n = tracked.frames.len();
    let fall = case.fall_expected();
    let (hit, false_alarms) = match r.onset {
        Some(onset) => {
            let early = onset.saturating_sub(fps.round() as usize);
            let hit = tracked.falls.iter().position(|f| f.onset_frame >= early);
            (hit, tracked.falls.len() - usize::from(hit.is_some()))
        }
        None => (None, tracked.falls.len()),
    };
    let delay = hit
        .zip(r.onset)
        .map(|(h, o)| tracked.falls[h].confirm_frame as i64 - o as i64);
    let after_impact = hit
        .zip(r.impact)
        .map(|(h, i)| tracked.falls[h].confirm_frame as i64 - i as i64);
    // over the labelled frames but the falling ones, as `posture evaluate`
    let label_acc = r.seq.labels().and_then(|truth| {
        let scored: Vec<bool> = truth
            .iter()
            .zip(&tracked.labels)
            .filter_map(|(t, l)| t.filter(|t| *t != Label::Falling).map(|t| t == *l))
            .collect();
        let correct = scored.iter().filter(|ok| **ok).count();
        (!scored.is_empty()).then(|| correct as f64 / scored.len() as f64)
    });
    let events: Vec<String> = tracked
        .falls
        .iter()
        .map(|f| {
            format!(
                "{}->{} {:?}/{:?}",
                f.onset_frame, f.confirm_frame, f.source, f.confirmation
            )
        })
        .collect();
    let secs = |f: i64| format!("{:.2}", f as f64 / fps);
    let dash = || "-".to_owned();
    let (shape, camera) = match case.motion {
        Motion::UrFall => ("real".to_owned(), "real (Kinect v1, camera 0)".to_owned()),
        _ => (
            format!("{:.2}/{:.2}", case.body.height_scale, case.body.girth_scale),
            format!(
                "{}/{}/{}/{}",
                case.camera.distance,
                case.camera.height,
                case.camera.yaw_deg,
                case.camera.pitch_deg
            ),
        ),
    };
    let line = format!(
        "| {} | {} | {shape} | {camera} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.0} % | {} | {} |",
        case.name,
        case.activity,
        n,
        true_peak_speed(&r.seq, fps).map_or_else(dash, |v| format!("{v:.2}")),
        r.in_view.map_or_else(dash, |v| format!("{:.0} %", 100.0 * v as f64 / n as f64)),
        if fall { "yes" } else { "no" },
        r.onset.map_or_else(dash, |o| o.to_string()),
        if fall { if hit.is_some() { "yes" } else { "**no**" } } else { "-" },
        delay.map_or_else(dash, |d| format!("{d} ({} s)", secs(d))),
        after_impact.map_or_else(dash, secs),
        false_alarms,
        100.0 * tracked.tracked_frames() as f64 / n as f64,
        label_acc.map_or_else(dash, |a| format!("{:.0} %", 100.0 * a)),
        if events.is_empty() { dash() } else { events.join(", ") },
    );
    eprintln!(
        "{}: rendered in {render_s:.1} s, tracked {n} frames in {track_s:.1} s",
        case.name
    );
    Ok(Row {
        fall,
        detected: fall.then_some(hit.is_some()),
        delay,
        after_impact,
        false_alarms,
        line,
    })
}

/// Fall detection over rendered sequences and UR Fall.
#[derive(Debug, clap::Parser)]
#[command(name = "fall_eval")]
struct Cli {
    /// The shared data folder [default: $POSTURE_DATA_DIR, else
    /// <workspace>/../shared/data].
    #[arg(long, value_name = "DIR")]
    data: Option<PathBuf>,
    /// Only the sequences whose name contains this text.
    #[arg(long, value_name = "TEXT")]
    only: Option<String>,
    /// Keep the rendered sequence folders here.
    #[arg(long, value_name = "DIR")]
    keep: Option<PathBuf>,
    /// The fall detector's confirmation time, seconds.
    #[arg(long, value_name = "S")]
    confirm_s: Option<f32>,
    /// The tracker's seed (the GNG's is seed + 1, as the posture tool's).
    #[arg(long)]
    seed: Option<u64>,
    /// Starting points of each frame's search (1 or 2).
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=2))]
    starts: Option<usize>,
}

fn main() -> Result<(), Box<dyn Error>> {
    let cli = <Cli as clap::Parser>::parse();
    let data = cli
        .data
        .clone()
        .or_else(|| std::env::var_os("POSTURE_DATA_DIR").map(PathBuf::from))
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"));
    let only = cli.only.clone();
    let keep = cli.keep.clone();
    let mut params = RunParams::default();
    if let Some(c) = cli.confirm_s {
        params.fall.confirm_time_s = c;
    }
    if let Some(seed) = cli.seed {
        // as the `posture` tool's --seed
        params.pipeline.tracker.seed = seed;
        params.pipeline.seed = seed.wrapping_add(1);
    }
    if let Some(starts) = cli.starts {
        params.pipeline.tracker.prediction_starts = starts;
    }
    let root = keep.clone().unwrap_or_else(|| {
        std::env::temp_dir().join(format!("posture-fall-eval-{}", std::process::id()))
    });
    if !data.join("cmu-mocap").is_dir() {
        return Err(format!(
            "{}: no cmu-mocap folder (set --data or POSTURE_DATA_DIR)",
            data.display()
        )
        .into());
    }
    std::fs::create_dir_all(&root)?;
    let t = Instant::now();
    let mut rows = Vec::new();
    for case in cases() {
        if only.as_deref().is_some_and(|o| !case.name.contains(o)) {
            continue;
        }
        if matches!(case.motion, Motion::UrFall) && !data.join("urfd/fall-01").is_dir() {
            eprintln!(
                "NOTICE: {} has no urfd/fall-01; skipping it",
                data.display()
            );
            continue;
        }
        let dir = root.join(case.name);
        if dir.exists() {
            std::fs::remove_dir_all(&dir)?;
        }
        rows.push(evaluate(&case, &data, &root, &params)?);
        if keep.is_none() {
            std::fs::remove_dir_all(&dir)?;
        }
    }
    if keep.is_none() {
        std::fs::remove_dir_all(&root).ok();
    }
    println!("| sequence | activity | body h/girth | camera dist/height/yaw/pitch | frames | true peak head speed (m/s) | in view | fall | labelled onset | detected | delay frames (s) | after impact (s) | false alarms | tracked | label accuracy | events (onset->confirm source/confirmation) |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for r in &rows {
        println!("{}", r.line);
    }
    let falls = rows.iter().filter(|r| r.fall).count();
    let detected = rows.iter().filter(|r| r.detected == Some(true)).count();
    let within = rows
        .iter()
        .filter(|r| {
            r.delay
                .is_some_and(|d| d as f64 <= posture::run::DEFAULT_FPS)
        })
        .count();
    let others = rows.iter().filter(|r| !r.fall).count();
    let clean = rows
        .iter()
        .filter(|r| !r.fall && r.false_alarms == 0)
        .count();
    let alarms: usize = rows.iter().map(|r| r.false_alarms).sum();
    let worst_after = rows.iter().filter_map(|r| r.after_impact).max();
    println!();
    println!(
        "sensitivity {detected}/{falls} = {:.2}; alerted within 1 s of onset: {within}/{falls}; \
         specificity {clean}/{others} = {:.2}; false alarms in all: {alarms}; \
         latest alert after impact: {}; {:.0} s in all",
        detected as f64 / falls.max(1) as f64,
        clean as f64 / others.max(1) as f64,
        worst_after.map_or_else(
            || "-".to_owned(),
            |f| format!("{:.2} s", f as f64 / posture::run::DEFAULT_FPS)
        ),
        t.elapsed().as_secs_f64()
    );
    Ok(())
}
