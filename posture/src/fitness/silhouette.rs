//! The person's silhouette at reduced resolution, for the coverage term
//! (ERRATA 16): a distance transform of the mask (see [`super::distance`])
//! and the observed depth inside it, read by bilinear interpolation between
//! cell centres.

use glam::Vec3;

use super::distance::chamfer_distance;
use crate::{Error, Intrinsics};

/// The silhouette of the person at reduced resolution: a distance transform
/// of the mask and the observed depth inside it.
#[derive(Debug, Clone, Default)]
pub struct Silhouette {
    pub(crate) width: usize,
    pub(crate) height: usize,
    /// The projection onto the cells, `None` when there is no silhouette.
    pub(crate) projection: Option<CellProjection>,
    /// Per cell: the distance to the nearest mask cell, in cells (0
    /// inside), and the nearest observed depth of the person in it (metres,
    /// 0 = none). Kept side by side: the coverage term reads both of one
    /// cell, and one cache line then serves both.
    pub(crate) cells: Vec<[f32; 2]>,
}

/// The pinhole projection scaled to silhouette cells.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CellProjection {
    pub(crate) fx: f32,
    pub(crate) fy: f32,
    pub(crate) cx: f32,
    pub(crate) cy: f32,
    /// Metres per cell at unit depth (`step / fx`).
    pub(crate) cell_size: f32,
}

impl Silhouette {
    /// Builds the silhouette from the person's pixels and their camera-frame
    /// points (as the foreground stage returns them), at `1 / step` of the
    /// image resolution.
    pub fn new(
        intrinsics: &Intrinsics,
        pixels: &[(u32, u32)],
        points: &[Vec3],
        step: usize,
    ) -> Result<Self, Error> {
        if pixels.len() != points.len() {
            return Err(Error::InvalidParameter {
                name: "pixels",
                reason: format!("{} pixels for {} points", pixels.len(), points.len()),
            });
        }
        intrinsics.validate()?;
        let step = step.max(1);
        let width = (intrinsics.width as usize).div_ceil(step);
        let height = (intrinsics.height as usize).div_ceil(step);
        let mut depth = vec![0.0f32; width * height];
        for (&(u, v), p) in pixels.iter().zip(points) {
            let (cu, cv) = (u as usize / step, v as usize / step);
            if cu < width && cv < height && p.z.is_finite() && p.z > 0.0 {
                let d = &mut depth[cv * width + cu];
                if *d == 0.0 || p.z < *d {
                    *d = p.z;
                }
            }
        }
        let dist = chamfer_distance(&depth, width, height);
        let s = step as f64;
        Ok(Silhouette {
            width,
            height,
            // Image coordinate u is cell coordinate u / s, and the
            // interpolation puts cell c's value at c + 1/2, i.e. at image
            // coordinate c s + s/2, half a pixel right of (and below) the
            // centre of the pixels the cell holds, which is c s + (s - 1)/2
            // (pixel u is centred at coordinate u). The centred mapping,
            // (u + 1/2) / s, measured 0.1-0.3 cm worse (`benches/BENCHMARKS.md`,
            // session 10), so the offset stays.
            projection: Some(CellProjection {
                fx: (intrinsics.fx / s) as f32,
                fy: (intrinsics.fy / s) as f32,
                cx: (intrinsics.cx / s) as f32,
                cy: (intrinsics.cy / s) as f32,
                cell_size: (s / intrinsics.fx) as f32,
            }),
            // One spare cell past the grid, so that a read of a cell and
            // the next never leaves the buffer (see `vector_readable`).
            cells: dist
                .into_iter()
                .zip(depth)
                .map(|(a, b)| [a, b])
                .chain([[0.0; 2]])
                .collect(),
        })
    }

    /// Coverage penalty of one point of the model with body radius `rho`, in
    /// metres: its distance outside the silhouette plus how far it floats in
    /// front of the observed surface. 0 when there is no silhouette.
    #[inline(always)]
    pub(crate) fn penalty(&self, p: Vec3, rho: f32) -> f32 {
        let Some(k) = self.projection.as_ref() else {
            return 0.0;
        };
        if !(p.z > 0.05 && p.z.is_finite()) {
            return 1.0;
        }
        let inv_z = 1.0 / p.z;
        let u = k.fx * p.x * inv_z + k.cx;
        let v = k.fy * p.y * inv_z + k.cy;
        let metres_per_cell = p.z * k.cell_size;
        if !(u >= 0.0 && v >= 0.0 && (u as usize) < self.width && (v as usize) < self.height) {
            // Outside the image. Where the person reaches that border the
            // sample is unobserved, not wrong: the body goes on out of the
            // picture. Elsewhere: as far as the nearest border cell is from
            // the silhouette, plus the rest.
            let du = (-u).max(u - self.width as f32).max(0.0);
            let dv = (-v).max(v - self.height as f32).max(0.0);
            let cu = (u.max(0.0) as usize).min(self.width - 1);
            let cv = (v.max(0.0) as usize).min(self.height - 1);
            let border = self.cells[cv * self.width + cu][0];
            if border == 0.0 {
                return 0.0;
            }
            return (border + du + dv) * metres_per_cell;
        }
        // The distance to the mask, interpolated between cell centres: read
        // from the nearest cell alone it would be a staircase whose steps
        // (a cell, 2-4 cm) are as large as the differences between good
        // poses (measured in `benches/BENCHMARKS.md`, session 10).
        let (i0, j0, fx, fy) = self.locate(u, v);
        self.inside_penalty(i0, j0, fx, fy, metres_per_cell, p.z, rho)
    }

