//! The batched path: many poses at once, structure-of-arrays, 8 lanes.
//!
//! A particle swarm evaluates the same tree for hundreds of angle vectors.
//! [`KinematicTree::fk_batch`] takes them in [`PoseBatch`] and processes
//! [`LANES`] poses at a time: every frame's transform is held as 12 arrays of
//! 8 f32 (one value per pose), and each DH row (eq. 19, expanded as in
//! `fast.rs`) is one fused loop over the lanes that the compiler turns into
//! SIMD instructions, sines and cosines included (`trig.rs`). A group's
//! angles are first transposed to lanes (up to 64 angles; larger trees read
//! them lane by lane). Frames without children compute their origin only.
//! No `unsafe`, no intrinsics, no allocation.

use glam::{Affine3A, Vec3};

use crate::compiled::{Alpha, CParam, CompiledFrame, Op, Rot, Src, MAX_LIVE_TRANSFORMS};
use crate::error::Error;
use crate::tree::{check_len, KinematicTree};
use crate::trig::sin_cos_lanes;

/// Poses per SIMD group of the batched path.
pub const LANES: usize = 8;

pub(crate) type L = [f32; LANES];

/// The link lengths of a batch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BatchLengths<'a> {
    /// One length vector (`n_lengths` values) for every pose: tracking a
    /// subject whose lengths are known.
    Shared(&'a [f32]),
    /// `n_poses * n_lengths` values, pose-major (pose `p` at
    /// `p * n_lengths ..`): fitting the lengths too.
    PerPose(&'a [f32]),
}

/// The root transforms (body frame to camera frame) of a batch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BatchRoots<'a> {
    /// The same root for every pose.
    Shared(Affine3A),
    /// One transform per pose.
    PerPose(&'a [Affine3A]),
    /// Six parameters per pose, pose-major, in the convention of
    /// [`RootPose`](crate::RootPose): `[tx, ty, tz, rx, ry, rz]` with
    /// `R = Rz(rz) Ry(ry) Rx(rx)`. Their sines and cosines are computed in
    /// the batch, vectorised like the joint angles.
    Params(&'a [f32]),
}

/// The input of [`KinematicTree::fk_batch`]: `n_poses` poses, where
/// `n_poses` is that of the [`BatchPositions`] written to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseBatch<'a> {
    /// `n_poses * n_angles` angles (radians), pose-major: pose `p`'s angle
    /// `k` is `angles[p * n_angles + k]` (one particle after another, as a
    /// swarm stores them).
    pub angles: &'a [f32],
    /// The link lengths (metres).
    pub lengths: BatchLengths<'a>,
    /// The root transforms.
    pub roots: BatchRoots<'a>,
}

/// The output of [`KinematicTree::fk_batch`]: the origin of every frame for
/// every pose, structure-of-arrays. Allocate it once with
/// [`BatchPositions::new`] and reuse it.
///
/// `x`, `y` and `z` are frame-major: the x coordinates of frame `f` for all
/// poses are `x[f * n_poses .. (f + 1) * n_poses]`, see
/// [`frame`](Self::frame).
#[derive(Debug, Clone, PartialEq)]
pub struct BatchPositions {
    n_frames: usize,
    n_poses: usize,
    x: Vec<f32>,
    y: Vec<f32>,
    z: Vec<f32>,
}

/// The coordinates of one frame's origin over all poses of a batch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameColumn<'a> {
    /// x coordinates, one per pose.
    pub x: &'a [f32],
    /// y coordinates, one per pose.
    pub y: &'a [f32],
    /// z coordinates, one per pose.
    pub z: &'a [f32],
}

impl BatchPositions {
    /// A zeroed buffer for `n_frames` frames (a tree's
    /// [`frame_count`](KinematicTree::frame_count)) and `n_poses` poses.
    #[must_use]
    pub fn new(n_frames: usize, n_poses: usize) -> Self {
        let len = n_frames * n_poses;
        BatchPositions {
            n_frames,
            n_poses,
            x: vec![0.0; len],
            y: vec![0.0; len],
            z: vec![0.0; len],
        }
    }

