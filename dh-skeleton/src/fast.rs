//! The fast scalar f32 path (glam): one pose, frame origins only.

use glam::{Affine3A, Mat3A, Vec3A};

use crate::compiled::{Alpha, CParam, Op, Rot, Src, MAX_LIVE_TRANSFORMS};
use crate::error::Error;
use crate::tree::{check_len, KinematicTree};
use crate::trig::sin_cos;

#[inline(always)]
fn value(p: CParam, l: &[f32]) -> f32 {
    match p {
        CParam::Zero => 0.0,
        CParam::Const(c) => c,
        CParam::Length { slot, scale } => scale * l[slot],
    }
}

/// One frame from its parent: the new origin and, if `need_rot`, the new axes.
///
/// For a DH row this is `P * Rz(theta) Tz(d) Tx(a) Rx(alpha)` (eq. 19) with
/// the products expanded: the Rz-rotated axes are `c0 = cos * p0 + sin * p1`,
/// `c1 = cos * p1 - sin * p0`, the origin moves by `d * p2 + a * c0`, and the
/// twist mixes `c1` and `p2`.
#[inline(always)]
pub(crate) fn step(op: &Op, p: &Affine3A, q: &[f32], l: &[f32], need_rot: bool) -> (Mat3A, Vec3A) {
    let (p0, p1, p2) = (p.matrix3.x_axis, p.matrix3.y_axis, p.matrix3.z_axis);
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
                Some(k) => sin_cos(sign * q[k] + offset),
                None => const_sc,
            };
            let c0 = p0 * c + p1 * s;
            let mut t = p.translation;
            if d != CParam::Zero {
                t += p2 * value(d, l);
            }
            if a != CParam::Zero {
                t += c0 * value(a, l);
            }
            if !need_rot {
                return (p.matrix3, t);
            }
            let c1 = p1 * c - p0 * s;
            let (y, z) = match alpha {
                Alpha::Zero => (c1, p2),
                Alpha::PlusHalfPi => (p2, -c1),
                Alpha::MinusHalfPi => (-p2, c1),
                Alpha::General { c: ca, s: sa } => (c1 * ca + p2 * sa, p2 * ca - c1 * sa),
            };
            (Mat3A::from_cols(c0, y, z), t)
        }
        Op::Fixed { rot, t: tf } => {
            let mut t = p.translation;
            for (axis, tp) in [p0, p1, p2].into_iter().zip(tf) {
                if tp != CParam::Zero {
                    t += axis * value(tp, l);
                }
            }
            if !need_rot {
                return (p.matrix3, t);
            }
            let m = match rot {
                Rot::Identity => p.matrix3,
                Rot::Perm(perm) => {
                    let cols = [p0, p1, p2];
                    let col = |(i, s): (usize, f32)| cols[i] * s;
                    Mat3A::from_cols(col(perm[0]), col(perm[1]), col(perm[2]))
                }
                Rot::General(cols) => p.matrix3 * Mat3A::from_cols_array_2d(&cols),
            };
            (m, t)
        }
    }
}

impl KinematicTree {
    /// The fast f32 path (glam): writes each frame's origin in the camera
    /// frame, `out[i] = (root * A_1 * ... * A_i) * 0`, for angles `q`
    /// (radians), lengths `l` (metres) and the root transform (body frame to
    /// camera frame). Agrees with [`fk_reference`](Self::fk_reference) within
    /// 1e-5 m for link lengths up to a few metres (tested). Allocates nothing;
    /// keeps at most [`MAX_LIVE_TRANSFORMS`](crate::MAX_LIVE_TRANSFORMS)
    /// transforms on the stack.
    ///
    /// # Errors
    /// [`Error::WrongLength`] if `q`, `l` or `out` do not have `n_angles`,
    /// `n_lengths`, `frame_count` entries; [`Error::NonFiniteInput`] for a
    /// NaN or infinite angle, length or root entry.
    pub fn fk_fast(
        &self,
        q: &[f32],
        l: &[f32],
        root: &Affine3A,
        out: &mut [Vec3A],
    ) -> Result<(), Error> {
        check_inputs_f32(self, q, l)?;
        if !root.is_finite() {
            let cols = root.to_cols_array();
            let index = cols.iter().position(|v| !v.is_finite()).unwrap_or(0);
            return Err(Error::NonFiniteInput {
                what: "root",
                index,
            });
        }
        check_len("output", self.frame_count(), out.len())?;
        self.fk_fast_unchecked(q, l, root, out);
        Ok(())
    }

    /// [`fk_fast`](Self::fk_fast) without the input checks; the lengths of
    /// `q`, `l` and `out` must be right (they index the buffers), non-finite
    /// values propagate to the output.
    pub(crate) fn fk_fast_unchecked(
        &self,
        q: &[f32],
        l: &[f32],
        root: &Affine3A,
        out: &mut [Vec3A],
    ) {
        let mut slots = [Affine3A::IDENTITY; MAX_LIVE_TRANSFORMS];
        for (c, o) in self.compiled.iter().zip(out.iter_mut()) {
            let parent = match c.src {
                Src::Root => *root,
                Src::Slot(s) => slots[s],
            };
            let (m, t) = step(&c.op, &parent, q, l, c.store.is_some());
            *o = t;
            if let Some(s) = c.store {
                slots[s] = Affine3A {
                    matrix3: m,
                    translation: t,
                };
            }
        }
    }
}

pub(crate) fn check_inputs_f32(tree: &KinematicTree, q: &[f32], l: &[f32]) -> Result<(), Error> {
    check_len("angles", tree.n_angles(), q.len())?;
    check_len("lengths", tree.n_lengths(), l.len())?;
    if let Some(index) = q.iter().position(|v| !v.is_finite()) {
        return Err(Error::NonFiniteInput {
            what: "angles",
            index,
        });
    }
    if let Some(index) = l.iter().position(|v| !v.is_finite()) {
        return Err(Error::NonFiniteInput {
            what: "lengths",
            index,
        });
    }
    Ok(())
}
