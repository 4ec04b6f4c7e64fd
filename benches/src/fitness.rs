//! The `fitness` line of the report: the cost of one evaluation of the
//! fitness on the evidence of a tracked frame of the bundled clip, whole
//! (every link moves: the trunk stage) and partial (one arm moves: a limb
//! stage), forward kinematics included.

use std::time::Instant;

use posture::fitness::{cost, cost_partial, PartialBase, Scratch};
use posture::PipelineParams;
use rand::{Rng, SeedableRng};

/// Measures and returns the report's JSON line.
#[must_use]
pub fn report(quick: bool) -> Option<serde_json::Value> {
    let clip = crate::pipeline::clip(30)?;
    let mut p = crate::pipeline::pipeline(&clip, PipelineParams::default())?;
    for f in &clip.frames {
        p.process(f).ok()?;
    }
    let ev = p.last_evidence()?.clone();
    let tracker = p.tracker();
    let (angles, root) = tracker.last_pose()?;
    let lengths = tracker.lengths();
    let params = PipelineParams::default().tracker.fitness;
    let body = tracker.body();
    let height = tracker.height();
    // Poses around the tracked one, as a swarm spreads them.
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
    let poses: Vec<_> = (0..256)
        .map(|_| {
            let mut a = angles;
            a.iter_mut()
                .for_each(|v| *v += rng.random_range(-0.2..0.2f32));
            let mut r = root;
            r.iter_mut()
                .take(3)
                .for_each(|v| *v += rng.random_range(-0.05..0.05f32));
            (a, r)
        })
        .collect();
    let mut fk = Vec::new();
    let mut points = vec![glam::Vec3::ZERO; body.point_count()];
    body.points(&angles, &lengths, &root, &mut fk, &mut points);
    let base = PartialBase::new(&params, body, height, &points, &ev, &body.limb_links(0));
    let mut scratch = Scratch::default();
    let rounds = if quick { 20 } else { 100 };
    let mut time = |partial: bool| {
        let mut best = f64::INFINITY;
        let mut sink = 0.0f32;
        for _ in 0..5 {
            let t = Instant::now();
            for _ in 0..rounds {
                for (a, r) in &poses {
                    body.points(a, &lengths, r, &mut fk, &mut points);
                    sink += if partial {
                        cost_partial(&params, height, &points, &ev, &mut scratch, &base)
                    } else {
                        cost(&params, body, height, &points, &ev, &mut scratch)
                    };
                }
            }
            best = best.min(t.elapsed().as_secs_f64());
        }
        std::hint::black_box(sink);
        best * 1e9 / (rounds * poses.len()) as f64
    };
    let whole = time(false);
    let partial = time(true);
    Some(serde_json::json!({
        "bench": "fitness",
        "nodes": ev.node_count(),
        "whole_ns": whole.round(),
        "partial_ns": partial.round(),
    }))
}
