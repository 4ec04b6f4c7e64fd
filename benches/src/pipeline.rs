//! The `pipeline` line of the report: the whole system on a rendered CMU
//! clip at 320x240, one core.

use std::time::Instant;

use posture::{BackgroundModel, Pipeline, PipelineParams};
use posture_synth::{Bvh, RenderConfig, SyntheticScene};

/// A rendered clip held in memory: the bundled walk of `posture demo`.
pub struct Clip {
    /// The scene.
    pub scene: SyntheticScene,
    /// The depth frames.
    pub frames: Vec<posture::DepthImage>,
}

/// Renders `max_frames` of the bundled clip with the default camera.
pub fn clip(max_frames: usize) -> Option<Clip> {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/data/cmu_002_01.bvh");
    let bvh = Bvh::load(&path).ok()?;
    let cfg = RenderConfig {
        max_frames: Some(max_frames),
        ..RenderConfig::default()
    };
    let scene = SyntheticScene::new(&bvh, &cfg).ok()?;
    let frames = (0..scene.frame_count())
        .filter_map(|i| scene.render(i).ok().map(|f| f.depth))
        .collect();
    Some(Clip { scene, frames })
}

/// A pipeline for the clip's camera with its background and floor.
pub fn pipeline(clip: &Clip, params: PipelineParams) -> Option<Pipeline> {
    Pipeline::new(
        params,
        clip.scene.intrinsics(),
        BackgroundModel::Image(clip.scene.background()),
        Some(clip.scene.floor_plane()),
    )
    .ok()
}

/// Measures and returns the report's JSON line.
#[must_use]
pub fn report(quick: bool) -> Option<serde_json::Value> {
    let n = if quick { 40 } else { 85 };
    let clip = clip(n)?;
    let mut p = pipeline(&clip, PipelineParams::default())?;
    let mut total = Vec::new();
    let mut gng = Vec::new();
    let mut foreground = Vec::new();
    let mut fit = Vec::new();
    let mut evals = Vec::new();
    for (i, f) in clip.frames.iter().enumerate() {
        let t = Instant::now();
        let out = p.process(f).ok()?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        // the first frame runs the initial step; report steady tracking
        if i > 0 {
            total.push(ms);
            gng.push(out.timings.gng_ms);
            foreground.push(out.timings.foreground_ms);
            fit.push(out.timings.fit_ms);
            evals.push(out.evaluations as f64);
        }
    }
    let median = |v: &[f64]| posture::run::quantile(v, 0.5);
    let evals_per_frame = median(&evals);
    let fitness_ns = if evals_per_frame > 0.0 {
        median(&fit) * 1e6 / evals_per_frame
    } else {
        0.0
    };
    Some(serde_json::json!({
        "bench": "pipeline",
        "ms_per_frame_median": round(median(&total)),
        "foreground_ms": round(median(&foreground)),
        "gng_ms": round(median(&gng)),
        "pso_ms": round(median(&fit)),
        "fitness_ns_per_eval": fitness_ns.round(),
        "evals_per_frame": evals_per_frame,
    }))
}

fn round(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}
