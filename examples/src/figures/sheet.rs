//! [`Sheet`]: a picture being laid out, with text drawn in the bundled font.

use std::path::Path;
use std::sync::{Once, OnceLock};

use ab_glyph::{point, Font, FontRef, PxScale, ScaleFont};
use plotters::prelude::*;

use super::Rect;
use crate::draw::{Canvas, Rgb};

/// The bundled DejaVu Sans subset (see `examples/fonts/LICENSE-DejaVu.txt`).
const FONT: &[u8] = include_bytes!("../../fonts/DejaVuSans-subset.ttf");

/// The family name the bundled font is registered under (also plotters'
/// default family for chart labels).
pub const FONT_FAMILY: &str = "sans-serif";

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
