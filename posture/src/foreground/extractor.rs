//! [`ForegroundExtractor`]: from a depth frame to the person's points.

use glam::Vec3;

use super::background::check_size;
use super::components::Components;
use super::filter::median_filter;
use super::{BackgroundModel, CheckedForegroundParams, ForegroundParams, RunningBackground};
use crate::{DepthImage, Error, Intrinsics, Plane, Sequence};

/// The foreground of one frame.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Foreground {
    /// The final mask (`width * height`, row-major): the kept person.
    pub mask: Vec<bool>,
    /// The mask after background subtraction, before the median filter.
    pub raw_mask: Vec<bool>,
    /// The kept pixels back-projected into the camera frame (metres), in
    /// raster order, parallel to `pixels`.
    pub points: Vec<Vec3>,
    /// The kept pixels `(u, v)`, in raster order.
    pub pixels: Vec<(u32, u32)>,
    /// The metric surface area of the kept component, square metres (0 when
    /// nothing was kept).
    pub area: f32,
}

impl Foreground {
    /// Whether nobody was found (no pixel kept).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Whether the kept person reaches the left or right edge of an image
    /// `width` pixels wide (within `margin` pixels): part of the body is then
    /// likely out of the picture at the side, as when someone walks out of
    /// view. The top and bottom edges are not counted: a camera close to the
    /// person often cuts the head or the feet, and the heights that matter
    /// for a fall (the top of the body coming down to the floor) are still
    /// measured then; someone lying on the floor near the camera reaches the
    /// bottom edge too.
    #[must_use]
    pub fn touches_border(&self, width: u32, margin: u32) -> bool {
        self.pixels
            .iter()
            .any(|&(u, _)| u <= margin || u.saturating_add(margin + 1) >= width)
    }
}

/// How the current frame is compared.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// `reference` is a fixed background.
    Fixed,
    /// `reference` is a background updated online.
    Running,
    /// `reference` is the previous frame (`has_reference` after the first).
    Difference,
    /// No reference.
    Nothing,
}

/// Foreground extraction (paper, section 4; ERRATA item 18): background
/// subtraction, median filter, floor removal, largest connected component.
///
/// 1. **Background subtraction**: a pixel is foreground when it has a reading
///    in the depth range and is closer than the background by more than
///    `t(z)` ([`ForegroundParams::bg_threshold`]); a pixel with a reading now
///    and none in the background counts as foreground. With
///    [`BackgroundModel::FrameDifference`] the previous frame is the
///    background and any change beyond `t(z)` counts.
/// 2. **Median filter** of the mask (majority vote, `median_size`); pixels
///    without a reading stay out.
/// 3. **Floor removal**: when a floor plane is given, points less than
///    `floor_margin` above it are dropped.
/// 4. **Person**: the largest 8-connected component by metric area, with the
///    depth-continuity condition between neighbours; kept when its area is at
///    least `min_component_area`.
///
/// All buffers live in the extractor; [`ForegroundExtractor::extract_into`]
/// reuses the output's too, so a steady-state frame allocates nothing.
#[derive(Debug, Clone)]
pub struct ForegroundExtractor {
    params: CheckedForegroundParams,
    intrinsics: Intrinsics,
    mode: Mode,
    /// Background depth (metres; 0 = none) or the previous frame.
    reference: Vec<f32>,
    has_reference: bool,
    /// Running background: consecutive frames each pixel was seen farther
    /// than its background.
    reveal: Vec<u8>,
    /// `(u - cx) / fx` per column and `(v - cy) / fy` per row.
    ray_x: Vec<f32>,
    ray_y: Vec<f32>,
    z: Vec<f32>,
    filtered: Vec<bool>,
    scratch: Vec<u8>,
    components: Components,
    /// Which components are kept (by label - 1).
    keep: Vec<bool>,
}

