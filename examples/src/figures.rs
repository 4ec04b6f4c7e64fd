//! Shared pieces of the examples that reproduce the paper's figures
//! (`examples/examples/fig*.rs`): where the data and the pictures live, the
//! motion clips, and a [`Sheet`] that lays out raster panels and draws text
//! and plots on them.
//!
//! Text is drawn with a bundled font (`examples/fonts/`, DejaVu Sans cut
//! down to ASCII; its licence is beside it), because plotters' bitmap back
//! end finds no system fonts here. Labels are drawn with `ab_glyph` directly
//! (plotters 0.3.7's `ab_glyph` text drops each glyph's left side bearing,
//! which spaces letters unevenly); chart tick labels go through plotters with
//! the same font registered.

use std::path::{Path, PathBuf};
use std::sync::{Once, OnceLock};

use ab_glyph::{point, Font, FontRef, PxScale, ScaleFont};

use glam::Vec3;
use gng::{Gng3, NodeId, Snapshot};
use plotters::prelude::*;
use posture::eval::Accuracy;
use posture::synth::{Bvh, RenderConfig, SyntheticScene};
use posture::{
    estimate_floor_seeded, BackgroundModel, DepthImage, FloorParams, Foreground,
    ForegroundExtractor, ForegroundParams, Intrinsics, JointSet, Plane, RunningBackground,
    Skeleton,
};

use crate::draw::{Canvas, Rgb};

/// The bundled DejaVu Sans subset (see `examples/fonts/LICENSE-DejaVu.txt`).
const FONT: &[u8] = include_bytes!("../fonts/DejaVuSans-subset.ttf");

/// The family name the bundled font is registered under (also plotters'
/// default family for chart labels).
pub const FONT_FAMILY: &str = "sans-serif";

/// Colour of a fitted skeleton.
pub const FITTED: Rgb = [20, 150, 60];
/// Colour of a ground-truth skeleton.
pub const TRUTH: Rgb = [215, 45, 45];
/// Colour of GNG edges.
pub const EDGE: Rgb = [60, 100, 210];
/// Colour of GNG nodes.
pub const NODE: Rgb = [10, 35, 140];
/// Background of panels that show points.
pub const PAPER: Rgb = [255, 255, 255];
/// Text colour.
pub const INK: Rgb = [20, 20, 20];

/// The bundled font for direct drawing (`None` if it failed to load, then
/// pictures lack text).
fn font() -> Option<&'static FontRef<'static>> {
    static FONT_REF: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FONT_REF
        .get_or_init(|| FontRef::try_from_slice(FONT).ok())
        .as_ref()
}

/// The width in pixels of `text` drawn `size` pixels high.
#[must_use]
pub fn text_width(text: &str, size: f64) -> f64 {
    let Some(font) = font() else { return 0.0 };
    let scaled = font.as_scaled(PxScale::from(size as f32));
    let mut w = 0.0;
    let mut previous = None;
    for ch in text.chars() {
        let id = scaled.glyph_id(ch);
        if let Some(p) = previous {
            w += scaled.kern(p, id);
        }
        w += scaled.h_advance(id);
        previous = Some(id);
    }
    f64::from(w)
}

/// Registers the bundled font with plotters (once per process).
pub fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType file checked into the repository;
        // a failure would only mean text is missing from the pictures.
        if plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, FONT).is_err() {
            eprintln!("warning: the bundled font could not be loaded; pictures will lack text");
        }
    });
}

/// The shared data folder: `$POSTURE_DATA_DIR`, else
/// `<workspace>/../shared/data`.
#[must_use]
pub fn data_dir() -> PathBuf {
    std::env::var_os("POSTURE_DATA_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"))
}

/// The output folder: the value of `--out <dir>` on the command line, else
/// `out`.
#[must_use]
pub fn out_dir() -> PathBuf {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == "--out")
        .and_then(|i| args.get(i + 1))
        .map_or_else(|| PathBuf::from("out"), PathBuf::from)
}

