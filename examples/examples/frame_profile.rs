//! Where a run's time goes, frame by frame: for each sequence folder given,
//! the median and 95th percentile of the processing time, the share of
//! frames over the 15 ms budget, and for those what the tracker did (status
//! and fitness evaluations). One core, the `posture track` defaults.
//!
//! `cargo run --release -p posture-examples --example frame_profile -- SEQ...`

use posture::run::{quantile, score, track_sequence};
use posture::Sequence;
use posture_examples::cli::{run_params, RunOpts};

fn main() {
    let mut params = match run_params(&RunOpts::default()) {
        Ok(p) => p,
        Err(e) => return eprintln!("{e}"),
    };
    // RECOVER_EVERY=n overrides the tracker's second-opinion interval.
    if let Some(n) = std::env::var("RECOVER_EVERY")
        .ok()
        .and_then(|v| v.parse().ok())
    {
        params.pipeline.tracker.recover_every = n;
    }
    // FRESH=particles,iterations overrides the fresh searches' swarm.
    if let Some((a, b)) = std::env::var("FRESH").ok().and_then(|v| {
        let (a, b) = v.split_once(',')?;
        Some((a.parse().ok()?, b.parse().ok()?))
    }) {
        params.pipeline.tracker.fresh_particles = a;
        params.pipeline.tracker.fresh_iterations = b;
    }
    let skip: usize = std::env::var("SKIP")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(30);
    for dir in std::env::args().skip(1) {
        let seq = match Sequence::open(std::path::Path::new(&dir)) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("{dir}: {e}");
                continue;
            }
        };
        let run = match track_sequence(&seq, &params, |_, _| {}) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("{dir}: {e}");
                continue;
            }
        };
        let acc = score(&seq, &run, skip);
        let mpjpe = acc.as_ref().and_then(|a| a.mpjpe()).unwrap_or(f64::NAN);
        let ms = &run.frame_ms;
        let slow: Vec<usize> = (0..ms.len()).filter(|&i| ms[i] > 15.0).collect();
        let evals: Vec<f64> = run.frames.iter().map(|f| f.evaluations as f64).collect();
        let slow_evals: Vec<f64> = slow.iter().map(|&i| evals[i]).collect();
        let mut by_status = std::collections::BTreeMap::new();
        for &i in &slow {
            *by_status
                .entry(format!("{:?}", run.frames[i].status))
                .or_insert(0usize) += 1;
        }
        println!(
            "{dir}: MPJPE {:.2} cm; {} frames, ms median {:.2} p95 {:.2}; evaluations median {:.0} p95 {:.0}; \
             over 15 ms: {} ({:.1} %), their evaluations median {:.0}, status {:?}",
            100.0 * mpjpe,
            ms.len(),
            quantile(ms, 0.5),
            quantile(ms, 0.95),
            quantile(&evals, 0.5),
            quantile(&evals, 0.95),
            slow.len(),
            100.0 * slow.len() as f64 / ms.len().max(1) as f64,
            quantile(&slow_evals, 0.5),
            by_status,
        );
    }
}