impl ForegroundExtractor {
    /// An extractor for frames of a camera with `intrinsics` and the given
    /// background model (its size must match the intrinsics).
    pub fn new(
        params: ForegroundParams,
        intrinsics: Intrinsics,
        background: BackgroundModel,
    ) -> Result<Self, Error> {
        let params = params.check()?;
        intrinsics.validate()?;
        let n = intrinsics.pixel_count();
        let scale = intrinsics.depth_scale as f32;
        let (mode, reference, has_reference) = match background {
            BackgroundModel::Image(img) => {
                check_size(&img, &intrinsics)?;
                let r = img
                    .data()
                    .iter()
                    .map(|&d| to_metres(d, scale, &params))
                    .collect::<Vec<f32>>();
                (Mode::Fixed, r, true)
            }
            BackgroundModel::Running(bg) => {
                if bg.width() != intrinsics.width || bg.height() != intrinsics.height {
                    return Err(Error::InvalidParameter {
                        name: "background",
                        reason: format!(
                            "running background is {}x{}, the intrinsics say {}x{}",
                            bg.width(),
                            bg.height(),
                            intrinsics.width,
                            intrinsics.height
                        ),
                    });
                }
                (Mode::Running, bg.into_depth(), true)
            }
            BackgroundModel::FrameDifference => (Mode::Difference, vec![0.0; n], false),
            BackgroundModel::None => (Mode::Nothing, Vec::new(), false),
        };
        let ray_x =
            (0..intrinsics.width).map(|u| ((f64::from(u) - intrinsics.cx) / intrinsics.fx) as f32);
        let ray_y =
            (0..intrinsics.height).map(|v| ((f64::from(v) - intrinsics.cy) / intrinsics.fy) as f32);
        Ok(ForegroundExtractor {
            params,
            intrinsics,
            mode,
            reference,
            has_reference,
            reveal: if mode == Mode::Running {
                vec![0; n]
            } else {
                Vec::new()
            },
            ray_x: ray_x.collect(),
            ray_y: ray_y.collect(),
            z: vec![0.0; n],
            filtered: vec![false; n],
            scratch: Vec::with_capacity(n + intrinsics.width as usize),
            components: Components::default(),
            keep: Vec::new(),
        })
    }

    /// An extractor for a sequence: its `background.png` when present,
    /// otherwise a [`RunningBackground`] learned from `params.learn_frames`
    /// frames sampled over the whole sequence (robust to a person moving
    /// through the scene; see [`RunningBackground`]). For the paper's frame
    /// differencing use [`ForegroundExtractor::new`] with
    /// [`BackgroundModel::FrameDifference`].
    pub fn from_sequence(seq: &Sequence, params: ForegroundParams) -> Result<Self, Error> {
        let model = match seq.background() {
            Some(img) => BackgroundModel::Image(img.clone()),
            None => BackgroundModel::Running(RunningBackground::from_sequence(seq, &params)?),
        };
        Self::new(params, *seq.intrinsics(), model)
    }

    /// The parameters.
    #[must_use]
    pub fn params(&self) -> &ForegroundParams {
        &self.params
    }

    /// The intrinsics.
    #[must_use]
    pub fn intrinsics(&self) -> &Intrinsics {
        &self.intrinsics
    }

    /// The current background depth per pixel (metres, 0 = none): the fixed
    /// or running background, or the previous frame for frame differencing;
    /// empty for [`BackgroundModel::None`].
    #[must_use]
    pub fn background_depth(&self) -> &[f32] {
        &self.reference
    }

    /// Extracts the foreground of one frame; `floor`, when given, is removed.
    pub fn extract(
        &mut self,
        depth: &DepthImage,
        floor: Option<&Plane>,
    ) -> Result<Foreground, Error> {
        let mut out = Foreground::default();
        self.extract_into(depth, floor, &mut out)?;
        Ok(out)
    }