    /// Number of frames.
    #[must_use]
    pub fn n_frames(&self) -> usize {
        self.n_frames
    }

    /// Number of poses.
    #[must_use]
    pub fn n_poses(&self) -> usize {
        self.n_poses
    }

    /// The origin of `frame` over all poses, `None` if out of range.
    #[must_use]
    pub fn frame(&self, frame: usize) -> Option<FrameColumn<'_>> {
        if frame >= self.n_frames {
            return None;
        }
        let r = frame * self.n_poses..(frame + 1) * self.n_poses;
        Some(FrameColumn {
            x: &self.x[r.clone()],
            y: &self.y[r.clone()],
            z: &self.z[r],
        })
    }

    /// The origin of `frame` in pose `pose`, `None` if out of range.
    #[must_use]
    pub fn point(&self, frame: usize, pose: usize) -> Option<Vec3> {
        if pose >= self.n_poses {
            return None;
        }
        let c = self.frame(frame)?;
        Some(Vec3::new(c.x[pose], c.y[pose], c.z[pose]))
    }

    /// The x, y and z coordinates to write, frame-major.
    pub(crate) fn as_mut_slices(&mut self) -> (&mut [f32], &mut [f32], &mut [f32]) {
        (&mut self.x, &mut self.y, &mut self.z)
    }

    /// All x, y and z coordinates, frame-major (see the type's docs).
    #[must_use]
    pub fn as_slices(&self) -> (&[f32], &[f32], &[f32]) {
        (&self.x, &self.y, &self.z)
    }
}

/// A 3-vector on 8 lanes, by component.
pub(crate) type V3 = [L; 3];

/// A transform on 8 lanes: `r[col][component]`, `t[component]`.
#[derive(Clone, Copy)]
pub(crate) struct LaneAffine {
    pub(crate) r: [V3; 3],
    pub(crate) t: V3,
}

pub(crate) const ZERO: L = [0.0; LANES];

impl LaneAffine {
    pub(crate) const IDENTITY: LaneAffine = LaneAffine {
        r: [
            [[1.0; LANES], ZERO, ZERO],
            [ZERO, [1.0; LANES], ZERO],
            [ZERO, ZERO, [1.0; LANES]],
        ],
        t: [ZERO; 3],
    };
}

/// The most angles the batched path transposes into a stack buffer; trees
/// with more read each lane's angles from the caller's slice directly.
pub(crate) const MAX_TRANSPOSED_ANGLES: usize = 64;

/// The per-group inputs: angles transposed to lanes, lengths.
pub(crate) struct Group<'a> {
    /// `angles[k]` = angle `k` of the group's poses (if transposed).
    pub(crate) angles: [L; MAX_TRANSPOSED_ANGLES],
    pub(crate) transposed: bool,
    /// Pose index per lane (for the untransposed fallback and per-pose lengths).
    pub(crate) idx: [usize; LANES],
    pub(crate) all_angles: &'a [f32],
    pub(crate) n_angles: usize,
    pub(crate) lengths: BatchLengths<'a>,
    pub(crate) n_lengths: usize,
}

