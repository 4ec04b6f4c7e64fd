//! The fitness of a skeleton against one frame's evidence (the paper's
//! eqs. 22–25, read as ERRATA items 14–16 say).
//!
//! The *data term* is the paper's: every GNG node `g` is scored against the
//! nearest link of the skeleton, each link a cylinder, and the weighted scores
//! are summed (eq. 22). Three forms of the per-node score `d(g)` (eq. 23):
//!
//! - [`FitnessForm::Literal`]: eq. 23 as printed, `exp(-|g - j|^2 / 2 sigma^2)`
//!   with `j` the nearest *joint*, `tau` when that joint is farther than `K`.
//!   It is a similarity that is then minimised, so it rewards skeletons that
//!   keep away from the nodes; kept only to show that (ERRATA 14).
//! - [`FitnessForm::Axis`]: ERRATA 14's reading, `r` the distance from `g` to
//!   the nearest link's axis segment, `d = 1 - exp(-r^2 / 2 sigma^2)` inside
//!   the cylinder of radius `K`, `tau` outside.
//! - [`FitnessForm::Surface`] (default): as `Axis`, but with `r` replaced by
//!   `|r - rho|`, `rho` the link's body radius. A depth camera sees the skin,
//!   not the bone; the `Axis` form pulls every bone onto the visible surface,
//!   a bias of the body's half-thickness (about 10 cm at the trunk). The
//!   cylinder is then `rho + K` wide.
//!
//! The *coverage term* (ERRATA 16) penalises links where there is no body:
//! points sampled along each link are projected into the image; a sample that
//! falls outside the person's silhouette costs its distance to the silhouette
//! (from a distance transform of the mask), and a sample that floats in front
//! of the observed surface costs half that gap. Both are interpolated between
//! the silhouette's cells, so that the term has no steps where a sample
//! crosses from one cell to the next (the mask's zero set is then half a
//! cell inside its edge). Without it a limb may be parked
//! anywhere the data term does not look. A sample beyond the image border,
//! where the silhouette reaches that border, is unobserved and costs
//! nothing (the person goes on out of the picture).
//!
//! The *collision term* (beyond the paper) penalises a body that passes
//! through itself: an arm inside the trunk, one leg through the other. A
//! limb the nodes do not pin down otherwise hides inside the trunk at no
//! cost; measured in `benches/BENCHMARKS.md`.
//!
//! The *stance term* (beyond the paper): when the evidence says the person
//! stands on the floor ([`Evidence::with_ground`]: the foreground reaches
//! down to the floor cut), the lower of the two ankles must be at ankle
//! height above the floor ([`ANKLE_HEIGHT`]). The foreground's floor cut
//! removes the soles and the data term is nearly blind to how far a leg
//! reaches down, so without it the supporting foot floats (measured in
//! `benches/BENCHMARKS.md`). Only the feet can satisfy it, so a hand put
//! on the floor (as in a bend) does not.
//!
//! Node weights (eqs. 24–25, ERRATA 15): uniform, the literal degree, or its
//! inverse ([`NodeWeighting`]).

use glam::Vec3;

use crate::body::{BodyModel, Link, LinkKind};
use crate::{Error, Intrinsics, Joint, Plane};

/// Which form of eq. 23 scores a node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FitnessForm {
    /// Eq. 23 as printed (nearest joint, similarity): for comparison only.
    Literal,
    /// ERRATA 14: distance to the nearest link axis.
    Axis,
    /// Distance to the nearest link's surface, `|r - rho|` (default).
    Surface,
}

/// How GNG nodes are weighted in eq. 22.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NodeWeighting {
    /// Every node weighs 1.
    Uniform,
    /// Eqs. 24–25 as printed: a node weighs its number of edges.
    Degree,
    /// The text's intent (ERRATA 15): nodes with fewer edges (silhouette,
    /// limbs) weigh more, `1 / degree`.
    InverseDegree,
}

/// Constants of the fitness; every length in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitnessParams {
    /// Form of the per-node score.
    pub form: FitnessForm,
    /// Node weighting.
    pub weighting: NodeWeighting,
    /// `sigma` of eq. 23: the scale of the Gaussian, about the sensor noise
    /// plus GNG quantisation (default 0.04 m).
    pub sigma: f32,
    /// `K` of eq. 23: how far beyond the surface (or the axis, for
    /// [`FitnessForm::Axis`] and [`FitnessForm::Literal`]) a node still
    /// counts as on the link (default 0.12 m).
    pub cutoff: f32,
    /// `tau` of eq. 23: the score of a node outside every cylinder. Larger
    /// than any in-cylinder score (which is below 1); default 1.5.
    pub tau: f32,
    /// Weight of the coverage term relative to the mean node score
    /// (ERRATA 16); 0 disables it. Default 1.0.
    pub coverage_weight: f32,
    /// Scale of the coverage penalty: a sample this far (metres) from the
    /// silhouette or in front of the surface costs 1 (default 0.05 m).
    pub coverage_scale: f32,
    /// Samples per link for the coverage term (default 5; 3 measured
    /// 0.15-0.2 cm worse once the silhouette is interpolated,
    /// `benches/BENCHMARKS.md`, session 10).
    pub samples_per_link: usize,
    /// Weight of the collision term (arms inside the trunk, one leg
    /// through the other; see the module docs); a penetration of
    /// `coverage_scale` costs this much. 0 disables it. Default 0.1.
    pub collision_weight: f32,
    /// Weight of the stance term (see the module docs): the lower ankle
    /// `coverage_scale` away from ankle height, beyond a 2 cm tolerance,
    /// costs this much. 0 disables it. Default 0.03.
    pub stance_weight: f32,
}

/// Ankle (lateral malleolus) height above the floor as a share of body
/// height, for a foot standing flat: 0.039 H (Winter, *Biomechanics and
/// Motor Control of Human Movement*, 4th ed., 2009, fig. 4.1).
pub const ANKLE_HEIGHT: f32 = 0.039;

/// Distance (metres) by which the lower ankle may miss [`ANKLE_HEIGHT`]
/// before the stance term counts: feet stand on their heels, toes or flat.
const STANCE_TOLERANCE: f32 = 0.02;

impl Default for FitnessParams {
    fn default() -> Self {
        FitnessParams {
            form: FitnessForm::Surface,
            weighting: NodeWeighting::InverseDegree,
            sigma: 0.04,
            cutoff: 0.12,
            tau: 1.5,
            coverage_weight: 1.0,
            coverage_scale: 0.05,
            samples_per_link: 5,
            collision_weight: 0.1,
            stance_weight: 0.03,
        }
    }
}

impl FitnessParams {
    /// The paper's fitness as printed (eq. 23 literal, degree weights, no
    /// coverage term).
    #[must_use]
    pub fn paper_literal() -> Self {
        FitnessParams {
            form: FitnessForm::Literal,
            weighting: NodeWeighting::Degree,
            coverage_weight: 0.0,
            collision_weight: 0.0,
            stance_weight: 0.0,
            ..FitnessParams::default()
        }
    }

    /// Checks every constant.
    pub fn validate(&self) -> Result<(), Error> {
        // `v` finite and > 0, or >= 0 where zero switches a term off.
        let check = |name: &'static str, v: f32, zero_ok: bool| {
            if v.is_finite() && (v > 0.0 || (zero_ok && v == 0.0)) {
                Ok(())
            } else {
                let bound = if zero_ok { ">= 0" } else { "> 0" };
                Err(Error::InvalidParameter {
                    name,
                    reason: format!("must be finite and {bound}, got {v}"),
                })
            }
        };
        let pos = |name, v| check(name, v, false);
        let weight = |name, v| check(name, v, true);
        pos("sigma", self.sigma)?;
        pos("cutoff", self.cutoff)?;
        pos("tau", self.tau)?;
        pos("coverage_scale", self.coverage_scale)?;
        weight("collision_weight", self.collision_weight)?;
        weight("stance_weight", self.stance_weight)?;
        weight("coverage_weight", self.coverage_weight)?;
        if self.samples_per_link == 0 || self.samples_per_link > 16 {
            return Err(Error::InvalidParameter {
                name: "samples_per_link",
                reason: format!("must be 1..=16, got {}", self.samples_per_link),
            });
        }
        Ok(())
    }
}

/// The silhouette of the person at reduced resolution: a distance transform
/// of the mask and the observed depth inside it.
#[derive(Debug, Clone, Default)]
pub struct Silhouette {
    width: usize,
    height: usize,
    /// The projection onto the cells, `None` when there is no silhouette.
    projection: Option<CellProjection>,
    /// Per cell: the distance to the nearest mask cell, in cells (0
    /// inside), and the nearest observed depth of the person in it (metres,
    /// 0 = none). Kept side by side: the coverage term reads both of one
    /// cell, and one cache line then serves both.
    cells: Vec<[f32; 2]>,
}

