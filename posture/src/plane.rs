//! Planes in the camera frame (the floor).

use glam::Vec3;

use crate::Error;

/// A plane `n . p + d = 0` with a unit normal `n`; for the floor, `n` points
/// up (away from the floor), so [`Plane::height`] is the height above it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    normal: Vec3,
    d: f32,
}

impl Plane {
    /// A plane from the coefficients `[a, b, c, d]` of `a x + b y + c z + d = 0`
    /// (as in `sequence.json`); the normal is normalised.
    pub fn from_coefficients(c: [f64; 4]) -> Result<Self, Error> {
        if c.iter().any(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                what: "plane coefficients".into(),
            });
        }
        let n = Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32);
        let len = n.length();
        if len < 1e-6 {
            return Err(Error::InvalidParameter {
                name: "floor",
                reason: "the plane normal (a, b, c) is zero".into(),
            });
        }
        Ok(Plane {
            normal: n / len,
            d: c[3] as f32 / len,
        })
    }

    /// The plane through `point` with normal `normal` (normalised here).
    pub fn from_point_normal(point: Vec3, normal: Vec3) -> Result<Self, Error> {
        let n = normal.normalize_or_zero();
        if n == Vec3::ZERO || !point.is_finite() {
            return Err(Error::InvalidParameter {
                name: "plane",
                reason: "zero normal or non-finite point".into(),
            });
        }
        Ok(Plane {
            normal: n,
            d: -n.dot(point),
        })
    }

    /// The unit normal (up, for a floor).
    #[must_use]
    pub fn normal(&self) -> Vec3 {
        self.normal
    }

    /// The offset `d`.
    #[must_use]
    pub fn offset(&self) -> f32 {
        self.d
    }

    /// Signed distance of `p` from the plane, positive on the normal's side.
    #[must_use]
    pub fn height(&self, p: Vec3) -> f32 {
        self.normal.dot(p) + self.d
    }

    /// The coefficients `[a, b, c, d]`.
    #[must_use]
    pub fn coefficients(&self) -> [f64; 4] {
        [
            f64::from(self.normal.x),
            f64::from(self.normal.y),
            f64::from(self.normal.z),
            f64::from(self.d),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn height_above_a_floor() {
        // floor 1.2 m below a camera looking along z, y down: n = (0,-1,0), d = 1.2
        let p = Plane::from_coefficients([0.0, -2.0, 0.0, 2.4]).unwrap();
        assert!((p.height(Vec3::new(0.3, 1.2, 2.0))).abs() < 1e-6);
        assert!((p.height(Vec3::new(0.0, 0.2, 3.0)) - 1.0).abs() < 1e-6);
        assert!(Plane::from_coefficients([0.0, 0.0, 0.0, 1.0]).is_err());
        assert!(Plane::from_coefficients([f64::NAN, 1.0, 0.0, 1.0]).is_err());
    }
}