impl Group<'_> {
    pub(crate) fn load(&mut self, idx: [usize; LANES]) {
        self.idx = idx;
        if self.transposed {
            let na = self.n_angles;
            for (i, &p) in idx.iter().enumerate() {
                let row = &self.all_angles[p * na..(p + 1) * na];
                for (k, &v) in row.iter().enumerate() {
                    self.angles[k][i] = v;
                }
            }
        }
    }

    /// `theta = sign * q[k] + offset` of a row on the lanes.
    #[inline(always)]
    fn theta(&self, k: usize, sign: f32, offset: f32) -> L {
        let mut th = if self.transposed {
            self.angles[k]
        } else {
            let mut th = ZERO;
            for i in 0..LANES {
                th[i] = self.all_angles[self.idx[i] * self.n_angles + k];
            }
            th
        };
        for v in &mut th {
            *v = sign * *v + offset;
        }
        th
    }

    /// `[sin theta, cos theta]` of a DH row (unused for a fixed frame).
    #[inline(always)]
    pub(crate) fn sin_cos(&self, op: &Op) -> [L; 2] {
        match *op {
            Op::Dh {
                angle: Some(k),
                sign,
                offset,
                ..
            } => {
                let (s, c) = sin_cos_lanes(&self.theta(k, sign, offset));
                [s, c]
            }
            Op::Dh {
                angle: None,
                const_sc,
                ..
            } => [[const_sc.0; LANES], [const_sc.1; LANES]],
            Op::Fixed { .. } => [ZERO; 2],
        }
    }

    /// A distance on the lanes, `None` for a constant zero.
    #[inline(always)]
    fn dist(&self, p: CParam) -> Option<L> {
        Some(match p {
            CParam::Zero => return None,
            CParam::Const(c) => [c; LANES],
            CParam::Length { slot, scale } => match self.lengths {
                BatchLengths::Shared(l) => [scale * l[slot]; LANES],
                BatchLengths::PerPose(l) => {
                    let mut v = ZERO;
                    for i in 0..LANES {
                        v[i] = scale * l[self.idx[i] * self.n_lengths + slot];
                    }
                    v
                }
            },
        })
    }
}

/// A DH row (eq. 19) on the lanes, fused into one pass: with the parent's
/// axes `p0, p1, p2` and origin `pt`, the Rz-rotated axes are
/// `c0 = cos p0 + sin p1`, `c1 = cos p1 - sin p0`; the origin moves to
/// `pt + d p2 + a c0`; the twist gives the new y and z from `c1` and `p2`
/// (`ALPHA`: 0 for 0, 1 for +90°, 2 for -90°, 3 for any other `(cos, sin)`).
/// `HAS_D` / `HAS_A` skip a zero `d` / `a`; `AXES` computes the axes too
/// (for frames with children; a leaf needs its origin only).
#[inline(always)]
fn dh_kernel<const ALPHA: u8, const HAS_D: bool, const HAS_A: bool, const AXES: bool>(
    p: &LaneAffine,
    c: &L,
    s: &L,
    d: &L,
    a: &L,
    twist: (f32, f32),
    dst: &mut LaneAffine,
) {
    let (ca, sa) = twist;
    for k in 0..3 {
        for i in 0..LANES {
            let (x0, x1, x2) = (p.r[0][k][i], p.r[1][k][i], p.r[2][k][i]);
            let c0 = c[i] * x0 + s[i] * x1;
            let mut t = p.t[k][i];
            if HAS_D {
                t += d[i] * x2;
            }
            if HAS_A {
                t += a[i] * c0;
            }
            dst.t[k][i] = t;
            if AXES {
                let c1 = c[i] * x1 - s[i] * x0;
                dst.r[0][k][i] = c0;
                let (y, z) = match ALPHA {
                    0 => (c1, x2),
                    1 => (x2, -c1),
                    2 => (-x2, c1),
                    _ => (ca * c1 + sa * x2, ca * x2 - sa * c1),
                };
                dst.r[1][k][i] = y;
                dst.r[2][k][i] = z;
            }
        }
    }
}