/// The pinhole projection scaled to silhouette cells.
#[derive(Debug, Clone, Copy)]
struct CellProjection {
    fx: f32,
    fy: f32,
    cx: f32,
    cy: f32,
    /// Metres per cell at unit depth (`step / fx`).
    cell_size: f32,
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
            // One spare cell past the grid, for the vector reads of two
            // neighbouring cells (see `vector_readable`).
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
    fn penalty(&self, p: Vec3, rho: f32) -> f32 {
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
    fn inside_penalty(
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

    /// The sum over the first `n` of `LANES` samples (`x`, `y`, `z`, body
    /// radius) of `min(penalty * inv_scale, 4)`, each penalty equal to
    /// [`Silhouette::penalty`]'s bit for bit, added in lane order. Where the
    /// CPU has AVX2 the lanes go through [`Silhouette::penalty_sum_avx2`]
    /// together, else through a loop over the lanes.
    fn penalty_sum(&self, s: &SampleLanes, n: usize, inv_scale: f32) -> f32 {
        self.penalty_sum_with(s, n, inv_scale, true)
    }

    /// Whether [`Silhouette::penalty_sum_avx2`] may read the cells: they
    /// hold the grid and one spare cell (a read of two neighbouring cells
    /// may reach one past the last), and the cell indices fit in `i32`
    /// (grids beyond that, over a billion cells, take the other path).
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    fn vector_readable(&self) -> bool {
        self.projection.is_some()
            && self.width > 0
            && self.height > 0
            && self.cells.len() <= (i32::MAX / 2) as usize
            && self.cells.len() == self.width * self.height + 1
    }

    /// [`Silhouette::penalty_sum`], by [`Silhouette::penalty_sum_avx2`]
    /// when `vector` and the CPU has AVX2, else by the portable loop.
    #[inline(always)]
    #[cfg_attr(not(target_arch = "x86_64"), allow(unused_variables))]
    fn penalty_sum_with(&self, s: &SampleLanes, n: usize, inv_scale: f32, vector: bool) -> f32 {
        #[cfg(target_arch = "x86_64")]
        if vector && self.vector_readable() && std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU reported AVX2, and the grid is readable by
            // vectors (checked just above): all that `penalty_sum_avx2`
            // needs.
            #[allow(unsafe_code)]
            return unsafe { self.penalty_sum_avx2(s, n, inv_scale) };
        }
        self.penalty_sum_portable(s, n, inv_scale)
    }

    /// The portable loop of [`Silhouette::penalty_sum`].
    #[inline(always)]
    fn penalty_sum_portable(&self, s: &SampleLanes, n: usize, inv_scale: f32) -> f32 {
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

    /// [`Silhouette::penalty_sum_portable`] on AVX2 vectors: the projection,
    /// the cell lookup and [`Silhouette::inside_penalty`] for all eight
    /// lanes at once. Each lane's two cells of a row (both channels) are one
    /// 16-byte read, and a transpose turns the reads into vectors (AVX2
    /// gathers cost several times more on AMD's cores). The
    /// same operations in the same order (no fused multiply-add; `min` and
    /// `max` pick as the portable code's do, NaN included), so each lane's
    /// penalty equals the portable one bit for bit; the lanes are then added
    /// in order. A corner without depth adds `w * 0` to the depth sum and
    /// nothing to its weight, as the portable branch skips it. Lanes
    /// outside the image take [`Silhouette::penalty`] one at a time; their
    /// cells are clamped into the grid, so the reads stay inside it.
    ///
    /// # Safety
    /// The CPU must support AVX2 and the grid must be
    /// [readable by vectors](Silhouette::vector_readable).
    #[cfg(target_arch = "x86_64")]
    #[allow(unsafe_code)]
    #[target_feature(enable = "avx2")]
    unsafe fn penalty_sum_avx2(&self, s: &SampleLanes, n: usize, inv_scale: f32) -> f32 {
        use std::arch::x86_64::{
            __m256, __m256i, _mm256_add_epi32, _mm256_add_ps, _mm256_and_ps, _mm256_blendv_ps,
            _mm256_castps128_ps256, _mm256_castsi256_ps, _mm256_cmp_ps, _mm256_cmpeq_epi32,
            _mm256_cvtepi32_ps, _mm256_cvttps_epi32, _mm256_div_ps, _mm256_insertf128_ps,
            _mm256_loadu_ps, _mm256_max_epi32, _mm256_max_ps, _mm256_min_epi32, _mm256_min_ps,
            _mm256_movemask_ps, _mm256_mul_ps, _mm256_mullo_epi32, _mm256_set1_epi32,
            _mm256_set1_ps, _mm256_setzero_ps, _mm256_setzero_si256, _mm256_shuffle_ps,
            _mm256_sub_ps, _mm256_unpackhi_ps, _mm256_unpacklo_ps, _mm_loadu_ps, _CMP_GE_OQ,
            _CMP_GT_OQ, _CMP_LT_OQ,
        };
        let Some(k) = self.projection.as_ref() else {
            return 0.0;
        };
        // SAFETY: each array holds `LANES` = 8 floats.
        let (x, y, z, rho) = unsafe {
            (
                _mm256_loadu_ps(s.x.as_ptr()),
                _mm256_loadu_ps(s.y.as_ptr()),
                _mm256_loadu_ps(s.z.as_ptr()),
                _mm256_loadu_ps(s.rho.as_ptr()),
            )
        };
        let zero = _mm256_setzero_ps();
        let one = _mm256_set1_ps(1.0);
        let half = _mm256_set1_ps(0.5);
        // As the portable loop: `ok`, then `u`, `v` and whether inside.
        let ok = _mm256_and_ps(
            _mm256_cmp_ps::<_CMP_GT_OQ>(z, _mm256_set1_ps(0.05)),
            _mm256_cmp_ps::<_CMP_LT_OQ>(z, _mm256_set1_ps(f32::INFINITY)),
        );
        let inv_z = _mm256_div_ps(one, _mm256_blendv_ps(one, z, ok));
        let u = _mm256_add_ps(
            _mm256_mul_ps(_mm256_mul_ps(_mm256_set1_ps(k.fx), x), inv_z),
            _mm256_set1_ps(k.cx),
        );
        let v = _mm256_add_ps(
            _mm256_mul_ps(_mm256_mul_ps(_mm256_set1_ps(k.fy), y), inv_z),
            _mm256_set1_ps(k.cy),
        );
        let (w, h) = (self.width as f32, self.height as f32);
        let inside = _mm256_and_ps(
            _mm256_and_ps(
                ok,
                _mm256_and_ps(
                    _mm256_cmp_ps::<_CMP_GE_OQ>(u, zero),
                    _mm256_cmp_ps::<_CMP_GE_OQ>(v, zero),
                ),
            ),
            _mm256_and_ps(
                _mm256_cmp_ps::<_CMP_LT_OQ>(u, _mm256_set1_ps(w)),
                _mm256_cmp_ps::<_CMP_LT_OQ>(v, _mm256_set1_ps(h)),
            ),
        );
        // `(u - 0.5).max(0.0)`: `max_ps` returns its second operand, 0,
        // for NaN, as `f32::max` does.
        let cx = _mm256_max_ps(_mm256_sub_ps(u, half), zero);
        let cy = _mm256_max_ps(_mm256_sub_ps(v, half), zero);
        // Both at least 0: the grid has a cell at least (see `new`).
        let last = |n: usize| i32::try_from(n.saturating_sub(1)).unwrap_or(i32::MAX);
        let (wmax, hmax) = (
            _mm256_set1_epi32(last(self.width)),
            _mm256_set1_epi32(last(self.height)),
        );
        // Truncation as `as i32` inside the image; beyond it (or NaN) the
        // conversion gives i32::MIN, clamped to 0: such lanes are not
        // inside, and their cells only need to lie in the grid.
        let zero_i = _mm256_setzero_si256();
        let clamp = |c: __m256, max| {
            _mm256_min_epi32(_mm256_max_epi32(_mm256_cvttps_epi32(c), zero_i), max)
        };
        let (i0, j0) = (clamp(cx, wmax), clamp(cy, hmax));
        // `(x - i0).clamp(0.0, 1.0)`, for the lanes inside.
        let unit = |c: __m256, i| {
            _mm256_min_ps(
                _mm256_max_ps(_mm256_sub_ps(c, _mm256_cvtepi32_ps(i)), zero),
                one,
            )
        };
        let (fx, fy) = (unit(cx, i0), unit(cy, j0));
        let mpc = _mm256_mul_ps(z, _mm256_set1_ps(k.cell_size));
        let one_i = _mm256_set1_epi32(1);
        let j1 = _mm256_min_epi32(_mm256_add_epi32(j0, one_i), hmax);
        let (gx, gy) = (_mm256_sub_ps(one, fx), _mm256_sub_ps(one, fy));
        let width = i32::try_from(self.width).unwrap_or(i32::MAX);
        let row = |j| _mm256_mullo_epi32(j, _mm256_set1_epi32(width));
        // The right neighbour `i1` is `min(i0 + 1, width - 1)`: in the last
        // column it is `i0`, so there the second cell read below (the next
        // row's first) is replaced by the first.
        let last_column = _mm256_castsi256_ps(_mm256_cmpeq_epi32(i0, wmax));
        // Each row's two cells (i0, i1) of every lane, both channels.
        let pair = |j| {
            // SAFETY: `__m256i` is eight `i32` lanes, in order.
            let at = unsafe {
                std::mem::transmute::<__m256i, [i32; LANES]>(_mm256_add_epi32(row(j), i0))
            };
            // SAFETY: every cell index is `j width + i0` with
            // `0 <= i0 < width` and `0 <= j < height` (clamped above), so
            // the four floats read (the cell and the next) lie within the
            // grid and its one spare cell (`vector_readable`).
            let read = |k: usize| unsafe {
                _mm_loadu_ps(self.cells.as_ptr().add(at[k] as usize).cast::<f32>())
            };
            let half =
                |k: usize| _mm256_insertf128_ps::<1>(_mm256_castps128_ps256(read(k)), read(k + 4));
            // Lane k of the row: [d(i0), z(i0), d(i0 + 1), z(i0 + 1)]; a 4 x 8
            // transpose gives each of the four as eight lanes.
            let (r0, r1, r2, r3) = (half(0), half(1), half(2), half(3));
            let (t0, t1) = (_mm256_unpacklo_ps(r0, r1), _mm256_unpackhi_ps(r0, r1));
            let (t2, t3) = (_mm256_unpacklo_ps(r2, r3), _mm256_unpackhi_ps(r2, r3));
            let d0 = _mm256_shuffle_ps::<0x44>(t0, t2);
            let z0 = _mm256_shuffle_ps::<0xEE>(t0, t2);
            let d1 = _mm256_blendv_ps(_mm256_shuffle_ps::<0x44>(t1, t3), d0, last_column);
            let z1 = _mm256_blendv_ps(_mm256_shuffle_ps::<0xEE>(t1, t3), z0, last_column);
            [(d0, z0), (d1, z1)]
        };
        let [(d00, z00), (d10, z10)] = pair(j0);
        let [(d01, z01), (d11, z11)] = pair(j1);
        let mut d = zero;
        let mut depth_sum = zero;
        let mut zw = zero;
        for ((cd, cz), weight) in [
            ((d00, z00), _mm256_mul_ps(gx, gy)),
            ((d10, z10), _mm256_mul_ps(fx, gy)),
            ((d01, z01), _mm256_mul_ps(gx, fy)),
            ((d11, z11), _mm256_mul_ps(fx, fy)),
        ] {
            d = _mm256_add_ps(d, _mm256_mul_ps(weight, cd));
            let has = _mm256_cmp_ps::<_CMP_GT_OQ>(cz, zero);
            depth_sum = _mm256_add_ps(depth_sum, _mm256_and_ps(has, _mm256_mul_ps(weight, cz)));
            zw = _mm256_add_ps(zw, _mm256_and_ps(has, weight));
        }
        let seen = _mm256_cmp_ps::<_CMP_GT_OQ>(zw, zero);
        let depth = _mm256_blendv_ps(zero, _mm256_div_ps(depth_sum, zw), seen);
        let outside = _mm256_mul_ps(d, mpc);
        let gap = _mm256_sub_ps(_mm256_add_ps(depth, rho), z);
        let pen = _mm256_add_ps(
            outside,
            _mm256_mul_ps(_mm256_mul_ps(zw, _mm256_max_ps(gap, zero)), half),
        );
        // `(pen * inv_scale).min(4.0)`: `min_ps` returns 4 for NaN, as
        // `f32::min` does.
        let capped = _mm256_min_ps(
            _mm256_mul_ps(pen, _mm256_set1_ps(inv_scale)),
            _mm256_set1_ps(4.0),
        );
        // SAFETY: `__m256` is eight `f32` lanes, in order.
        let capped = unsafe { std::mem::transmute::<__m256, [f32; LANES]>(capped) };
        let inside = _mm256_movemask_ps(inside);
        let mut sum = 0.0f32;
        for (i, &c) in capped.iter().enumerate().take(n.min(LANES)) {
            sum += if inside & (1 << i) != 0 {
                c
            } else {
                (self.penalty(Vec3::new(s.x[i], s.y[i], s.z[i]), s.rho[i]) * inv_scale).min(4.0)
            };
        }
        sum
    }
}

/// Samples processed together by [`Silhouette::penalty_sum`].
const LANES: usize = 8;

/// Up to [`LANES`] coverage samples, one array per coordinate.
#[derive(Debug, Clone, Copy, Default)]
struct SampleLanes {
    x: [f32; LANES],
    y: [f32; LANES],
    z: [f32; LANES],
    rho: [f32; LANES],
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

/// Two-pass 3-4 chamfer distance (Borgefors 1986) to the non-zero cells of
/// `occupied`, in cells. Each pass takes a row's three neighbours in the
/// previous row for all its cells at once (a loop that vectorises), then
/// sweeps the row for the neighbour beside each cell: the minimum over the
/// same candidates as a cell-by-cell pass, so the same distances.
fn chamfer_distance(occupied: &[f32], w: usize, h: usize) -> Vec<f32> {
    const BIG: f32 = 1.0e6;
    let mut d: Vec<f32> = occupied
        .iter()
        .map(|&z| if z > 0.0 { 0.0 } else { BIG })
        .collect();
    if w == 0 || h == 0 || d.len() < w * h {
        return d;
    }
    let (a, b) = (1.0f32, 1.4f32);
    // The neighbours in row `from` of each cell of row `to`.
    let from_row = |d: &mut [f32], from: usize, to: usize| {
        let (src, dst) = if from < to {
            let (lo, hi) = d.split_at_mut(to * w);
            (&lo[from * w..(from + 1) * w], &mut hi[..w])
        } else {
            let (lo, hi) = d.split_at_mut(from * w);
            (&hi[..w], &mut lo[to * w..(to + 1) * w])
        };
        dst[0] = dst[0].min(src[0] + a);
        if w > 1 {
            dst[0] = dst[0].min(src[1] + b);
            dst[w - 1] = dst[w - 1].min(src[w - 1] + a).min(src[w - 2] + b);
        }
        for x in 1..w.saturating_sub(1) {
            dst[x] = dst[x]
                .min(src[x] + a)
                .min(src[x - 1] + b)
                .min(src[x + 1] + b);
        }
    };
    for y in 0..h {
        if y > 0 {
            from_row(&mut d, y - 1, y);
        }
        let row = &mut d[y * w..(y + 1) * w];
        for x in 1..w {
            row[x] = row[x].min(row[x - 1] + a);
        }
    }
    for y in (0..h).rev() {
        if y + 1 < h {
            from_row(&mut d, y + 1, y);
        }
        let row = &mut d[y * w..(y + 1) * w];
        for x in (0..w - 1).rev() {
            row[x] = row[x].min(row[x + 1] + a);
        }
    }
    // No mask at all: no coverage information.
    if d.iter().all(|&v| v >= BIG) {
        d.iter_mut().for_each(|v| *v = 0.0);
    }
    d
}

/// One frame's evidence: the GNG nodes with their weights, and the
/// silhouette.
#[derive(Debug, Clone, Default)]
pub struct Evidence {
    // The nodes are stored in blocks of up to `BLOCK` nodes near each
    // other (see `spatial_order`); `pos[i]` is where input node `i` went.
    xs: Vec<f32>,
    ys: Vec<f32>,
    zs: Vec<f32>,
    /// The nodes' weights in stored order, padded with zeros to whole
    /// blocks (the padding scores nothing).
    block_weights: Vec<f32>,
    pos: Vec<u32>,
    blocks: Vec<Block>,
    weight_sum: f32,
    silhouette: Silhouette,
    /// The floor the person stands on, when the foreground reaches it.
    ground: Option<Plane>,
}

impl Evidence {
    /// Evidence from node positions and degrees (the GNG graph) and an
    /// optional silhouette.
    pub fn new(
        nodes: &[Vec3],
        degrees: &[usize],
        weighting: NodeWeighting,
        silhouette: Option<Silhouette>,
    ) -> Result<Self, Error> {
        if nodes.len() != degrees.len() {
            return Err(Error::InvalidParameter {
                name: "degrees",
                reason: format!("{} degrees for {} nodes", degrees.len(), nodes.len()),
            });
        }
        if nodes.iter().any(|p| !p.is_finite()) {
            return Err(Error::NonFinite {
                what: "GNG node position".into(),
            });
        }
        let weight = |k: usize| match weighting {
            NodeWeighting::Uniform => 1.0,
            NodeWeighting::Degree => k as f32,
            NodeWeighting::InverseDegree => 1.0 / k.max(1) as f32,
        };
        let mut order: Vec<u32> = (0..nodes.len() as u32).collect();
        let mut blocks = Vec::with_capacity(nodes.len().div_ceil(BLOCK));
        spatial_order(nodes, &mut order, &mut blocks);
        let mut pos = vec![0u32; nodes.len()];
        for (k, &i) in order.iter().enumerate() {
            pos[i as usize] = k as u32;
        }
        // Coordinates padded to whole blocks with a far-away node that no
        // cylinder reaches.
        let padded = nodes.len().div_ceil(BLOCK) * BLOCK;
        let gather = |f: &dyn Fn(usize) -> f32, pad: Option<f32>| -> Vec<f32> {
            let mut v: Vec<f32> = order.iter().map(|&i| f(i as usize)).collect();
            if let Some(p) = pad {
                v.resize(padded, p);
            }
            v
        };
        let block_weights = gather(&|i| weight(degrees[i]), Some(0.0));
        let weight_sum = degrees.iter().map(|&k| weight(k)).sum::<f32>().max(1e-6);
        Ok(Evidence {
            xs: gather(&|i| nodes[i].x, Some(FAR)),
            ys: gather(&|i| nodes[i].y, Some(FAR)),
            zs: gather(&|i| nodes[i].z, Some(FAR)),
            block_weights,
            pos,
            blocks,
            weight_sum,
            silhouette: silhouette.unwrap_or_default(),
            ground: None,
        })
    }

    /// The same evidence, saying that the person stands on `floor` (the
    /// foreground reaches down to the floor cut): the stance term then
    /// holds the lower ankle at ankle height above it.
    #[must_use]
    pub fn with_ground(mut self, floor: Plane) -> Self {
        self.ground = Some(floor);
        self
    }

    /// The floor the person stands on, if the evidence says so.
    #[must_use]
    pub fn ground(&self) -> Option<Plane> {
        self.ground
    }

    /// Number of nodes.
    #[must_use]
    pub fn node_count(&self) -> usize {
        self.pos.len()
    }

    /// The weights of the stored nodes, without the padding.
    #[cfg(test)]
    fn weights(&self) -> &[f32] {
        &self.block_weights[..self.node_count()]
    }

    /// Length of the stored (block-padded) coordinate arrays.
    fn stored_len(&self) -> usize {
        self.xs.len()
    }

    /// The position of node `i` (in the order given to [`Evidence::new`]).
    ///
    /// # Panics
    /// If `i` is not below [`Evidence::node_count`].
    #[must_use]
    pub fn node(&self, i: usize) -> Vec3 {
        self.at(self.pos[i] as usize)
    }

    /// The node stored at `k` (the evidence's own order).
    fn at(&self, k: usize) -> Vec3 {
        Vec3::new(self.xs[k], self.ys[k], self.zs[k])
    }

    /// The centroid of the nodes (ERRATA 17: it seeds the root position).
    #[must_use]
    pub fn centroid(&self) -> Option<Vec3> {
        let n = self.node_count();
        (n > 0).then(|| {
            // In input order (as the literal term; the node term sums in
            // stored order).
            let s = |v: &[f32]| self.pos.iter().map(|&k| v[k as usize]).sum::<f32>() / n as f32;
            Vec3::new(s(&self.xs), s(&self.ys), s(&self.zs))
        })
    }
}

/// Nodes per block of [`Evidence`]: one AVX2 vector of `f32`.
const BLOCK: usize = 8;

/// Coordinate of the padding nodes that fill the last block (metres): far
/// beyond every cylinder's reach, small enough to square in `f32`.
const FAR: f32 = 1.0e6;

/// The bounding box of one block of stored nodes (block `k` holds nodes
/// `k * BLOCK ..`): the node loop skips a link's cylinder for every block
/// its reach cannot touch.
#[derive(Debug, Clone, Copy, Default)]
struct Block {
    lo: Vec3,
    hi: Vec3,
}

/// Orders `idx` (indices into `nodes`) into blocks of [`BLOCK`] nearby
/// nodes by recursive halving along the widest axis of their bounding box
/// (a k-d tree's leaves), appending the blocks' boxes to `blocks`. Ties
/// break by index, so the order depends only on the input.
fn spatial_order(nodes: &[Vec3], idx: &mut [u32], blocks: &mut Vec<Block>) {
    if idx.is_empty() {
        return;
    }
    let (lo, hi) = idx.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), &i| (lo.min(nodes[i as usize]), hi.max(nodes[i as usize])),
    );
    if idx.len() <= BLOCK {
        blocks.push(Block { lo, hi });
        return;
    }
    let extent = hi - lo;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    idx.sort_unstable_by(|&a, &b| {
        nodes[a as usize][axis]
            .total_cmp(&nodes[b as usize][axis])
            .then(a.cmp(&b))
    });
    // Whole blocks on the left, so only the last block is short.
    let left = (idx.len().div_ceil(BLOCK) / 2) * BLOCK;
    let (l, r) = idx.split_at_mut(left);
    spatial_order(nodes, l, blocks);
    spatial_order(nodes, r, blocks);
}

/// Reusable buffers of one evaluator (one per thread).
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    best: Vec<f32>,
    segments: Segments,
}

