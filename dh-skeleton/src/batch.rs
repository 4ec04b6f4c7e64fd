//! The batched path: many poses at once, structure-of-arrays, 8 lanes.
//!
//! A particle swarm evaluates the same tree for hundreds of angle vectors.
//! [`KinematicTree::fk_batch`] takes them in [`PoseBatch`] and processes
//! [`LANES`] poses at a time: every frame's transform is held as 12 arrays of
//! 8 f32 (one value per pose), so each arithmetic step of the fast path
//! (see `fast.rs`) becomes a plain loop over 8 lanes that the compiler turns
//! into SIMD instructions, sines and cosines included (`trig.rs`). No
//! `unsafe`, no intrinsics, no allocation.

use glam::{Affine3A, Vec3};

use crate::compiled::{Alpha, CParam, Op, Rot, Src, MAX_LIVE_TRANSFORMS};
use crate::error::Error;
use crate::tree::{check_len, KinematicTree};
use crate::trig::sin_cos_lanes;

/// Poses per SIMD group of the batched path.
pub const LANES: usize = 8;

type L = [f32; LANES];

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

    /// All x, y and z coordinates, frame-major (see the type's docs).
    #[must_use]
    pub fn as_slices(&self) -> (&[f32], &[f32], &[f32]) {
        (&self.x, &self.y, &self.z)
    }
}

/// A transform on 8 lanes: `r[col][component]`, `t[component]`.
#[derive(Clone, Copy)]
struct LaneAffine {
    r: [[L; 3]; 3],
    t: [L; 3],
}

const ZERO: L = [0.0; LANES];

impl LaneAffine {
    const IDENTITY: LaneAffine = LaneAffine {
        r: [
            [[1.0; LANES], ZERO, ZERO],
            [ZERO, [1.0; LANES], ZERO],
            [ZERO, ZERO, [1.0; LANES]],
        ],
        t: [ZERO; 3],
    };
}

#[inline(always)]
fn splat(v: f32) -> L {
    [v; LANES]
}

/// `acc += a * s` per lane.
#[inline(always)]
fn madd3(acc: &mut [L; 3], a: &[L; 3], s: &L) {
    for k in 0..3 {
        for i in 0..LANES {
            acc[k][i] += a[k][i] * s[i];
        }
    }
}

/// `a * sa + b * sb` per lane.
#[inline(always)]
fn lin2(a: &[L; 3], sa: &L, b: &[L; 3], sb: &L) -> [L; 3] {
    let mut out = [ZERO; 3];
    for k in 0..3 {
        for i in 0..LANES {
            out[k][i] = a[k][i] * sa[i] + b[k][i] * sb[i];
        }
    }
    out
}

#[inline(always)]
fn neg3(a: &[L; 3]) -> [L; 3] {
    let mut out = *a;
    for v in out.iter_mut().flatten() {
        *v = -*v;
    }
    out
}

#[inline(always)]
fn scale3(a: &[L; 3], s: f32) -> [L; 3] {
    let mut out = *a;
    for v in out.iter_mut().flatten() {
        *v *= s;
    }
    out
}

/// The per-group view of a batch: which pose each lane reads.
struct Group<'a> {
    idx: [usize; LANES],
    angles: &'a [f32],
    n_angles: usize,
    lengths: BatchLengths<'a>,
    n_lengths: usize,
}

impl Group<'_> {
    #[inline(always)]
    fn param(&self, p: CParam) -> L {
        match p {
            CParam::Zero => ZERO,
            CParam::Const(c) => splat(c),
            CParam::Length { slot, scale } => match self.lengths {
                BatchLengths::Shared(l) => splat(scale * l[slot]),
                BatchLengths::PerPose(l) => self.idx.map(|p| scale * l[p * self.n_lengths + slot]),
            },
        }
    }

    #[inline(always)]
    fn theta(&self, k: usize, sign: f32, offset: f32) -> L {
        self.idx
            .map(|p| sign * self.angles[p * self.n_angles + k] + offset)
    }
}

