//! `posture demo`: render the bundled CMU clip, track it, print the
//! evaluation and draw a few frames.

use std::path::Path;
use std::time::Instant;

use posture::Accuracy;
use posture::{Joint, Pipeline, Sequence};
use posture_synth::{rerender_sequence, Bvh, RenderConfig};

use crate::cli::{CliError, RunOpts};
use crate::draw::{self, Canvas};
use crate::figures::{FITTED, TRUTH};

/// The bundled clip: CMU subject 2, trial 1 (walk); see `examples/data/README.md`.
pub const BUNDLED_CLIP: &str = include_str!("../data/cmu_002_01.bvh");

/// Renders, tracks, evaluates and draws into `out`.
pub fn run(out: &Path, seed: u64) -> Result<(), CliError> {
    let seq_dir = out.join("demo-sequence");
    let bvh = Bvh::parse(BUNDLED_CLIP)?;
    // The walk covers about 4 m: from 4.5 m away and 30 degrees to the
    // subject's right most of it stays in view.
    let mut cfg = RenderConfig {
        seed,
        ..RenderConfig::default()
    };
    cfg.camera.distance = 4.5;
    cfg.camera.yaw_deg = -30.0;
    // the subject walks out of the picture after about 84 frames
    cfg.max_frames = Some(84);
    eprintln!(
        "rendering the bundled CMU clip 02_01 (walk) to {} ...",
        seq_dir.display()
    );
    let t = Instant::now();
    // the demo's own folder: a second run replaces it
    rerender_sequence(&bvh, &cfg, &seq_dir)?;
    eprintln!(
        "rendered in {:.1} s; tracking ...",
        t.elapsed().as_secs_f64()
    );
    let seq = Sequence::open(&seq_dir)?;
    let mut params = crate::cli::run_params(&RunOpts::default())?.pipeline;
    params.tracker.seed = seed;
    let mut pipeline = Pipeline::for_sequence(&seq, params)?;
    let k = *seq.intrinsics();
    let truth = seq.ground_truth().map(<[_]>::to_vec);
    let n = seq.frame_count();
    let picks: Vec<usize> = [0, n / 4, n / 2, 3 * n / 4, n.saturating_sub(1)]
        .into_iter()
        .collect();
    let mut acc = Accuracy::default();
    let mut ms = Vec::with_capacity(n);
    let mut panels = Vec::new();
    let mut tracked = 0;
    for i in 0..n {
        let depth = seq.read_frame(i)?;
        let t = Instant::now();
        let res = pipeline.process(&depth)?;
        ms.push(t.elapsed().as_secs_f64() * 1e3);
        if res.status.is_tracked() {
            tracked += 1;
        }
        if let Some(tr) = truth.as_ref().and_then(|t| t.get(i)) {
            acc.add(res.skeleton.as_ref(), tr);
        }
        if picks.contains(&i) {
            // depth | graph over points | skeleton (blue) over truth (vermillion)
            let w = k.width;
            let h = k.height;
            let mut panel = Canvas::new(w * 3, h, [20, 20, 20]);
            panel.blit(&Canvas::from_depth(&depth, &k), 0, 0);
            let mut g = Canvas::new(w, h, [255, 255, 255]);
            if let Some(fg) = pipeline.last_foreground() {
                for &(u, v) in &fg.pixels {
                    g.set(i64::from(u), i64::from(v), [200, 200, 210]);
                }
            }
            let gng = pipeline.gng();
            for e in gng.edges() {
                if let (Some(a), Some(b)) = (gng.node(e.a), gng.node(e.b)) {
                    g.line3(
                        &k,
                        a.position().into(),
                        b.position().into(),
                        1.0,
                        [40, 90, 200],
                    );
                }
            }
            for nd in gng.nodes() {
                g.point3(&k, nd.position().into(), 1.8, [10, 40, 150]);
            }
            panel.blit(&g, w, 0);
            let mut s = Canvas::from_depth(&depth, &k);
            if let Some(tr) = truth.as_ref().and_then(|t| t.get(i)) {
                draw::skeleton(&mut s, &k, |j: Joint| tr.get(j), TRUTH);
            }
            if let Some(sk) = res.skeleton.as_ref() {
                draw::skeleton(&mut s, &k, |j: Joint| Some(sk.get(j)), FITTED);
            }
            panel.blit(&s, 2 * w, 0);
            panels.push(panel);
        }
    }
    if let Some(first) = panels.first() {
        let (pw, ph) = (first.width(), first.height());
        let mut sheet = Canvas::new(pw, ph * panels.len() as u32, [0, 0, 0]);
        for (r, p) in panels.iter().enumerate() {
            sheet.blit(p, 0, ph * r as u32);
        }
        let path = out.join("demo.png");
        sheet.save(&path).map_err(|source| CliError::Io {
            path: path.clone(),
            source,
        })?;
        eprintln!("wrote {} (rows: frames {picks:?}; columns: depth, GNG graph, skeleton blue / truth vermillion)", path.display());
    }
    let median = posture::run::quantile(&ms, 0.5);
    let line = serde_json::json!({
        "frames": n,
        "tracked_frames": tracked,
        "mpjpe_cm": acc.mpjpe().map(|v| (v * 1e4).round() / 100.0),
        "pck10": acc.pck().map(|v| (v * 1e3).round() / 1e3),
        "ms_per_frame_median": (median * 1e3).round() / 1e3,
    });
    println!("{line}");
    Ok(())
}