/// exp(-x) for x >= 0 by (1 - x/256)^256: vectorisable, absolute error below
/// 1.1e-3, exact at 0 and monotone.
#[inline]
fn exp_neg(x: f32) -> f32 {
    let mut y = (1.0 - x.min(200.0) * (1.0 / 256.0)).max(0.0);
    for _ in 0..8 {
        y *= y;
    }
    y
}

/// [`exp_neg`] by comparisons instead of `f32::min` and `f32::max` (their
/// NaN rule costs the vector loops): the same value for every `x` but NaN.
#[inline(always)]
#[allow(clippy::manual_clamp)]
fn exp_neg_ordered(x: f32) -> f32 {
    let x = if x < 200.0 { x } else { 200.0 };
    let y = 1.0 - x * (1.0 / 256.0);
    let mut y = if y > 0.0 { y } else { 0.0 };
    for _ in 0..8 {
        y *= y;
    }
    y
}

/// Segments of the links of a pose, with radii, precomputed for the node loop.
#[derive(Debug, Clone, Copy)]
struct Segment {
    a: Vec3,
    ab: Vec3,
    inv_len2: f32,
    rho: f32,
    reach2: f32,
    /// Bounding box of the points within reach of the axis.
    lo: Vec3,
    hi: Vec3,
}

impl Segment {
    /// The segment `a`–`a + ab` scoring nodes within `reach` of its axis
    /// against the surface at `rho` from it.
    fn new(a: Vec3, ab: Vec3, rho: f32, reach: f32) -> Self {
        let b = a + ab;
        Segment {
            a,
            ab,
            inv_len2: 1.0 / ab.length_squared().max(1e-12),
            rho,
            reach2: reach * reach,
            // A hair wider than the reach, so that rounding can never put
            // a node the distance test accepts outside the box.
            lo: a.min(b) - Vec3::splat(reach * (1.0 + 1e-5) + 1e-6),
            hi: a.max(b) + Vec3::splat(reach * (1.0 + 1e-5) + 1e-6),
        }
    }

    /// Whether every node of `b` is beyond this segment's reach, by
    /// bounding boxes.
    #[inline(always)]
    fn misses(&self, b: &Block) -> bool {
        self.lo.x > b.hi.x
            || self.hi.x < b.lo.x
            || self.lo.y > b.hi.y
            || self.hi.y < b.lo.y
            || self.lo.z > b.hi.z
            || self.hi.z < b.lo.z
    }

    /// The distance of one node that the node loop of [`nearest_cylinder`]
    /// computes for whole arrays: `|r - rho|` inside the cylinder, `OUTSIDE`
    /// beyond it.
    #[inline(always)]
    fn score_distance(&self, g: Vec3) -> f32 {
        self.surface_distance(g.x, g.y, g.z)
    }

    /// Min-merges into `d` the distances of one block's nodes (coordinates
    /// `xs`, `ys`, `zs`, [`BLOCK`] each) to this cylinder.
    #[inline(always)]
    fn merge_into(&self, xs: &[f32], ys: &[f32], zs: &[f32], d: &mut [f32; BLOCK]) {
        for i in 0..BLOCK {
            let e = self.surface_distance(xs[i], ys[i], zs[i]);
            d[i] = if e < d[i] { e } else { d[i] };
        }
    }

    /// [`Segment::score_distance`] on plain components, written so that
    /// the node loop vectorises: comparisons rather than `f32::clamp` and
    /// `f32::min` (no NaN handling; node positions are checked finite).
    /// The clamp of `t` is a vector maximum and minimum, which turn a NaN
    /// `t` into 0; `t` is NaN only when the segment is (a NaN pose), and
    /// then `r2` is NaN and the node `OUTSIDE` either way.
    #[inline(always)]
    fn surface_distance(&self, x: f32, y: f32, z: f32) -> f32 {
        let px = x - self.a.x;
        let py = y - self.a.y;
        let pz = z - self.a.z;
        let t = (px * self.ab.x + py * self.ab.y + pz * self.ab.z) * self.inv_len2;
        let t = if t > 0.0 { t } else { 0.0 };
        let t = if t < 1.0 { t } else { 1.0 };
        let dx = px - t * self.ab.x;
        let dy = py - t * self.ab.y;
        let dz = pz - t * self.ab.z;
        let r2 = dx * dx + dy * dy + dz * dz;
        let e = (r2.sqrt() - self.rho).abs();
        if r2 <= self.reach2 {
            e
        } else {
            OUTSIDE
        }
    }
}

/// Up to eight [`Segment`]s side by side, one array per field and axis
/// (structure of arrays): the node loop tests a block against all eight
/// reach boxes at once, and the AVX2 build fills a group in a few vector
/// operations. Unused entries are empty boxes that every block misses.
#[derive(Debug, Clone, Copy)]
struct SegmentGroup {
    a: [[f32; 8]; 3],
    ab: [[f32; 8]; 3],
    inv_len2: [f32; 8],
    rho: [f32; 8],
    reach2: [f32; 8],
    lo: [[f32; 8]; 3],
    hi: [[f32; 8]; 3],
}

impl SegmentGroup {
    const EMPTY: SegmentGroup = SegmentGroup {
        a: [[0.0; 8]; 3],
        ab: [[0.0; 8]; 3],
        inv_len2: [0.0; 8],
        rho: [0.0; 8],
        reach2: [0.0; 8],
        lo: [[f32::INFINITY; 8]; 3],
        hi: [[f32::NEG_INFINITY; 8]; 3],
    };

    /// Entry `k` (below 8).
    #[inline(always)]
    fn get(&self, k: usize) -> Segment {
        let v = |c: &[[f32; 8]; 3]| Vec3::new(c[0][k], c[1][k], c[2][k]);
        Segment {
            a: v(&self.a),
            ab: v(&self.ab),
            inv_len2: self.inv_len2[k],
            rho: self.rho[k],
            reach2: self.reach2[k],
            lo: v(&self.lo),
            hi: v(&self.hi),
        }
    }

    /// [`Segment::merge_into`] for entry `k` (below 8) on one block's
    /// coordinates `p` and distances `d`, on AVX2 vectors: the operations of
    /// [`Segment::surface_distance`] in its order (no fused multiply-add;
    /// the vector maximum, minimum and blend pick as its comparisons do),
    /// the entry's fields broadcast straight from the group.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[allow(unsafe_code)]
    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn merge_avx2(
        &self,
        k: usize,
        p: [std::arch::x86_64::__m256; 3],
        d: std::arch::x86_64::__m256,
    ) -> std::arch::x86_64::__m256 {
        use std::arch::x86_64::{
            _mm256_add_ps, _mm256_and_ps, _mm256_blendv_ps, _mm256_broadcast_ss,
            _mm256_castsi256_ps, _mm256_cmp_ps, _mm256_max_ps, _mm256_min_ps, _mm256_mul_ps,
            _mm256_set1_epi32, _mm256_set1_ps, _mm256_setzero_ps, _mm256_sqrt_ps, _mm256_sub_ps,
            _CMP_LE_OQ,
        };
        let pa: [_; 3] =
            std::array::from_fn(|c| _mm256_sub_ps(p[c], _mm256_broadcast_ss(&self.a[c][k])));
        let ab: [_; 3] = std::array::from_fn(|c| _mm256_broadcast_ss(&self.ab[c][k]));
        let dot = _mm256_add_ps(
            _mm256_add_ps(_mm256_mul_ps(pa[0], ab[0]), _mm256_mul_ps(pa[1], ab[1])),
            _mm256_mul_ps(pa[2], ab[2]),
        );
        let t = _mm256_mul_ps(dot, _mm256_broadcast_ss(&self.inv_len2[k]));
        let t = _mm256_min_ps(_mm256_max_ps(t, _mm256_setzero_ps()), _mm256_set1_ps(1.0));
        let r: [_; 3] = std::array::from_fn(|c| _mm256_sub_ps(pa[c], _mm256_mul_ps(t, ab[c])));
        let r2 = _mm256_add_ps(
            _mm256_add_ps(_mm256_mul_ps(r[0], r[0]), _mm256_mul_ps(r[1], r[1])),
            _mm256_mul_ps(r[2], r[2]),
        );
        let abs = _mm256_castsi256_ps(_mm256_set1_epi32(i32::MAX));
        let e = _mm256_and_ps(
            _mm256_sub_ps(_mm256_sqrt_ps(r2), _mm256_broadcast_ss(&self.rho[k])),
            abs,
        );
        let within = _mm256_cmp_ps::<_CMP_LE_OQ>(r2, _mm256_broadcast_ss(&self.reach2[k]));
        let e = _mm256_blendv_ps(_mm256_set1_ps(OUTSIDE), e, within);
        _mm256_min_ps(e, d)
    }

    /// Sets entry `k` (below 8).
    #[inline(always)]
    fn set(&mut self, k: usize, s: &Segment) {
        for axis in 0..3 {
            self.a[axis][k] = s.a[axis];
            self.ab[axis][k] = s.ab[axis];
            self.lo[axis][k] = s.lo[axis];
            self.hi[axis][k] = s.hi[axis];
        }
        self.inv_len2[k] = s.inv_len2;
        self.rho[k] = s.rho;
        self.reach2[k] = s.reach2;
    }
}

/// The segments of a pose's links for the node loop, in groups of eight.
#[derive(Debug, Clone, Default)]
struct Segments {
    len: usize,
    groups: Vec<SegmentGroup>,
}

impl Segments {
    fn len(&self) -> usize {
        self.len
    }

    fn clear(&mut self) {
        self.len = 0;
        self.groups.clear();
    }

    /// Segment `k` (below `len`).
    #[inline(always)]
    fn get(&self, k: usize) -> Segment {
        self.groups[k / 8].get(k % 8)
    }

    fn push(&mut self, s: &Segment) {
        if self.len.is_multiple_of(8) {
            self.groups.push(SegmentGroup::EMPTY);
        }
        let k = self.len % 8;
        if let Some(g) = self.groups.last_mut() {
            g.set(k, s);
        }
        self.len += 1;
    }

    fn iter(&self) -> impl Iterator<Item = Segment> + '_ {
        (0..self.len).map(|k| self.get(k))
    }
}

/// Scores a pose (its fitted points, see [`BodyModel::points`]) against the
/// evidence. `body_height` scales the link radii. Lower is better.
#[must_use]
pub fn cost(
    params: &FitnessParams,
    body: &BodyModel,
    body_height: f32,
    points: &[Vec3],
    ev: &Evidence,
    scratch: &mut Scratch,
) -> f32 {
    cost_below(
        params,
        body,
        body_height,
        points,
        ev,
        scratch,
        Abandon::NEVER,
    )
}

/// When a cost evaluation may stop early (early abandoning, as in
/// nearest-neighbour search over sums of non-negative terms: Rakthanmanon
/// et al., *Searching and mining trillions of time series subsequences
/// under dynamic time warping*, KDD 2012). The evaluation returns
/// `prior + cost`, needed exactly only when below `limit`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Abandon {
    /// Added to the cost first (the tracker's motion prior).
    pub prior: f32,
    /// The total is needed exactly only below this (`+inf`: always).
    pub limit: f32,
}

impl Abandon {
    /// The exact cost, always.
    pub const NEVER: Abandon = Abandon {
        prior: 0.0,
        limit: f32::INFINITY,
    };

