//! Tracks one sequence folder with tracker and fitness settings overridden
//! from the command line, and prints one line with the accuracy and the
//! median time per frame: the tool behind the "what each change measured"
//! tables of `benches/BENCHMARKS.md` (run over several clips and seeds by
//! `benches/scripts/sweep.sh`).
//!
//! ```text
//! cargo run --release -p posture-examples --example tracker_sweep -- \
//!     <sequence-dir> [--skip 30] [--verbose] [--heights] [name=value ...]
//! ```
//!
//! `name=value` sets one field of `PipelineParams` (see `--help` for the
//! names); `--verbose` prints one line per frame on stderr (status, cost,
//! nodes, mean joint error, the error with left and right swapped);
//! `--heights` ends with each joint's mean height error above the floor
//! (estimate minus truth, cm; a bias, where the mean error hides its sign).

use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

use posture::fitness::{FitnessForm, NodeWeighting};
use posture::Accuracy;
use posture::{Joint, Pipeline, PipelineParams, Sequence};

/// The settings that can be overridden, with a one-line meaning each.
const NAMES: &[(&str, &str)] = &[
    ("seed", "tracker seed"),
    ("particles", "prediction step: trunk stage particles"),
    ("iterations", "prediction step: trunk stage iterations"),
    ("limb_particles", "prediction step: particles per limb"),
    ("limb_iterations", "prediction step: iterations per limb"),
    ("refine_passes", "passes of trunk-then-limbs per frame"),
    (
        "prediction_starts",
        "1: from the velocity prediction; 2: also from the previous pose",
    ),
    (
        "centroid_start",
        "the previous-pose start follows the nodes' centroid (0 or 1)",
    ),
    (
        "recover_ignores_heading",
        "a poor fit's fresh search covers every heading (0 or 1)",
    ),
    (
        "arm_proposals",
        "arms refitted to nodes nothing explains (0 or 1)",
    ),
    (
        "leg_proposals",
        "legs refitted to nodes nothing explains (0 or 1)",
    ),
    ("angle_spread_deg", "search spread of each angle"),
    ("rotation_spread_deg", "search spread of the root rotations"),
    (
        "translation_spread",
        "search spread of the root position (m)",
    ),
    (
        "velocity_damping",
        "share of the last change added to the prediction",
    ),
    (
        "motion_prior",
        "weight of the prior on the change from the prediction",
    ),
    ("recover_cost", "absolute cost that triggers a fresh search"),
    (
        "recover_ratio",
        "cost / running mean that triggers a fresh search",
    ),
    ("lost_cost", "cost above which the fit is lost"),
    ("heading_window_deg", "heading range of a fresh search"),
    (
        "walk_flip_distance",
        "backwards walk that turns the fit about (m)",
    ),
    ("tpose_init", "the first frame is a T-pose (0 or 1)"),
    ("sigma", "fitness sigma (m)"),
    ("tau", "fitness tau"),
    ("cutoff", "fitness K (m)"),
    ("coverage_weight", "weight of the coverage term"),
    ("collision_weight", "weight of the collision term"),
    ("stance_weight", "weight of the stance term"),
    ("form", "fitness form: literal, axis or surface"),
    ("weighting", "node weights: uniform, degree or inverse"),
    ("max_nodes", "GNG node cap"),
    ("signals_per_frame", "GNG signals per frame"),
    ("silhouette_step", "image pixels per silhouette cell"),
    ("lambda", "GNG signals between insertions"),
    ("utility_k", "GNG-U removal threshold k"),
];

