//! Every vector-instruction body of the fitness, behind safe functions.
//!
//! Each safe function of [`Simd`] runs the AVX2 build where the CPU has it
//! (detected once per process) and otherwise its portable twin, which lives
//! beside the code it speeds up (named in each function's docs). Both
//! perform the same IEEE operations in the same order (no fused
//! multiply-add; the vector `min`, `max` and blends pick as the portable
//! comparisons do), so the results are the same bit for bit; the tests in
//! `simd/tests.rs` check each pair. An AVX2 vector holds eight `f32`: the
//! evidence's node blocks, the segment groups and the coverage batches are
//! eight wide to fill one.
#![allow(unsafe_code)]

use std::sync::OnceLock;

use glam::Vec3;

use super::evidence::Evidence;
use super::segments::{fill_segments_portable, nearest_cylinder_portable, Segments};
use super::silhouette::{SampleLanes, Silhouette};
use super::terms::collision::CollisionLanes;
use super::terms::coverage::coverage_sums_portable;
use super::terms::node::score_nodes_portable;
use super::FitnessParams;
use crate::body::Link;

/// Which build of the vector bodies runs: AVX2 only once [`Simd::detect`]
/// found the CPU feature.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Simd {
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    avx2: bool,
}

impl Simd {
    /// The portable builds only.
    #[cfg_attr(not(test), allow(dead_code))]
    pub(crate) const PORTABLE: Simd = Simd { avx2: false };

    /// The fastest build this CPU supports, detected on the first call.
    #[inline]
    pub(crate) fn detect() -> Simd {
        static DETECTED: OnceLock<Simd> = OnceLock::new();
        *DETECTED.get_or_init(|| {
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                return Simd { avx2: true };
            }
            Simd::PORTABLE
        })
    }

    /// The sum over the first `n` of the samples `s` of
    /// `min(penalty * inv_scale, 4)`: `avx2::penalty_sum` where the grid is
    /// readable by vectors, else [`Silhouette::penalty_sum_portable`].
    #[inline(always)]
    pub(crate) fn penalty_sum(
        self,
        sil: &Silhouette,
        s: &SampleLanes,
        n: usize,
        inv_scale: f32,
    ) -> f32 {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 && sil.vector_readable() {
            // SAFETY: the CPU reported AVX2 and the grid is readable by
            // vectors (checked just above): all that the function needs.
            return unsafe { avx2::penalty_sum(sil, s, n, inv_scale) };
        }
        sil.penalty_sum_portable(s, n, inv_scale)
    }

    /// The collision term's sixteen point-to-segment distances; the twin is
    /// [`CollisionLanes::distances_portable`].
    #[inline(always)]
    pub(crate) fn collision_distances(self, q: &CollisionLanes) -> [f32; 16] {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: the CPU reported AVX2, all that the function needs.
            return unsafe { avx2::collision_distances(q) };
        }
        q.distances_portable()
    }

    /// The segments of `links` into `out`; the twin is
    /// [`fill_segments_portable`].
    #[inline(always)]
    pub(crate) fn fill_segments(
        self,
        params: &FitnessParams,
        links: &[Link],
        body_height: f32,
        points: &[Vec3],
        out: &mut Segments,
    ) {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: the CPU reported AVX2, all that the function needs.
            unsafe { avx2::fill_segments(params, links, body_height, points, out) };
            return;
        }
        fill_segments_portable(params, links, body_height, points, out);
    }

    /// Each stored node's distance to the nearest of `segs` (min-merged with
    /// `init`) into `best`; the twin is [`nearest_cylinder_portable`].
    #[inline]
    pub(crate) fn nearest_cylinder(
        self,
        segs: &Segments,
        ev: &Evidence,
        init: Option<&[f32]>,
        best: &mut [f32],
    ) {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: the CPU reported AVX2, all that the function needs;
            // its only other unsafe operations are loads and stores of
            // whole blocks.
            unsafe { avx2::nearest_cylinder(segs, ev, init, best) };
            return;
        }
        nearest_cylinder_portable(segs, ev, init, best);
    }

    /// Eq. 22 over the per-node distances `best`; the twin is
    /// [`score_nodes_portable`].
    #[inline]
    pub(crate) fn score_nodes(self, params: &FitnessParams, best: &[f32], ev: &Evidence) -> f32 {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: the CPU reported AVX2, all that the function needs.
            return unsafe { avx2::score_nodes(params, best, ev) };
        }
        score_nodes_portable(params, best, ev)
    }

    /// Sum and count of the coverage penalties along `links`, `stop` seeing
    /// the running sum after each batch; the twin is
    /// [`coverage_sums_portable`].
    #[inline(always)]
    pub(crate) fn coverage_sums<'a>(
        self,
        params: &FitnessParams,
        links: impl Iterator<Item = &'a Link>,
        body_height: f32,
        points: &[Vec3],
        ev: &Evidence,
        stop: impl FnMut(f32) -> bool,
    ) -> (f32, usize) {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 && params.samples_per_link <= avx2::LANES && ev.silhouette.vector_readable() {
            // SAFETY: the CPU reported AVX2, the grid is readable by vectors
            // and a link's samples fit one vector (all checked just above).
            return unsafe { avx2::coverage_sums(params, links, body_height, points, ev, stop) };
        }
        coverage_sums_portable(self, params, links, body_height, points, ev, stop)
    }
}

