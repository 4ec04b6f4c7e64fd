//! The root pose: the rigid transform from the body frame to the camera frame.

use glam::{Affine3A, Mat3A, Vec3A};
use nalgebra::{Matrix3, Matrix4};

/// The root pose of a skeleton: 3 translations and 3 rotation angles that map
/// the body frame (origin `center_hip`, x forward, y left, z up) to the
/// camera frame. It is a separate rigid transform, not extra DH rows.
///
/// `rotation = [rx, ry, rz]` (radians) with `R = Rz(rz) * Ry(ry) * Rx(rx)`;
/// a body point `p` lands at `R p + translation`.
///
/// ```
/// use dh_skeleton::RootPose;
/// let root = RootPose { translation: [1.0, 2.0, 3.0], rotation: [0.0, 0.0, std::f64::consts::FRAC_PI_2] };
/// let m = root.matrix();
/// // the body's x axis (forward) points along the camera's y axis
/// assert!((m[(1, 0)] - 1.0).abs() < 1e-12 && (m[(0, 3)] - 1.0).abs() < 1e-12);
/// let a = root.affine();
/// assert!((a.transform_point3(glam::Vec3::X) - glam::Vec3::new(1.0, 3.0, 3.0)).length() < 1e-6);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RootPose {
    /// Position of the body origin in the camera frame (metres).
    pub translation: [f64; 3],
    /// `[rx, ry, rz]`, radians, `R = Rz(rz) * Ry(ry) * Rx(rx)`.
    pub rotation: [f64; 3],
}

impl RootPose {
    /// The identity: the body frame is the camera frame.
    pub const IDENTITY: RootPose = RootPose {
        translation: [0.0; 3],
        rotation: [0.0; 3],
    };

    /// From `[tx, ty, tz, rx, ry, rz]` (the order of
    /// [`BatchRoots::Params`](crate::BatchRoots::Params)).
    #[must_use]
    pub const fn from_array(p: [f64; 6]) -> Self {
        RootPose {
            translation: [p[0], p[1], p[2]],
            rotation: [p[3], p[4], p[5]],
        }
    }

    /// `[tx, ty, tz, rx, ry, rz]`.
    #[must_use]
    pub const fn to_array(&self) -> [f64; 6] {
        let ([tx, ty, tz], [rx, ry, rz]) = (self.translation, self.rotation);
        [tx, ty, tz, rx, ry, rz]
    }

    /// The rotation `Rz(rz) * Ry(ry) * Rx(rx)`.
    #[must_use]
    pub fn rotation_matrix(&self) -> Matrix3<f64> {
        let [rx, ry, rz] = self.rotation;
        let (sx, cx) = rx.sin_cos();
        let (sy, cy) = ry.sin_cos();
        let (sz, cz) = rz.sin_cos();
        Matrix3::new(
            cz * cy,
            cz * sy * sx - sz * cx,
            cz * sy * cx + sz * sx,
            sz * cy,
            sz * sy * sx + cz * cx,
            sz * sy * cx - cz * sx,
            -sy,
            cy * sx,
            cy * cx,
        )
    }

    /// The 4x4 homogeneous transform (f64), for
    /// [`KinematicTree::fk_reference`](crate::KinematicTree::fk_reference).
    #[must_use]
    pub fn matrix(&self) -> Matrix4<f64> {
        let mut m = self.rotation_matrix().to_homogeneous();
        for (i, t) in self.translation.iter().enumerate() {
            m[(i, 3)] = *t;
        }
        m
    }

    /// The same transform in f32, for
    /// [`KinematicTree::fk_fast`](crate::KinematicTree::fk_fast) and
    /// [`HumanModel::joints`](crate::HumanModel::joints).
    #[must_use]
    pub fn affine(&self) -> Affine3A {
        let r = self.rotation_matrix();
        let col = |j: usize| Vec3A::new(r[(0, j)] as f32, r[(1, j)] as f32, r[(2, j)] as f32);
        let [tx, ty, tz] = self.translation;
        Affine3A {
            matrix3: Mat3A::from_cols(col(0), col(1), col(2)),
            translation: Vec3A::new(tx as f32, ty as f32, tz as f32),
        }
    }
}
