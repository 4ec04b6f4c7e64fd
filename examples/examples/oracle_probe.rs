//! Does the fitness or the search limit the accuracy? Tracks one sequence
//! folder that has ground truth and, for every tracked frame with all 15
//! scored joints, compares three poses:
//!
//! - **tracked**: what the tracker returned;
//! - **truth**: the model pose nearest the true joints (the tracker's own
//!   lengths; angles and root fitted to the true joints by a pattern
//!   search), which says how well the model can represent the truth;
//! - **near truth**: the tracker's staged local search
//!   ([`posture::Tracker::search_from`]) started from the truth pose on a
//!   clone of the tracker (the tracking itself is not disturbed), which says
//!   where the fitness's nearest optimum to the truth lies.
//!
//! If "near truth" costs less than "tracked" and is more accurate, the
//! fitness would accept a better answer than the tracker finds: the search
//! is what limits. Prints one line with the means over the scored frames
//! (cost, then mean joint error in cm) and with `--verbose` one line a frame.
//! With `--terms`, also the tracked and the near-truth pose's cost term by
//! term ([`posture::Tracker::terms`]: data, weighted coverage, collision,
//! stance), which says what makes the fitness prefer one of them.
//!
//! ```text
//! cargo run --release -p posture-examples --example oracle_probe -- \
//!     <sequence-dir> [--skip 30] [--seed N] [--verbose] [--terms]
//! ```

use std::path::Path;
use std::process::ExitCode;

use posture::body::{N_ANGLES, N_ROOT};
use posture::fitness::ReferenceTerms;
use posture::{Joint, JointSet, Pipeline, PipelineParams, Sequence, TrackStatus, Tracker};

/// Rounds of the pattern search that fits a pose to the true joints.
const IK_ROUNDS: usize = 60;

/// Mean distance (metres) between a pose's joints and the true ones.
fn joint_error(tracker: &Tracker, q: &[f32; N_ANGLES], root: &[f32; N_ROOT], t: &JointSet) -> f32 {
    let joints = tracker.body().joints(q, &tracker.lengths(), root);
    let (sum, n) = Joint::SCORED
        .iter()
        .filter_map(|&j| t.get(j).map(|tj| joints[j.index()].distance(tj)))
        .fold((0.0, 0usize), |(s, n), d| (s + d, n + 1));
    sum / n.max(1) as f32
}

/// The pose nearest the true joints: a coordinate pattern search over the
/// angles (within the model's limits) and the root, from `start`, on the
/// sum of squared joint distances.
fn fit_to_truth(
    tracker: &Tracker,
    start: ([f32; N_ANGLES], [f32; N_ROOT]),
    t: &JointSet,
) -> ([f32; N_ANGLES], [f32; N_ROOT]) {
    let limits = tracker.body().human().angle_limits();
    let lengths = tracker.lengths();
    let sq = |q: &[f32; N_ANGLES], r: &[f32; N_ROOT]| -> f32 {
        let joints = tracker.body().joints(q, &lengths, r);
        Joint::SCORED
            .iter()
            .filter_map(|&j| t.get(j).map(|tj| (joints[j.index()] - tj).length_squared()))
            .sum()
    };
    let (mut q, mut r) = start;
    let mut best = sq(&q, &r);
    let mut step = [0.0f32; N_ANGLES + N_ROOT];
    for (i, s) in step.iter_mut().enumerate() {
        *s = match i {
            _ if i < N_ANGLES => 0.2,
            _ if i < N_ANGLES + 3 => 0.05,
            _ => 0.1,
        };
    }
    for _ in 0..IK_ROUNDS {
        let mut improved = false;
        for i in 0..step.len() {
            for sign in [1.0f32, -1.0] {
                let (mut q2, mut r2) = (q, r);
                if i < N_ANGLES {
                    let (lo, hi) = limits[i];
                    q2[i] = (q2[i] + sign * step[i]).clamp(lo as f32, hi as f32);
                } else {
                    r2[i - N_ANGLES] += sign * step[i];
                }
                let e = sq(&q2, &r2);
                if e < best {
                    (best, q, r, improved) = (e, q2, r2, true);
                    break;
                }
            }
        }
        if !improved {
            step.iter_mut().for_each(|s| *s *= 0.5);
        }
    }
    (q, r)
}

#[derive(Default)]
struct Sums {
    n: usize,
    cost: [f64; 3],
    err: [f64; 3],
    near_cheaper: usize,
    /// Per pose coordinate, the summed absolute difference between the
    /// tracked pose and the near-truth optimum (radians, metres).
    gap: [f64; N_ANGLES + N_ROOT],
    /// With `--terms`: the tracked and the near-truth pose's summed terms
    /// (data, weighted coverage, collision, stance).
    terms: [[f64; 4]; 2],
}

/// A pose's terms as data, weighted coverage, collision, stance.
fn term_parts(t: &ReferenceTerms) -> [f32; 4] {
    [
        t.data,
        t.coverage_weight * t.coverage,
        t.collision,
        t.stance,
    ]
}

/// Compares the tracked pose's cost with the cost near the truth.
#[derive(Debug, clap::Parser)]
#[command(name = "oracle_probe")]
struct Cli {
    #[command(flatten)]
    probe: posture_examples::figures::SequenceProbe,
    /// Seed of the tracker.
    #[arg(long)]
    seed: Option<u64>,
    /// Also compare the tracked and the near-truth pose term by term.
    #[arg(long)]
    terms: bool,
}

