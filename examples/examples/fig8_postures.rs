//! Fig. 8 of the paper: posture recognition results on a grid of postures.
//! Each posture shows the person's points with the GNG-U2 graph (faint) and
//! the fitted skeleton (Okabe–Ito blue), and beside it the same points with
//! the ground truth (vermillion) where it is known, with the frame's MPJPE
//! and what the tracker reported.
//!
//! Every clip is tracked from its first frame with `PipelineParams::default()`
//! (the rendered clips start with a T-pose for the initial step; the real
//! UR Fall recording does not, so there the average adult of the observed
//! height is used).
//!
//! Postures and sources: T-pose, bending and scooping from CMU 02_06, walking
//! from the bundled CMU 02_01, sitting from CMU 01_08 (on a climbing frame
//! that is not rendered: the person sits in mid-air), a sideways fall and
//! lying from a hand-made motion (`figures::sideways_fall_bvh`), and a real
//! fall from UR Fall fall-01 (no ground truth). The CMU clips and UR Fall
//! come from `$POSTURE_DATA_DIR` (default `../shared/data`); what is absent
//! is left out (the bundled walk and the hand-made fall are always there).
//!
//! ```text
//! cargo run --release -p posture-examples --example fig8_postures [-- --out <dir>]
//! ```

use std::ops::Range;

use gng::Snapshot;
use posture::{Foreground, Intrinsics, Joint, JointSet, Pipeline, PipelineParams, Skeleton};
use posture::{Plane, TrackStatus};
use posture_examples::draw::{self, Canvas};
use posture_examples::figures::{self, Clip, Rect, Sheet, View, FITTED, INK, TRUTH};
use posture_synth::RenderConfig;

/// Size of one sub-panel (fitted or truth).
const PW: u32 = 150;
/// See [`PW`].
const PH: u32 = 210;
/// UR Fall frame shown (source numbering; the fall starts at 83).
const URFD_FALL_FRAME: u64 = 95;

/// One posture to show: which frame of which clip.
struct Pick {
    title: String,
    frame: usize,
}

/// One posture, tracked.
struct Shot {
    title: String,
    source: String,
    k: Intrinsics,
    fg: Foreground,
    graph: Snapshot<3>,
    skeleton: Option<Skeleton>,
    status: TrackStatus,
    truth: Option<JointSet>,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = figures::out_dir();
    let mut shots = Vec::new();

    // CMU 02_06: T-pose, bending, scooping (default camera, 3 m in front)
    let walk = figures::bundled_clip()?;
    match figures::cmu_clip("002_06")? {
        Some(bvh) => {
            let clip = Clip::rendered(&bvh, &RenderConfig::default(), Some(261), "CMU 02_06")?;
            let bend = lowest(&clip, 40..110, Joint::Head);
            let scoop = lowest(&clip, 200..261, Joint::CenterHip);
            shots.extend(track(
                &clip,
                &[
                    pick("T-pose (initial step)", 5),
                    pick("bending", bend),
                    pick("scooping (hips low)", scoop),
                ],
            )?);
        }
        None => {
            eprintln!("CMU 02_06 not found; T-pose from the bundled walk, no bending");
            let clip = Clip::rendered(&walk, &figures::walk_config(), Some(6), "CMU 02_01")?;
            shots.extend(track(&clip, &[pick("T-pose (initial step)", 5)])?);
        }
    }

    // the bundled walk, seen from behind and to the side
    let clip = Clip::rendered(&walk, &figures::walk_config(), Some(81), "CMU 02_01")?;
    let stride = widest_stride(&clip, 50..81);
    shots.extend(track(&clip, &[pick("walking", stride)])?);

    // CMU 01_08: sitting (the climbing frame is not rendered)
    match figures::cmu_clip("001_08")? {
        Some(bvh) => {
            let mut cfg = RenderConfig {
                wall: None,
                ..RenderConfig::default()
            };
            cfg.camera.distance = 7.0;
            cfg.camera.yaw_deg = 20.0;
            let clip = Clip::rendered(&bvh, &cfg, Some(401), "CMU 01_08")?;
            shots.extend(track(&clip, &[pick("sitting (in mid-air)", 400)])?);
        }
        None => eprintln!("CMU 01_08 not found; no sitting panel"),
    }