/// A motion clip: the CMU clip `name` (for example `"002_06"`) from
/// `<data>/cmu-mocap/`, or `None` when it is not there.
pub fn cmu_clip(name: &str) -> Result<Option<Bvh>, posture::Error> {
    let path = data_dir().join("cmu-mocap").join(format!("{name}.bvh"));
    if path.is_file() {
        Bvh::load(&path).map(Some)
    } else {
        Ok(None)
    }
}

/// The clip bundled with the examples (CMU subject 2, trial 1: a walk).
pub fn bundled_clip() -> Result<Bvh, posture::Error> {
    Bvh::parse(crate::demo::BUNDLED_CLIP)
}

/// The UR Fall sequence `fall-01` frames folder, when present.
#[must_use]
pub fn urfd_fall01() -> Option<PathBuf> {
    let dir = data_dir().join("urfd").join("fall-01");
    dir.is_dir().then_some(dir)
}

/// A pixel rectangle `x0..x1` by `y0..y1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rect {
    /// Left column (inclusive).
    pub x0: u32,
    /// Top row (inclusive).
    pub y0: u32,
    /// Right column (exclusive).
    pub x1: u32,
    /// Bottom row (exclusive).
    pub y1: u32,
}

impl Rect {
    /// Width in pixels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.x1 - self.x0
    }

    /// Height in pixels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.y1 - self.y0
    }

    /// A rectangle of `w` by `h` centred on this one's centre, moved to lie
    /// inside `limit_w` by `limit_h` where possible.
    #[must_use]
    pub fn recentred(&self, w: u32, h: u32, limit_w: u32, limit_h: u32) -> Rect {
        let cx = i64::from(self.x0 + self.x1) / 2;
        let cy = i64::from(self.y0 + self.y1) / 2;
        let place = |c: i64, size: u32, limit: u32| -> u32 {
            let lo = c - i64::from(size) / 2;
            let hi_start = i64::from(limit) - i64::from(size);
            lo.min(hi_start).max(0) as u32
        };
        let x0 = place(cx, w, limit_w);
        let y0 = place(cy, h, limit_h);
        Rect {
            x0,
            y0,
            x1: x0 + w,
            y1: y0 + h,
        }
    }
}

/// The bounding box of a set of pixels, widened by `margin` on each side
/// and clipped to `width` by `height`; `None` for no pixels.
#[must_use]
pub fn bounding_box(pixels: &[(u32, u32)], margin: u32, width: u32, height: u32) -> Option<Rect> {
    let first = pixels.first()?;
    let (mut x0, mut y0, mut x1, mut y1) = (first.0, first.1, first.0, first.1);
    for &(u, v) in pixels {
        x0 = x0.min(u);
        y0 = y0.min(v);
        x1 = x1.max(u);
        y1 = y1.max(v);
    }
    Some(Rect {
        x0: x0.saturating_sub(margin),
        y0: y0.saturating_sub(margin),
        x1: (x1 + 1 + margin).min(width),
        y1: (y1 + 1 + margin).min(height),
    })
}

/// The pixels of `c` inside `r` (parts outside `c` are left `bg`).
#[must_use]
pub fn crop(c: &Canvas, r: Rect, bg: Rgb) -> Canvas {
    let mut out = Canvas::new(r.width(), r.height(), bg);
    let rgb = c.rgb();
    for y in r.y0..r.y1.min(c.height()) {
        for x in r.x0..r.x1.min(c.width()) {
            let i = (y as usize * c.width() as usize + x as usize) * 3;
            out.set(
                i64::from(x - r.x0),
                i64::from(y - r.y0),
                [rgb[i], rgb[i + 1], rgb[i + 2]],
            );
        }
    }
    out
}