/// The AVX2 bodies. Each requires (`# Safety`) that the CPU supports AVX2.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use glam::Vec3;

    use super::super::evidence::{Evidence, BLOCK};
    use super::super::segments::{block_start, node_blocks, SegmentGroup, Segments, OUTSIDE};
    pub(super) use super::super::silhouette::LANES;
    use super::super::silhouette::{SampleLanes, Silhouette};
    use super::super::terms::collision::CollisionLanes;
    use super::super::{FitnessForm, FitnessParams};
    use crate::body::Link;
    use std::arch::x86_64::{
        __m256, __m256i, _mm256_add_epi32, _mm256_add_ps, _mm256_and_ps, _mm256_blendv_ps,
        _mm256_castps128_ps256, _mm256_castsi256_ps, _mm256_cmp_ps, _mm256_cmpeq_epi32,
        _mm256_cvtepi32_ps, _mm256_cvttps_epi32, _mm256_div_ps, _mm256_insertf128_ps,
        _mm256_loadu_ps, _mm256_max_epi32, _mm256_max_ps, _mm256_min_epi32, _mm256_min_ps,
        _mm256_movemask_ps, _mm256_mul_ps, _mm256_mullo_epi32, _mm256_set1_epi32, _mm256_set1_ps,
        _mm256_setzero_ps, _mm256_setzero_si256, _mm256_shuffle_ps, _mm256_sub_ps,
        _mm256_unpackhi_ps, _mm256_unpacklo_ps, _mm_loadu_ps, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_LT_OQ,
    };

    /// `Silhouette::penalty_sum_portable` on AVX2 vectors: the projection,
    /// the cell lookup and `Silhouette::inside_penalty` for all eight
    /// lanes at once. Each lane's two cells of a row (both channels) are one
    /// 16-byte read, and a transpose turns the reads into vectors (AVX2
    /// gathers cost several times more on AMD's cores). The
    /// same operations in the same order (no fused multiply-add; `min` and
    /// `max` pick as the portable code's do, NaN included), so each lane's
    /// penalty equals the portable one bit for bit; the lanes are then added
    /// in order. A corner without depth adds `w * 0` to the depth sum and
    /// nothing to its weight, as the portable branch skips it. Lanes
    /// outside the image take `Silhouette::penalty` one at a time; their
    /// cells are clamped into the grid, so the reads stay inside it.
    ///
    /// # Safety
    /// The CPU must support AVX2 and the grid must be
    /// [readable by vectors](Silhouette::vector_readable).
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn penalty_sum(
        sil: &Silhouette,
        s: &SampleLanes,
        n: usize,
        inv_scale: f32,
    ) -> f32 {
        let Some(k) = sil.projection.as_ref() else {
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
        let (w, h) = (sil.width as f32, sil.height as f32);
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
            _mm256_set1_epi32(last(sil.width)),
            _mm256_set1_epi32(last(sil.height)),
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
        // SAFETY: the CPU supports AVX2 (this function's contract); the
        // cells are clamped into the grid.
        let (d, depth_sum, zw) = unsafe { interpolate(sil, (i0, j0), (fx, fy), (wmax, hmax)) };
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
                (sil.penalty(Vec3::new(s.x[i], s.y[i], s.z[i]), s.rho[i]) * inv_scale).min(4.0)
            };
        }
        sum
    }

    /// The bilinear interpolation of `penalty_sum` for eight lanes, from
    /// each lane's cell `(i0, j0)` (clamped into the grid, whose last column
    /// and row are `(wmax, hmax)`) towards the next by `(fx, fy)`: the
    /// distance, the weighted depth sum over the corners that have a depth,
    /// and their weight, as `Silhouette::blend` computes them. Each lane's
    /// two cells of a row (both channels) are one 16-byte read, and a
    /// transpose turns the reads into vectors (AVX2 gathers cost several
    /// times more on AMD's cores).
    ///
    /// # Safety
    /// The CPU must support AVX2, the grid must be readable by vectors and
    /// the cells must lie in it.
    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn interpolate(
        sil: &Silhouette,
        (i0, j0): (__m256i, __m256i),
        (fx, fy): (__m256, __m256),
        (wmax, hmax): (__m256i, __m256i),
    ) -> (__m256, __m256, __m256) {
        let (zero, one) = (_mm256_setzero_ps(), _mm256_set1_ps(1.0));
        let one_i = _mm256_set1_epi32(1);
        let j1 = _mm256_min_epi32(_mm256_add_epi32(j0, one_i), hmax);
        let (gx, gy) = (_mm256_sub_ps(one, fx), _mm256_sub_ps(one, fy));
        let width = i32::try_from(sil.width).unwrap_or(i32::MAX);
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
                _mm_loadu_ps(sil.cells.as_ptr().add(at[k] as usize).cast::<f32>())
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
        (d, depth_sum, zw)
    }

    /// `Segment::merge_into` for entry `k` (below 8) on one block's
    /// coordinates `p` and distances `d`, on AVX2 vectors: the operations of
    /// `Segment::surface_distance` in its order (no fused multiply-add;
    /// the vector maximum, minimum and blend pick as its comparisons do),
    /// the entry's fields broadcast straight from the group.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn merge(
        g: &SegmentGroup,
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
            std::array::from_fn(|c| _mm256_sub_ps(p[c], _mm256_broadcast_ss(&g.a[c][k])));
        let ab: [_; 3] = std::array::from_fn(|c| _mm256_broadcast_ss(&g.ab[c][k]));
        let dot = _mm256_add_ps(
            _mm256_add_ps(_mm256_mul_ps(pa[0], ab[0]), _mm256_mul_ps(pa[1], ab[1])),
            _mm256_mul_ps(pa[2], ab[2]),
        );
        let t = _mm256_mul_ps(dot, _mm256_broadcast_ss(&g.inv_len2[k]));
        let t = _mm256_min_ps(_mm256_max_ps(t, _mm256_setzero_ps()), _mm256_set1_ps(1.0));
        let r: [_; 3] = std::array::from_fn(|c| _mm256_sub_ps(pa[c], _mm256_mul_ps(t, ab[c])));
        let r2 = _mm256_add_ps(
            _mm256_add_ps(_mm256_mul_ps(r[0], r[0]), _mm256_mul_ps(r[1], r[1])),
            _mm256_mul_ps(r[2], r[2]),
        );
        let abs = _mm256_castsi256_ps(_mm256_set1_epi32(i32::MAX));
        let e = _mm256_and_ps(
            _mm256_sub_ps(_mm256_sqrt_ps(r2), _mm256_broadcast_ss(&g.rho[k])),
            abs,
        );
        let within = _mm256_cmp_ps::<_CMP_LE_OQ>(r2, _mm256_broadcast_ss(&g.reach2[k]));
        let e = _mm256_blendv_ps(_mm256_set1_ps(OUTSIDE), e, within);
        _mm256_min_ps(e, d)
    }

    /// `CollisionLanes::distances_portable` on AVX2 vectors, bit for bit:
    /// no fused multiply-add; `max` returns its second operand (1e-12) for
    /// NaN as `f32::max` does, and the clamp, by comparisons, keeps NaN as
    /// `f32::clamp` does.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn collision_distances(q: &CollisionLanes) -> [f32; 16] {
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
            let p: [__m256; 3] = std::array::from_fn(|k| load(&q.p, k));
            let a: [__m256; 3] = std::array::from_fn(|k| load(&q.a, k));
            let b: [__m256; 3] = std::array::from_fn(|k| load(&q.b, k));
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

    /// `fill_segments_portable` eight links at a time on AVX2 vectors: the
    /// operations of `Segment::new` in its order (no fused multiply-add; the
    /// vector `min` and `max` pick as glam's comparisons do, and the length's
    /// floor as `f32::max` does, NaN included), so the same segments bit for
    /// bit.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn fill_segments(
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

    /// `nearest_cylinder_portable` compiled for AVX2: eight nodes per
    /// instruction instead of four. Only plain multiplies, adds and square
    /// roots (no fused multiply-add), so its results equal the portable
    /// build's bit for bit. With eight cylinders or more it also tests each
    /// block against a group's eight reach boxes at once (the portable loop
    /// tests them one at a time, with a branch each), then visits the
    /// cylinders that may touch the block in the same order: the minima, and
    /// so the results, are the same. Fewer cylinders (a limb's) are tested one
    /// at a time, as the portable loop does, which is faster for them. The
    /// hits run `merge` on the block's coordinates,
    /// loaded once a block.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn nearest_cylinder(
        segs: &Segments,
        ev: &Evidence,
        init: Option<&[f32]>,
        best: &mut [f32],
    ) {
        use std::arch::x86_64::{
            __m256, _mm256_cmp_ps, _mm256_loadu_ps, _mm256_movemask_ps, _mm256_or_ps,
            _mm256_set1_ps, _mm256_storeu_ps, _CMP_GT_OQ, _CMP_LT_OQ,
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
                        d = merge(g, i % 8, p, d);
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
                    d = merge(g, k, [x, y, z], d);
                }
            }
            // SAFETY: `best` is one block of `BLOCK` = 8 floats.
            unsafe { _mm256_storeu_ps(best.as_mut_ptr(), d) };
        }
    }

    /// `score_nodes_portable` on AVX2 vectors, one per block: the same
    /// operations in the same order (no fused multiply-add; `min` and `max`
    /// pick as its comparisons do for numbers, and no distance is NaN), so the
    /// same value bit for bit.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn score_nodes(params: &FitnessParams, best: &[f32], ev: &Evidence) -> f32 {
        use std::arch::x86_64::{
            __m256, _mm256_add_ps, _mm256_blendv_ps, _mm256_cmp_ps, _mm256_loadu_ps, _mm256_max_ps,
            _mm256_min_ps, _mm256_mul_ps, _mm256_set1_ps, _mm256_setzero_ps, _mm256_sub_ps,
            _CMP_LT_OQ,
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

    /// `coverage_sums_portable` with each link's samples placed by one AVX2
    /// vector operation per coordinate (`a + ab t` as glam computes it, no
    /// fused multiply-add) into a staging area twice a batch long, and each
    /// full batch scored by `penalty_sum`: the same samples
    /// in the same batches, so the same sums bit for bit.
    ///
    /// # Safety
    /// The CPU must support AVX2, `ev`'s silhouette must be
    /// [readable by vectors](Silhouette::vector_readable) and
    /// `params.samples_per_link` at most `LANES`.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn coverage_sums<'a>(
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
            unsafe { penalty_sum(&ev.silhouette, &lanes, k, inv_scale) }
        };
        for l in links {
            count += s;
            let a = points[l.from];
            let ab = points[l.to] - a;
            let r = l.kind.radius_ratio() * body_height;
            let place = |c: f32, d: f32| {
                _mm256_add_ps(_mm256_set1_ps(c), _mm256_mul_ps(_mm256_set1_ps(d), t))
            };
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
}

#[cfg(test)]
mod tests;
