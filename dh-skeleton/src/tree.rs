//! The validated kinematic tree and its f64 reference forward kinematics.

use nalgebra::Matrix4;

use crate::compiled::{compile, CompiledFrame};
use crate::error::Error;
use crate::spec::{FrameKind, FrameSpec, Param};

/// A validated, immutable table of frames in topological order (parents
/// first), each a fixed rigid transform or a standard-DH row (eq. 19) driven
/// by one of `n_angles` angles, with distances that may refer to one of
/// `n_lengths` length slots.
///
/// The tree holds no state: angles, lengths and the root transform (body
/// frame to camera frame) are passed to each forward-kinematics call, which
/// writes into the caller's buffer and allocates nothing. The tree is
/// `Send + Sync` and can be shared by any number of threads.
///
/// Three forward-kinematics paths agree within 1e-5 m (tested):
/// [`fk_reference`](Self::fk_reference) (f64, nalgebra, the eq. 19 matrices
/// multiplied as written), [`fk_fast`](Self::fk_fast) (f32, glam) and
/// [`fk_batch`](Self::fk_batch) (f32, many poses at once in
/// structure-of-arrays form). For poses that differ from a reference pose
/// only in some angles, [`fk_batch_moving`](Self::fk_batch_moving) computes
/// only the frames that depend on them, bit for bit as `fk_batch` does.
#[derive(Debug, Clone)]
pub struct KinematicTree {
    frames: Vec<FrameSpec>,
    n_angles: usize,
    n_lengths: usize,
    pub(crate) compiled: Vec<CompiledFrame>,
}

impl PartialEq for KinematicTree {
    fn eq(&self, other: &Self) -> bool {
        self.frames == other.frames
            && self.n_angles == other.n_angles
            && self.n_lengths == other.n_lengths
    }
}

/// A frame's local transform resolved for given angles and lengths (see
/// [`KinematicTree::resolve`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ResolvedFrame {
    /// A fixed frame: its 4x4 transform to the parent.
    Fixed(Matrix4<f64>),
    /// A DH frame: `[theta, d, a, alpha]` (radians, metres).
    Dh([f64; 4]),
}

impl KinematicTree {
    /// Validates a table: at least one frame; every parent precedes its child;
    /// every angle index `< n_angles` and length slot `< n_lengths`; every
    /// constant finite; every fixed rotation proper. Each broken rule is its
    /// own [`Error`] variant naming the first offending frame.
    ///
    /// # Errors
    /// [`Error::NoFrames`], [`Error::ParentNotBefore`],
    /// [`Error::AngleOutOfRange`], [`Error::LengthOutOfRange`],
    /// [`Error::NonFiniteValue`], [`Error::NotARotation`],
    /// [`Error::TooManyLiveTransforms`].
    pub fn new(frames: Vec<FrameSpec>, n_angles: usize, n_lengths: usize) -> Result<Self, Error> {
        if frames.is_empty() {
            return Err(Error::NoFrames);
        }
        for (i, f) in frames.iter().enumerate() {
            validate_frame(i, f, n_angles, n_lengths)?;
        }
        let compiled = compile(&frames)?;
        Ok(KinematicTree {
            frames,
            n_angles,
            n_lengths,
            compiled,
        })
    }

    /// Number of frames (the length of every output buffer).
    #[must_use]
    pub fn frame_count(&self) -> usize {
        self.frames.len()
    }

    /// Number of angles `q` the tree expects.
    #[must_use]
    pub fn n_angles(&self) -> usize {
        self.n_angles
    }

    /// Number of length slots `l` the tree expects.
    #[must_use]
    pub fn n_lengths(&self) -> usize {
        self.n_lengths
    }

    /// The table, in order.
    #[must_use]
    pub fn frames(&self) -> &[FrameSpec] {
        &self.frames
    }

    /// A frame's local transform for angles `q` and lengths `l`, as the FK
    /// example prints it.
    ///
    /// # Errors
    /// [`Error::FrameOutOfRange`], or the input errors of
    /// [`fk_reference`](Self::fk_reference).
    pub fn resolve(&self, frame: usize, q: &[f64], l: &[f64]) -> Result<ResolvedFrame, Error> {
        check_inputs_f64(self, q, l)?;
        let spec = self.frames.get(frame).ok_or(Error::FrameOutOfRange {
            frame,
            frame_count: self.frames.len(),
        })?;
        // Indices were validated at construction and the input lengths just now.
        let wrong = || Error::FrameOutOfRange {
            frame,
            frame_count: self.frames.len(),
        };
        match &spec.kind {
            FrameKind::Dh(row) => row.resolve(q, l).map(ResolvedFrame::Dh).ok_or_else(wrong),
            FrameKind::Fixed { .. } => spec
                .local_transform(q, l)
                .map(ResolvedFrame::Fixed)
                .ok_or_else(wrong),
        }
    }

