//! The table a [`KinematicTree`](crate::KinematicTree) is built from.

use nalgebra::{Matrix3, Matrix4, Vector3};

use crate::dh::dh_transform;

/// A distance in the table: a constant, or a multiple of one of the tree's
/// length slots, so that a new subject needs new lengths but no new table.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Param {
    /// A constant distance in metres.
    Const(f64),
    /// `scale * l[slot]`.
    Length {
        /// Index into the length vector `l`.
        slot: usize,
        /// Factor applied to the length (1 for the whole length, 0.5 for a
        /// midpoint, -1 for the opposite direction).
        scale: f64,
    },
}

impl Param {
    /// The constant 0.
    pub const ZERO: Param = Param::Const(0.0);

    /// The whole length `l[slot]`.
    #[must_use]
    pub const fn length(slot: usize) -> Param {
        Param::Length { slot, scale: 1.0 }
    }

    /// `scale * l[slot]`.
    #[must_use]
    pub const fn scaled(slot: usize, scale: f64) -> Param {
        Param::Length { slot, scale }
    }

    /// The value for the length vector `l`, `None` if the slot is out of range.
    #[must_use]
    pub fn value(&self, l: &[f64]) -> Option<f64> {
        match *self {
            Param::Const(c) => Some(c),
            Param::Length { slot, scale } => l.get(slot).map(|v| scale * v),
        }
    }
}

/// One standard-DH row (eq. 19): `A = Rz(theta) Tz(d) Tx(a) Rx(alpha)` with
/// `theta = sign * q[angle] + offset` (or `theta = offset` for a row that is
/// driven by no angle).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DhRow {
    /// The index `k` of the driving angle `q[k]`, or `None` for a constant
    /// `theta`.
    pub angle: Option<usize>,
    /// Factor on the angle, usually `+1` or `-1` (mirrored limbs).
    pub sign: f64,
    /// Constant added to `theta`, radians.
    pub offset: f64,
    /// Offset along the previous z axis.
    pub d: Param,
    /// Offset along the new x axis.
    pub a: Param,
    /// Twist about the new x axis, radians.
    pub alpha: f64,
}

impl DhRow {
    /// A revolute row driven by `q[angle]`.
    #[must_use]
    pub const fn revolute(
        angle: usize,
        sign: f64,
        offset: f64,
        d: Param,
        a: Param,
        alpha: f64,
    ) -> Self {
        DhRow {
            angle: Some(angle),
            sign,
            offset,
            d,
            a,
            alpha,
        }
    }

    /// `theta` for the angle vector `q`, `None` if the angle index is out of
    /// range.
    #[must_use]
    pub fn theta(&self, q: &[f64]) -> Option<f64> {
        match self.angle {
            None => Some(self.offset),
            Some(k) => q.get(k).map(|v| self.sign * v + self.offset),
        }
    }

    /// The resolved `[theta, d, a, alpha]` for angles `q` and lengths `l`,
    /// `None` if an index is out of range.
    #[must_use]
    pub fn resolve(&self, q: &[f64], l: &[f64]) -> Option<[f64; 4]> {
        Some([
            self.theta(q)?,
            self.d.value(l)?,
            self.a.value(l)?,
            self.alpha,
        ])
    }
}

/// What a frame is relative to its parent.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum FrameKind {
    /// A rigid transform `[R t; 0 1]` whose rotation is constant and whose
    /// translation entries may refer to length slots.
    Fixed {
        /// The rotation, row-major (`rotation[row][col]`); must be proper
        /// (orthonormal, det +1).
        rotation: [[f64; 3]; 3],
        /// The translation (x, y, z) in the parent frame.
        translation: [Param; 3],
    },
    /// A standard-DH row (eq. 19).
    Dh(DhRow),
}

/// The rotation of a fixed frame that does not rotate.
pub const IDENTITY_ROTATION: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// One frame of the table: its parent and its transform relative to it.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FrameSpec {
    /// The parent frame's index, which must be smaller than this frame's;
    /// `None` hangs the frame from the root transform (body to camera).
    pub parent: Option<usize>,
    /// The transform from this frame to its parent.
    pub kind: FrameKind,
}

impl FrameSpec {
    /// A fixed frame.
    #[must_use]
    pub const fn fixed(
        parent: Option<usize>,
        rotation: [[f64; 3]; 3],
        translation: [Param; 3],
    ) -> Self {
        FrameSpec {
            parent,
            kind: FrameKind::Fixed {
                rotation,
                translation,
            },
        }
    }

    /// A DH frame.
    #[must_use]
    pub const fn dh(parent: Option<usize>, row: DhRow) -> Self {
        FrameSpec {
            parent,
            kind: FrameKind::Dh(row),
        }
    }

    /// The local transform (this frame to its parent) for angles `q` and
    /// lengths `l`; `None` if an index is out of range.
    #[must_use]
    pub fn local_transform(&self, q: &[f64], l: &[f64]) -> Option<Matrix4<f64>> {
        match &self.kind {
            FrameKind::Dh(row) => {
                let [theta, d, a, alpha] = row.resolve(q, l)?;
                Some(dh_transform(theta, d, a, alpha))
            }
            FrameKind::Fixed {
                rotation,
                translation,
            } => {
                let r = Matrix3::from_fn(|i, j| rotation[i][j]);
                let t = Vector3::new(
                    translation[0].value(l)?,
                    translation[1].value(l)?,
                    translation[2].value(l)?,
                );
                let mut m = r.to_homogeneous();
                m.fixed_view_mut::<3, 1>(0, 3).copy_from(&t);
                Some(m)
            }
        }
    }
}
