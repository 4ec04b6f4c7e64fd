//! Fig. 5 of the paper, foreground extraction: a depth frame, the foreground
//! mask before and after the median filter, and the person that is kept.
//!
//! Top row: background subtraction against a background learned from the
//! recording (the default); bottom row: the paper's literal frame
//! differencing against the previous frame (ERRATA item 18), which finds
//! only what moved.
//!
//! Uses the real UR Fall frame fall-01 #50 (Kwolek & Kepski 2014) from
//! `$POSTURE_DATA_DIR/urfd` (default `../shared/data`) when present, else a
//! frame rendered from the bundled CMU walk.
//!
//! ```text
//! cargo run --release -p posture-examples --example fig5_foreground [-- --out <dir>]
//! ```

use posture::{
    median_filter, BackgroundModel, DepthImage, ForegroundExtractor, ForegroundParams, Intrinsics,
    Plane,
};
use posture_examples::draw::Canvas;
use posture_examples::figures::{self, Rect, Sheet, INK};
use posture_synth::SyntheticScene;

/// The UR Fall frame shown (source numbering; the person walks in the room).
const URFD_FRAME: u64 = 50;
/// The rendered frame shown when UR Fall is absent (walking).
const RENDERED_FRAME: usize = 60;

/// What one row shows.
struct Row {
    title: String,
    raw: Vec<bool>,
    filtered: Vec<bool>,
    kept: Vec<bool>,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = figures::out_dir();
    let (k, previous, frame, background, floor, source, bg_name, floor_name) =
        match figures::UrFall::load()? {
            Some(ur) => {
                let prev = ur.frame(URFD_FRAME - 1).ok_or("UR Fall frame 49 missing")?;
                let cur = ur.frame(URFD_FRAME).ok_or("UR Fall frame 50 missing")?;
                (
                    ur.intrinsics,
                    prev.clone(),
                    cur.clone(),
                    BackgroundModel::Running(ur.background.clone()),
                    ur.floor,
                    format!("UR Fall fall-01, frame {URFD_FRAME} (real Kinect v1, 640x480)"),
                    "background learned from the recording",
                    "floor plane found by RANSAC",
                )
            }
            None => {
                eprintln!("UR Fall data not found; using a rendered frame of the bundled CMU walk");
                let bvh = figures::bundled_clip()?;
                let scene = SyntheticScene::new(&bvh, &figures::walk_config())?;
                (
                    scene.intrinsics(),
                    scene.render(RENDERED_FRAME - 1)?.depth,
                    scene.render(RENDERED_FRAME)?.depth,
                    BackgroundModel::Image(scene.background()),
                    Some(scene.floor_plane()),
                    format!("rendered CMU 02_01 walk, frame {RENDERED_FRAME} (320x240)"),
                    "the rendered empty scene",
                    "the scene's floor plane",
                )
            }
        };
    let params = ForegroundParams::default();
    let rows = [
        row(
            &format!("background subtraction ({bg_name})"),
            params,
            k,
            background,
            floor,
            &previous,
            &frame,
        )?,
        row(
            "frame differencing (the paper's literal method)",
            params,
            k,
            BackgroundModel::FrameDifference,
            floor,
            &previous,
            &frame,
        )?,
    ];

    // Layout: four panels per row, shrunk to at most 320 pixels wide.
    let factor = k.width.div_ceil(320).max(1);
    let (pw, ph) = (k.width / factor, k.height / factor);
    let (gap, head, title, label) = (8u32, 34u32, 24u32, 20u32);
    let width = 4 * pw + 5 * gap;
    let row_h = title + label + ph + gap;
    let height = head + 2 * row_h + 26;
    let mut sheet = Sheet::new(width, height, [255, 255, 255]);
    sheet.text(
        gap as i32,
        8,
        &format!("Foreground extraction: {source}"),
        17.0,
        INK,
    );
    let depth_panels = [
        (
            "depth (near bright)",
            figures::shrink(&Canvas::from_depth(&frame, &k), factor),
        ),
        (
            "reference: the previous frame",
            figures::shrink(&Canvas::from_depth(&previous, &k), factor),
        ),
    ];
    for (r, row) in rows.iter().enumerate() {
        let y = head + r as u32 * row_h;
        sheet.text(gap as i32, y as i32 + 2, &row.title, 16.0, INK);
        let panels = [
            (depth_panels[r].0.to_string(), depth_panels[r].1.clone()),
            (
                format!("mask: {} px", count(&row.raw)),
                mask_panel(&row.raw, &k, factor),
            ),
            (
                format!("median 3x3: {} px", count(&row.filtered)),
                mask_panel(&row.filtered, &k, factor),
            ),
            (
                match count(&row.kept) {
                    0 => "person kept: none (no part large enough)".to_string(),
                    n => format!("person kept: {n} px"),
                },
                mask_panel(&row.kept, &k, factor),
            ),
        ];
        for (c, (name, panel)) in panels.iter().enumerate() {
            let x = gap + c as u32 * (pw + gap);
            let py = y + title + label;
            sheet.place(panel, x, py);
            sheet.outline(
                Rect {
                    x0: x.saturating_sub(1),
                    y0: py.saturating_sub(1),
                    x1: x + pw + 1,
                    y1: py + ph + 1,
                },
                [150, 150, 150],
            );
            sheet.text(x as i32, (py - label) as i32 + 1, name, 14.0, [60, 60, 60]);
        }
    }
    sheet.text(
        gap as i32,
        height as i32 - 22,
        &format!(
            "person kept = median-filtered mask, floor removed ({floor_name}), largest depth-continuous \
             component of at least {} m2",
            params.min_component_area
        ),
        13.0,
        [90, 90, 90],
    );
    let path = out.join("fig5_foreground.png");
    figures::save_and_report(
        &sheet,
        &path,
        "Fig. 5: depth, mask before / after the median filter, person kept",
    )?;
    Ok(())
}

/// Runs one background model on `frame` (after `previous`, for frame
/// differencing) and collects the three masks.
fn row(
    title: &str,
    params: ForegroundParams,
    k: Intrinsics,
    model: BackgroundModel,
    floor: Option<Plane>,
    previous: &DepthImage,
    frame: &DepthImage,
) -> Result<Row, posture::Error> {
    let mut fx = ForegroundExtractor::new(params, k, model)?;
    fx.extract(previous, floor.as_ref())?;
    let fg = fx.extract(frame, floor.as_ref())?;
    let (w, h) = (k.width as usize, k.height as usize);
    let mut filtered = vec![false; w * h];
    let mut scratch = Vec::new();
    median_filter(
        &fg.raw_mask,
        w,
        h,
        params.median_size,
        &mut filtered,
        &mut scratch,
    );
    // as the extractor does: only pixels with a reading in the depth range
    for (m, &d) in filtered.iter_mut().zip(frame.data()) {
        let z = (f64::from(d) * k.depth_scale) as f32;
        *m &= d > 0 && z >= params.min_depth && z <= params.max_depth;
    }
    Ok(Row {
        title: title.to_string(),
        raw: fg.raw_mask.clone(),
        filtered,
        kept: fg.mask.clone(),
    })
}

fn count(mask: &[bool]) -> usize {
    mask.iter().filter(|&&m| m).count()
}

fn mask_panel(mask: &[bool], k: &Intrinsics, factor: u32) -> Canvas {
    let c = figures::mask_canvas(mask, k.width, k.height, [0, 0, 0], [255, 255, 255]);
    figures::shrink(&c, factor)
}