    /// The f64 reference path: writes each frame's world transform (the
    /// frame to the camera) into `out[i] = W(parent) * A_i`, with
    /// `W(None) = root` and `A_i` the eq. 19 matrix of
    /// [`dh_transform`](crate::dh_transform) (or the fixed transform), multiplied
    /// as written. A frame's origin is `out[i].column(3)`.
    ///
    /// # Errors
    /// [`Error::WrongLength`] if `q`, `l` or `out` do not have
    /// `n_angles`, `n_lengths`, `frame_count` entries;
    /// [`Error::NonFiniteInput`] for a NaN or infinite angle, length or root
    /// entry.
    pub fn fk_reference(
        &self,
        q: &[f64],
        l: &[f64],
        root: &Matrix4<f64>,
        out: &mut [Matrix4<f64>],
    ) -> Result<(), Error> {
        check_inputs_f64(self, q, l)?;
        if let Some(index) = root.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFiniteInput {
                what: "root",
                index,
            });
        }
        check_len("output", self.frames.len(), out.len())?;
        for (i, spec) in self.frames.iter().enumerate() {
            // Validated at construction; the lengths of q and l were checked above.
            let local = spec.local_transform(q, l).ok_or(Error::FrameOutOfRange {
                frame: i,
                frame_count: self.frames.len(),
            })?;
            let base = match spec.parent {
                None => *root,
                Some(p) => out[p],
            };
            out[i] = base * local;
        }
        Ok(())
    }
}

pub(crate) fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), Error> {
    if expected == got {
        Ok(())
    } else {
        Err(Error::WrongLength {
            what,
            expected,
            got,
        })
    }
}

fn check_inputs_f64(tree: &KinematicTree, q: &[f64], l: &[f64]) -> Result<(), Error> {
    check_len("angles", tree.n_angles, q.len())?;
    check_len("lengths", tree.n_lengths, l.len())?;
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

fn finite(frame: usize, field: &'static str, value: f64) -> Result<(), Error> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Error::NonFiniteValue {
            frame,
            field,
            value,
        })
    }
}

fn validate_param(
    frame: usize,
    field: &'static str,
    p: &Param,
    n_lengths: usize,
) -> Result<(), Error> {
    match *p {
        Param::Const(c) => finite(frame, field, c),
        Param::Length { slot, scale } => {
            if slot >= n_lengths {
                return Err(Error::LengthOutOfRange {
                    frame,
                    slot,
                    n_lengths,
                });
            }
            finite(frame, field, scale)
        }
    }
}

fn validate_frame(i: usize, f: &FrameSpec, n_angles: usize, n_lengths: usize) -> Result<(), Error> {
    if let Some(parent) = f.parent {
        if parent >= i {
            return Err(Error::ParentNotBefore { frame: i, parent });
        }
    }
    match &f.kind {
        FrameKind::Dh(row) => {
            if let Some(angle) = row.angle {
                if angle >= n_angles {
                    return Err(Error::AngleOutOfRange {
                        frame: i,
                        angle,
                        n_angles,
                    });
                }
            }
            finite(i, "sign", row.sign)?;
            finite(i, "offset", row.offset)?;
            finite(i, "alpha", row.alpha)?;
            validate_param(i, "d", &row.d, n_lengths)?;
            validate_param(i, "a", &row.a, n_lengths)?;
        }
        FrameKind::Fixed {
            rotation,
            translation,
        } => {
            for v in rotation.iter().flatten() {
                finite(i, "rotation", *v)?;
            }
            if !is_proper_rotation(rotation) {
                return Err(Error::NotARotation { frame: i });
            }
            for p in translation {
                validate_param(i, "translation", p, n_lengths)?;
            }
        }
    }
    Ok(())
}

fn is_proper_rotation(r: &[[f64; 3]; 3]) -> bool {
    let m = nalgebra::Matrix3::from_fn(|i, j| r[i][j]);
    let err = (m.transpose() * m - nalgebra::Matrix3::identity())
        .abs()
        .max();
    err < 1e-9 && m.determinant() > 0.0
}