/// `c` shrunk by an integer `factor` (box average of `factor` x `factor`
/// pixels).
#[must_use]
pub fn shrink(c: &Canvas, factor: u32) -> Canvas {
    let f = factor.max(1);
    let (w, h) = (c.width() / f, c.height() / f);
    let mut out = Canvas::new(w, h, [0, 0, 0]);
    let rgb = c.rgb();
    for y in 0..h {
        for x in 0..w {
            let mut sum = [0u32; 3];
            for dy in 0..f {
                for dx in 0..f {
                    let i = (((y * f + dy) * c.width() + x * f + dx) * 3) as usize;
                    for (s, &b) in sum.iter_mut().zip(&rgb[i..i + 3]) {
                        *s += u32::from(b);
                    }
                }
            }
            let n = f * f;
            out.set(
                i64::from(x),
                i64::from(y),
                [(sum[0] / n) as u8, (sum[1] / n) as u8, (sum[2] / n) as u8],
            );
        }
    }
    out
}

/// A mask as a picture: `on` where set, `off` elsewhere.
#[must_use]
pub fn mask_canvas(mask: &[bool], width: u32, height: u32, on: Rgb, off: Rgb) -> Canvas {
    let mut c = Canvas::new(width, height, off);
    for (i, _) in mask.iter().enumerate().filter(|(_, &m)| m) {
        let i = i as u32;
        c.set(i64::from(i % width), i64::from(i / width), on);
    }
    c
}

/// The person's points as a picture on white: each kept pixel shaded by its
/// depth (near dark, far light grey).
#[must_use]
pub fn points_canvas(fg: &Foreground, k: &Intrinsics) -> Canvas {
    let mut c = Canvas::new(k.width, k.height, PAPER);
    let (lo, hi) = fg.points.iter().fold((f32::MAX, f32::MIN), |(lo, hi), p| {
        (lo.min(p.z), hi.max(p.z))
    });
    let span = (hi - lo).max(0.05);
    for (&(u, v), p) in fg.pixels.iter().zip(&fg.points) {
        let g = (140.0 + 80.0 * (p.z - lo) / span) as u8;
        c.set(i64::from(u), i64::from(v), [g, g, g.saturating_add(8)]);
    }
    c
}

/// Draws a GNG graph projected with `k`: edges, then nodes.
pub fn draw_graph(c: &mut Canvas, k: &Intrinsics, gng: &Gng3, edge: Rgb, node: Rgb) {
    for e in gng.edges() {
        if let (Some(a), Some(b)) = (gng.node(e.a), gng.node(e.b)) {
            c.line3(k, a.position().into(), b.position().into(), 1.0, edge);
        }
    }
    for n in gng.nodes() {
        c.point3(k, Vec3::from(n.position()), 1.8, node);
    }
}

/// Intrinsics whose image is the rectangle `r` of `k`'s image (for drawing
/// 3-D things straight into a cropped panel).
#[must_use]
pub fn cropped_intrinsics(k: &Intrinsics, r: Rect) -> Intrinsics {
    Intrinsics {
        width: r.width(),
        height: r.height(),
        cx: k.cx - f64::from(r.x0),
        cy: k.cy - f64::from(r.y0),
        ..*k
    }
}

/// The depth image as grey (near bright), like [`Canvas::from_depth`].
#[must_use]
pub fn depth_canvas(img: &DepthImage, k: &Intrinsics) -> Canvas {
    Canvas::from_depth(img, k)
}

/// A picture being laid out: raster panels, text and plots.
#[derive(Debug, Clone)]
pub struct Sheet {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

impl Sheet {
    /// A sheet filled with `bg`.
    #[must_use]
    pub fn new(width: u32, height: u32, bg: Rgb) -> Self {
        register_font();
        let n = width as usize * height as usize;
        let mut rgb = Vec::with_capacity(n * 3);
        for _ in 0..n {
            rgb.extend_from_slice(&bg);
        }
        Sheet { width, height, rgb }
    }

    /// Width in pixels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Copies `c` with its top left corner at `(x, y)` (clipped).
    pub fn place(&mut self, c: &Canvas, x: u32, y: u32) {
        let src = c.rgb();
        for v in 0..c.height() {
            let ty = y + v;
            if ty >= self.height {
                break;
            }
            for u in 0..c.width() {
                let tx = x + u;
                if tx >= self.width {
                    break;
                }
                let i = (v as usize * c.width() as usize + u as usize) * 3;
                let j = (ty as usize * self.width as usize + tx as usize) * 3;
                self.rgb[j..j + 3].copy_from_slice(&src[i..i + 3]);
            }
        }
    }