    /// Whether a lower bound `lb` of the total reaches the limit.
    #[inline(always)]
    fn reached(self, lb: f32) -> bool {
        lb >= self.limit && self.limit < f32::INFINITY
    }
}

/// `stop.prior + cost(..)` bit for bit, or, once a lower bound of that
/// total reaches `stop.limit`, that lower bound (at least the limit). Every
/// term is non-negative, and replacing the terms not yet computed by 0 in
/// the same sum gives a lower bound: floating-point addition and
/// multiplication by a non-negative factor are monotone. The terms go
/// cheapest first: collision and stance, the node term, then the coverage
/// samples eight at a time.
pub(crate) fn cost_below(
    params: &FitnessParams,
    body: &BodyModel,
    body_height: f32,
    points: &[Vec3],
    ev: &Evidence,
    scratch: &mut Scratch,
    stop: Abandon,
) -> f32 {
    let (collision, stance) = match cheap_terms(params, points, body_height, ev, stop) {
        Ok(terms) => terms,
        Err(lb) => return lb,
    };
    let data = match params.form {
        FitnessForm::Literal => literal_term(params, points, ev),
        FitnessForm::Axis | FitnessForm::Surface => {
            data_term(params, body.links(), body_height, points, ev, scratch)
        }
    };
    let links = body.links();
    let order = body.coverage_order().iter().filter_map(|&k| links.get(k));
    let node_part = data + collision + stance;
    let n = links.len();
    with_coverage(
        params,
        order,
        n,
        body_height,
        points,
        ev,
        stop,
        node_part,
        (0.0, 0),
    )
}

/// The self-collision term: how deep the arms reach into the trunk's core
/// and one leg into the other, summed over a few samples per limb, per
/// [`FitnessParams::coverage_scale`], times
/// [`FitnessParams::collision_weight`].
///
/// Without it a limb the nodes do not pin down can hide inside the trunk
/// (or cross through the other leg) at no cost: the nodes it should explain
/// are few, and inside the body it breaks neither the silhouette nor free
/// space. Bodies do not interpenetrate; Ganapathi et al. (*Real-time human
/// pose tracking from range data*, ECCV 2012) likewise constrain their
/// model against self-collision.
///
/// - Arms: samples from the upper arm's outer quarter to the wrist must stay
///   `(r_spine + r_upper_arm) H` (0.086 H) from the spine axis, taken from a
///   little below the shoulders (where the arm joins the trunk) to the hips.
/// - Legs: samples of one thigh and shank must stay 1.2 thigh radii from the
///   other leg's thigh and shank axes (thighs touch, they do not overlap).
fn collision_term(params: &FitnessParams, points: &[Vec3], body_height: f32) -> f32 {
    if params.collision_weight == 0.0 || points.len() < 16 {
        return 0.0;
    }
    let j = |x: Joint| points[x.index()];
    let core_top = j(Joint::CenterShoulder).lerp(j(Joint::CenterHip), 0.15);
    let core_bottom = j(Joint::CenterHip);
    let arm_clearance =
        (LinkKind::Spine.radius_ratio() + LinkKind::UpperArm.radius_ratio()) * body_height;
    let leg_clearance = 1.2 * LinkKind::Thigh.radius_ratio() * body_height;
    // Lanes 0-7: the arm samples against the core; lanes 8-15: the left
    // leg's four samples against the right thigh, then the right shank.
    let mut q = CollisionLanes::default();
    let mut lane = 0;
    for (shoulder, elbow, wrist) in [
        (Joint::LeftShoulder, Joint::LeftElbow, Joint::LeftHand),
        (Joint::RightShoulder, Joint::RightElbow, Joint::RightHand),
    ] {
        let (s, e, w) = (j(shoulder), j(elbow), j(wrist));
        for p in [s.lerp(e, 0.75), e, e.lerp(w, 0.5), w] {
            q.set(lane, p, core_top, core_bottom);
            lane += 1;
        }
    }
    let (lh, lk, lf) = (j(Joint::LeftHip), j(Joint::LeftKnee), j(Joint::LeftFoot));
    let (rh, rk, rf) = (j(Joint::RightHip), j(Joint::RightKnee), j(Joint::RightFoot));
    for (i, p) in [lh.lerp(lk, 0.5), lk, lk.lerp(lf, 0.5), lf]
        .into_iter()
        .enumerate()
    {
        q.set(8 + i, p, rh, rk);
        q.set(12 + i, p, rk, rf);
    }
    let d = q.distances();
    let mut depth = 0.0;
    for &di in &d[..8] {
        depth += (arm_clearance - di).max(0.0);
    }
    for i in 8..12 {
        depth += (leg_clearance - d[i].min(d[i + 4])).max(0.0);
    }
    params.collision_weight * depth / params.coverage_scale
}

/// The sixteen point-to-segment distances of [`collision_term`], one lane
/// each: point `p`, segment `a`–`b`, one array per coordinate.
#[derive(Debug, Clone, Copy, Default)]
struct CollisionLanes {
    p: [[f32; 16]; 3],
    a: [[f32; 16]; 3],
    b: [[f32; 16]; 3],
}

impl CollisionLanes {
    #[inline(always)]
    fn set(&mut self, lane: usize, p: Vec3, a: Vec3, b: Vec3) {
        for (k, (pk, (ak, bk))) in p
            .to_array()
            .into_iter()
            .zip(a.to_array().into_iter().zip(b.to_array()))
            .enumerate()
        {
            self.p[k][lane] = pk;
            self.a[k][lane] = ak;
            self.b[k][lane] = bk;
        }
    }

    /// Each lane's distance from its point to its segment: with `ab = b -
    /// a`, `t = ((p - a) . ab / max(|ab|^2, 1e-12))` clamped to 0..1, then
    /// `|p - (a + ab t)|`, as glam computes it (the same operations in the
    /// same order), by AVX2 where the CPU has it.
    #[inline(always)]
    fn distances(&self) -> [f32; 16] {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU reported AVX2, all that the function needs.
            #[allow(unsafe_code)]
            return unsafe { self.distances_avx2() };
        }
        self.distances_portable()
    }

    #[inline(always)]
    fn distances_portable(&self) -> [f32; 16] {
        std::array::from_fn(|i| {
            let v = |c: &[[f32; 16]; 3]| Vec3::new(c[0][i], c[1][i], c[2][i]);
            let (p, a, b) = (v(&self.p), v(&self.a), v(&self.b));
            let ab = b - a;
            let t = ((p - a).dot(ab) / ab.length_squared().max(1e-12)).clamp(0.0, 1.0);
            p.distance(a + ab * t)
        })
    }

    /// [`CollisionLanes::distances_portable`] on AVX2 vectors, bit for bit:
    /// no fused multiply-add; `max` returns its second operand (1e-12) for
    /// NaN as `f32::max` does, and the clamp, by comparisons, keeps NaN as
    /// `f32::clamp` does.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[allow(unsafe_code)]
    #[target_feature(enable = "avx2")]
    unsafe fn distances_avx2(&self) -> [f32; 16] {
        use std::arch::x86_64::{
            __m256, _mm256_add_ps, _mm256_blendv_ps, _mm256_cmp_ps, _mm256_div_ps, _mm256_loadu_ps,
            _mm256_max_ps, _mm256_mul_ps, _mm256_set1_ps, _mm256_setzero_ps, _mm256_sqrt_ps,
            _mm256_sub_ps, _CMP_GT_OQ, _CMP_LT_OQ,
        };
        let mut out = [0.0f32; 16];
        for half in 0..2 {
            let at = half * 8;
            // SAFETY: each row holds 16 floats; `at + 8 <= 16`.
            let load =
                |c: &[[f32; 16]; 3], k: usize| unsafe { _mm256_loadu_ps(c[k][at..].as_ptr()) };
            let dot = |x: [__m256; 3], y: [__m256; 3]| {
                _mm256_add_ps(
                    _mm256_add_ps(_mm256_mul_ps(x[0], y[0]), _mm256_mul_ps(x[1], y[1])),
                    _mm256_mul_ps(x[2], y[2]),
                )
            };
            let p: [__m256; 3] = std::array::from_fn(|k| load(&self.p, k));
            let a: [__m256; 3] = std::array::from_fn(|k| load(&self.a, k));
            let b: [__m256; 3] = std::array::from_fn(|k| load(&self.b, k));
            let ab: [__m256; 3] = std::array::from_fn(|k| _mm256_sub_ps(b[k], a[k]));
            let pa: [__m256; 3] = std::array::from_fn(|k| _mm256_sub_ps(p[k], a[k]));
            let den = _mm256_max_ps(dot(ab, ab), _mm256_set1_ps(1e-12));
            let t = _mm256_div_ps(dot(pa, ab), den);
            let (zero, one) = (_mm256_setzero_ps(), _mm256_set1_ps(1.0));
            let t = _mm256_blendv_ps(t, zero, _mm256_cmp_ps::<_CMP_LT_OQ>(t, zero));
            let t = _mm256_blendv_ps(t, one, _mm256_cmp_ps::<_CMP_GT_OQ>(t, one));
            let d: [__m256; 3] = std::array::from_fn(|k| {
                _mm256_sub_ps(p[k], _mm256_add_ps(a[k], _mm256_mul_ps(ab[k], t)))
            });
            let dist = _mm256_sqrt_ps(dot(d, d));
            // SAFETY: `__m256` is eight `f32` lanes, in order.
            let lanes = unsafe { std::mem::transmute::<__m256, [f32; 8]>(dist) };
            out[at..at + 8].copy_from_slice(&lanes);
        }
        out
    }
}

/// The stance term (see the module docs): how far the lower ankle is from
/// ankle height above the ground, beyond [`STANCE_TOLERANCE`], per
/// [`FitnessParams::coverage_scale`], times [`FitnessParams::stance_weight`];
/// 0 when the evidence has no ground.
fn stance_term(params: &FitnessParams, points: &[Vec3], body_height: f32, ev: &Evidence) -> f32 {
    let Some(ground) = ev.ground else {
        return 0.0;
    };
    if params.stance_weight == 0.0 || points.len() < 16 {
        return 0.0;
    }
    let low = ground
        .height(points[Joint::LeftFoot.index()])
        .min(ground.height(points[Joint::RightFoot.index()]));
    let miss = ((low - ANKLE_HEIGHT * body_height).abs() - STANCE_TOLERANCE).max(0.0);
    params.stance_weight * miss / params.coverage_scale
}

/// The [`Segment`]s of `links` for the node loop, into `out`.
#[inline(always)]
fn fill_segments(
    params: &FitnessParams,
    links: &[Link],
    body_height: f32,
    points: &[Vec3],
    out: &mut Segments,
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU reported AVX2, all that the function needs.
        #[allow(unsafe_code)]
        unsafe {
            fill_segments_avx2(params, links, body_height, points, out);
        }
        return;
    }
    fill_segments_portable(params, links, body_height, points, out);
}

/// A link's cylinder radius in the fitness form of `params`.
#[inline(always)]
fn link_radius(params: &FitnessParams, l: &Link, body_height: f32) -> f32 {
    match params.form {
        FitnessForm::Surface => l.kind.radius_ratio() * body_height,
        _ => 0.0,
    }
}

/// [`fill_segments`] one [`Segment::new`] at a time.
fn fill_segments_portable(
    params: &FitnessParams,
    links: &[Link],
    body_height: f32,
    points: &[Vec3],
    out: &mut Segments,
) {
    out.clear();
    for l in links {
        let a = points[l.from];
        let ab = points[l.to] - a;
        let rho = link_radius(params, l, body_height);
        out.push(&Segment::new(a, ab, rho, rho + params.cutoff));
    }
}

/// [`fill_segments_portable`] eight links at a time on AVX2 vectors: the
/// operations of [`Segment::new`] in its order (no fused multiply-add; the
/// vector `min` and `max` pick as glam's comparisons do, and the length's
/// floor as `f32::max` does, NaN included), so the same segments bit for
/// bit.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
#[target_feature(enable = "avx2")]
unsafe fn fill_segments_avx2(
    params: &FitnessParams,
    links: &[Link],
    body_height: f32,
    points: &[Vec3],
    out: &mut Segments,
) {
    use std::arch::x86_64::{
        __m256, _mm256_add_ps, _mm256_blendv_ps, _mm256_castsi256_ps, _mm256_cmpgt_epi32,
        _mm256_div_ps, _mm256_loadu_ps, _mm256_max_ps, _mm256_min_ps, _mm256_mul_ps,
        _mm256_set1_epi32, _mm256_set1_ps, _mm256_setr_epi32, _mm256_storeu_ps, _mm256_sub_ps,
    };
    // As `link_radius`.
    let surface = matches!(params.form, FitnessForm::Surface);
    // The groups are overwritten in place (no copies of whole groups).
    out.groups
        .resize(links.len().div_ceil(8), SegmentGroup::EMPTY);
    out.len = links.len();
    for (chunk, g) in links.chunks(8).zip(out.groups.iter_mut()) {
        let mut a = [[0.0f32; 8]; 3];
        let mut to = [[0.0f32; 8]; 3];
        let mut rho = [0.0f32; 8];
        for (k, l) in chunk.iter().enumerate() {
            let (p, q) = (points[l.from], points[l.to]);
            (a[0][k], a[1][k], a[2][k]) = (p.x, p.y, p.z);
            (to[0][k], to[1][k], to[2][k]) = (q.x, q.y, q.z);
            rho[k] = if surface {
                l.kind.radius_ratio() * body_height
            } else {
                0.0
            };
        }
        // SAFETY (every load and store): each array holds 8 floats.
        let ld = |v: &[f32; 8]| unsafe { _mm256_loadu_ps(v.as_ptr()) };
        // The spare entries (past the chunk) are those of an empty group:
        // each vector is blended with it before it is stored.
        let valid = _mm256_cmpgt_epi32(
            _mm256_set1_epi32(chunk.len() as i32),
            _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
        );
        let valid = _mm256_castsi256_ps(valid);
        let put = |dst: &mut [f32; 8], v: __m256, spare: f32| {
            let v = _mm256_blendv_ps(_mm256_set1_ps(spare), v, valid);
            // SAFETY: `dst` holds 8 floats.
            unsafe { _mm256_storeu_ps(dst.as_mut_ptr(), v) }
        };
        let st = |dst: &mut [f32; 8], v: __m256| put(dst, v, 0.0);
        let av: [__m256; 3] = std::array::from_fn(|k| ld(&a[k]));
        let ab: [__m256; 3] = std::array::from_fn(|k| _mm256_sub_ps(ld(&to[k]), av[k]));
        let rho_v = ld(&rho);
        let reach = _mm256_add_ps(rho_v, _mm256_set1_ps(params.cutoff));
        let len2 = _mm256_add_ps(
            _mm256_add_ps(_mm256_mul_ps(ab[0], ab[0]), _mm256_mul_ps(ab[1], ab[1])),
            _mm256_mul_ps(ab[2], ab[2]),
        );
        st(
            &mut g.inv_len2,
            _mm256_div_ps(
                _mm256_set1_ps(1.0),
                _mm256_max_ps(len2, _mm256_set1_ps(1e-12)),
            ),
        );
        st(&mut g.rho, rho_v);
        st(&mut g.reach2, _mm256_mul_ps(reach, reach));
        let pad = _mm256_add_ps(
            _mm256_mul_ps(reach, _mm256_set1_ps(1.0 + 1e-5)),
            _mm256_set1_ps(1e-6),
        );
        for k in 0..3 {
            let b = _mm256_add_ps(av[k], ab[k]);
            st(&mut g.a[k], av[k]);
            st(&mut g.ab[k], ab[k]);
            let lo = _mm256_sub_ps(_mm256_min_ps(av[k], b), pad);
            put(&mut g.lo[k], lo, f32::INFINITY);
            let hi = _mm256_add_ps(_mm256_max_ps(av[k], b), pad);
            put(&mut g.hi[k], hi, f32::NEG_INFINITY);
        }
    }
}