    /// [`ForegroundExtractor::extract`] into a reused output (its buffers are
    /// cleared and refilled, so steady-state frames allocate nothing).
    pub fn extract_into(
        &mut self,
        depth: &DepthImage,
        floor: Option<&Plane>,
        out: &mut Foreground,
    ) -> Result<(), Error> {
        check_size(depth, &self.intrinsics)?;
        let (w, h) = (
            self.intrinsics.width as usize,
            self.intrinsics.height as usize,
        );
        let n = w * h;
        let p = self.params;
        let scale = self.intrinsics.depth_scale as f32;
        for (z, &d) in self.z.iter_mut().zip(depth.data()) {
            *z = to_metres(d, scale, &p);
        }

        // 1. background subtraction
        out.raw_mask.clear();
        out.raw_mask.resize(n, false);
        self.subtract(&mut out.raw_mask);

        // 2. median filter; only pixels with a reading
        median_filter(
            &out.raw_mask,
            w,
            h,
            p.median_size,
            &mut self.filtered,
            &mut self.scratch,
        );
        // 3. floor removal, in the same pass (without branches: every
        // pixel's height is computed, the mask only keeps or drops it)
        match floor {
            Some(plane) => {
                let rows = self
                    .filtered
                    .chunks_exact_mut(w)
                    .zip(self.z.chunks_exact(w));
                for ((m, z), &ry) in rows.zip(&self.ray_y) {
                    for ((m, &z), &rx) in m.iter_mut().zip(z).zip(&self.ray_x) {
                        let below = plane.height(Vec3::new(rx * z, ry * z, z)) < p.floor_margin;
                        *m = *m && z > 0.0 && !below;
                    }
                }
            }
            None => {
                for (m, &z) in self.filtered.iter_mut().zip(&self.z) {
                    *m &= z > 0.0;
                }
            }
        }

        // 4. the largest component
        let pixel_area = (1.0 / (self.intrinsics.fx * self.intrinsics.fy)) as f32;
        let best = self
            .components
            .largest(&self.filtered, &self.z, w, h, pixel_area, &p);
        out.mask.clear();
        out.mask.resize(n, false);
        out.points.clear();
        out.pixels.clear();
        out.area = 0.0;
        if let Some(best) = best.filter(|b| b.area >= p.min_component_area) {
            // Parts of the person cut off by a depth step or a line of
            // missing pixels (an arm in front of the trunk, a shadow at an
            // edge) join it when they are near and smaller than it.
            let stats = self.components.stats();
            let main = stats[best.label as usize - 1];
            let f = self.intrinsics.fx as f32;
            self.keep.clear();
            self.keep.extend(stats.iter().enumerate().map(|(k, s)| {
                k + 1 == best.label as usize
                    || (s.area >= p.min_part_area
                        && s.area < main.area
                        && s.gap(&main, f) <= p.attach_distance)
            }));
            out.area = stats
                .iter()
                .zip(&self.keep)
                .filter(|(_, &k)| k)
                .map(|(s, _)| s.area)
                .sum();
            let keep = &self.keep;
            let labels = self.components.labels();
            for v in 0..h {
                let ry = self.ray_y[v];
                for u in 0..w {
                    let i = v * w + u;
                    if labels[i] != super::components::OUT && keep[labels[i] as usize - 1] {
                        let z = self.z[i];
                        out.mask[i] = true;
                        out.points.push(Vec3::new(self.ray_x[u] * z, ry * z, z));
                        out.pixels.push((u as u32, v as u32));
                    }
                }
            }
        }
        Ok(())
    }

    /// Step 1 into `raw`, and the update of the running or previous-frame
    /// reference.
    fn subtract(&mut self, raw: &mut [bool]) {
        let p = self.params;
        match self.mode {
            Mode::Nothing => {
                for (m, &z) in raw.iter_mut().zip(&self.z) {
                    *m = z > 0.0;
                }
            }
            Mode::Fixed => {
                for ((m, &z), &b) in raw.iter_mut().zip(&self.z).zip(&self.reference) {
                    *m = z > 0.0 && (b == 0.0 || b - z > p.bg_threshold(z));
                }
            }
            Mode::Running => {
                for ((m, &z), &b) in raw.iter_mut().zip(&self.z).zip(&self.reference) {
                    *m = z > 0.0 && (b == 0.0 || b - z > p.bg_threshold(z));
                }
                if p.update_rate > 0.0 {
                    self.update_running();
                }
            }
            Mode::Difference => {
                if self.has_reference {
                    for ((m, &z), &b) in raw.iter_mut().zip(&self.z).zip(&self.reference) {
                        *m = z > 0.0 && (b == 0.0 || (b - z).abs() > p.bg_threshold(z));
                    }
                } else {
                    raw.iter_mut().for_each(|m| *m = false);
                }
                self.reference.copy_from_slice(&self.z);
                self.has_reference = true;
            }
        }
    }
}

impl ForegroundExtractor {
    /// The online update of the running background (see
    /// [`RunningBackground`]), written with selects rather than branches.
    fn update_running(&mut self) {
        let p = self.params;
        let rate = p.update_rate;
        let reveal = p.reveal_frames as u8;
        let pixels = self.z.iter().zip(self.reference.iter_mut());
        for ((&z, b), c) in pixels.zip(self.reveal.iter_mut()) {
            let bv = *b;
            let diff = z - bv;
            let known = z > 0.0 && bv > 0.0;
            let farther = known && diff > p.bg_threshold(bv);
            let count = if farther { c.saturating_add(1) } else { 0 };
            let revealed = count >= reveal;
            let close = known && diff.abs() <= p.bg_threshold(z);
            let pulled = if close { bv + rate * diff } else { bv };
            *b = if revealed { z } else { pulled };
            *c = if revealed { 0 } else { count };
        }
    }
}

/// Raw depth units to metres; 0 for no reading or a reading outside the
/// depth range.
#[inline]
fn to_metres(d: u16, scale: f32, p: &ForegroundParams) -> f32 {
    let z = f32::from(d) * scale;
    if d != 0 && z >= p.min_depth && z <= p.max_depth {
        z
    } else {
        0.0
    }
}