/// Picks the [`dh_kernel`] instance for a row.
#[inline(always)]
fn dh_dispatch<const AXES: bool>(
    p: &LaneAffine,
    cs: (&L, &L),
    da: (Option<L>, Option<L>),
    alpha: Alpha,
    dst: &mut LaneAffine,
) {
    let (c, s) = cs;
    macro_rules! with_alpha {
        ($hd:literal, $ha:literal, $d:expr, $a:expr) => {
            match alpha {
                Alpha::Zero => dh_kernel::<0, $hd, $ha, AXES>(p, c, s, $d, $a, (1.0, 0.0), dst),
                Alpha::PlusHalfPi => {
                    dh_kernel::<1, $hd, $ha, AXES>(p, c, s, $d, $a, (0.0, 1.0), dst)
                }
                Alpha::MinusHalfPi => {
                    dh_kernel::<2, $hd, $ha, AXES>(p, c, s, $d, $a, (0.0, -1.0), dst)
                }
                Alpha::General { c: ca, s: sa } => {
                    dh_kernel::<3, $hd, $ha, AXES>(p, c, s, $d, $a, (ca, sa), dst)
                }
            }
        };
    }
    match da {
        (None, None) => with_alpha!(false, false, &ZERO, &ZERO),
        (Some(d), None) => with_alpha!(true, false, &d, &ZERO),
        (None, Some(a)) => with_alpha!(false, true, &ZERO, &a),
        (Some(d), Some(a)) => with_alpha!(true, true, &d, &a),
    }
}

/// The origin of a fixed frame, `pt + R_p tf`, into `t`.
#[inline(always)]
fn fixed_origin(p: &LaneAffine, g: &Group<'_>, tf: &[CParam; 3], t: &mut V3) {
    *t = p.t;
    for (axis, &tp) in p.r.iter().zip(tf) {
        if let Some(v) = g.dist(tp) {
            for k in 0..3 {
                for i in 0..LANES {
                    t[k][i] += v[i] * axis[k][i];
                }
            }
        }
    }
}

/// The axes of a fixed frame: `R_p R_f`.
#[inline(always)]
fn fixed_axes(p: &LaneAffine, rot: &Rot, dst: &mut [V3; 3]) {
    match rot {
        Rot::Identity => *dst = p.r,
        Rot::Perm(perm) => {
            for (col, &(src, sign)) in dst.iter_mut().zip(perm) {
                if sign >= 0.0 {
                    *col = p.r[src];
                } else {
                    for k in 0..3 {
                        for i in 0..LANES {
                            col[k][i] = -p.r[src][k][i];
                        }
                    }
                }
            }
        }
        Rot::General(cols) => {
            for (col, w) in dst.iter_mut().zip(cols) {
                for k in 0..3 {
                    for i in 0..LANES {
                        col[k][i] = w[0] * p.r[0][k][i] + w[1] * p.r[1][k][i] + w[2] * p.r[2][k][i];
                    }
                }
            }
        }
    }
}

/// One frame from its parent `p`, written into `dst`; only its origin
/// when `AXES` is false (the frame has no children).
#[inline(always)]
fn step<const AXES: bool>(
    op: &Op,
    p: &LaneAffine,
    g: &Group<'_>,
    sc: &[L; 2],
    dst: &mut LaneAffine,
) {
    match *op {
        Op::Dh { d, a, alpha, .. } => {
            dh_dispatch::<AXES>(p, (&sc[1], &sc[0]), (g.dist(d), g.dist(a)), alpha, dst);
        }
        Op::Fixed { rot, t: tf } => {
            fixed_origin(p, g, &tf, &mut dst.t);
            if AXES {
                fixed_axes(p, &rot, &mut dst.r);
            }
        }
    }
}

/// One compiled frame on the lanes of group `g`: computed from the root or
/// its parent's slot, stored in its own slot if it has children (only its
/// origin, in `leaf`, if not); returns its origin.
#[inline(always)]
pub(crate) fn frame_lanes<'s, const N: usize>(
    c: &CompiledFrame,
    root: &LaneAffine,
    slots: &'s mut [LaneAffine; N],
    leaf: &'s mut LaneAffine,
    g: &Group<'_>,
) -> &'s V3 {
    let sc = &g.sin_cos(&c.op);
    // Compiled slots: a frame's own slot differs from its parent's.
    match (c.src, c.store) {
        (Src::Root, None) => {
            step::<false>(&c.op, root, g, sc, leaf);
            &leaf.t
        }
        (Src::Slot(s), None) => {
            step::<false>(&c.op, &slots[s], g, sc, leaf);
            &leaf.t
        }
        (Src::Root, Some(d)) => {
            step::<true>(&c.op, root, g, sc, &mut slots[d]);
            &slots[d].t
        }
        (Src::Slot(s), Some(d)) => {
            let (parent, dst) = read_write(slots, s, d);
            step::<true>(&c.op, parent, g, sc, dst);
            &dst.t
        }
    }
}