/// A node outside every cylinder.
const OUTSIDE: f32 = 1.0e9;

/// Writes into `best` each node's distance to the nearest cylinder surface
/// (or axis) among `segs`, min-merged with `init` (the distances to other
/// cylinders) when given; `OUTSIDE` where no cylinder holds it. `best` (and
/// `init`) hold the evidence's stored nodes.
fn nearest_cylinder(segs: &Segments, ev: &Evidence, init: Option<&[f32]>, best: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        #[allow(unsafe_code)]
        // SAFETY: the CPU reported AVX2, all that `nearest_cylinder_avx2`
        // requires; its only other unsafe operations are loads of whole
        // `[f32; 8]` arrays.
        unsafe {
            nearest_cylinder_avx2(segs, ev, init, best);
        }
        return;
    }
    nearest_cylinder_portable(segs, ev, init, best);
}

/// [`nearest_cylinder_portable`] compiled for AVX2: eight nodes per
/// instruction instead of four. Only plain multiplies, adds and square
/// roots (no fused multiply-add), so its results equal the portable
/// build's bit for bit. With eight cylinders or more it also tests each
/// block against a group's eight reach boxes at once (the portable loop
/// tests them one at a time, with a branch each), then visits the
/// cylinders that may touch the block in the same order: the minima, and
/// so the results, are the same. Fewer cylinders (a limb's) are tested one
/// at a time, as the portable loop does, which is faster for them. The
/// hits run [`SegmentGroup::merge_avx2`] on the block's coordinates,
/// loaded once a block.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
#[target_feature(enable = "avx2")]
unsafe fn nearest_cylinder_avx2(
    segs: &Segments,
    ev: &Evidence,
    init: Option<&[f32]>,
    best: &mut [f32],
) {
    use std::arch::x86_64::{
        __m256, _mm256_cmp_ps, _mm256_loadu_ps, _mm256_movemask_ps, _mm256_or_ps, _mm256_set1_ps,
        _mm256_storeu_ps, _CMP_GT_OQ, _CMP_LT_OQ,
    };
    // SAFETY: each array holds 8 floats.
    let load = |a: &[f32; 8]| unsafe { _mm256_loadu_ps(a.as_ptr()) };
    let lanes = |v: &[f32]| -> __m256 {
        debug_assert_eq!(v.len(), BLOCK);
        // SAFETY: the evidence's arrays hold whole blocks of `BLOCK` = 8.
        unsafe { _mm256_loadu_ps(v.as_ptr()) }
    };
    if segs.len() < 8 {
        // A few cylinders (a limb's): each block against each reach box in
        // turn, as the portable loop, the hits on vectors.
        for (k, (b, (((xs, ys), zs), best))) in node_blocks(ev, best).enumerate() {
            let start = block_start(init, k);
            let mut d = load(&start);
            let p = [lanes(xs), lanes(ys), lanes(zs)];
            for i in 0..segs.len() {
                let g = &segs.groups[i / 8];
                if !g.get(i % 8).misses(b) {
                    d = g.merge_avx2(i % 8, p, d);
                }
            }
            // SAFETY: `best` is one block of `BLOCK` = 8 floats.
            unsafe { _mm256_storeu_ps(best.as_mut_ptr(), d) };
        }
        return;
    }
    for (k, (b, (((xs, ys), zs), best))) in node_blocks(ev, best).enumerate() {
        let start = block_start(init, k);
        let mut d = load(&start);
        let (x, y, z) = (lanes(xs), lanes(ys), lanes(zs));
        let (blx, bly, blz) = (
            _mm256_set1_ps(b.lo.x),
            _mm256_set1_ps(b.lo.y),
            _mm256_set1_ps(b.lo.z),
        );
        let (bhx, bhy, bhz) = (
            _mm256_set1_ps(b.hi.x),
            _mm256_set1_ps(b.hi.y),
            _mm256_set1_ps(b.hi.z),
        );
        for g in &segs.groups {
            // As `Segment::misses`, for eight cylinders (the spare entries
            // are empty boxes: always missed).
            let miss = _mm256_or_ps(
                _mm256_or_ps(
                    _mm256_cmp_ps::<_CMP_GT_OQ>(load(&g.lo[0]), bhx),
                    _mm256_cmp_ps::<_CMP_LT_OQ>(load(&g.hi[0]), blx),
                ),
                _mm256_or_ps(
                    _mm256_or_ps(
                        _mm256_cmp_ps::<_CMP_GT_OQ>(load(&g.lo[1]), bhy),
                        _mm256_cmp_ps::<_CMP_LT_OQ>(load(&g.hi[1]), bly),
                    ),
                    _mm256_or_ps(
                        _mm256_cmp_ps::<_CMP_GT_OQ>(load(&g.lo[2]), bhz),
                        _mm256_cmp_ps::<_CMP_LT_OQ>(load(&g.hi[2]), blz),
                    ),
                ),
            );
            let mut hits = !(_mm256_movemask_ps(miss) as u32) & 0xff;
            while hits != 0 {
                let k = hits.trailing_zeros() as usize;
                hits &= hits - 1;
                d = g.merge_avx2(k, [x, y, z], d);
            }
        }
        // SAFETY: `best` is one block of `BLOCK` = 8 floats.
        unsafe { _mm256_storeu_ps(best.as_mut_ptr(), d) };
    }
}

#[inline(always)]
fn nearest_cylinder_portable(
    segs: &Segments,
    ev: &Evidence,
    init: Option<&[f32]>,
    best: &mut [f32],
) {
    for (k, (b, (((xs, ys), zs), best))) in node_blocks(ev, best).enumerate() {
        let mut d = block_start(init, k);
        for s in segs.iter() {
            // A node beyond the reach would score `OUTSIDE`, which the
            // minimum ignores: skipping the block changes nothing.
            if s.misses(b) {
                continue;
            }
            s.merge_into(xs, ys, zs, &mut d);
        }
        best.copy_from_slice(&d);
    }
}

/// The evidence's stored nodes block by block: each block's box, its
/// coordinates and its entries of `best`.
#[allow(clippy::type_complexity)]
#[inline(always)]
fn node_blocks<'a>(
    ev: &'a Evidence,
    best: &'a mut [f32],
) -> impl Iterator<
    Item = (
        &'a Block,
        (((&'a [f32], &'a [f32]), &'a [f32]), &'a mut [f32]),
    ),
> {
    let lanes = ev
        .xs
        .chunks_exact(BLOCK)
        .zip(ev.ys.chunks_exact(BLOCK))
        .zip(ev.zs.chunks_exact(BLOCK))
        .zip(best.chunks_exact_mut(BLOCK));
    ev.blocks.iter().zip(lanes)
}

/// Block `k`'s distances to start the minimum from: `init`'s, else
/// `OUTSIDE`.
#[inline(always)]
fn block_start(init: Option<&[f32]>, k: usize) -> [f32; BLOCK] {
    let mut d = [OUTSIDE; BLOCK];
    if let Some(from) = init.and_then(|v| v.get(k * BLOCK..(k + 1) * BLOCK)) {
        d.copy_from_slice(from);
    }
    d
}

/// Eq. 22 over per-node distances (`best`, the evidence's stored nodes),
/// divided by the total weight (so that the value does not depend on the
/// node count).
///
/// Summed in the stored order, one accumulator per lane of a block (eight
/// independent chains of additions, not one whose latency bounds the loop),
/// then the accumulators in a fixed tree; the padding that fills the last
/// block weighs 0 and adds exactly 0. The stored order depends only on the
/// nodes given, so the cost does too.
#[inline]
fn score_nodes(params: &FitnessParams, best: &[f32], ev: &Evidence) -> f32 {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU reported AVX2, all that `score_nodes_avx2` needs.
        #[allow(unsafe_code)]
        return unsafe { score_nodes_avx2(params, best, ev) };
    }
    score_nodes_portable(params, best, ev)
}

/// [`score_nodes_portable`] on AVX2 vectors, one per block: the same
/// operations in the same order (no fused multiply-add; `min` and `max`
/// pick as its comparisons do for numbers, and no distance is NaN), so the
/// same value bit for bit.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
#[target_feature(enable = "avx2")]
unsafe fn score_nodes_avx2(params: &FitnessParams, best: &[f32], ev: &Evidence) -> f32 {
    use std::arch::x86_64::{
        __m256, _mm256_add_ps, _mm256_blendv_ps, _mm256_cmp_ps, _mm256_loadu_ps, _mm256_max_ps,
        _mm256_min_ps, _mm256_mul_ps, _mm256_set1_ps, _mm256_setzero_ps, _mm256_sub_ps, _CMP_LT_OQ,
    };
    let inv_two_sigma2 = _mm256_set1_ps(1.0 / (2.0 * params.sigma * params.sigma));
    let tau = _mm256_set1_ps(params.tau);
    let (one, zero) = (_mm256_set1_ps(1.0), _mm256_setzero_ps());
    let (cap, step, outside) = (
        _mm256_set1_ps(200.0),
        _mm256_set1_ps(1.0 / 256.0),
        _mm256_set1_ps(OUTSIDE),
    );
    let mut acc = zero;
    for (e, w) in best
        .chunks_exact(BLOCK)
        .zip(ev.block_weights.chunks_exact(BLOCK))
    {
        // SAFETY: both chunks hold `BLOCK` = 8 floats.
        let (e, w) = unsafe { (_mm256_loadu_ps(e.as_ptr()), _mm256_loadu_ps(w.as_ptr())) };
        let x = _mm256_min_ps(_mm256_mul_ps(_mm256_mul_ps(e, e), inv_two_sigma2), cap);
        let mut y = _mm256_max_ps(_mm256_sub_ps(one, _mm256_mul_ps(x, step)), zero);
        for _ in 0..8 {
            y = _mm256_mul_ps(y, y);
        }
        let inside = _mm256_sub_ps(one, y);
        let d = _mm256_blendv_ps(tau, inside, _mm256_cmp_ps::<_CMP_LT_OQ>(e, outside));
        acc = _mm256_add_ps(acc, _mm256_mul_ps(w, d));
    }
    // SAFETY: `__m256` is eight `f32` lanes, in order.
    let acc = unsafe { std::mem::transmute::<__m256, [f32; BLOCK]>(acc) };
    let sum = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
    sum / ev.weight_sum
}

#[inline(always)]
fn score_nodes_portable(params: &FitnessParams, best: &[f32], ev: &Evidence) -> f32 {
    let inv_two_sigma2 = 1.0 / (2.0 * params.sigma * params.sigma);
    let tau = params.tau;
    let mut acc = [0.0f32; BLOCK];
    for (e, w) in best
        .chunks_exact(BLOCK)
        .zip(ev.block_weights.chunks_exact(BLOCK))
    {
        for i in 0..BLOCK {
            // Both sides computed, then one chosen: a loop without branches
            // (`OUTSIDE` squared stays finite in `f32`).
            let inside = 1.0 - exp_neg_ordered(e[i] * e[i] * inv_two_sigma2);
            let d = if e[i] < OUTSIDE { inside } else { tau };
            acc[i] += w[i] * d;
        }
    }
    let sum = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
    sum / ev.weight_sum
}

/// The mean weighted node score of a pose (eqs. 22–23).
fn data_term(
    params: &FitnessParams,
    links: &[Link],
    body_height: f32,
    points: &[Vec3],
    ev: &Evidence,
    scratch: &mut Scratch,
) -> f32 {
    let n = ev.node_count();
    if n == 0 {
        return 0.0;
    }
    fill_segments(params, links, body_height, points, &mut scratch.segments);
    scratch.best.resize(ev.stored_len(), OUTSIDE);
    nearest_cylinder(&scratch.segments, ev, None, &mut scratch.best);
    score_nodes(params, &scratch.best, ev)
}

/// The part of a pose's cost that a search over a few links leaves fixed:
/// the per-node distances to the other links and their coverage penalty.
/// With it, [`cost_partial`] evaluates only the moving links (a limb's
/// search then costs a fraction of a full evaluation).
#[derive(Debug, Clone, Default)]
pub struct PartialBase {
    moving: Vec<Link>,
    best: Vec<f32>,
    coverage_sum: f32,
    coverage_count: usize,
}