    /// The penalty of a sample inside the image at depth `z`, located by
    /// [`Silhouette::locate`]: its interpolated distance to the mask, plus
    /// the free-space gap.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn inside_penalty(
        &self,
        i0: usize,
        j0: usize,
        fx: f32,
        fy: f32,
        metres_per_cell: f32,
        z: f32,
        rho: f32,
    ) -> f32 {
        let (d, depth, share) = self.blend(i0, j0, fx, fy);
        let outside = d * metres_per_cell;
        // Inside: the bone lies rho behind the skin; in front of that is
        // free space. Weighted by the share of the four cells that see the
        // person, so that it fades out across the mask's edge.
        let gap = depth + rho - z;
        outside + share * gap.max(0.0) * 0.5
    }

    /// Whether the projection of `p` falls on a cell that sees the person
    /// (read from the nearest cell, not interpolated); `None` when there is
    /// no silhouette or `p` is behind the camera or projects outside the
    /// image.
    pub(crate) fn covers(&self, p: Vec3) -> Option<bool> {
        let k = self.projection.as_ref()?;
        if !(p.z > 0.05 && p.z.is_finite()) {
            return None;
        }
        let u = k.fx * p.x / p.z + k.cx;
        let v = k.fy * p.y / p.z + k.cy;
        if !(u >= 0.0 && v >= 0.0 && (u as usize) < self.width && (v as usize) < self.height) {
            return None;
        }
        Some(self.cells[v as usize * self.width + u as usize][0] == 0.0)
    }

    /// Whether the vector build of the penalty sums (`simd`) may read the
    /// cells: they hold the grid and one spare cell (a read of two
    /// neighbouring cells may reach one past the last), and the cell indices
    /// fit in `i32` (grids beyond that, over a billion cells, take the
    /// portable path).
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    pub(crate) fn vector_readable(&self) -> bool {
        self.projection.is_some()
            && self.width > 0
            && self.height > 0
            && self.cells.len() <= (i32::MAX / 2) as usize
            && self.cells.len() == self.width * self.height + 1
    }

    /// The sum over the first `n` of `LANES` samples (`x`, `y`, `z`, body
    /// radius) of `min(penalty * inv_scale, 4)`, each penalty equal to
    /// [`Silhouette::penalty`]'s bit for bit, added in lane order: the
    /// portable twin of `Simd::penalty_sum`.
    #[inline(always)]
    pub(crate) fn penalty_sum_portable(&self, s: &SampleLanes, n: usize, inv_scale: f32) -> f32 {
        let Some(k) = self.projection.as_ref() else {
            return 0.0;
        };
        let (w, h) = (self.width as f32, self.height as f32);
        // Both at least 0: the grid has a cell at least (see `new`).
        let last = |n: usize| i32::try_from(n.saturating_sub(1)).unwrap_or(i32::MAX);
        let (wmax, hmax) = (last(self.width), last(self.height));
        let mut inside = [false; LANES];
        let mut cell = [(0i32, 0i32); LANES];
        let mut frac = [(0.0f32, 0.0f32); LANES];
        let mut mpc = [0.0f32; LANES];
        for i in 0..LANES {
            let z = s.z[i];
            let ok = z > 0.05 && z < f32::INFINITY;
            let inv_z = 1.0 / if ok { z } else { 1.0 };
            let u = k.fx * s.x[i] * inv_z + k.cx;
            let v = k.fy * s.y[i] * inv_z + k.cy;
            // (u as usize) < width is u < width for u >= 0.
            inside[i] = ok && u >= 0.0 && v >= 0.0 && u < w && v < h;
            // As in `locate`, on i32 (the same values inside the image).
            let x = (u - 0.5).max(0.0);
            let y = (v - 0.5).max(0.0);
            let i0 = (x as i32).clamp(0, wmax);
            let j0 = (y as i32).clamp(0, hmax);
            cell[i] = (i0, j0);
            frac[i] = (
                (x - i0 as f32).clamp(0.0, 1.0),
                (y - j0 as f32).clamp(0.0, 1.0),
            );
            mpc[i] = z * k.cell_size;
        }
        let mut sum = 0.0f32;
        for i in 0..n.min(LANES) {
            let pen = if inside[i] {
                let ((i0, j0), (fx, fy)) = (cell[i], frac[i]);
                self.inside_penalty(i0 as usize, j0 as usize, fx, fy, mpc[i], s.z[i], s.rho[i])
            } else {
                self.penalty(Vec3::new(s.x[i], s.y[i], s.z[i]), s.rho[i])
            };
            sum += (pen * inv_scale).min(4.0);
        }
        sum
    }
}