fn set(p: &mut PipelineParams, name: &str, value: &str) -> Result<(), String> {
    let f = || {
        value
            .parse::<f32>()
            .map_err(|e| format!("{name}={value}: {e}"))
    };
    let u = || {
        value
            .parse::<usize>()
            .map_err(|e| format!("{name}={value}: {e}"))
    };
    let t = &mut p.tracker;
    match name {
        "seed" => t.seed = value.parse().map_err(|e| format!("{name}={value}: {e}"))?,
        "particles" => t.particles = u()?,
        "iterations" => t.iterations = u()?,
        "limb_particles" => t.limb_particles = u()?,
        "limb_iterations" => t.limb_iterations = u()?,
        "stall_iterations" => t.stall_iterations = u()?,
        "refine_passes" => t.refine_passes = u()?,
        "prediction_starts" => t.prediction_starts = u()?,
        "polish_rounds" => t.polish_rounds = u()?,
        "polish_step_deg" => t.polish_step_deg = f()?,
        "leg_swap" => {
            t.leg_swap = match value {
                "1" | "true" => true,
                "0" | "false" => false,
                _ => return Err(format!("leg_swap={value}: 0, 1, true or false")),
            }
        }
        "centroid_start" => t.centroid_start = u()? != 0,
        "arm_proposals" => t.arm_proposals = u()? != 0,
        "leg_proposals" => t.leg_proposals = u()? != 0,
        "recover_ignores_heading" => t.recover_ignores_heading = u()? != 0,
        "angle_spread_deg" => t.angle_spread_deg = f()?,
        "rotation_spread_deg" => t.rotation_spread_deg = f()?,
        "translation_spread" => t.translation_spread = f()?,
        "velocity_damping" => t.velocity_damping = f()?,
        "motion_prior" => t.motion_prior = f()?,
        "recover_cost" => t.recover_cost = f()?,
        "recover_ratio" => t.recover_ratio = f()?,
        "lost_cost" => t.lost_cost = f()?,
        "heading_window_deg" => t.heading_window_deg = f()?,
        "walk_flip_distance" => t.walk_flip_distance = f()?,
        "tpose_init" => t.tpose_init = u()? != 0,
        "sigma" => t.fitness.sigma = f()?,
        "tau" => t.fitness.tau = f()?,
        "cutoff" => t.fitness.cutoff = f()?,
        "coverage_weight" => t.fitness.coverage_weight = f()?,
        "collision_weight" => t.fitness.collision_weight = f()?,
        "stance_weight" => t.fitness.stance_weight = f()?,
        "samples_per_link" => t.fitness.samples_per_link = u()?,
        "form" => {
            t.fitness.form = match value {
                "literal" => FitnessForm::Literal,
                "axis" => FitnessForm::Axis,
                "surface" => FitnessForm::Surface,
                _ => return Err(format!("form={value}: literal, axis or surface")),
            }
        }
        "weighting" => {
            t.fitness.weighting = match value {
                "uniform" => NodeWeighting::Uniform,
                "degree" => NodeWeighting::Degree,
                "inverse" => NodeWeighting::InverseDegree,
                _ => return Err(format!("weighting={value}: uniform, degree or inverse")),
            }
        }
        "max_nodes" => p.gng.max_nodes = u()?,
        "signals_per_frame" => p.signals_per_frame = u()?,
        "silhouette_step" => p.silhouette_step = u()?,
        "lambda" => p.gng.lambda = u()?,
        "utility_k" => match p.gng.utility.as_mut() {
            Some(ut) => ut.k = f()?,
            None => return Err("utility_k: the GNG has no utility".into()),
        },
        _ => return Err(format!("unknown setting {name:?} (see --help)")),
    }
    Ok(())
}

/// Mean error over the scored joints of one frame, the estimate's joints
/// looked up through `map` (identity, or left-right swapped).
fn mean_error(
    s: &posture::Skeleton,
    truth: &posture::JointSet,
    map: impl Fn(Joint) -> Joint,
) -> Option<f32> {
    let errs: Vec<f32> = Joint::SCORED
        .iter()
        .filter_map(|&j| truth.get(j).map(|t| s.get(map(j)).distance(t)))
        .collect();
    (!errs.is_empty()).then(|| errs.iter().sum::<f32>() / errs.len() as f32)
}

