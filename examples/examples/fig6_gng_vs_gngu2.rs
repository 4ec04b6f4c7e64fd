//! Fig. 6 of the paper: the standard GNG (Fritzke 1995) against GNG-U2
//! (Toda et al. 2016) over a series of frames of a moving person. Top row:
//! the depth frames; middle: the standard GNG's graph over the person's
//! points; bottom: GNG-U2's. Both networks are trained as the pipeline
//! trains its own (`PipelineParams::default()`: 20,000 signals on the first
//! frame with a person, then 2,000 a frame, at most 160 nodes, the same
//! seed), from the first frame on.
//!
//! Stability is measured over the whole clip: the share of nodes more than
//! 5 cm from every foreground point of the frame (off the body), the mean
//! distance of a node to the points, and how far the nodes that survive
//! from one frame to the next move.
//!
//! Uses the real UR Fall recording fall-01 from `$POSTURE_DATA_DIR/urfd`
//! (default `../shared/data`) when present (or when `--rendered` is not
//! given), else the bundled CMU walk rendered.
//!
//! ```text
//! cargo run --release -p posture-examples --example fig6_gng_vs_gngu2 [-- --out <dir>] [--rendered]
//! ```

use std::collections::HashMap;

use glam::Vec3;
use gng::{Gng3, GngParams, NodeId, Snapshot, Stop};
use posture::PipelineParams;
use posture_examples::draw::Canvas;
use posture_examples::figures::{self, Clip, Rect, Sheet, EDGE, INK, NODE};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

/// Nodes farther than this from every foreground point are off the body (m).
const OFF_BODY: f32 = 0.05;
/// Frames shown: UR Fall source numbers (walking towards the camera).
const URFD_SHOWN: [u64; 5] = [40, 44, 48, 52, 56];
/// Frames shown of the rendered walk (after the T-pose and blend).
const RENDERED_SHOWN: [u64; 5] = [50, 54, 58, 62, 66];

/// One variant's run.
struct Run {
    name: String,
    /// Snapshots of the shown frames.
    shown: Vec<Snapshot<3>>,
    /// Per frame with a person: nodes, share off the body, mean distance to
    /// the points (m), mean displacement of surviving nodes (m).
    stats: Vec<(usize, f32, f32, Option<f32>)>,
}

/// Draws the GNG / GNG-U2 comparison figure.
#[derive(Debug, clap::Parser)]
struct Cli {
    #[command(flatten)]
    out: figures::OutArg,
    /// Use the rendered clip even when UR Fall's frames are there.
    #[arg(long)]
    rendered: bool,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let cli = <Cli as clap::Parser>::parse();
    let out = cli.out.out;
    let rendered = cli.rendered;
    let ur = if rendered {
        None
    } else {
        figures::UrFall::load()?
    };
    let (clip, shown) = match &ur {
        Some(ur) => (Clip::from_ur_fall(ur), URFD_SHOWN.to_vec()),
        None => {
            if !rendered {
                eprintln!("UR Fall data not found; using the bundled CMU walk, rendered");
            }
            let bvh = figures::bundled_clip()?;
            let last = *RENDERED_SHOWN.last().unwrap_or(&0) as usize;
            let clip = Clip::rendered(
                &bvh,
                &figures::walk_config(),
                Some(last + 20),
                "rendered CMU 02_01 walk (320x240)",
            )?;
            (clip, RENDERED_SHOWN.to_vec())
        }
    };

    // The person's points in every frame, and the boxes of the shown ones.
    let mut fx = clip.extractor()?;
    let mut clouds = Vec::with_capacity(clip.frames.len());
    let mut boxes = Vec::new();
    let k = clip.intrinsics;
    for (depth, n) in clip.frames.iter().zip(&clip.numbers) {
        let fg = fx.extract(depth, clip.floor.as_ref())?;
        if shown.contains(n) {
            boxes.push(figures::bounding_box(&fg.pixels, 6, k.width, k.height));
        }
        clouds.push(fg.points);
    }

    let defaults = PipelineParams::default();
    let u2 = defaults.gng.clone();
    let mut standard = GngParams::fritzke_1995();
    standard.max_nodes = u2.max_nodes;
    let runs = [
        run(
            "standard GNG (Fritzke 1995)",
            standard,
            &defaults,
            &clouds,
            &clip.numbers,
            &shown,
        )?,
        run(
            "GNG-U2 (Toda et al. 2016)",
            u2,
            &defaults,
            &clouds,
            &clip.numbers,
            &shown,
        )?,
    ];