/// Coverage samples scored together.
pub(crate) const LANES: usize = 8;

/// Up to [`LANES`] coverage samples, one array per coordinate.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct SampleLanes {
    pub(crate) x: [f32; LANES],
    pub(crate) y: [f32; LANES],
    pub(crate) z: [f32; LANES],
    pub(crate) rho: [f32; LANES],
}

impl Silhouette {
    /// The cell whose centre is up and left of the continuous cell position
    /// `(u, v)` (inside the grid), and how far `(u, v)` lies towards the next
    /// cell centres (0 to 1): the corners and weights of bilinear
    /// interpolation between cell centres.
    #[inline(always)]
    fn locate(&self, u: f32, v: f32) -> (usize, usize, f32, f32) {
        let x = (u - 0.5).max(0.0);
        let y = (v - 0.5).max(0.0);
        let i0 = (x as usize).min(self.width - 1);
        let j0 = (y as usize).min(self.height - 1);
        let fx = (x - i0 as f32).clamp(0.0, 1.0);
        let fy = (y - j0 as f32).clamp(0.0, 1.0);
        (i0, j0, fx, fy)
    }

    /// Both channels interpolated bilinearly from cell `(i0, j0)` towards
    /// the next by `(fx, fy)` (see [`Silhouette::locate`]): the distance,
    /// the depth over the cells that have one (0 where none has), and the
    /// interpolation weight of those cells (0 to 1).
    #[inline(always)]
    fn blend(&self, i0: usize, j0: usize, fx: f32, fy: f32) -> (f32, f32, f32) {
        let i1 = (i0 + 1).min(self.width - 1);
        let j1 = (j0 + 1).min(self.height - 1);
        let mut d = 0.0;
        let mut z = 0.0;
        let mut zw = 0.0;
        for (i, j, w) in [
            (i0, j0, (1.0 - fx) * (1.0 - fy)),
            (i1, j0, fx * (1.0 - fy)),
            (i0, j1, (1.0 - fx) * fy),
            (i1, j1, fx * fy),
        ] {
            let [cd, cz] = self.cells[j * self.width + i];
            d += w * cd;
            if cz > 0.0 {
                z += w * cz;
                zw += w;
            }
        }
        (d, if zw > 0.0 { z / zw } else { 0.0 }, zw)
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::block_silhouette;

    #[test]
    fn beyond_the_image_border_the_person_reaches_nothing_is_penalised() {
        // The person fills columns 30.. (cut by the right border) of rows
        // 5..25.
        let (k, sil) = block_silhouette(30..40, 5..25);
        let at = |u: f64, v: f64| k.back_project(u, v, 2.05);
        // Inside the person, behind the surface: free.
        assert_eq!(sil.penalty(at(35.0, 15.0), 0.05), 0.0);
        // Beside the person, in the picture: penalised.
        assert!(sil.penalty(at(20.0, 15.0), 0.05) > 0.2);
        // Out of the picture to the right, where the person is cut: free.
        assert_eq!(sil.penalty(at(45.0, 15.0), 0.05), 0.0);
        // Out of the picture at the top, where the person is not: penalised.
        assert!(sil.penalty(at(35.0, -5.0), 0.05) > 0.2);
    }

    #[test]
    fn the_coverage_penalty_has_no_steps_at_cell_boundaries() {
        // The person fills columns 20.. of every row; a point moves from
        // column 10 into the person in twentieths of a pixel.
        let (k, sil) = block_silhouette(20..40, 0..30);
        // At 2.05 m the point lies behind the surface (2 m) by the radius,
        // at 1.95 m 10 cm in front of where the bone may be, which costs
        // half that inside the mask; the row runs off the cells' centres.
        for (z, inside) in [(2.05, 0.0), (1.95, 0.05)] {
            let pen = |u: f64| sil.penalty(k.back_project(u, 15.3, z), 0.05);
            // One cell is about 5 cm here: read from the nearest cell, the
            // penalty would jump by that much at every cell boundary.
            let mut largest_jump = 0.0f32;
            for i in 0..300 {
                let u = 10.0 + f64::from(i) * 0.05;
                largest_jump = largest_jump.max((pen(u + 0.05) - pen(u)).abs());
            }
            assert!(largest_jump < 0.005, "z {z}: largest jump {largest_jump} m");
            assert!(pen(10.0) > 0.4, "z {z}: ten cells out: {}", pen(10.0));
            assert!(
                (pen(30.0) - inside).abs() < 1e-4,
                "z {z}: inside: {}",
                pen(30.0)
            );
        }
    }
}