    /// Fills a rectangle.
    pub fn fill(&mut self, r: Rect, c: Rgb) {
        for y in r.y0..r.y1.min(self.height) {
            for x in r.x0..r.x1.min(self.width) {
                let j = (y as usize * self.width as usize + x as usize) * 3;
                self.rgb[j..j + 3].copy_from_slice(&c);
            }
        }
    }

    /// A one-pixel frame around `r`.
    pub fn outline(&mut self, r: Rect, c: Rgb) {
        if r.width() == 0 || r.height() == 0 {
            return;
        }
        self.fill(Rect { y1: r.y0 + 1, ..r }, c);
        self.fill(Rect { y0: r.y1 - 1, ..r }, c);
        self.fill(Rect { x1: r.x0 + 1, ..r }, c);
        self.fill(Rect { x0: r.x1 - 1, ..r }, c);
    }

    /// Draws `text` with its top left corner at `(x, y)`; `size` is the
    /// font's pixel height (ascent to descent).
    pub fn text(&mut self, x: i32, y: i32, text: &str, size: f64, colour: Rgb) {
        self.draw_text(x as f32, y as f32, text, size as f32, colour);
    }

    /// Draws `text` centred horizontally on `x`, top at `y`.
    pub fn text_centred(&mut self, x: i32, y: i32, text: &str, size: f64, colour: Rgb) {
        let w = text_width(text, size);
        self.draw_text(
            x as f32 - w as f32 / 2.0,
            y as f32,
            text,
            size as f32,
            colour,
        );
    }

    /// Draws `text` turned 90 degrees anticlockwise (reading upwards),
    /// centred vertically on `y`, its top (left after turning) at `x`.
    pub fn text_vertical(&mut self, x: i32, y: i32, text: &str, size: f64, colour: Rgb) {
        let w = text_width(text, size).ceil() as u32 + 2;
        let h = size.ceil() as u32 + 2;
        let mut tmp = Sheet::new(w, h, [255, 255, 255]);
        tmp.draw_text(1.0, 1.0, text, size as f32, [0, 0, 0]);
        let top = y - w as i32 / 2;
        for ty in 0..h {
            for tx in 0..w {
                let j = (ty as usize * w as usize + tx as usize) * 3;
                let cov = 1.0 - f32::from(tmp.rgb[j]) / 255.0;
                // (tx, ty) -> (x + ty, top + w - 1 - tx)
                self.blend(x + ty as i32, top + (w - 1 - tx) as i32, colour, cov);
            }
        }
    }

    fn blend(&mut self, x: i32, y: i32, c: Rgb, coverage: f32) {
        if x < 0 || y < 0 || x as u32 >= self.width || y as u32 >= self.height || coverage <= 0.0 {
            return;
        }
        let a = coverage.min(1.0);
        let j = (y as usize * self.width as usize + x as usize) * 3;
        for (dst, &src) in self.rgb[j..j + 3].iter_mut().zip(&c) {
            *dst = (f32::from(*dst) * (1.0 - a) + f32::from(src) * a).round() as u8;
        }
    }

    fn draw_text(&mut self, x: f32, y: f32, text: &str, size: f32, colour: Rgb) {
        let Some(font) = font() else { return };
        let scaled = font.as_scaled(PxScale::from(size));
        let baseline = y + scaled.ascent();
        let mut caret = x;
        let mut previous = None;
        for ch in text.chars() {
            let id = scaled.glyph_id(ch);
            if let Some(p) = previous {
                caret += scaled.kern(p, id);
            }
            let glyph = id.with_scale_and_position(size, point(caret, baseline));
            caret += scaled.h_advance(id);
            previous = Some(id);
            if let Some(outline) = font.outline_glyph(glyph) {
                let b = outline.px_bounds();
                let mut hits = Vec::new();
                outline.draw(|gx, gy, cov| hits.push((gx, gy, cov)));
                for (gx, gy, cov) in hits {
                    self.blend(
                        b.min.x as i32 + gx as i32,
                        b.min.y as i32 + gy as i32,
                        colour,
                        cov,
                    );
                }
            }
        }
    }