impl PartialBase {
    /// The fixed part of `points`' cost when only the links listed in
    /// `moving` (indices into [`BodyModel::links`]) change.
    #[must_use]
    pub fn new(
        params: &FitnessParams,
        body: &BodyModel,
        body_height: f32,
        points: &[Vec3],
        ev: &Evidence,
        moving: &[usize],
    ) -> Self {
        let fixed: Vec<Link> = body
            .links()
            .iter()
            .enumerate()
            .filter(|(k, _)| !moving.contains(k))
            .map(|(_, l)| *l)
            .collect();
        let moving: Vec<Link> = moving
            .iter()
            .filter_map(|&k| body.links().get(k).copied())
            .collect();
        let mut segs = Segments::default();
        fill_segments(params, &fixed, body_height, points, &mut segs);
        let mut best = vec![OUTSIDE; ev.stored_len()];
        nearest_cylinder(&segs, ev, None, &mut best);
        let (coverage_sum, coverage_count) =
            coverage_sums(params, fixed.iter(), body_height, points, ev, |_| false);
        PartialBase {
            moving,
            best,
            coverage_sum,
            coverage_count,
        }
    }
}

/// The cost of a pose that differs from the [`PartialBase`]'s only in its
/// moving links; equal to [`cost`] (within rounding) for the
/// [`FitnessForm::Axis`] and [`FitnessForm::Surface`] forms.
#[must_use]
pub fn cost_partial(
    params: &FitnessParams,
    body_height: f32,
    points: &[Vec3],
    ev: &Evidence,
    scratch: &mut Scratch,
    base: &PartialBase,
) -> f32 {
    cost_partial_below(
        params,
        body_height,
        points,
        ev,
        scratch,
        base,
        Abandon::NEVER,
    )
}

/// [`cost_partial`] with early abandoning, as [`cost_below`] is [`cost`].
pub(crate) fn cost_partial_below(
    params: &FitnessParams,
    body_height: f32,
    points: &[Vec3],
    ev: &Evidence,
    scratch: &mut Scratch,
    base: &PartialBase,
    stop: Abandon,
) -> f32 {
    let (collision, stance) = match cheap_terms(params, points, body_height, ev, stop) {
        Ok(terms) => terms,
        Err(lb) => return lb,
    };
    let data = if ev.node_count() == 0 {
        0.0
    } else {
        fill_segments(
            params,
            &base.moving,
            body_height,
            points,
            &mut scratch.segments,
        );
        debug_assert_eq!(base.best.len(), ev.stored_len(), "base from other evidence");
        scratch.best.resize(ev.stored_len(), OUTSIDE);
        nearest_cylinder(&scratch.segments, ev, Some(&base.best), &mut scratch.best);
        score_nodes(params, &scratch.best, ev)
    };
    let node_part = data + collision + stance;
    let fixed = (base.coverage_sum, base.coverage_count);
    let (moving, n) = (base.moving.iter(), base.moving.len());
    with_coverage(
        params,
        moving,
        n,
        body_height,
        points,
        ev,
        stop,
        node_part,
        fixed,
    )
}

/// The collision and stance terms of `points`, or, when they alone (the
/// node term and the coverage at 0) reach `stop`'s limit, that lower bound.
fn cheap_terms(
    params: &FitnessParams,
    points: &[Vec3],
    body_height: f32,
    ev: &Evidence,
    stop: Abandon,
) -> Result<(f32, f32), f32> {
    let collision = collision_term(params, points, body_height);
    let stance = stance_term(params, points, body_height, ev);
    // (0 + collision) + stance: the total with the node term at 0.
    let lb = stop.prior + (collision + stance);
    if stop.reached(lb) {
        Err(lb)
    } else {
        Ok((collision, stance))
    }
}

/// `stop.prior + (node_part + coverage_weight * coverage)`, the coverage
/// the mean penalty of the samples along `links` (`n_links` of them)
/// together with `fixed` (a sum and a count of samples already scored), or
/// the partial total once it reaches `stop`'s limit (see [`cost_below`]).
fn with_coverage<'a>(
    params: &FitnessParams,
    links: impl Iterator<Item = &'a Link>,
    n_links: usize,
    body_height: f32,
    points: &[Vec3],
    ev: &Evidence,
    stop: Abandon,
    node_part: f32,
    fixed: (f32, usize),
) -> f32 {
    if params.coverage_weight == 0.0 {
        return stop.prior + node_part;
    }
    let count = fixed.1 + n_links * params.samples_per_link;
    let total = |sum: f32| {
        let coverage = if count == 0 {
            0.0
        } else {
            (fixed.0 + sum) / count as f32
        };
        stop.prior + (node_part + params.coverage_weight * coverage)
    };
    // The node term with the fixed links' coverage alone may be enough.
    if stop.reached(total(0.0)) {
        return total(0.0);
    }
    let (sum, _) = coverage_sums(params, links, body_height, points, ev, |sum| {
        stop.reached(total(sum))
    });
    total(sum)
}

/// Eq. 23 as printed: nearest joint, similarity.
fn literal_term(params: &FitnessParams, points: &[Vec3], ev: &Evidence) -> f32 {
    let inv_two_sigma2 = 1.0 / (2.0 * params.sigma * params.sigma);
    let k2 = params.cutoff * params.cutoff;
    let mut sum = 0.0f32;
    for (i, &k) in ev.pos.iter().enumerate() {
        let g = ev.node(i);
        let r2 = points[..16]
            .iter()
            .map(|j| (g - *j).length_squared())
            .fold(f32::INFINITY, f32::min);
        let d = if r2 <= k2 {
            exp_neg(r2 * inv_two_sigma2)
        } else {
            params.tau
        };
        sum += ev.block_weights[k as usize] * d;
    }
    sum / ev.weight_sum
}

/// Sum and count of the coverage penalties of samples along `links`, in
/// that order (the coverage term of ERRATA 16 is their mean). After each
/// batch of samples, `stop` sees the running sum; when it returns true the
/// sum so far is returned, with the count of the links' samples begun.
#[inline(always)]
fn coverage_sums<'a>(
    params: &FitnessParams,
    links: impl Iterator<Item = &'a Link>,
    body_height: f32,
    points: &[Vec3],
    ev: &Evidence,
    stop: impl FnMut(f32) -> bool,
) -> (f32, usize) {
    #[cfg(target_arch = "x86_64")]
    if params.samples_per_link <= LANES
        && ev.silhouette.vector_readable()
        && std::arch::is_x86_feature_detected!("avx2")
    {
        // SAFETY: the CPU reported AVX2, the grid is readable by vectors
        // and a link's samples fit one vector (all checked just above).
        #[allow(unsafe_code)]
        return unsafe { coverage_sums_avx2(params, links, body_height, points, ev, stop) };
    }
    coverage_sums_portable(params, links, body_height, points, ev, stop)
}

/// [`coverage_sums_portable`] with each link's samples placed by one AVX2
/// vector operation per coordinate (`a + ab t` as glam computes it, no
/// fused multiply-add) into a staging area twice a batch long, and each
/// full batch scored by [`Silhouette::penalty_sum_avx2`]: the same samples
/// in the same batches, so the same sums bit for bit.
///
/// # Safety
/// The CPU must support AVX2, `ev`'s silhouette must be
/// [readable by vectors](Silhouette::vector_readable) and
/// `params.samples_per_link` at most [`LANES`].
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
#[target_feature(enable = "avx2")]
unsafe fn coverage_sums_avx2<'a>(
    params: &FitnessParams,
    links: impl Iterator<Item = &'a Link>,
    body_height: f32,
    points: &[Vec3],
    ev: &Evidence,
    mut stop: impl FnMut(f32) -> bool,
) -> (f32, usize) {
    use std::arch::x86_64::{
        _mm256_add_ps, _mm256_loadu_ps, _mm256_mul_ps, _mm256_set1_ps, _mm256_storeu_ps,
    };
    let s = params.samples_per_link;
    let inv_scale = 1.0 / params.coverage_scale;
    let mut places = [0.0f32; LANES];
    for (k, t) in places.iter_mut().enumerate().take(s) {
        *t = (k as f32 + 0.5) / s as f32;
    }
    // SAFETY: `places` holds 8 floats.
    let t = unsafe { _mm256_loadu_ps(places.as_ptr()) };
    // Two batches long: a link's samples (at most a batch) start below one.
    let mut x = [0.0f32; 2 * LANES];
    let mut y = [0.0f32; 2 * LANES];
    let mut z = [0.0f32; 2 * LANES];
    let mut rho = [0.0f32; 2 * LANES];
    let (mut sum, mut count, mut n) = (0.0f32, 0, 0);
    // The first `k` of the staged batch's samples, scored.
    let score = |x: &[f32], y: &[f32], z: &[f32], rho: &[f32], k: usize| {
        let mut lanes = SampleLanes::default();
        lanes.x.copy_from_slice(&x[..LANES]);
        lanes.y.copy_from_slice(&y[..LANES]);
        lanes.z.copy_from_slice(&z[..LANES]);
        lanes.rho.copy_from_slice(&rho[..LANES]);
        // SAFETY: as this function's own contract.
        unsafe { ev.silhouette.penalty_sum_avx2(&lanes, k, inv_scale) }
    };
    for l in links {
        count += s;
        let a = points[l.from];
        let ab = points[l.to] - a;
        let r = l.kind.radius_ratio() * body_height;
        let place =
            |c: f32, d: f32| _mm256_add_ps(_mm256_set1_ps(c), _mm256_mul_ps(_mm256_set1_ps(d), t));
        // SAFETY: `n < LANES`, so the 8 floats from `n` lie in each array.
        unsafe {
            _mm256_storeu_ps(x[n..].as_mut_ptr(), place(a.x, ab.x));
            _mm256_storeu_ps(y[n..].as_mut_ptr(), place(a.y, ab.y));
            _mm256_storeu_ps(z[n..].as_mut_ptr(), place(a.z, ab.z));
            _mm256_storeu_ps(rho[n..].as_mut_ptr(), _mm256_set1_ps(r));
        }
        n += s;
        if n >= LANES {
            sum += score(&x, &y, &z, &rho, LANES);
            n -= LANES;
            x.copy_within(LANES.., 0);
            y.copy_within(LANES.., 0);
            z.copy_within(LANES.., 0);
            rho.copy_within(LANES.., 0);
            if stop(sum) {
                return (sum, count);
            }
        }
    }
    if n > 0 {
        sum += score(&x, &y, &z, &rho, n);
    }
    (sum, count)
}

/// [`coverage_sums`] one sample at a time.
#[inline(always)]
fn coverage_sums_portable<'a>(
    params: &FitnessParams,
    links: impl Iterator<Item = &'a Link>,
    body_height: f32,
    points: &[Vec3],
    ev: &Evidence,
    mut stop: impl FnMut(f32) -> bool,
) -> (f32, usize) {
    let s = params.samples_per_link;
    let mut count = 0;
    let inv_scale = 1.0 / params.coverage_scale;
    let mut sum = 0.0f32;
    let mut lanes = SampleLanes::default();
    let mut n = 0;
    // The samples' places along a link, once (a valid `samples_per_link`
    // is at most 16; unvalidated larger counts get theirs one at a time).
    let place = |k: usize| (k as f32 + 0.5) / s as f32;
    let mut places = [0.0f32; 16];
    for (k, t) in places.iter_mut().enumerate() {
        *t = place(k);
    }
    for l in links {
        count += s;
        let a = points[l.from];
        let ab = points[l.to] - a;
        let rho = l.kind.radius_ratio() * body_height;
        for k in 0..s {
            let t = places.get(k).copied().unwrap_or_else(|| place(k));
            let p = a + ab * t;
            (lanes.x[n], lanes.y[n], lanes.z[n], lanes.rho[n]) = (p.x, p.y, p.z, rho);
            n += 1;
            if n == LANES {
                sum += ev.silhouette.penalty_sum(&lanes, n, inv_scale);
                n = 0;
                if stop(sum) {
                    return (sum, count);
                }
            }
        }
    }
    if n > 0 {
        sum += ev.silhouette.penalty_sum(&lanes, n, inv_scale);
    }
    (sum, count)
}

/// Per-link support of a pose: the share of nodes whose nearest link it is
/// and their mean score (lower is better).
#[derive(Debug, Clone, PartialEq)]
pub struct LinkSupport {
    /// Number of nodes whose nearest cylinder is the link.
    pub nodes: Vec<usize>,
    /// Mean coverage penalty of the link's samples (metres;
    /// [`FitnessParams::samples_per_link`] of them).
    pub coverage: Vec<f32>,
}