/// Tracks one sequence with settings overridden and prints its accuracy.
#[derive(Debug, clap::Parser)]
#[command(name = "tracker_sweep")]
struct Cli {
    #[command(flatten)]
    probe: posture_examples::figures::SequenceProbe,
    /// End with each joint's mean height error above the floor.
    #[arg(long)]
    heights: bool,
    /// Settings of the pipeline, `name=value` (the names are listed below).
    #[arg(value_name = "NAME=VALUE")]
    settings: Vec<String>,
}

fn run() -> Result<(), String> {
    use clap::{CommandFactory, FromArgMatches};
    let names: String = NAMES
        .iter()
        .map(|(n, what)| format!("  {n:<20} {what}\n"))
        .collect();
    let matches = Cli::command()
        .after_help(format!("Settings:\n{names}"))
        .get_matches();
    let cli = Cli::from_arg_matches(&matches).map_err(|e| e.to_string())?;
    let mut params = PipelineParams::default();
    for a in &cli.settings {
        let (n, v) = a
            .split_once('=')
            .ok_or_else(|| format!("unexpected argument {a:?} (settings are name=value)"))?;
        set(&mut params, n, v)?;
    }
    let (skip, verbose, heights) = (cli.probe.skip, cli.probe.verbose, cli.heights);
    let dir = cli.probe.sequence.display().to_string();
    let seq = Sequence::open(Path::new(&dir)).map_err(|e| e.to_string())?;
    let truth = seq
        .ground_truth()
        .ok_or_else(|| format!("{dir}: no joints.csv to score against"))?
        .to_vec();
    let mut pipeline = Pipeline::for_sequence(&seq, params).map_err(|e| e.to_string())?;
    let mut acc = Accuracy::default();
    let mut height_bias = [(0.0f64, 0usize); 15];
    let mut ms = Vec::with_capacity(seq.frame_count());
    for (i, t) in truth.iter().enumerate().take(seq.frame_count()) {
        let depth = seq.read_frame(i).map_err(|e| e.to_string())?;
        let start = Instant::now();
        let out = pipeline.process(&depth).map_err(|e| e.to_string())?;
        ms.push(start.elapsed().as_secs_f64() * 1e3);
        if i >= skip {
            acc.add(out.skeleton.as_ref(), t);
            if let (Some(s), Some(floor)) = (out.skeleton.as_ref(), pipeline.floor()) {
                for (k, j) in Joint::SCORED.iter().enumerate() {
                    if let Some(tj) = t.get(*j) {
                        let d = floor.height(s.get(*j)) - floor.height(tj);
                        height_bias[k].0 += f64::from(d);
                        height_bias[k].1 += 1;
                    }
                }
            }
        }
        if verbose && i == skip {
            let t = pipeline.tracker();
            eprintln!(
                "height {:.3} lengths {:?}",
                t.height(),
                t.lengths().map(|l| (l * 1000.0).round() / 1000.0)
            );
        }
        if verbose {
            let err = out.skeleton.as_ref().and_then(|s| mean_error(s, t, |j| j));
            let swapped = out
                .skeleton
                .as_ref()
                .and_then(|s| mean_error(s, t, Joint::mirrored));
            let cm = |v: Option<f32>| v.map_or("-".into(), |v| format!("{:.1}", v * 100.0));
            eprintln!(
                "frame {i} {:?} cost {:.3} nodes {} error_cm {} swapped_cm {}",
                out.status,
                out.fitness,
                out.nodes,
                cm(err),
                cm(swapped)
            );
        }
    }
    if heights {
        for (j, (sum, n)) in Joint::SCORED.iter().zip(height_bias) {
            eprintln!(
                "{:?} height bias {:+.1} cm",
                j,
                100.0 * sum / n.max(1) as f64
            );
        }
    }
    println!(
        "{dir} mpjpe_cm {:.2} pck10 {:.3} ms_median {:.2}",
        acc.mpjpe().unwrap_or(f64::NAN) * 100.0,
        acc.pck().unwrap_or(f64::NAN),
        posture::run::quantile(&ms, 0.5)
    );
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("tracker_sweep: {e}");
            ExitCode::FAILURE
        }
    }
}