    /// Runs plotters drawing code on the area `r` of the sheet.
    pub fn plot<E>(
        &mut self,
        r: Rect,
        draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> Result<(), E>,
    ) -> Result<(), E> {
        let (w, h) = (self.width, self.height);
        let root = BitMapBackend::with_buffer(&mut self.rgb, (w, h)).into_drawing_area();
        let area = root
            .margin(0, 0, 0, 0)
            .shrink((r.x0 as i32, r.y0 as i32), (r.width(), r.height()));
        let out = draw(&area);
        let _ = root.present();
        out
    }

    /// Writes the sheet as an 8-bit RGB PNG (creating the folder).
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        let mut c = Canvas::new(self.width, self.height, [0, 0, 0]);
        // Canvas::save owns the PNG writing; copy the pixels over.
        for y in 0..self.height {
            for x in 0..self.width {
                let j = (y as usize * self.width as usize + x as usize) * 3;
                c.set(
                    i64::from(x),
                    i64::from(y),
                    [self.rgb[j], self.rgb[j + 1], self.rgb[j + 2]],
                );
            }
        }
        c.save(path)
    }
}

/// Saves a sheet and prints what was written.
pub fn save_and_report(sheet: &Sheet, path: &Path, what: &str) -> std::io::Result<()> {
    sheet.save(path)?;
    let bytes = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
    println!(
        "wrote {} ({}x{}, {} KB): {what}",
        path.display(),
        sheet.width(),
        sheet.height(),
        bytes.div_ceil(1024)
    );
    Ok(())
}

/// A render configuration for the CMU walks: the camera behind and to the
/// side of the start (`yaw 150 deg, 2.5 m`, see
/// [`CameraPlacement`](posture::CameraPlacement)) so that the walker stays in
/// view, and no wall (the walk would pass through it).
#[must_use]
pub fn walk_config() -> RenderConfig {
    let mut cfg = RenderConfig {
        wall: None,
        ..RenderConfig::default()
    };
    cfg.camera.yaw_deg = 150.0;
    cfg.camera.distance = 2.5;
    cfg
}

/// The UR Fall recording `fall-01` made ready for the pipeline: its frames,
/// a background learned from frames sampled over the recording, and the
/// floor found by RANSAC in that background.
#[derive(Debug, Clone)]
pub struct UrFall {
    /// The camera ([`posture::urfd_intrinsics`]).
    pub intrinsics: Intrinsics,
    /// `(source frame number, depth)` in order.
    pub frames: Vec<(u64, DepthImage)>,
    /// The learned background.
    pub background: RunningBackground,
    /// The floor, when RANSAC found one.
    pub floor: Option<Plane>,
}

impl UrFall {
    /// Reads `fall-01` from the data folder; `None` when it is absent.
    pub fn load() -> Result<Option<Self>, posture::Error> {
        let Some(dir) = urfd_fall01() else {
            return Ok(None);
        };
        let k = posture::urfd_intrinsics();
        let mut frames = Vec::new();
        for f in posture::list_raw_frames(&dir)? {
            frames.push((f.number, posture::read_depth_png(&f.path)?));
        }
        let p = ForegroundParams::default();
        let step = frames.len().div_ceil(p.learn_frames).max(1);
        let sample: Vec<DepthImage> = frames.iter().step_by(step).map(|f| f.1.clone()).collect();
        let background = RunningBackground::learn(&sample, &k, &p)?;
        let img = background.to_image(k.depth_scale)?;
        let scene = posture::pipeline::depth_points(&k, &img, 2);
        let floor = estimate_floor_seeded(&scene, &FloorParams::default())
            .ok()
            .map(|e| e.plane);
        Ok(Some(UrFall {
            intrinsics: k,
            frames,
            background,
            floor,
        }))
    }