    // One crop size for all panels: the largest person box.
    let (mut cw, mut ch) = (0, 0);
    for b in boxes.iter().flatten() {
        cw = cw.max(b.width());
        ch = ch.max(b.height());
    }
    let factor = if ch > 340 { 2 } else { 1 };
    let (pw, ph) = (cw / factor, ch / factor);
    let (gap, left, head) = (8u32, 250u32, 56u32);
    let title = format!(
        "Standard GNG vs GNG-U2 over consecutive frames: {}",
        clip.source
    );
    let notes = [
        "grey: the person's foreground points; blue: the graph. Numbers: means over all frames \
         with a person;"
            .to_string(),
        format!(
            "off the body = more than {} cm from every point of the frame; moves = displacement \
             of the nodes that survive a frame.",
            OFF_BODY * 100.0
        ),
    ];
    let text_w = notes
        .iter()
        .map(|n| figures::text_width(n, 13.0))
        .fold(figures::text_width(&title, 17.0), f64::max) as u32;
    let width = (left + shown.len() as u32 * (pw + gap) + gap).max(text_w + 2 * gap);
    let height = head + 3 * (ph + gap) + 44;
    let mut sheet = Sheet::new(width, height, [255, 255, 255]);
    sheet.text(gap as i32, 8, &title, 17.0, INK);
    let mut row_titles = vec![("original frame".to_string(), String::new(), String::new())];
    for r in &runs {
        row_titles.push(summary(r));
    }
    for (c, n) in shown.iter().enumerate() {
        let x = left + c as u32 * (pw + gap);
        sheet.text_centred((x + pw / 2) as i32, 34, &format!("frame {n}"), 14.0, INK);
        let idx = clip.numbers.iter().position(|m| m == n).unwrap_or(0);
        let Some(b) = boxes[c] else { continue };
        let r = b.recentred(cw, ch, k.width, k.height);
        let kc = figures::cropped_intrinsics(&k, r);
        let depth = figures::crop(&Canvas::from_depth(&clip.frames[idx], &k), r, [0, 0, 0]);
        let mut panels = vec![depth];
        for run in &runs {
            let mut p = figures::crop(&points_only(&clouds[idx], &k), r, [255, 255, 255]);
            figures::draw_snapshot(&mut p, &kc, &run.shown[c], EDGE, NODE);
            panels.push(p);
        }
        for (row, p) in panels.iter().enumerate() {
            let y = head + row as u32 * (ph + gap);
            sheet.place(&figures::shrink(p, factor), x, y);
            sheet.outline(
                Rect {
                    x0: x - 1,
                    y0: y - 1,
                    x1: x + pw + 1,
                    y1: y + ph + 1,
                },
                [160, 160, 160],
            );
        }
    }
    for (row, (title, line1, line2)) in row_titles.iter().enumerate() {
        let y = (head + row as u32 * (ph + gap)) as i32;
        sheet.text(gap as i32, y + 4, title, 15.0, INK);
        sheet.text(gap as i32, y + 26, line1, 13.0, [70, 70, 70]);
        sheet.text(gap as i32, y + 44, line2, 13.0, [70, 70, 70]);
    }
    for (i, n) in notes.iter().enumerate() {
        let y = height as i32 - 40 + 18 * i as i32;
        sheet.text(gap as i32, y, n, 13.0, [90, 90, 90]);
    }
    let path = out.join("fig6_gng_vs_gngu2.png");
    figures::save_and_report(&sheet, &path, "Fig. 6: standard GNG vs GNG-U2")?;
    for r in &runs {
        let (t, a, b) = summary(r);
        println!("{t}: {a}; {b}");
    }
    Ok(())
}

/// Trains one variant through all clouds as the pipeline does.
fn run(
    name: &str,
    params: GngParams,
    defaults: &PipelineParams,
    clouds: &[Vec<Vec3>],
    numbers: &[u64],
    shown: &[u64],
) -> Result<Run, Box<dyn std::error::Error>> {
    let mut gng = Gng3::new(params)?;
    let mut rng = Pcg64Mcg::seed_from_u64(defaults.seed);
    let min_points = defaults.tracker.min_nodes.max(2);
    let mut grown = false;
    let mut previous: HashMap<NodeId, Vec3> = HashMap::new();
    let mut out = Run {
        name: name.to_string(),
        shown: Vec::new(),
        stats: Vec::new(),
    };
    for (cloud, n) in clouds.iter().zip(numbers) {
        if cloud.len() >= min_points {
            let pts: Vec<[f32; 3]> = cloud.iter().map(|p| p.to_array()).collect();
            let signals = if grown {
                defaults.signals_per_frame
            } else {
                defaults.initial_signals
            };
            gng.train(&pts, Stop::Signals(signals), &mut rng)?;
            grown = true;
            let snap = gng.snapshot();
            let mut off = 0usize;
            let mut dist = 0.0f32;
            let mut moved = (0.0f32, 0usize);
            let mut now = HashMap::new();
            for node in &snap.nodes {
                let p = Vec3::from(node.position);
                let d = cloud
                    .iter()
                    .map(|q| q.distance_squared(p))
                    .fold(f32::INFINITY, f32::min)
                    .sqrt();
                off += usize::from(d > OFF_BODY);
                dist += d;
                if let Some(q) = previous.get(&node.id) {
                    moved.0 += q.distance(p);
                    moved.1 += 1;
                }
                now.insert(node.id, p);
            }
            let count = snap.nodes.len().max(1);
            out.stats.push((
                snap.nodes.len(),
                off as f32 / count as f32,
                dist / count as f32,
                (moved.1 > 0 && !previous.is_empty()).then(|| moved.0 / moved.1 as f32),
            ));
            previous = now;
        }
        if shown.contains(n) {
            out.shown.push(gng.snapshot());
        }
    }
    Ok(out)
}

/// The row title and two lines of numbers for a run.
fn summary(r: &Run) -> (String, String, String) {
    let n = r.stats.len().max(1) as f32;
    let nodes = r.stats.iter().map(|s| s.0 as f32).sum::<f32>() / n;
    let off = r.stats.iter().map(|s| s.1).sum::<f32>() / n;
    let dist = r.stats.iter().map(|s| s.2).sum::<f32>() / n;
    let moves: Vec<f32> = r.stats.iter().filter_map(|s| s.3).collect();
    let moved = moves.iter().sum::<f32>() / moves.len().max(1) as f32;
    (
        r.name.clone(),
        format!("{:.0} nodes, {:.1} % off the body", nodes, 100.0 * off),
        format!(
            "node-point {:.1} cm, moves {:.1} cm/frame",
            100.0 * dist,
            100.0 * moved
        ),
    )
}

/// The person's pixels in light grey on white.
fn points_only(cloud: &[Vec3], k: &posture::Intrinsics) -> Canvas {
    let mut c = Canvas::new(k.width, k.height, [255, 255, 255]);
    for p in cloud {
        c.point3(k, *p, 0.5, [200, 200, 205]);
    }
    c
}
