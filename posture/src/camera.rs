//! Pinhole camera intrinsics, back-projection and projection.
//!
//! The camera frame follows OpenCV: x to the right of the image, y down the
//! image, z forward along the optical axis, metres.

use glam::Vec3;

use crate::Error;

/// The largest image side [`Intrinsics::check_plausible`] accepts, pixels.
pub const MAX_IMAGE_SIDE: u32 = 16_384;

/// Pinhole intrinsics of a depth camera, as stored in `intrinsics.json`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Intrinsics {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Focal length along x, pixels.
    pub fx: f64,
    /// Focal length along y, pixels.
    pub fy: f64,
    /// Principal point x, pixels.
    pub cx: f64,
    /// Principal point y, pixels.
    pub cy: f64,
    /// Metres per depth unit (0.001: the PNG stores millimetres).
    pub depth_scale: f64,
}

impl Intrinsics {
    /// Intrinsics with the given size, a focal length `f` (pixels), the
    /// principal point at the image centre and millimetre depth.
    #[must_use]
    pub fn centered(width: u32, height: u32, f: f64) -> Self {
        Intrinsics {
            width,
            height,
            fx: f,
            fy: f,
            cx: f64::from(width) / 2.0,
            cy: f64::from(height) / 2.0,
            depth_scale: 0.001,
        }
    }

    /// Checks that the size is non-zero and every value finite, focal lengths
    /// and depth scale positive.
    pub fn validate(&self) -> Result<(), Error> {
        let bad = |what: &str| Error::InvalidIntrinsics {
            reason: what.to_owned(),
        };
        if self.width == 0 || self.height == 0 {
            return Err(bad("width and height must be positive"));
        }
        for (name, v) in [
            ("fx", self.fx),
            ("fy", self.fy),
            ("depth_scale", self.depth_scale),
        ] {
            if !v.is_finite() || v <= 0.0 {
                return Err(bad(&format!("{name} must be finite and positive, got {v}")));
            }
        }
        for (name, v) in [("cx", self.cx), ("cy", self.cy)] {
            if !v.is_finite() {
                return Err(bad(&format!("{name} must be finite, got {v}")));
            }
        }
        Ok(())
    }

    /// [`Intrinsics::validate`], and that the values are those of a real
    /// depth camera, so that a typing mistake is caught where it was made
    /// (naming the field) rather than as an empty cloud later:
    /// - width and height at most [`MAX_IMAGE_SIDE`];
    /// - `fx` and `fy` between 1/100 and 100 times the longer image side (a
    ///   field of view of about 0.6 to 178 degrees);
    /// - the principal point no farther than one image size outside the
    ///   image (`-width <= cx <= 2 width`, likewise `cy`);
    /// - `depth_scale` from 1e-6 to 1 metre per unit.
    pub fn check_plausible(&self) -> Result<(), Error> {
        self.validate()?;
        let bad = |what: String| Err(Error::InvalidIntrinsics { reason: what });
        if self.width > MAX_IMAGE_SIDE || self.height > MAX_IMAGE_SIDE {
            return bad(format!(
                "the image is {}x{}, more than {MAX_IMAGE_SIDE} pixels a side",
                self.width, self.height
            ));
        }
        let side = f64::from(self.width.max(self.height));
        for (name, v) in [("fx", self.fx), ("fy", self.fy)] {
            if !(side / 100.0..=side * 100.0).contains(&v) {
                return bad(format!(
                    "{name} = {v} px is not a focal length for a {}x{} image \
                     (expected {} to {} px)",
                    self.width,
                    self.height,
                    side / 100.0,
                    side * 100.0
                ));
            }
        }
        for (name, v, size) in [("cx", self.cx, self.width), ("cy", self.cy, self.height)] {
            let size = f64::from(size);
            if !(-size..=2.0 * size).contains(&v) {
                return bad(format!(
                    "{name} = {v} px is far outside the {}x{} image (expected {} to {} px)",
                    self.width,
                    self.height,
                    -size,
                    2.0 * size
                ));
            }
        }
        if !(1e-6..=1.0).contains(&self.depth_scale) {
            return bad(format!(
                "depth_scale = {} m per unit is outside 1e-6 to 1 (0.001: millimetres)",
                self.depth_scale
            ));
        }
        Ok(())
    }

