//! Raster panels: crops, shrinking, masks, points and graphs.

use std::collections::HashMap;

use glam::Vec3;
use gng::{Gng3, NodeId, Snapshot};
use posture::{DepthImage, Foreground, Intrinsics};

use super::PAPER;
use crate::draw::{Canvas, Rgb};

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

/// Draws a GNG snapshot projected with `k`: edges, then nodes.
pub fn draw_snapshot(c: &mut Canvas, k: &Intrinsics, s: &Snapshot<3>, edge: Rgb, node: Rgb) {
    let pos: HashMap<NodeId, Vec3> = s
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

/// A view of the rectangle `r` of a camera image scaled to fit a `w` by `h`
/// panel, centred: the intrinsics that project straight into the panel and
/// the pixel mapping.
#[derive(Debug, Clone, Copy)]
pub struct View {
    /// Intrinsics of the panel (3-D drawing goes straight into it).
    pub intrinsics: Intrinsics,
    /// Panel pixels per image pixel.
    pub scale: f64,
    /// Panel position of image pixel (0, 0)'s corner.
    pub origin: (f64, f64),
}

impl View {
    /// The view of `r` of `k`'s image in a `w` by `h` panel.
    #[must_use]
    pub fn new(k: &Intrinsics, r: Rect, w: u32, h: u32) -> Self {
        let scale = (f64::from(w) / f64::from(r.width().max(1)))
            .min(f64::from(h) / f64::from(r.height().max(1)));
        let ox = (f64::from(w) - scale * f64::from(r.width())) / 2.0 - scale * f64::from(r.x0);
        let oy = (f64::from(h) - scale * f64::from(r.height())) / 2.0 - scale * f64::from(r.y0);
        // a pixel's centre (u + 0.5) maps to ox + scale * (u + 0.5)
        let intrinsics = Intrinsics {
            width: w,
            height: h,
            fx: k.fx * scale,
            fy: k.fy * scale,
            cx: ox + scale * (k.cx + 0.5) - 0.5,
            cy: oy + scale * (k.cy + 0.5) - 0.5,
            depth_scale: k.depth_scale,
        };
        View {
            intrinsics,
            scale,
            origin: (ox, oy),
        }
    }

    /// Paints image pixel `(u, v)` (a square of the panel).
    pub fn pixel(&self, c: &mut Canvas, u: u32, v: u32, colour: Rgb) {
        let x0 = self.origin.0 + self.scale * f64::from(u);
        let y0 = self.origin.1 + self.scale * f64::from(v);
        let (x1, y1) = (x0 + self.scale, y0 + self.scale);
        let (xa, ya) = (x0.floor() as i64, y0.floor() as i64);
        let (xb, yb) = (
            (x1.ceil() as i64).max(xa + 1),
            (y1.ceil() as i64).max(ya + 1),
        );
        for y in ya..yb {
            for x in xa..xb {
                c.set(x, y, colour);
            }
        }
    }
}

/// The person's pixels in a view, shaded by depth (near dark, far light).
pub fn draw_points(c: &mut Canvas, view: &View, fg: &Foreground) {
    let (lo, hi) = fg.points.iter().fold((f32::MAX, f32::MIN), |(lo, hi), p| {
        (lo.min(p.z), hi.max(p.z))
    });
    let span = (hi - lo).max(0.05);
    for (&(u, v), p) in fg.pixels.iter().zip(&fg.points) {
        let g = (150.0 + 75.0 * (p.z - lo) / span) as u8;
        view.pixel(c, u, v, [g, g, g.saturating_add(8)]);
    }
}

/// The bounding box of 3-D points projected with `k` (clipped to the
/// image); `None` when none projects.
#[must_use]
pub fn projected_box(k: &Intrinsics, points: &[Vec3], margin: u32) -> Option<Rect> {
    let px: Vec<(u32, u32)> = points
        .iter()
        .filter_map(|&p| k.project(p))
        .filter(|&(u, v)| u >= 0.0 && v >= 0.0 && u < f64::from(k.width) && v < f64::from(k.height))
        .map(|(u, v)| (u as u32, v as u32))
        .collect();
    bounding_box(&px, margin, k.width, k.height)
}

/// The smallest rectangle holding both.
#[must_use]
pub fn union(a: Rect, b: Rect) -> Rect {
    Rect {
        x0: a.x0.min(b.x0),
        y0: a.y0.min(b.y0),
        x1: a.x1.max(b.x1),
        y1: a.y1.max(b.y1),
    }
}