/// Fills `out` with the root transforms of one group.
pub(crate) fn root_lanes(out: &mut LaneAffine, roots: &BatchRoots<'_>, idx: &[usize; LANES]) {
    let mut set = |i: usize, a: &Affine3A| {
        let cols = [a.matrix3.x_axis, a.matrix3.y_axis, a.matrix3.z_axis];
        for (c, col) in cols.iter().enumerate() {
            out.r[c][0][i] = col.x;
            out.r[c][1][i] = col.y;
            out.r[c][2][i] = col.z;
        }
        out.t[0][i] = a.translation.x;
        out.t[1][i] = a.translation.y;
        out.t[2][i] = a.translation.z;
    };
    match roots {
        BatchRoots::Shared(a) => (0..LANES).for_each(|i| set(i, a)),
        BatchRoots::PerPose(all) => (0..LANES).for_each(|i| set(i, &all[idx[i]])),
        BatchRoots::Params(p) => {
            let mut v = [ZERO; 6];
            for (i, &pose) in idx.iter().enumerate() {
                for (j, vj) in v.iter_mut().enumerate() {
                    vj[i] = p[pose * 6 + j];
                }
            }
            let (sx, cx) = sin_cos_lanes(&v[3]);
            let (sy, cy) = sin_cos_lanes(&v[4]);
            let (sz, cz) = sin_cos_lanes(&v[5]);
            out.t = [v[0], v[1], v[2]];
            // R = Rz(rz) Ry(ry) Rx(rx), by columns.
            for i in 0..LANES {
                out.r[0][0][i] = cz[i] * cy[i];
                out.r[0][1][i] = sz[i] * cy[i];
                out.r[0][2][i] = -sy[i];
                out.r[1][0][i] = cz[i] * sy[i] * sx[i] - sz[i] * cx[i];
                out.r[1][1][i] = sz[i] * sy[i] * sx[i] + cz[i] * cx[i];
                out.r[1][2][i] = cy[i] * sx[i];
                out.r[2][0][i] = cz[i] * sy[i] * cx[i] + sz[i] * sx[i];
                out.r[2][1][i] = sz[i] * sy[i] * cx[i] - cz[i] * sx[i];
                out.r[2][2][i] = cy[i] * cx[i];
            }
        }
    }
}

/// The slot `s` to read and the distinct slot `d` to write.
#[inline(always)]
fn read_write(slots: &mut [LaneAffine], s: usize, d: usize) -> (&LaneAffine, &mut LaneAffine) {
    if s < d {
        let (lo, hi) = slots.split_at_mut(d);
        (&lo[s], &mut hi[0])
    } else {
        let (lo, hi) = slots.split_at_mut(s);
        (&hi[0], &mut lo[d])
    }
}

/// Writes the lanes `..valid` of `v` at `dst[at..]`.
#[inline(always)]
pub(crate) fn write_lanes(dst: &mut [f32], at: usize, v: &L, valid: usize) {
    if valid == LANES {
        dst[at..at + LANES].copy_from_slice(v);
    } else {
        for (d, s) in dst[at..at + valid].iter_mut().zip(v) {
            *d = *s;
        }
    }
}

pub(crate) fn first_non_finite(v: &[f32]) -> Option<usize> {
    // A branch-free pass first (vectorised), the position only on failure.
    let all_finite = v.iter().fold(true, |acc, x| acc & x.is_finite());
    if all_finite {
        None
    } else {
        v.iter().position(|x| !x.is_finite())
    }
}