    /// Back-projects pixel `(u, v)` with depth `z` metres into the camera
    /// frame: `x = (u - cx) z / fx`, `y = (v - cy) z / fy`.
    #[must_use]
    pub fn back_project(&self, u: f64, v: f64, z: f64) -> Vec3 {
        Vec3::new(
            ((u - self.cx) * z / self.fx) as f32,
            ((v - self.cy) * z / self.fy) as f32,
            z as f32,
        )
    }

    /// Projects a camera-frame point to pixel coordinates `(u, v)`; `None`
    /// when the point is not in front of the camera.
    #[must_use]
    pub fn project(&self, p: Vec3) -> Option<(f64, f64)> {
        let z = f64::from(p.z);
        if z <= 1e-9 || !z.is_finite() {
            return None;
        }
        Some((
            self.fx * f64::from(p.x) / z + self.cx,
            self.fy * f64::from(p.y) / z + self.cy,
        ))
    }

    /// Number of pixels of an image of this size.
    #[must_use]
    pub fn pixel_count(&self) -> usize {
        self.width as usize * self.height as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn back_projection_matches_hand_values() {
        let k = Intrinsics {
            width: 320,
            height: 240,
            fx: 285.71,
            fy: 285.71,
            cx: 160.0,
            cy: 120.0,
            depth_scale: 0.001,
        };
        // pixel (445.71, 120) at 2 m: x = 285.71 * 2 / 285.71 = 2 m... scaled
        let p = k.back_project(160.0 + 285.71, 120.0 - 285.71 / 2.0, 2.0);
        assert!((p.x - 2.0).abs() < 1e-5, "{p:?}");
        assert!((p.y + 1.0).abs() < 1e-5, "{p:?}");
        assert!((p.z - 2.0).abs() < 1e-6);
        let (u, v) = k.project(p).unwrap();
        assert!((u - 445.71).abs() < 1e-3 && (v - (120.0 - 142.855)).abs() < 1e-3);
        assert!(k.project(Vec3::new(0.0, 0.0, -1.0)).is_none());
    }

    #[test]
    fn implausible_intrinsics_name_the_field() {
        let good = Intrinsics::centered(320, 240, 285.7);
        assert!(good.check_plausible().is_ok());
        for (k, field) in [
            (Intrinsics { fx: 1e-300, ..good }, "fx"),
            (Intrinsics { fy: 1e9, ..good }, "fy"),
            (Intrinsics { cx: 1e12, ..good }, "cx"),
            (Intrinsics { cy: -500.0, ..good }, "cy"),
            (
                Intrinsics {
                    depth_scale: 10.0,
                    ..good
                },
                "depth_scale",
            ),
            (
                Intrinsics {
                    width: 30_000,
                    ..good
                },
                "30000x240",
            ),
        ] {
            // each passes the basic checks and fails the plausible ones
            assert!(k.validate().is_ok());
            let e = k.check_plausible().unwrap_err().to_string();
            assert!(e.contains(field), "{field}: {e}");
        }
    }

    #[test]
    fn invalid_intrinsics_are_rejected() {
        let mut k = Intrinsics::centered(320, 240, 285.0);
        assert!(k.validate().is_ok());
        k.fx = f64::NAN;
        assert!(matches!(k.validate(), Err(Error::InvalidIntrinsics { .. })));
        let mut k = Intrinsics::centered(0, 240, 285.0);
        assert!(k.validate().is_err());
        k.width = 10;
        k.depth_scale = 0.0;
        assert!(k.validate().is_err());
    }
}
