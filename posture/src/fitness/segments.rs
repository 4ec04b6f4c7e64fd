//! The skeleton's links as segments for the node loop of the data term
//! (eqs. 22-23): each link a cylinder around its axis, with the bounding box
//! of its reach, grouped eight side by side; and the loop that finds each
//! node's nearest cylinder, block by block of the evidence.

use glam::Vec3;

use super::evidence::{Block, BLOCK};
use super::simd::Simd;
use super::{Evidence, FitnessForm, FitnessParams};
use crate::body::Link;

/// Segments of the links of a pose, with radii, precomputed for the node loop.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Segment {
    pub(crate) a: Vec3,
    pub(crate) ab: Vec3,
    pub(crate) inv_len2: f32,
    pub(crate) rho: f32,
    pub(crate) reach2: f32,
    /// Bounding box of the points within reach of the axis.
    pub(crate) lo: Vec3,
    pub(crate) hi: Vec3,
}

impl Segment {
    /// The segment `a`–`a + ab` scoring nodes within `reach` of its axis
    /// against the surface at `rho` from it.
    pub(crate) fn new(a: Vec3, ab: Vec3, rho: f32, reach: f32) -> Self {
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
    pub(crate) fn misses(&self, b: &Block) -> bool {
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
    pub(crate) fn score_distance(&self, g: Vec3) -> f32 {
        self.surface_distance(g.x, g.y, g.z)
    }

    /// Min-merges into `d` the distances of one block's nodes (coordinates
    /// `xs`, `ys`, `zs`, [`BLOCK`] each) to this cylinder.
    #[inline(always)]
    pub(crate) fn merge_into(&self, xs: &[f32], ys: &[f32], zs: &[f32], d: &mut [f32; BLOCK]) {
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
    pub(crate) fn surface_distance(&self, x: f32, y: f32, z: f32) -> f32 {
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
/// reach boxes at once, and a vector build fills a group in a few
/// operations. Unused entries are empty boxes that every block misses.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SegmentGroup {
    pub(crate) a: [[f32; 8]; 3],
    pub(crate) ab: [[f32; 8]; 3],
    pub(crate) inv_len2: [f32; 8],
    pub(crate) rho: [f32; 8],
    pub(crate) reach2: [f32; 8],
    pub(crate) lo: [[f32; 8]; 3],
    pub(crate) hi: [[f32; 8]; 3],
}

impl SegmentGroup {
    pub(crate) const EMPTY: SegmentGroup = SegmentGroup {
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
    pub(crate) fn get(&self, k: usize) -> Segment {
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

    /// Sets entry `k` (below 8).
    #[inline(always)]
    pub(crate) fn set(&mut self, k: usize, s: &Segment) {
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
pub(crate) struct Segments {
    pub(crate) len: usize,
    pub(crate) groups: Vec<SegmentGroup>,
}

impl Segments {
    pub(crate) fn len(&self) -> usize {
        self.len
    }

    pub(crate) fn clear(&mut self) {
        self.len = 0;
        self.groups.clear();
    }

    /// Segment `k` (below `len`).
    #[inline(always)]
    pub(crate) fn get(&self, k: usize) -> Segment {
        self.groups[k / 8].get(k % 8)
    }

    pub(crate) fn push(&mut self, s: &Segment) {
        if self.len.is_multiple_of(8) {
            self.groups.push(SegmentGroup::EMPTY);
        }
        let k = self.len % 8;
        if let Some(g) = self.groups.last_mut() {
            g.set(k, s);
        }
        self.len += 1;
    }

    pub(crate) fn iter(&self) -> impl Iterator<Item = Segment> + '_ {
        (0..self.len).map(|k| self.get(k))
    }
}

/// The [`Segment`]s of `links` for the node loop, into `out` (by
/// [`Simd::fill_segments`]).
#[inline(always)]
pub(crate) fn fill_segments(
    params: &FitnessParams,
    links: &[Link],
    body_height: f32,
    points: &[Vec3],
    out: &mut Segments,
) {
    Simd::detect().fill_segments(params, links, body_height, points, out);
}

/// A link's cylinder radius in the fitness form of `params`.
#[inline(always)]
pub(crate) fn link_radius(params: &FitnessParams, l: &Link, body_height: f32) -> f32 {
    match params.form {
        FitnessForm::Surface => l.kind.radius_ratio() * body_height,
        _ => 0.0,
    }
}

/// [`fill_segments`] one [`Segment::new`] at a time.
pub(crate) fn fill_segments_portable(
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

/// A node outside every cylinder.
pub(crate) const OUTSIDE: f32 = 1.0e9;

/// Writes into `best` each node's distance to the nearest cylinder surface
/// (or axis) among `segs`, min-merged with `init` (the distances to other
/// cylinders) when given; `OUTSIDE` where no cylinder holds it. `best` (and
/// `init`) hold the evidence's stored nodes. By [`Simd::nearest_cylinder`].
pub(crate) fn nearest_cylinder(
    segs: &Segments,
    ev: &Evidence,
    init: Option<&[f32]>,
    best: &mut [f32],
) {
    Simd::detect().nearest_cylinder(segs, ev, init, best);
}

/// [`nearest_cylinder`] one cylinder at a time, skipping the blocks beyond
/// its reach: the portable twin of [`Simd::nearest_cylinder`].
#[inline(always)]
pub(crate) fn nearest_cylinder_portable(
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
pub(crate) fn node_blocks<'a>(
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
pub(crate) fn block_start(init: Option<&[f32]>, k: usize) -> [f32; BLOCK] {
    let mut d = [OUTSIDE; BLOCK];
    if let Some(from) = init.and_then(|v| v.get(k * BLOCK..(k + 1) * BLOCK)) {
        d.copy_from_slice(from);
    }
    d
}