    /// The frame with source number `number`.
    #[must_use]
    pub fn frame(&self, number: u64) -> Option<&DepthImage> {
        self.frames
            .iter()
            .find(|(n, _)| *n == number)
            .map(|(_, d)| d)
    }
}

/// The mean distance between estimated and true joints over the 15 scored
/// joints of one frame (metres); `None` without an estimate or truth.
#[must_use]
pub fn frame_mpjpe(estimate: Option<&Skeleton>, truth: &JointSet) -> Option<f64> {
    let mut acc = Accuracy::default();
    estimate?;
    acc.add(estimate, truth);
    acc.mpjpe()
}

/// Depth frames of one recording with what the foreground extraction
/// needs, real or rendered.
#[derive(Debug, Clone)]
pub struct Clip {
    /// What the frames are (for titles).
    pub source: String,
    /// The camera.
    pub intrinsics: Intrinsics,
    /// The frames, in order.
    pub frames: Vec<DepthImage>,
    /// The frame number to print for each frame.
    pub numbers: Vec<u64>,
    /// Ground-truth joints per frame (rendered clips).
    pub truth: Option<Vec<JointSet>>,
    /// The background model.
    pub background: BackgroundModel,
    /// The floor, when known.
    pub floor: Option<Plane>,
    /// Leading frames that are the rendered T-pose and its blend (0 for real
    /// recordings).
    pub tpose_frames: usize,
}

impl Clip {
    /// The first `count` frames (all when `None`) of `bvh` rendered with
    /// `cfg`.
    pub fn rendered(
        bvh: &Bvh,
        cfg: &RenderConfig,
        count: Option<usize>,
        source: &str,
    ) -> Result<Self, posture::Error> {
        let scene = SyntheticScene::new(bvh, cfg)?;
        let n = count.map_or(scene.frame_count(), |c| c.min(scene.frame_count()));
        let mut frames = Vec::with_capacity(n);
        let mut truth = Vec::with_capacity(n);
        for i in 0..n {
            let f = scene.render(i)?;
            frames.push(f.depth);
            truth.push(f.joints);
        }
        Ok(Clip {
            source: source.to_string(),
            intrinsics: scene.intrinsics(),
            frames,
            numbers: (0..n as u64).collect(),
            truth: Some(truth),
            background: BackgroundModel::Image(scene.background()),
            floor: Some(scene.floor_plane()),
            tpose_frames: scene.tpose_frames().min(n),
        })
    }

    /// The UR Fall recording as a clip (no ground truth).
    #[must_use]
    pub fn from_ur_fall(ur: &UrFall) -> Self {
        Clip {
            source: "UR Fall fall-01 (real Kinect v1, 640x480)".to_string(),
            intrinsics: ur.intrinsics,
            frames: ur.frames.iter().map(|f| f.1.clone()).collect(),
            numbers: ur.frames.iter().map(|f| f.0).collect(),
            truth: None,
            background: BackgroundModel::Running(ur.background.clone()),
            floor: ur.floor,
            tpose_frames: 0,
        }
    }

    /// A foreground extractor for this clip (default parameters).
    pub fn extractor(&self) -> Result<ForegroundExtractor, posture::Error> {
        ForegroundExtractor::new(
            ForegroundParams::default(),
            self.intrinsics,
            self.background.clone(),
        )
    }
}

/// Draws a GNG snapshot projected with `k`: edges, then nodes.
pub fn draw_snapshot(c: &mut Canvas, k: &Intrinsics, s: &Snapshot<3>, edge: Rgb, node: Rgb) {
    let pos: std::collections::HashMap<NodeId, Vec3> = s
        .nodes
        .iter()
        .map(|n| (n.id, Vec3::from(n.position)))
        .collect();
    for e in &s.edges {
        if let (Some(&a), Some(&b)) = (pos.get(&e.a), pos.get(&e.b)) {
            c.line3(k, a, b, 1.0, edge);
        }
    }
    for n in &s.nodes {
        c.point3(k, Vec3::from(n.position), 1.8, node);
    }
}
