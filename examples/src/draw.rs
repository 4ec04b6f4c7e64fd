//! A tiny RGB raster for pictures of depth frames, graphs and skeletons,
//! written as PNG.

use std::path::Path;

use glam::Vec3;
use posture::{DepthImage, Intrinsics};

/// An RGB image.
#[derive(Debug, Clone)]
pub struct Canvas {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

/// An RGB colour.
pub type Rgb = [u8; 3];

/// The colours of the Okabe–Ito palette (Okabe and Ito, "Color Universal
/// Design", 2008), which readers with any of the common colour-vision
/// deficiencies tell apart. Every picture the tool and the examples draw
/// takes its distinguishing colours from here: the overlay's left and
/// right, and the figures' fitted skeleton and ground truth.
pub mod okabe_ito {
    use super::Rgb;

    /// Orange, `#E69F00`.
    pub const ORANGE: Rgb = [0xE6, 0x9F, 0x00];
    /// Sky blue, `#56B4E9`.
    pub const SKY_BLUE: Rgb = [0x56, 0xB4, 0xE9];
    /// Bluish green, `#009E73`.
    pub const BLUISH_GREEN: Rgb = [0x00, 0x9E, 0x73];
    /// Yellow, `#F0E442`.
    pub const YELLOW: Rgb = [0xF0, 0xE4, 0x42];
    /// Blue, `#0072B2`.
    pub const BLUE: Rgb = [0x00, 0x72, 0xB2];
    /// Vermillion, `#D55E00`.
    pub const VERMILLION: Rgb = [0xD5, 0x5E, 0x00];
    /// Reddish purple, `#CC79A7`.
    pub const REDDISH_PURPLE: Rgb = [0xCC, 0x79, 0xA7];
}

impl Canvas {
    /// A canvas filled with `bg`.
    #[must_use]
    pub fn new(width: u32, height: u32, bg: Rgb) -> Self {
        let mut rgb = Vec::with_capacity(width as usize * height as usize * 3);
        for _ in 0..width as usize * height as usize {
            rgb.extend_from_slice(&bg);
        }
        Canvas { width, height, rgb }
    }

    /// The depth image in grey (near bright), no reading black.
    #[must_use]
    pub fn from_depth(img: &DepthImage, k: &Intrinsics) -> Self {
        let mut c = Canvas::new(img.width(), img.height(), [0, 0, 0]);
        let (mut lo, mut hi) = (f64::MAX, 0.0f64);
        for &d in img.data() {
            if d > 0 {
                let z = f64::from(d) * k.depth_scale;
                lo = lo.min(z);
                hi = hi.max(z);
            }
        }
        let span = (hi - lo).max(1e-3);
        for v in 0..img.height() {
            for u in 0..img.width() {
                let d = img.get(u, v).unwrap_or(0);
                if d > 0 {
                    let z = f64::from(d) * k.depth_scale;
                    let g = (235.0 - 190.0 * (z - lo) / span) as u8;
                    c.set(u as i64, v as i64, [g, g, g]);
                }
            }
        }
        c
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

    /// The pixels, row-major RGB (3 bytes a pixel).
    #[must_use]
    pub fn rgb(&self) -> &[u8] {
        &self.rgb
    }

    /// Sets one pixel (ignored outside).
    pub fn set(&mut self, x: i64, y: i64, c: Rgb) {
        if x >= 0 && y >= 0 && (x as u32) < self.width && (y as u32) < self.height {
            let i = (y as usize * self.width as usize + x as usize) * 3;
            self.rgb[i..i + 3].copy_from_slice(&c);
        }
    }

    /// A filled disc.
    pub fn disc(&mut self, x: f64, y: f64, r: f64, c: Rgb) {
        let ri = r.ceil() as i64;
        let (cx, cy) = (x.round() as i64, y.round() as i64);
        for dy in -ri..=ri {
            for dx in -ri..=ri {
                if (dx * dx + dy * dy) as f64 <= r * r {
                    self.set(cx + dx, cy + dy, c);
                }
            }
        }
    }

    /// A circle outline of radius `r` and the given stroke width.
    pub fn ring(&mut self, x: f64, y: f64, r: f64, width: f64, c: Rgb) {
        let outer = r + width / 2.0;
        let inner = (r - width / 2.0).max(0.0);
        let ri = outer.ceil() as i64;
        let (cx, cy) = (x.round() as i64, y.round() as i64);
        for dy in -ri..=ri {
            for dx in -ri..=ri {
                let d2 = (dx * dx + dy * dy) as f64;
                if d2 <= outer * outer && d2 >= inner * inner {
                    self.set(cx + dx, cy + dy, c);
                }
            }
        }
    }

    /// A frame of `width` pixels around the whole canvas.
    pub fn border(&mut self, width: u32, c: Rgb) {
        for v in 0..self.height {
            for u in 0..self.width {
                let edge = u.min(v).min(self.width - 1 - u).min(self.height - 1 - v);
                if edge < width {
                    self.set(i64::from(u), i64::from(v), c);
                }
            }
        }
    }

    /// A line of the given width.
    pub fn line(&mut self, a: (f64, f64), b: (f64, f64), width: f64, c: Rgb) {
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        if !len.is_finite() || len > 1e5 {
            return;
        }
        let steps = (len * 2.0).ceil().max(1.0) as usize;
        for s in 0..=steps {
            let t = s as f64 / steps as f64;
            self.disc(a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t, width / 2.0, c);
        }
    }

    /// Draws a 3-D segment projected with `k`.
    pub fn line3(&mut self, k: &Intrinsics, a: Vec3, b: Vec3, width: f64, c: Rgb) {
        if let (Some(pa), Some(pb)) = (k.project(a), k.project(b)) {
            self.line(pa, pb, width, c);
        }
    }

    /// Draws a 3-D point projected with `k`.
    pub fn point3(&mut self, k: &Intrinsics, p: Vec3, r: f64, c: Rgb) {
        if let Some((u, v)) = k.project(p) {
            self.disc(u, v, r, c);
        }
    }

    /// Places `other` at `(x, y)`.
    pub fn blit(&mut self, other: &Canvas, x: u32, y: u32) {
        for v in 0..other.height {
            for u in 0..other.width {
                let i = (v as usize * other.width as usize + u as usize) * 3;
                let c = [other.rgb[i], other.rgb[i + 1], other.rgb[i + 2]];
                self.set(i64::from(x + u), i64::from(y + v), c);
            }
        }
    }

    /// Writes the canvas as an 8-bit RGB PNG.
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir)?;
        }
        let file = std::fs::File::create(path)?;
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), self.width, self.height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().map_err(std::io::Error::other)?;
        w.write_image_data(&self.rgb)
            .map_err(std::io::Error::other)?;
        Ok(())
    }
}