fn run() -> Result<(), String> {
    let cli = <Cli as clap::Parser>::parse();
    let mut params = PipelineParams::default();
    if let Some(seed) = cli.seed {
        params.tracker.seed = seed;
    }
    let (skip, verbose) = (cli.probe.skip, cli.probe.verbose);
    let dir = cli.probe.sequence.display().to_string();
    let seq = Sequence::open(Path::new(&dir)).map_err(|e| e.to_string())?;
    let truth = seq
        .ground_truth()
        .ok_or_else(|| format!("{dir}: no joints.csv to compare with"))?
        .to_vec();
    let mut pipeline = Pipeline::for_sequence(&seq, params).map_err(|e| e.to_string())?;
    let mut sums = Sums::default();
    for (i, t) in truth.iter().enumerate().take(seq.frame_count()) {
        let depth = seq.read_frame(i).map_err(|e| e.to_string())?;
        let out = pipeline.process(&depth).map_err(|e| e.to_string())?;
        let complete = Joint::SCORED.iter().all(|&j| t.get(j).is_some());
        if i < skip || out.status != TrackStatus::Tracked || !complete {
            continue;
        }
        let (Some(ev), Some(tracked)) = (pipeline.last_evidence(), pipeline.tracker().last_pose())
        else {
            continue;
        };
        let mut probe = pipeline.tracker().clone();
        let (tq, tr) = fit_to_truth(&probe, tracked, t);
        let truth_cost = probe.score(ev, &tq, &tr).map_err(|e| e.to_string())?;
        let near = probe.search_from(ev, &tq, &tr).map_err(|e| e.to_string())?;
        let costs = [out.fitness, truth_cost, near.cost];
        let errs = [
            joint_error(&probe, &tracked.0, &tracked.1, t),
            joint_error(&probe, &tq, &tr, t),
            joint_error(&probe, &near.angles, &near.root, t),
        ];
        sums.n += 1;
        sums.near_cheaper += usize::from(near.cost < out.fitness);
        let tracked_vec = tracked.0.iter().chain(tracked.1.iter());
        let near_vec = near.angles.iter().chain(near.root.iter());
        for (g, (a, b)) in sums.gap.iter_mut().zip(tracked_vec.zip(near_vec)) {
            *g += f64::from((a - b).abs());
        }
        for k in 0..3 {
            sums.cost[k] += f64::from(costs[k]);
            sums.err[k] += f64::from(errs[k]);
        }
        if cli.terms {
            let parts = [
                term_parts(
                    &probe
                        .terms(ev, &tracked.0, &tracked.1)
                        .map_err(|e| e.to_string())?,
                ),
                term_parts(
                    &probe
                        .terms(ev, &near.angles, &near.root)
                        .map_err(|e| e.to_string())?,
                ),
            ];
            for (sum, part) in sums.terms.iter_mut().zip(&parts) {
                for (s, p) in sum.iter_mut().zip(part) {
                    *s += f64::from(*p);
                }
            }
            if verbose {
                eprintln!(
                    "frame {i} terms tracked {:.4?} near_truth {:.4?}",
                    parts[0], parts[1]
                );
            }
        }
        if verbose {
            eprintln!(
                "frame {i} tracked {:.4} {:.1} truth {:.4} {:.1} near_truth {:.4} {:.1}",
                costs[0],
                errs[0] * 100.0,
                costs[1],
                errs[1] * 100.0,
                costs[2],
                errs[2] * 100.0
            );
        }
    }
    let n = sums.n.max(1) as f64;
    let m = |v: f64| v / n;
    println!(
        "{dir} frames {} tracked {:.4} {:.2} truth {:.4} {:.2} near_truth {:.4} {:.2} near_truth_cheaper {:.2}",
        sums.n,
        m(sums.cost[0]),
        m(sums.err[0]) * 100.0,
        m(sums.cost[1]),
        m(sums.err[1]) * 100.0,
        m(sums.cost[2]),
        m(sums.err[2]) * 100.0,
        sums.near_cheaper as f64 / n
    );
    // Where the tracked pose and the near-truth optimum differ: the mean
    // absolute gap per angle (degrees, q1..q20) and per root coordinate
    // (cm for the translation, degrees for the rotation).
    let gaps: Vec<String> = sums
        .gap
        .iter()
        .enumerate()
        .map(|(k, g)| {
            let scale = if (N_ANGLES..N_ANGLES + 3).contains(&k) {
                100.0
            } else {
                180.0 / std::f64::consts::PI
            };
            format!("{:.1}", m(*g) * scale)
        })
        .collect();
    println!(
        "gap tracked-near_truth: angles {} | root {}",
        gaps[..N_ANGLES].join(" "),
        gaps[N_ANGLES..].join(" ")
    );
    if cli.terms {
        let means = |t: &[f64; 4]| {
            format!(
                "{:.4} {:.4} {:.4} {:.4}",
                m(t[0]),
                m(t[1]),
                m(t[2]),
                m(t[3])
            )
        };
        println!(
            "terms (data coverage collision stance): tracked {} | near_truth {}",
            means(&sums.terms[0]),
            means(&sums.terms[1])
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("oracle_probe: {e}");
            ExitCode::FAILURE
        }
    }
}