impl KinematicTree {
    /// The batched path: the origin of every frame for `out.n_poses()` poses
    /// at once, written into `out` (structure-of-arrays, frame-major; see
    /// [`BatchPositions`]). Poses are processed [`LANES`] at a time; a last,
    /// partial group repeats the last pose in its spare lanes and writes only
    /// the real ones. Agrees with [`fk_fast`](Self::fk_fast) and
    /// [`fk_reference`](Self::fk_reference) within 1e-5 m (tested).
    /// Allocates nothing.
    ///
    /// # Errors
    /// [`Error::WrongLength`] if `out` was not made for this tree's
    /// `frame_count` (`"output"`), or `batch.angles`, its lengths or its
    /// roots do not hold `out.n_poses()` poses; [`Error::NonFiniteInput`]
    /// for a NaN or infinite input (the index is into the flat slice).
    pub fn fk_batch(&self, batch: &PoseBatch<'_>, out: &mut BatchPositions) -> Result<(), Error> {
        let n = out.n_poses;
        let (na, nl) = (self.n_angles(), self.n_lengths());
        check_len("output", self.frame_count(), out.n_frames)?;
        self.check_batch(batch, n)?;
        if n == 0 {
            return Ok(());
        }
        let mut slots = [LaneAffine::IDENTITY; MAX_LIVE_TRANSFORMS];
        let mut root = LaneAffine::IDENTITY;
        let mut leaf = LaneAffine::IDENTITY;
        let mut g = Group {
            angles: [ZERO; MAX_TRANSPOSED_ANGLES],
            transposed: na <= MAX_TRANSPOSED_ANGLES,
            idx: [0; LANES],
            all_angles: batch.angles,
            n_angles: na,
            lengths: batch.lengths,
            n_lengths: nl,
        };
        for start in (0..n).step_by(LANES) {
            let valid = (n - start).min(LANES);
            let idx: [usize; LANES] = std::array::from_fn(|i| start + i.min(valid - 1));
            g.load(idx);
            root_lanes(&mut root, &batch.roots, &idx);
            for (f, c) in self.compiled.iter().enumerate() {
                let t = frame_lanes(c, &root, &mut slots, &mut leaf, &g);
                let at = f * n + start;
                write_lanes(&mut out.x, at, &t[0], valid);
                write_lanes(&mut out.y, at, &t[1], valid);
                write_lanes(&mut out.z, at, &t[2], valid);
            }
        }
        Ok(())
    }

    /// The input checks of [`fk_batch`](Self::fk_batch) for a batch of `n`
    /// poses (all but the output's): lengths, then finiteness.
    pub(crate) fn check_batch(&self, batch: &PoseBatch<'_>, n: usize) -> Result<(), Error> {
        let (na, nl) = (self.n_angles(), self.n_lengths());
        check_len("angles", n * na, batch.angles.len())?;
        match batch.lengths {
            BatchLengths::Shared(l) => check_len("lengths", nl, l.len())?,
            BatchLengths::PerPose(l) => check_len("lengths", n * nl, l.len())?,
        }
        match batch.roots {
            BatchRoots::Shared(_) => {}
            BatchRoots::PerPose(r) => check_len("roots", n, r.len())?,
            BatchRoots::Params(r) => check_len("roots", n * 6, r.len())?,
        }
        if let Some(index) = first_non_finite(batch.angles) {
            return Err(Error::NonFiniteInput {
                what: "angles",
                index,
            });
        }
        let (BatchLengths::Shared(l) | BatchLengths::PerPose(l)) = batch.lengths;
        if let Some(index) = first_non_finite(l) {
            return Err(Error::NonFiniteInput {
                what: "lengths",
                index,
            });
        }
        let root_bad = match batch.roots {
            BatchRoots::Shared(a) => first_non_finite(&a.to_cols_array()),
            BatchRoots::PerPose(r) => r.iter().position(|a| !a.is_finite()).map(|p| p * 12),
            BatchRoots::Params(r) => first_non_finite(r),
        };
        if let Some(index) = root_bad {
            return Err(Error::NonFiniteInput {
                what: "root",
                index,
            });
        }
        Ok(())
    }
}