    // the hand-made sideways fall: falling and lying
    let (fall, stand) = figures::sideways_fall_bvh()?;
    let mut cfg = RenderConfig {
        frame_step: 1,
        ..RenderConfig::default()
    };
    cfg.camera.distance = 4.5;
    let clip = Clip::rendered(&fall, &cfg, None, "hand-made fall")?;
    let onset = clip.tpose_frames + stand;
    let last = clip.frames.len() - 1;
    shots.extend(track(
        &clip,
        &[pick("falling", onset + 15), pick("lying", last)],
    )?);

    // the real UR Fall recording
    match figures::UrFall::load()? {
        Some(ur) => {
            let mut clip = Clip::from_ur_fall(&ur);
            clip.source = "UR Fall fall-01 (real)".to_string();
            let frame = clip
                .numbers
                .iter()
                .position(|&n| n == URFD_FALL_FRAME)
                .ok_or("UR Fall frame missing")?;
            shots.extend(track(&clip, &[pick("a real fall", frame)])?);
        }
        None => eprintln!("UR Fall data not found; no real-fall panel"),
    }

    let sheet = layout(&shots);
    let path = out.join("fig8_postures.png");
    figures::save_and_report(
        &sheet,
        &path,
        "Fig. 8: postures, fitted skeleton and ground truth",
    )?;
    for s in &shots {
        let err = s
            .truth
            .as_ref()
            .and_then(|t| figures::frame_mpjpe(s.skeleton.as_ref(), t));
        println!(
            "{} ({}): {:?}, MPJPE {}",
            s.title,
            s.source,
            s.status,
            err.map_or("n/a".to_string(), |e| format!("{:.1} cm", e * 100.0))
        );
    }
    Ok(())
}

fn pick(title: &str, frame: usize) -> Pick {
    Pick {
        title: title.to_string(),
        frame,
    }
}

/// Tracks `clip` from its first frame up to the last pick and keeps the
/// picked frames.
fn track(clip: &Clip, picks: &[Pick]) -> Result<Vec<Shot>, Box<dyn std::error::Error>> {
    let mut params = PipelineParams::default();
    params.tracker.tpose_init = clip.tpose_frames > 0;
    let mut p = Pipeline::new(params, clip.intrinsics, clip.background.clone(), clip.floor)?;
    let end = picks.iter().map(|p| p.frame).max().unwrap_or(0);
    let mut shots = Vec::new();
    for (i, depth) in clip.frames.iter().enumerate().take(end + 1) {
        let o = p.process(depth)?;
        for pk in picks.iter().filter(|pk| pk.frame == i) {
            shots.push(Shot {
                title: pk.title.clone(),
                source: format!("{}, frame {}", clip.source, clip.numbers[i]),
                k: clip.intrinsics,
                fg: p.last_foreground().cloned().unwrap_or_default(),
                graph: p.gng().snapshot(),
                skeleton: o.skeleton,
                status: o.status,
                truth: clip.truth.as_ref().and_then(|t| t.get(i).copied()),
            });
        }
    }
    Ok(shots)
}

/// The frame in `range` where `joint` is lowest above the floor.
fn lowest(clip: &Clip, range: Range<usize>, joint: Joint) -> usize {
    let (Some(truth), Some(floor)) = (clip.truth.as_ref(), clip.floor) else {
        return range.start;
    };
    let height = |i: usize| height_of(truth, floor, i, joint);
    range
        .clone()
        .filter(|&i| i < truth.len())
        .min_by(|&a, &b| height(a).total_cmp(&height(b)))
        .unwrap_or(range.start)
}

fn height_of(truth: &[JointSet], floor: Plane, i: usize, joint: Joint) -> f32 {
    truth[i].get(joint).map_or(f32::MAX, |p| floor.height(p))
}

/// The frame in `range` with the feet farthest apart.
fn widest_stride(clip: &Clip, range: Range<usize>) -> usize {
    let Some(truth) = clip.truth.as_ref() else {
        return range.start;
    };
    let gap = |i: usize| match (
        truth[i].get(Joint::LeftFoot),
        truth[i].get(Joint::RightFoot),
    ) {
        (Some(a), Some(b)) => a.distance(b),
        _ => 0.0,
    };
    range
        .clone()
        .filter(|&i| i < truth.len())
        .max_by(|&a, &b| gap(a).total_cmp(&gap(b)))
        .unwrap_or(range.start)
}