/// The skeleton's bones as joint pairs, for drawing.
pub const BONES: [(posture::Joint, posture::Joint); 15] = {
    use posture::Joint::*;
    [
        (CenterShoulder, Head),
        (CenterShoulder, LeftShoulder),
        (CenterShoulder, RightShoulder),
        (LeftShoulder, LeftElbow),
        (LeftElbow, LeftHand),
        (RightShoulder, RightElbow),
        (RightElbow, RightHand),
        (CenterShoulder, CenterTorso),
        (CenterTorso, CenterHip),
        (CenterHip, LeftHip),
        (CenterHip, RightHip),
        (LeftHip, LeftKnee),
        (LeftKnee, LeftFoot),
        (RightHip, RightKnee),
        (RightKnee, RightFoot),
    ]
};

/// Draws a skeleton given by a joint lookup.
pub fn skeleton(
    c: &mut Canvas,
    k: &Intrinsics,
    joint: impl Fn(posture::Joint) -> Option<Vec3>,
    colour: Rgb,
) {
    for (a, b) in BONES {
        if let (Some(pa), Some(pb)) = (joint(a), joint(b)) {
            c.line3(k, pa, pb, 2.0, colour);
        }
    }
    for j in posture::Joint::ALL {
        if let Some(p) = joint(j) {
            c.point3(k, p, 2.5, colour);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::okabe_ito::*;
    use super::Rgb;
    use crate::figures::{FITTED, TRUTH};

    /// Linear-light RGB of an sRGB colour.
    fn linear(c: Rgb) -> [f64; 3] {
        c.map(|v| {
            let v = f64::from(v) / 255.0;
            if v <= 0.04045 {
                v / 12.92
            } else {
                ((v + 0.055) / 1.055).powf(2.4)
            }
        })
    }

    /// Full protanopia, deuteranopia and tritanopia on linear RGB (Machado,
    /// Oliveira and Fernandes, "A physiologically-based model for
    /// simulation of color vision deficiency", 2009, severity 1).
    const DEFICIENCIES: [(&str, [[f64; 3]; 3]); 3] = [
        (
            "protanopia",
            [
                [0.152286, 1.052583, -0.204868],
                [0.114503, 0.786281, 0.099216],
                [-0.003882, -0.048116, 1.051998],
            ],
        ),
        (
            "deuteranopia",
            [
                [0.367322, 0.860646, -0.227968],
                [0.280085, 0.672501, 0.047413],
                [-0.011820, 0.042940, 0.968881],
            ],
        ),
        (
            "tritanopia",
            [
                [1.255528, -0.076749, -0.178779],
                [-0.078411, 0.930809, 0.147602],
                [0.004733, 0.691367, 0.303900],
            ],
        ),
    ];

    /// The smallest distance (linear RGB, 0..1 a channel) between the two
    /// colours as seen with each deficiency.
    fn worst_separation(a: Rgb, b: Rgb) -> f64 {
        let (a, b) = (linear(a), linear(b));
        DEFICIENCIES
            .iter()
            .map(|(_, m)| {
                let seen = |c: [f64; 3]| {
                    m.map(|row| (row[0] * c[0] + row[1] * c[1] + row[2] * c[2]).clamp(0.0, 1.0))
                };
                let (sa, sb) = (seen(a), seen(b));
                sa.iter()
                    .zip(&sb)
                    .map(|(x, y)| (x - y).powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn pictures_tell_their_colours_apart_with_any_common_colour_deficiency() {
        // the figures' former fit green and truth red, all but the same to
        // a deuteranope: the measure must reject them
        assert!(worst_separation([20, 150, 60], [215, 45, 45]) < 0.05);
        let pairs = [
            ("fit / truth", FITTED, TRUTH),
            // the overlay's left, right and centre
            ("blue / orange", BLUE, ORANGE),
            ("blue / reddish purple", BLUE, REDDISH_PURPLE),
            ("orange / reddish purple", ORANGE, REDDISH_PURPLE),
        ];
        for (what, a, b) in pairs {
            let d = worst_separation(a, b);
            assert!(d > 0.15, "{what}: {a:?} and {b:?} only {d:.3} apart");
        }
        assert_eq!((FITTED, TRUTH), (BLUE, VERMILLION));
    }
}
