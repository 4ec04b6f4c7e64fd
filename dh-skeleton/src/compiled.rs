//! The f32 form of a validated table that the fast and batched paths run.
//!
//! Built once by [`KinematicTree::new`](crate::KinematicTree::new): constants
//! are converted to f32, twists of 0 and +-90 degrees and fixed rotations that
//! are signed permutations become column shuffles (no arithmetic), and each
//! frame that has children gets a slot in a small stack buffer, reused as soon
//! as its last child has been computed.

use crate::error::Error;
use crate::spec::{FrameKind, FrameSpec, Param};

/// The most frame transforms the fast paths keep at once (frames whose
/// children are still to come). A depth-first table needs about one per open
/// branch; the human model needs 4.
pub const MAX_LIVE_TRANSFORMS: usize = 32;

/// Where a frame's parent transform is read from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Src {
    /// The root transform.
    Root,
    /// A slot of the live-transform buffer.
    Slot(usize),
}

/// A distance in f32.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum CParam {
    Zero,
    Const(f32),
    Length { slot: usize, scale: f32 },
}

/// The twist of a DH row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Alpha {
    /// `alpha = 0`: the Rz-rotated frame as is.
    Zero,
    /// `alpha = +90 deg`: new y = old z, new z = -(Rz-rotated y).
    PlusHalfPi,
    /// `alpha = -90 deg`: new y = -old z, new z = Rz-rotated y.
    MinusHalfPi,
    /// Any other twist.
    General { c: f32, s: f32 },
}

/// A fixed rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Rot {
    Identity,
    /// Column `j` of the result is `sign_j` times column `idx_j` of the parent.
    Perm([(usize, f32); 3]),
    /// General rotation, by columns.
    General([[f32; 3]; 3]),
}

/// The operation that computes a frame from its parent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Op {
    Fixed {
        rot: Rot,
        t: [CParam; 3],
    },
    Dh {
        angle: Option<usize>,
        sign: f32,
        offset: f32,
        const_sc: (f32, f32),
        d: CParam,
        a: CParam,
        alpha: Alpha,
    },
}

/// One compiled frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CompiledFrame {
    pub src: Src,
    /// The slot this frame's transform is stored in, if it has children.
    pub store: Option<usize>,
    pub op: Op,
}

fn cparam(p: &Param) -> CParam {
    match *p {
        Param::Const(0.0) => CParam::Zero,
        Param::Const(c) => CParam::Const(c as f32),
        Param::Length { scale: 0.0, .. } => CParam::Zero,
        Param::Length { slot, scale } => CParam::Length {
            slot,
            scale: scale as f32,
        },
    }
}

fn alpha_kind(alpha: f64) -> Alpha {
    let (s, c) = alpha.sin_cos();
    const EPS: f64 = 1e-12;
    if s.abs() < EPS && c > 0.0 {
        Alpha::Zero
    } else if c.abs() < EPS && s > 0.0 {
        Alpha::PlusHalfPi
    } else if c.abs() < EPS && s < 0.0 {
        Alpha::MinusHalfPi
    } else {
        Alpha::General {
            c: c as f32,
            s: s as f32,
        }
    }
}

fn rot_kind(r: &[[f64; 3]; 3]) -> Rot {
    const EPS: f64 = 1e-12;
    let mut perm = [(0usize, 1.0f32); 3];
    let mut is_perm = true;
    for (j, slot) in perm.iter_mut().enumerate() {
        let big: Vec<usize> = (0..3).filter(|&i| r[i][j].abs() > EPS).collect();
        if big.len() == 1 && (r[big[0]][j].abs() - 1.0).abs() < EPS {
            *slot = (big[0], r[big[0]][j].signum() as f32);
        } else {
            is_perm = false;
        }
    }
    if is_perm {
        if perm == [(0, 1.0), (1, 1.0), (2, 1.0)] {
            Rot::Identity
        } else {
            Rot::Perm(perm)
        }
    } else {
        Rot::General([0, 1, 2].map(|j| [0, 1, 2].map(|i| r[i][j] as f32)))
    }
}

/// Compiles a validated table; fails only when more than
/// [`MAX_LIVE_TRANSFORMS`] transforms would be live at once.
pub(crate) fn compile(frames: &[FrameSpec]) -> Result<Vec<CompiledFrame>, Error> {
    let n = frames.len();
    let mut last_child: Vec<Option<usize>> = vec![None; n];
    for (i, f) in frames.iter().enumerate() {
        if let Some(p) = f.parent {
            last_child[p] = Some(i);
        }
    }
    let mut slot_of: Vec<Option<usize>> = vec![None; n];
    let mut free: Vec<usize> = (0..MAX_LIVE_TRANSFORMS).rev().collect();
    let mut out = Vec::with_capacity(n);
    for (i, f) in frames.iter().enumerate() {
        let src = match f.parent {
            None => Src::Root,
            // A parent has a child (this frame), so it was given a slot.
            Some(p) => Src::Slot(slot_of[p].unwrap_or_default()),
        };
        // The frame's own slot is taken before its parent's is released, so
        // a frame is never written over the transform it is computed from.
        let store = if last_child[i].is_some() {
            Some(free.pop().ok_or(Error::TooManyLiveTransforms {
                frame: i,
                max: MAX_LIVE_TRANSFORMS,
            })?)
        } else {
            None
        };
        if let (Some(p), Src::Slot(s)) = (f.parent, src) {
            if last_child[p] == Some(i) {
                free.push(s);
            }
        }
        slot_of[i] = store;
        let op = match &f.kind {
            FrameKind::Fixed {
                rotation,
                translation,
            } => Op::Fixed {
                rot: rot_kind(rotation),
                t: [
                    cparam(&translation[0]),
                    cparam(&translation[1]),
                    cparam(&translation[2]),
                ],
            },
            FrameKind::Dh(row) => {
                let (s, c) = row.offset.sin_cos();
                Op::Dh {
                    angle: row.angle,
                    sign: row.sign as f32,
                    offset: row.offset as f32,
                    const_sc: (s as f32, c as f32),
                    d: cparam(&row.d),
                    a: cparam(&row.a),
                    alpha: alpha_kind(row.alpha),
                }
            }
        };
        out.push(CompiledFrame { src, store, op });
    }
    Ok(out)
}