/// The grid: four postures a row, each a fitted and a truth panel.
fn layout(shots: &[Shot]) -> Sheet {
    let cols = 4u32;
    let rows = (shots.len() as u32).div_ceil(cols).max(1);
    let (gap, head, cap_top, cap_bottom) = (14u32, 40u32, 40u32, 22u32);
    let cell_w = 2 * PW + 4;
    let cell_h = cap_top + PH + cap_bottom;
    let width = cols * (cell_w + gap) + gap;
    let height = head + rows * (cell_h + gap) + 24;
    let mut sheet = Sheet::new(width, height, [255, 255, 255]);
    sheet.text(
        gap as i32,
        8,
        "Posture recognition: points, GNG-U2 graph (faint) and fitted skeleton (blue) | ground truth (vermillion)",
        17.0,
        INK,
    );
    for (n, s) in shots.iter().enumerate() {
        let (c, r) = (n as u32 % cols, n as u32 / cols);
        let x = gap + c * (cell_w + gap);
        let y = head + r * (cell_h + gap);
        sheet.text(x as i32, y as i32, &s.title, 15.0, INK);
        sheet.text(x as i32, y as i32 + 19, &s.source, 12.0, [90, 90, 90]);
        let (left, right) = panels(s);
        let py = y + cap_top;
        for (i, p) in [left, right].iter().enumerate() {
            let px = x + i as u32 * (PW + 4);
            sheet.place(p, px, py);
            sheet.outline(
                Rect {
                    x0: px - 1,
                    y0: py - 1,
                    x1: px + PW + 1,
                    y1: py + PH + 1,
                },
                [170, 170, 170],
            );
        }
        let err = s
            .truth
            .as_ref()
            .and_then(|t| figures::frame_mpjpe(s.skeleton.as_ref(), t));
        let line = match err {
            Some(e) => format!("MPJPE {:.1} cm; tracker: {}", e * 100.0, status(s.status)),
            None => format!("no ground truth; tracker: {}", status(s.status)),
        };
        sheet.text(x as i32, (py + PH + 4) as i32, &line, 13.0, [60, 60, 60]);
    }
    sheet.text(
        gap as i32,
        height as i32 - 22,
        "Each clip tracked from its first frame with the default settings; the panels are crops \
         of the camera image around the person.",
        13.0,
        [90, 90, 90],
    );
    sheet
}

fn status(s: TrackStatus) -> &'static str {
    match s {
        TrackStatus::Initialised => "initial step",
        TrackStatus::Tracked => "tracked",
        TrackStatus::Reacquired => "found again",
        TrackStatus::Lost => "lost (best guess shown)",
        TrackStatus::NoPerson => "no person",
    }
}

/// The fitted and the truth panel of one shot.
fn panels(s: &Shot) -> (Canvas, Canvas) {
    let k = &s.k;
    let mut r = figures::bounding_box(&s.fg.pixels, 8, k.width, k.height).unwrap_or(Rect {
        x0: 0,
        y0: 0,
        x1: k.width,
        y1: k.height,
    });
    if let Some(t) = &s.truth {
        let pts: Vec<_> = t.joints.iter().flatten().copied().collect();
        if let Some(b) = figures::projected_box(k, &pts, 12) {
            r = figures::union(r, b);
        }
    }
    // the panel's aspect, about the same centre
    let aspect = f64::from(PW) / f64::from(PH);
    let (w, h) = (f64::from(r.width()), f64::from(r.height()));
    let (w, h) = if w / h < aspect {
        (h * aspect, h)
    } else {
        (w, w / aspect)
    };
    let r = r.recentred(w.ceil() as u32, h.ceil() as u32, k.width, k.height);
    let view = View::new(k, r, PW, PH);
    let vk = view.intrinsics;
    let mut left = Canvas::new(PW, PH, [255, 255, 255]);
    figures::draw_points(&mut left, &view, &s.fg);
    figures::draw_snapshot(&mut left, &vk, &s.graph, [175, 195, 240], [130, 150, 215]);
    if let Some(sk) = &s.skeleton {
        draw::skeleton(&mut left, &vk, |j| Some(sk.get(j)), FITTED);
    }
    let mut right = Canvas::new(PW, PH, [255, 255, 255]);
    figures::draw_points(&mut right, &view, &s.fg);
    match &s.truth {
        Some(t) => draw::skeleton(&mut right, &vk, |j| t.get(j), TRUTH),
        None => figures::draw_snapshot(&mut right, &vk, &s.graph, figures::EDGE, figures::NODE),
    }
    (left, right)
}