/// Computes [`LinkSupport`] for a pose (used for per-joint confidence).
#[must_use]
pub fn link_support(
    params: &FitnessParams,
    body: &BodyModel,
    body_height: f32,
    points: &[Vec3],
    ev: &Evidence,
) -> LinkSupport {
    let surface = FitnessParams {
        form: FitnessForm::Surface,
        ..*params
    };
    let mut segs = Segments::default();
    fill_segments(&surface, body.links(), body_height, points, &mut segs);
    let mut nodes = vec![0usize; body.links().len()];
    for i in 0..ev.node_count() {
        let g = ev.at(i);
        let mut best = (OUTSIDE, usize::MAX);
        for (k, seg) in segs.iter().enumerate() {
            let e = seg.score_distance(g);
            if e < best.0 {
                best = (e, k);
            }
        }
        if let Some(c) = nodes.get_mut(best.1) {
            *c += 1;
        }
    }
    let coverage = body
        .links()
        .iter()
        .map(|l| {
            let rho = l.kind.radius_ratio() * body_height;
            let (a, b) = (points[l.from], points[l.to]);
            let n = params.samples_per_link.max(1);
            (0..n)
                .map(|k| {
                    ev.silhouette
                        .penalty(a + (b - a) * ((k as f32 + 0.5) / n as f32), rho)
                })
                .sum::<f32>()
                / n as f32
        })
        .collect();
    LinkSupport { nodes, coverage }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_exp_is_close() {
        for i in 0..200 {
            let x = i as f32 * 0.05;
            assert!((exp_neg(x) - (-x).exp()).abs() < 1.2e-3, "x = {x}");
        }
        assert_eq!(exp_neg(0.0), 1.0);
        assert!(exp_neg(1000.0) >= 0.0);
    }

    fn one_link_evidence(nodes: &[Vec3]) -> Evidence {
        Evidence::new(nodes, &vec![2; nodes.len()], NodeWeighting::Uniform, None).unwrap()
    }

    fn one_link_cost(form: FitnessForm, node: Vec3) -> f32 {
        use crate::body::LinkKind;
        let params = FitnessParams {
            form,
            coverage_weight: 0.0,
            ..FitnessParams::default()
        };
        let links = [Link {
            from: 0,
            to: 1,
            kind: LinkKind::UpperArm,
        }];
        // body height chosen so that the upper arm's radius is 0.05 m
        let height = 0.05 / LinkKind::UpperArm.radius_ratio();
        let points = [Vec3::ZERO, Vec3::X];
        let mut scratch = Scratch::default();
        data_term(
            &params,
            &links,
            height,
            &points,
            &one_link_evidence(&[node]),
            &mut scratch,
        )
    }

    #[test]
    fn node_inside_and_outside_a_cylinder_match_hand_values() {
        // sigma 0.04, K 0.12, tau 1.5; node 0.08 m from the axis of a link of radius 0.05
        let inside = Vec3::new(0.5, 0.08, 0.0);
        let surface = 1.0 - (-(0.03f32 * 0.03) / (2.0 * 0.04 * 0.04)).exp(); // 0.2452
        let axis = 1.0 - (-(0.08f32 * 0.08) / (2.0 * 0.04 * 0.04)).exp(); // 0.8647
        assert!((one_link_cost(FitnessForm::Surface, inside) - surface).abs() < 2e-3);
        assert!((one_link_cost(FitnessForm::Axis, inside) - axis).abs() < 2e-3);
        // beyond the end of the segment the distance is to the end point
        let beyond = Vec3::new(1.1, 0.0, 0.0);
        let e = 0.1f32 - 0.05;
        assert!(
            (one_link_cost(FitnessForm::Surface, beyond) - (1.0 - (-(e * e) / 0.0032).exp())).abs()
                < 2e-3
        );
        // outside the cylinder (0.5 m > 0.05 + 0.12): tau
        let far = Vec3::new(0.5, 0.5, 0.0);
        assert_eq!(one_link_cost(FitnessForm::Surface, far), 1.5);
        assert_eq!(one_link_cost(FitnessForm::Axis, far), 1.5);
    }

    #[test]
    fn nodes_are_stored_in_bounded_blocks_and_found_in_input_order() {
        let mut next = unit_stream(7);
        let nodes: Vec<Vec3> = (0..77)
            .map(|_| Vec3::new(next(), next() * 2.0, 3.0 + next()))
            .collect();
        let degrees: Vec<usize> = (0..nodes.len()).map(|i| 1 + i % 4).collect();
        let ev = Evidence::new(&nodes, &degrees, NodeWeighting::Degree, None).unwrap();
        for (i, p) in nodes.iter().enumerate() {
            assert_eq!(ev.node(i), *p);
            assert_eq!(ev.weights()[ev.pos[i] as usize], degrees[i] as f32);
        }
        // one box per block of BLOCK stored nodes, bounding its nodes; the
        // padding that fills the last block lies outside every box
        assert_eq!(ev.blocks.len(), nodes.len().div_ceil(BLOCK));
        assert_eq!(ev.stored_len(), ev.blocks.len() * BLOCK);
        for k in 0..ev.stored_len() {
            let b = ev.blocks[k / BLOCK];
            let g = ev.at(k);
            let inside = g.cmpge(b.lo).all() && g.cmple(b.hi).all();
            assert_eq!(inside, k < nodes.len(), "stored node {k}");
        }
        // the boxes are a k-d tree's disjoint leaves: together no larger
        // than the cloud's box (eight random nodes span about half of it)
        let volume = |lo: Vec3, hi: Vec3| (hi - lo).max(Vec3::ZERO).element_product();
        let total: f32 = ev.blocks.iter().map(|b| volume(b.lo, b.hi)).sum();
        assert!(total <= volume(Vec3::new(0.0, 0.0, 3.0), Vec3::new(1.0, 2.0, 4.0)));
    }

    #[test]
    fn weights_follow_the_degree() {
        let nodes = [Vec3::ZERO, Vec3::X];
        let deg = Evidence::new(&nodes, &[1, 3], NodeWeighting::Degree, None).unwrap();
        let inv = Evidence::new(&nodes, &[1, 4], NodeWeighting::InverseDegree, None).unwrap();
        assert_eq!(deg.weights(), [1.0, 3.0]);
        assert_eq!(inv.weights(), [1.0, 0.25]);
        assert!(Evidence::new(&nodes, &[1], NodeWeighting::Degree, None).is_err());
        assert!(Evidence::new(&[Vec3::NAN], &[1], NodeWeighting::Degree, None).is_err());
    }

    #[test]
    fn every_build_of_the_node_loop_agrees_bit_for_bit() {
        // 203 nodes (not a multiple of the block) around 3 to 40 segments
        // (a limb, the body's 24, and more), one of them non-finite (a NaN
        // pose) in the larger sets.
        let mut unit = unit_stream(12345);
        let mut next = || unit() - 0.5;
        let nodes: Vec<Vec3> = (0..203)
            .map(|_| Vec3::new(next(), next() * 2.0, 3.0 + next()))
            .collect();
        let ev =
            Evidence::new(&nodes, &vec![2; nodes.len()], NodeWeighting::Uniform, None).unwrap();
        for count in [3, 9, 24, 40] {
            let mut segs: Vec<Segment> = (0..count)
                .map(|_| {
                    let a = Vec3::new(next(), next() * 2.0, 3.0 + next());
                    let ab = Vec3::new(next(), next(), next()) * 0.6;
                    let rho = 0.03 + 0.05 * (next() + 0.5);
                    Segment::new(a, ab, rho, rho + 0.12)
                })
                .collect();
            if count > 3 {
                segs[5] = Segment::new(Vec3::NAN, Vec3::X, 0.05, 0.17);
            }
            let segs = {
                let mut grouped = Segments::default();
                segs.iter().for_each(|s| grouped.push(s));
                grouped
            };
            let mut dispatched = vec![OUTSIDE; ev.stored_len()];
            nearest_cylinder(&segs, &ev, None, &mut dispatched);
            let mut portable = vec![OUTSIDE; ev.stored_len()];
            nearest_cylinder_portable(&segs, &ev, None, &mut portable);
            // every node against every segment, no blocks skipped
            let scalar: Vec<f32> = (0..nodes.len())
                .map(|k| {
                    let g = ev.at(k);
                    segs.iter()
                        .map(|s| s.score_distance(g))
                        .fold(OUTSIDE, |m, e| if e < m { e } else { m })
                })
                .collect();
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&dispatched), bits(&portable), "{count} segments");
            let n = nodes.len();
            assert_eq!(bits(&portable[..n]), bits(&scalar), "{count} segments");
            // the padding that fills the last block is out of every reach
            assert!(portable[n..].iter().all(|&d| d == OUTSIDE));
            assert!(portable.iter().any(|&d| d < OUTSIDE), "some node inside");
            assert!(portable[..n].contains(&OUTSIDE), "some node outside");
        }
    }

    /// A linear congruential stream of numbers in 0..1 from `seed`.
    fn unit_stream(seed: u32) -> impl FnMut() -> f32 {
        let mut state = seed;
        move || {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (state >> 8) as f32 / (1u32 << 24) as f32
        }
    }

    #[test]
    fn every_build_of_the_node_scores_agrees_bit_for_bit() {
        // 203 nodes of mixed degrees: the last block is padded.
        let mut next = unit_stream(777);
        let nodes: Vec<Vec3> = (0..203)
            .map(|_| Vec3::new(next(), next() * 2.0, 3.0 + next()))
            .collect();
        let degrees: Vec<usize> = (0..203).map(|i| 1 + i % 5).collect();
        let ev = Evidence::new(&nodes, &degrees, NodeWeighting::InverseDegree, None).unwrap();
        let params = FitnessParams::default();
        let best: Vec<f32> = (0..ev.stored_len())
            .map(|k| match k % 4 {
                _ if k >= nodes.len() => OUTSIDE,
                0 => OUTSIDE,
                1 => 0.0,
                _ => next() * 0.15,
            })
            .collect();
        let fast = score_nodes(&params, &best, &ev);
        let portable = score_nodes_portable(&params, &best, &ev);
        assert_eq!(fast.to_bits(), portable.to_bits());
        // eq. 22 in f64, node by node in input order
        let two_sigma2 = 2.0 * f64::from(params.sigma).powi(2);
        let mut sum = 0.0f64;
        let mut weight = 0.0f64;
        for i in 0..nodes.len() {
            let k = ev.pos[i] as usize;
            let e = f64::from(best[k]);
            let d = if best[k] < OUTSIDE {
                1.0 - (-e * e / two_sigma2).exp()
            } else {
                f64::from(params.tau)
            };
            let w = 1.0 / degrees[i] as f64;
            sum += w * d;
            weight += w;
        }
        // exp_neg's error is below 1.1e-3
        assert!(
            (f64::from(portable) - sum / weight).abs() < 2e-3,
            "{portable}"
        );
    }

    #[test]
    fn every_build_of_the_segments_agrees_bit_for_bit() {
        use rand::{Rng, SeedableRng};
        let body = BodyModel::new(Vec3::NEG_Y);
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(5);
        let n_points = body.point_count();
        for round in 0..50 {
            let mut points: Vec<Vec3> = (0..n_points)
                .map(|_| {
                    Vec3::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(2.0..4.0),
                    )
                })
                .collect();
            // Now and then a link of length 0, or a NaN point.
            match round % 5 {
                0 => points[body.links()[0].from] = points[body.links()[0].to],
                1 => points[7] = Vec3::NAN,
                _ => {}
            }
            for form in [FitnessForm::Surface, FitnessForm::Axis] {
                let params = FitnessParams {
                    form,
                    ..FitnessParams::default()
                };
                // the whole body (three groups), and a limb's three links
                for links in [body.links(), &body.links()[..3]] {
                    let (mut fast, mut portable) = (Segments::default(), Segments::default());
                    fill_segments(&params, links, 1.7, &points, &mut fast);
                    fill_segments_portable(&params, links, 1.7, &points, &mut portable);
                    assert_eq!(fast.len(), links.len());
                    assert_eq!(fast.groups.len(), portable.groups.len());
                    let bits = |g: &SegmentGroup| {
                        let mut v: Vec<u32> = Vec::new();
                        for c in [g.a, g.ab, g.lo, g.hi] {
                            v.extend(c.iter().flatten().map(|x| x.to_bits()));
                        }
                        for c in [g.inv_len2, g.rho, g.reach2] {
                            v.extend(c.iter().map(|x| x.to_bits()));
                        }
                        v
                    };
                    for (f, p) in fast.groups.iter().zip(&portable.groups) {
                        assert_eq!(bits(f), bits(p), "round {round}");
                    }
                }
            }
        }
    }

    #[test]
    fn every_build_of_the_coverage_sums_agrees_bit_for_bit() {
        use rand::{Rng, SeedableRng};
        let (k, sil) = block_silhouette(12..31, 4..27);
        let ev = Evidence::new(
            &[Vec3::new(0.0, 0.0, 2.0)],
            &[1],
            NodeWeighting::Uniform,
            Some(sil),
        )
        .unwrap();
        let body = BodyModel::new(Vec3::NEG_Y);
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(21);
        for round in 0..60 {
            // Points over the image and beyond it, now and then behind the
            // camera or NaN.
            let points: Vec<Vec3> = (0..body.point_count())
                .map(|i| match (round + i) % 23 {
                    0 => Vec3::NAN,
                    1 => Vec3::new(0.0, 0.0, -1.0),
                    _ => k.back_project(
                        rng.random_range(-10.0..50.0),
                        rng.random_range(-10.0..40.0),
                        rng.random_range(1.5..2.5),
                    ),
                })
                .collect();
            for samples in [1, 3, 5, 8, 9] {
                let params = FitnessParams {
                    samples_per_link: samples,
                    ..FitnessParams::default()
                };
                // never stopping, and stopping once the sum passes a limit
                for limit in [f32::INFINITY, 2.0, 20.0] {
                    let run = |portable: bool| {
                        let stop = |sum: f32| sum >= limit;
                        let links = body.links().iter();
                        if portable {
                            coverage_sums_portable(&params, links, 1.7, &points, &ev, stop)
                        } else {
                            coverage_sums(&params, links, 1.7, &points, &ev, stop)
                        }
                    };
                    let (fast, portable) = (run(false), run(true));
                    assert_eq!(fast.0.to_bits(), portable.0.to_bits(), "round {round}");
                    assert_eq!(fast.1, portable.1, "round {round}");
                }
            }
        }
    }

    fn standing_points() -> Vec<Vec3> {
        let mut p = vec![Vec3::ZERO; 24];
        let mut set = |j: Joint, x: f32, y: f32| p[j.index()] = Vec3::new(x, y, 3.0);
        set(Joint::CenterShoulder, 0.0, 1.4);
        set(Joint::CenterTorso, 0.0, 1.15);
        set(Joint::CenterHip, 0.0, 0.9);
        set(Joint::Head, 0.0, 1.62);
        for (side, sh, el, ha, hi, kn, ft) in [
            (
                1.0,
                Joint::LeftShoulder,
                Joint::LeftElbow,
                Joint::LeftHand,
                Joint::LeftHip,
                Joint::LeftKnee,
                Joint::LeftFoot,
            ),
            (
                -1.0,
                Joint::RightShoulder,
                Joint::RightElbow,
                Joint::RightHand,
                Joint::RightHip,
                Joint::RightKnee,
                Joint::RightFoot,
            ),
        ] {
            set(sh, 0.18 * side, 1.4);
            set(el, 0.2 * side, 1.1);
            set(ha, 0.2 * side, 0.85);
            set(hi, 0.095 * side, 0.9);
            set(kn, 0.1 * side, 0.48);
            set(ft, 0.1 * side, 0.07);
        }
        p
    }

    #[test]
    fn collision_term_counts_limbs_inside_the_body() {
        let params = FitnessParams::default();
        let upright = standing_points();
        assert_eq!(collision_term(&params, &upright, 1.7), 0.0);
        // The left forearm folded into the belly.
        let mut arm = upright.clone();
        arm[Joint::LeftHand.index()] = Vec3::new(-0.05, 1.0, 3.0);
        let arm_cost = collision_term(&params, &arm, 1.7);
        assert!(arm_cost > 0.0);
        // The left leg swung across through the right one.
        let mut legs = upright.clone();
        legs[Joint::LeftKnee.index()] = Vec3::new(-0.1, 0.48, 3.0);
        legs[Joint::LeftFoot.index()] = Vec3::new(-0.12, 0.07, 3.0);
        assert!(collision_term(&params, &legs, 1.7) > 0.0);
        // Deeper inside costs more; the weight scales it; 0 turns it off.
        let mut deeper = arm.clone();
        deeper[Joint::LeftElbow.index()] = Vec3::new(0.05, 1.1, 3.0);
        assert!(collision_term(&params, &deeper, 1.7) > arm_cost);
        let double = FitnessParams {
            collision_weight: 0.2,
            ..params
        };
        assert!((collision_term(&double, &arm, 1.7) - 2.0 * arm_cost).abs() < 1e-6);
        let off = FitnessParams {
            collision_weight: 0.0,
            ..params
        };
        assert_eq!(collision_term(&off, &deeper, 1.7), 0.0);
        assert!(FitnessParams {
            collision_weight: -1.0,
            ..params
        }
        .validate()
        .is_err());
    }

    #[test]
    fn every_build_of_the_collision_distances_agrees_bit_for_bit() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(11);
        let v = |r: &mut rand_pcg::Pcg64Mcg| {
            Vec3::new(
                r.random_range(-1.0..1.0),
                r.random_range(-1.0..1.0),
                r.random_range(2.0..4.0),
            )
        };
        for round in 0..100 {
            let mut q = CollisionLanes::default();
            for lane in 0..16 {
                let (p, a) = (v(&mut rng), v(&mut rng));
                // Now and then a segment of length 0, or a NaN point.
                let b = match (round + lane) % 9 {
                    0 => a,
                    1 => Vec3::NAN,
                    _ => v(&mut rng),
                };
                q.set(lane, p, a, b);
            }
            let bits = |d: [f32; 16]| d.map(f32::to_bits);
            assert_eq!(
                bits(q.distances()),
                bits(q.distances_portable()),
                "round {round}"
            );
        }
        // the hand-checked case: (1, 1, 0) from the segment (0, 0, 0)-(2, 0, 0)
        let mut q = CollisionLanes::default();
        q.set(
            0,
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::ZERO,
            Vec3::new(2.0, 0.0, 0.0),
        );
        assert_eq!(q.distances()[0], 1.0);
    }

    #[test]
    fn stance_term_holds_the_lower_ankle_at_ankle_height() {
        let params = FitnessParams::default();
        let floor = Plane::from_point_normal(Vec3::ZERO, Vec3::Y).unwrap();
        let ev = one_link_evidence(&[Vec3::ZERO]);
        let on = ev.clone().with_ground(floor);
        let upright = standing_points();
        // Both ankles 7 cm up, ankle height 0.039 * 1.7 = 6.6 cm: no cost.
        assert_eq!(stance_term(&params, &upright, 1.7, &on), 0.0);
        // One foot lifted (a step): the other still stands.
        let mut step = upright.clone();
        step[Joint::LeftFoot.index()].y = 0.3;
        assert_eq!(stance_term(&params, &step, 1.7, &on), 0.0);
        // Both feet 10 cm higher, or 5 cm into the floor: a cost, larger
        // the farther.
        let lifted = |dy: f32| {
            let mut p = upright.clone();
            p[Joint::LeftFoot.index()].y += dy;
            p[Joint::RightFoot.index()].y += dy;
            stance_term(&params, &p, 1.7, &on)
        };
        assert!(lifted(0.1) > 0.0);
        assert!(lifted(0.2) > lifted(0.1));
        assert!(lifted(-0.05) > 0.0);
        // (0.17 - 0.066 - 0.02) / 0.05 * 0.03
        assert!((lifted(0.1) - 0.0503).abs() < 1e-3, "{}", lifted(0.1));
        // No ground (the person does not reach the floor) or no weight: 0.
        let mut up = upright.clone();
        up[Joint::LeftFoot.index()].y = 0.5;
        up[Joint::RightFoot.index()].y = 0.5;
        assert_eq!(stance_term(&params, &up, 1.7, &ev), 0.0);
        let off = FitnessParams {
            stance_weight: 0.0,
            ..params
        };
        assert_eq!(stance_term(&off, &up, 1.7, &on), 0.0);
        assert!(FitnessParams {
            stance_weight: f32::NAN,
            ..params
        }
        .validate()
        .is_err());
    }

    /// A 40 x 30 image with focal length 40 whose person fills the pixels
    /// `cols` x `rows` at 2 m, and its silhouette at full resolution.
    fn block_silhouette(
        cols: std::ops::Range<u32>,
        rows: std::ops::Range<u32>,
    ) -> (Intrinsics, Silhouette) {
        let k = Intrinsics::centered(40, 30, 40.0);
        let (pixels, points): (Vec<_>, Vec<_>) = rows
            .flat_map(|v| cols.clone().map(move |u| (u, v)))
            .map(|(u, v)| ((u, v), k.back_project(f64::from(u), f64::from(v), 2.0)))
            .unzip();
        let sil = Silhouette::new(&k, &pixels, &points, 1).unwrap();
        (k, sil)
    }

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

    #[test]
    fn the_batched_coverage_penalty_equals_the_scalar_one_bit_for_bit() {
        use rand::{Rng, SeedableRng};
        let (k, sil) = block_silhouette(12..31, 4..27);
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
        for round in 0..200 {
            let mut lanes = SampleLanes::default();
            let n = 1 + round % LANES;
            for i in 0..n {
                // Inside, beside and outside the image, behind the camera,
                // and now and then not finite.
                let mut u = rng.random_range(-15.0..55.0);
                let mut v = rng.random_range(-15.0..45.0);
                // Every tenth round: the last column, whose right
                // neighbour is the next row's first cell, and the last
                // cell, whose is the spare one past the grid.
                if round % 10 == 0 {
                    u = rng.random_range(39.5..40.0);
                    if i % 2 == 0 {
                        v = rng.random_range(29.5..30.0);
                    }
                }
                let z = match rng.random_range(0..20) {
                    0 => f64::NAN,
                    1 => f64::INFINITY,
                    2 => -0.5,
                    _ => rng.random_range(1.7..2.4),
                };
                let p = k.back_project(u, v, if z.is_finite() { z } else { 2.0 });
                (lanes.x[i], lanes.y[i], lanes.z[i]) = (p.x, p.y, z as f32);
                lanes.rho[i] = rng.random_range(0.02..0.12);
            }
            // The coverage's scale, and one small enough that no penalty
            // reaches the cap (the grid's far corners count too).
            for inv_scale in [20.0, 0.25] {
                let scalar = (0..n).fold(0.0f32, |s, i| {
                    let p = Vec3::new(lanes.x[i], lanes.y[i], lanes.z[i]);
                    s + (sil.penalty(p, lanes.rho[i]) * inv_scale).min(4.0)
                });
                // Both builds: AVX2 (where the CPU has it) and the portable
                // loop.
                for vector in [true, false] {
                    let batched = sil.penalty_sum_with(&lanes, n, inv_scale, vector);
                    assert_eq!(
                        batched.to_bits(),
                        scalar.to_bits(),
                        "round {round}, vector {vector}: {batched} vs {scalar}"
                    );
                }
            }
        }
    }

    /// The standing points padded to the body model's point count (the
    /// extra points at the hands and feet) and moved by up to `jitter`
    /// metres each.
    fn jittered_body(rng: &mut impl rand::Rng, count: usize, jitter: f32) -> Vec<Vec3> {
        let mut p = standing_points();
        let ends = [
            Joint::LeftHand,
            Joint::RightHand,
            Joint::LeftFoot,
            Joint::RightFoot,
        ];
        while p.len() < count {
            let k = ends[p.len() % 4].index();
            p.push(p[k] + Vec3::new(0.0, -0.08, 0.0));
        }
        p.truncate(count);
        if jitter == 0.0 {
            return p;
        }
        for q in &mut p {
            *q += Vec3::new(
                rng.random_range(-jitter..jitter),
                rng.random_range(-jitter..jitter),
                rng.random_range(-jitter..jitter),
            );
        }
        p
    }

    #[test]
    fn an_abandoned_cost_is_a_lower_bound_at_the_limit_and_otherwise_exact() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(11);
        let body = BodyModel::new(Vec3::NEG_Y);
        let n = body.point_count();
        let params = FitnessParams::default();
        // Evidence: nodes around a standing body, its silhouette (the
        // projected link samples) and the floor below its feet.
        let truth = jittered_body(&mut rng, n, 0.0);
        let mut nodes = Vec::new();
        for l in body.links() {
            for k in 0..6 {
                let t = k as f32 / 5.0;
                nodes.push(truth[l.from].lerp(truth[l.to], t) + Vec3::new(0.0, 0.0, -0.05));
            }
        }
        let k = Intrinsics::centered(80, 60, 50.0);
        let (pixels, points): (Vec<_>, Vec<_>) = nodes
            .iter()
            .filter_map(|&p| {
                let (u, v) = k.project(p)?;
                Some(((u as u32, v as u32), p))
            })
            .unzip();
        let sil = Silhouette::new(&k, &pixels, &points, 1).unwrap();
        let floor = Plane::from_point_normal(Vec3::new(0.0, 0.0, 0.0), Vec3::Y).unwrap();
        let ev = Evidence::new(
            &nodes,
            &vec![2; nodes.len()],
            NodeWeighting::InverseDegree,
            Some(sil),
        )
        .unwrap()
        .with_ground(floor);
        let moving = body.limb_links(0);
        let mut scratch = Scratch::default();
        let (mut exact_seen, mut abandoned) = (0, 0);
        for _ in 0..400 {
            let pose = jittered_body(&mut rng, n, 0.12);
            let base = PartialBase::new(
                &params,
                &body,
                1.7,
                &jittered_body(&mut rng, n, 0.05),
                &ev,
                &moving,
            );
            let prior = rng.random_range(0.0..0.05f32);
            let full = prior + cost(&params, &body, 1.7, &pose, &ev, &mut scratch);
            let part = prior + cost_partial(&params, 1.7, &pose, &ev, &mut scratch, &base);
            for (exact, which) in [(full, 0), (part, 1)] {
                let limit = exact * rng.random_range(0.6..1.4f32);
                let stop = Abandon { prior, limit };
                let v = if which == 0 {
                    cost_below(&params, &body, 1.7, &pose, &ev, &mut scratch, stop)
                } else {
                    cost_partial_below(&params, 1.7, &pose, &ev, &mut scratch, &base, stop)
                };
                if v < limit {
                    assert_eq!(v.to_bits(), exact.to_bits(), "below the limit: exact");
                    exact_seen += 1;
                } else {
                    assert!(v <= exact, "{v} above the cost {exact}");
                    abandoned += usize::from(v < exact);
                }
                // Without a limit: the cost itself.
                let never = Abandon {
                    prior,
                    limit: f32::INFINITY,
                };
                let w = if which == 0 {
                    cost_below(&params, &body, 1.7, &pose, &ev, &mut scratch, never)
                } else {
                    cost_partial_below(&params, 1.7, &pose, &ev, &mut scratch, &base, never)
                };
                assert_eq!(w.to_bits(), exact.to_bits());
            }
        }
        assert!(
            exact_seen > 100 && abandoned > 100,
            "{exact_seen} exact, {abandoned} abandoned"
        );
    }

    /// The cell-by-cell two-pass chamfer distance (the form `chamfer_distance`
    /// had until session 11), as a reference.
    fn chamfer_reference(occupied: &[f32], w: usize, h: usize) -> Vec<f32> {
        const BIG: f32 = 1.0e6;
        let mut d: Vec<f32> = occupied
            .iter()
            .map(|&z| if z > 0.0 { 0.0 } else { BIG })
            .collect();
        if w == 0 || h == 0 {
            return d;
        }
        let (a, b) = (1.0f32, 1.4f32);
        for y in 0..h {
            for x in 0..w {
                let i = y * w + x;
                let mut v = d[i];
                if x > 0 {
                    v = v.min(d[i - 1] + a);
                }
                if y > 0 {
                    v = v.min(d[i - w] + a);
                    if x > 0 {
                        v = v.min(d[i - w - 1] + b);
                    }
                    if x + 1 < w {
                        v = v.min(d[i - w + 1] + b);
                    }
                }
                d[i] = v;
            }
        }
        for y in (0..h).rev() {
            for x in (0..w).rev() {
                let i = y * w + x;
                let mut v = d[i];
                if x + 1 < w {
                    v = v.min(d[i + 1] + a);
                }
                if y + 1 < h {
                    v = v.min(d[i + w] + a);
                    if x + 1 < w {
                        v = v.min(d[i + w + 1] + b);
                    }
                    if x > 0 {
                        v = v.min(d[i + w - 1] + b);
                    }
                }
                d[i] = v;
            }
        }
        // No mask at all: no coverage information.
        if d.iter().all(|&v| v >= BIG) {
            d.iter_mut().for_each(|v| *v = 0.0);
        }
        d
    }

    #[test]
    fn the_row_wise_chamfer_equals_the_cell_by_cell_one() {
        let mut state = 5u32;
        let mut next = || {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            state >> 8
        };
        for (w, h) in [(1, 1), (1, 7), (9, 1), (2, 2), (37, 23), (160, 120)] {
            for density in [0, 1, 20, 500] {
                let occupied: Vec<f32> = (0..w * h)
                    .map(|_| if next() % 1000 < density { 2.5 } else { 0.0 })
                    .collect();
                let fast = chamfer_distance(&occupied, w, h);
                let slow = chamfer_reference(&occupied, w, h);
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&fast), bits(&slow), "{w}x{h}, density {density}");
            }
        }
    }

    #[test]
    fn chamfer_distance_counts_cells() {
        let mut occ = vec![0.0; 25];
        occ[12] = 1.0; // centre of 5x5
        let d = chamfer_distance(&occ, 5, 5);
        assert_eq!(d[12], 0.0);
        assert_eq!(d[13], 1.0);
        assert!((d[18] - 1.4).abs() < 1e-6);
        assert!((d[14] - 2.0).abs() < 1e-6);
        let none = chamfer_distance(&[0.0; 4], 2, 2);
        assert!(none.iter().all(|&v| v == 0.0));
    }
}