#[inline(always)]
fn step(op: &Op, p: &LaneAffine, g: &Group<'_>, need_rot: bool) -> LaneAffine {
    let [p0, p1, p2] = &p.r;
    match *op {
        Op::Dh {
            angle,
            sign,
            offset,
            const_sc,
            d,
            a,
            alpha,
        } => {
            let (s, c) = match angle {
                Some(k) => sin_cos_lanes(&g.theta(k, sign, offset)),
                None => (splat(const_sc.0), splat(const_sc.1)),
            };
            let c0 = lin2(p0, &c, p1, &s);
            let mut t = p.t;
            if d != CParam::Zero {
                madd3(&mut t, p2, &g.param(d));
            }
            if a != CParam::Zero {
                madd3(&mut t, &c0, &g.param(a));
            }
            if !need_rot {
                return LaneAffine { r: p.r, t };
            }
            let ns = s.map(|v| -v);
            let c1 = lin2(p1, &c, p0, &ns);
            let (y, z) = match alpha {
                Alpha::Zero => (c1, *p2),
                Alpha::PlusHalfPi => (*p2, neg3(&c1)),
                Alpha::MinusHalfPi => (neg3(p2), c1),
                Alpha::General { c: ca, s: sa } => (
                    lin2(&c1, &splat(ca), p2, &splat(sa)),
                    lin2(p2, &splat(ca), &c1, &splat(-sa)),
                ),
            };
            LaneAffine { r: [c0, y, z], t }
        }
        Op::Fixed { rot, t: tf } => {
            let mut t = p.t;
            for (axis, tp) in p.r.iter().zip(tf) {
                if tp != CParam::Zero {
                    madd3(&mut t, axis, &g.param(tp));
                }
            }
            if !need_rot {
                return LaneAffine { r: p.r, t };
            }
            let r = match rot {
                Rot::Identity => p.r,
                Rot::Perm(perm) => perm.map(|(i, s)| scale3(&p.r[i], s)),
                Rot::General(cols) => cols.map(|col| {
                    let mut out = [ZERO; 3];
                    for (axis, w) in p.r.iter().zip(col) {
                        madd3(&mut out, axis, &splat(w));
                    }
                    out
                }),
            };
            LaneAffine { r, t }
        }
    }
}

/// The root transforms of one group.
fn root_lanes(roots: &BatchRoots<'_>, idx: &[usize; LANES]) -> LaneAffine {
    let mut out = LaneAffine::IDENTITY;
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
            let get = |j: usize| idx.map(|pose| p[pose * 6 + j]);
            let (sx, cx) = sin_cos_lanes(&get(3));
            let (sy, cy) = sin_cos_lanes(&get(4));
            let (sz, cz) = sin_cos_lanes(&get(5));
            out.t = [get(0), get(1), get(2)];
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
    out
}

fn first_non_finite(v: &[f32]) -> Option<usize> {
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
        if n == 0 {
            return Ok(());
        }
        let mut slots = [LaneAffine::IDENTITY; MAX_LIVE_TRANSFORMS];
        for start in (0..n).step_by(LANES) {
            let valid = (n - start).min(LANES);
            let idx: [usize; LANES] = std::array::from_fn(|i| start + i.min(valid - 1));
            let g = Group {
                idx,
                angles: batch.angles,
                n_angles: na,
                lengths: batch.lengths,
                n_lengths: nl,
            };
            let root = root_lanes(&batch.roots, &idx);
            for (f, c) in self.compiled.iter().enumerate() {
                let parent = match c.src {
                    Src::Root => &root,
                    Src::Slot(s) => &slots[s],
                };
                let m = step(&c.op, parent, &g, c.store.is_some());
                let at = f * n + start;
                out.x[at..at + valid].copy_from_slice(&m.t[0][..valid]);
                out.y[at..at + valid].copy_from_slice(&m.t[1][..valid]);
                out.z[at..at + valid].copy_from_slice(&m.t[2][..valid]);
                if let Some(s) = c.store {
                    slots[s] = m;
                }
            }
        }
        Ok(())
    }
}
