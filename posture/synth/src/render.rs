//! Ray casting of planes and capsules into a depth buffer.
//!
//! Each pixel `(u, v)` casts the ray through the point that
//! [`Intrinsics::back_project`] gives for it, `((u - cx)/fx, (v - cy)/fy, 1)`,
//! so rendered depths back-project exactly onto the surface. A z-buffer keeps
//! the nearest hit. Planes are intersected analytically for every pixel;
//! each capsule only over the pixels of its projected bounding box. The
//! ray–capsule test is the closed form of Quílez ("Capsule - intersection",
//! iquilezles.org, 2011): the infinite cylinder first, then the sphere at the
//! nearer cap when the hit lies beyond the segment.

use glam::Vec3;

use super::body::CapsuleF;
use posture::{Intrinsics, Plane};

/// Nearest depth that is rendered, metres.
pub(crate) const NEAR: f32 = 0.05;

/// The unit ray direction of every pixel, row-major.
#[derive(Debug, Clone)]
pub(crate) struct Rays {
    width: usize,
    height: usize,
    dirs: Vec<Vec3>,
    k: Intrinsics,
}

impl Rays {
    /// The rays of a camera with intrinsics `k`.
    pub(crate) fn new(k: &Intrinsics) -> Rays {
        let (width, height) = (k.width as usize, k.height as usize);
        let mut dirs = Vec::with_capacity(width * height);
        for v in 0..height {
            for u in 0..width {
                dirs.push(k.back_project(u as f64, v as f64, 1.0).normalize());
            }
        }
        Rays {
            width,
            height,
            dirs,
            k: *k,
        }
    }

    /// Depth of every pixel's nearest hit on `planes` (`INFINITY` where none
    /// is hit in front of the camera).
    pub(crate) fn planes(&self, planes: &[Plane]) -> Vec<f32> {
        let mut z = vec![f32::INFINITY; self.dirs.len()];
        for plane in planes {
            let n = plane.normal();
            let d = plane.offset();
            for (zi, dir) in z.iter_mut().zip(&self.dirs) {
                let den = n.dot(*dir);
                if den.abs() < 1e-9 {
                    continue;
                }
                let t = -d / den;
                let depth = t * dir.z;
                if t > 0.0 && depth >= NEAR && depth < *zi {
                    *zi = depth;
                }
            }
        }
        z
    }

    /// Renders capsules into the depth buffer `z` (nearest hit wins).
    pub(crate) fn capsules(&self, capsules: &[CapsuleF], z: &mut [f32]) {
        for c in capsules {
            let Some((u0, u1, v0, v1)) = self.bounds(c) else {
                continue;
            };
            for v in v0..v1 {
                let row = v * self.width;
                for u in u0..u1 {
                    let i = row + u;
                    let dir = self.dirs[i];
                    if let Some(t) = ray_capsule(dir, c) {
                        let depth = t * dir.z;
                        if depth >= NEAR && depth < z[i] {
                            z[i] = depth;
                        }
                    }
                }
            }
        }
    }

    /// The pixel rectangle `[u0, u1) x [v0, v1)` that holds the projection
    /// of the capsule's bounding box; `None` when it is behind the camera or
    /// off the image.
    fn bounds(&self, c: &CapsuleF) -> Option<(usize, usize, usize, usize)> {
        let lo = c.a.min(c.b) - Vec3::splat(c.r);
        let hi = c.a.max(c.b) + Vec3::splat(c.r);
        if hi.z < NEAR {
            return None;
        }
        if lo.z < NEAR {
            // straddles the camera plane: test every pixel
            return Some((0, self.width, 0, self.height));
        }
        let k = &self.k;
        let (mut umin, mut umax, mut vmin, mut vmax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for z in [lo.z, hi.z] {
            let z = f64::from(z);
            for x in [lo.x, hi.x] {
                let u = k.fx * f64::from(x) / z + k.cx;
                umin = umin.min(u);
                umax = umax.max(u);
            }
            for y in [lo.y, hi.y] {
                let v = k.fy * f64::from(y) / z + k.cy;
                vmin = vmin.min(v);
                vmax = vmax.max(v);
            }
        }
        let clamp = |x: f64, n: usize| x.clamp(0.0, n as f64) as usize;
        let (u0, u1) = (
            clamp(umin.floor(), self.width),
            clamp(umax.ceil() + 1.0, self.width),
        );
        let (v0, v1) = (
            clamp(vmin.floor(), self.height),
            clamp(vmax.ceil() + 1.0, self.height),
        );
        (u0 < u1 && v0 < v1).then_some((u0, u1, v0, v1))
    }
}

/// Distance along the unit ray from the origin with direction `rd` to its
/// first hit on the capsule, if any in front (Quílez 2011).
pub(crate) fn ray_capsule(rd: Vec3, c: &CapsuleF) -> Option<f32> {
    let ba = c.b - c.a;
    let oa = -c.a;
    let baba = ba.dot(ba);
    let bard = ba.dot(rd);
    let baoa = ba.dot(oa);
    let rdoa = rd.dot(oa);
    let oaoa = oa.dot(oa);
    let r2 = c.r * c.r;
    let a = baba - bard * bard;
    let b = baba * rdoa - baoa * bard;
    let cc = baba * oaoa - baoa * baoa - r2 * baba;
    let h = b * b - a * cc;
    if h < 0.0 {
        return None;
    }
    if a > 1e-12 {
        let t = (-b - h.sqrt()) / a;
        let y = baoa + t * bard;
        if y > 0.0 && y < baba {
            return (t > 0.0).then_some(t);
        }
        // beyond the segment: the sphere at the nearer end
        let oc = if y <= 0.0 { oa } else { -c.b };
        return ray_sphere(rd, oc, r2);
    }
    // ray parallel to the axis (or a zero-length segment): the nearer sphere
    let ta = ray_sphere(rd, oa, r2);
    let tb = ray_sphere(rd, -c.b, r2);
    match (ta, tb) {
        (Some(x), Some(y)) => Some(x.min(y)),
        (x, y) => x.or(y),
    }
}

/// First hit of the unit ray from the origin on the sphere of squared radius
/// `r2` centred at `-oc`.
fn ray_sphere(rd: Vec3, oc: Vec3, r2: f32) -> Option<f32> {
    let b = rd.dot(oc);
    let c = oc.dot(oc) - r2;
    let h = b * b - c;
    if h < 0.0 {
        return None;
    }
    let t = -b - h.sqrt();
    (t > 0.0).then_some(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cap(a: [f32; 3], b: [f32; 3], r: f32) -> CapsuleF {
        CapsuleF {
            a: Vec3::from(a),
            b: Vec3::from(b),
            r,
        }
    }

    #[test]
    fn ray_capsule_hand_values() {
        // a horizontal capsule at z = 2 across the optical axis
        let c = cap([-1.0, 0.0, 2.0], [1.0, 0.0, 2.0], 0.1);
        assert!((ray_capsule(Vec3::Z, &c).unwrap() - 1.9).abs() < 1e-6);
        // beyond the end: hits the cap sphere of centre (1, 0, 2)
        let rd = Vec3::new(1.08, 0.0, 2.0).normalize();
        let t = ray_capsule(rd, &c).unwrap();
        let hit = rd * t;
        assert!(((hit - Vec3::new(1.0, 0.0, 2.0)).length() - 0.1).abs() < 1e-5);
        // misses above
        assert!(ray_capsule(Vec3::new(0.0, 0.2, 2.0).normalize(), &c).is_none());
        // along the axis of a capsule pointing at the camera: the near sphere
        let c = cap([0.0, 0.0, 2.0], [0.0, 0.0, 3.0], 0.2);
        assert!((ray_capsule(Vec3::Z, &c).unwrap() - 1.8).abs() < 1e-6);
        // behind the camera: no hit
        let c = cap([-1.0, 0.0, -2.0], [1.0, 0.0, -2.0], 0.1);
        assert!(ray_capsule(Vec3::Z, &c).is_none());
    }

    #[test]
    fn bounded_rendering_equals_testing_every_pixel() {
        let k = Intrinsics::centered(64, 48, 60.0);
        let rays = Rays::new(&k);
        let caps = [
            cap([-0.3, -0.2, 2.0], [0.4, 0.3, 2.5], 0.08),
            cap([0.0, 0.5, 1.0], [0.1, -0.5, 1.2], 0.05),
            cap([-2.0, 0.0, 3.0], [-1.0, 0.0, 0.02], 0.1), // crosses the near plane
        ];
        let mut fast = vec![f32::INFINITY; k.pixel_count()];
        rays.capsules(&caps, &mut fast);
        let mut slow = vec![f32::INFINITY; k.pixel_count()];
        for (i, dir) in rays.dirs.iter().enumerate() {
            for c in &caps {
                if let Some(t) = ray_capsule(*dir, c) {
                    let d = t * dir.z;
                    if d >= NEAR && d < slow[i] {
                        slow[i] = d;
                    }
                }
            }
        }
        assert_eq!(fast, slow);
        assert!(fast.iter().filter(|z| z.is_finite()).count() > 100);
    }

    #[test]
    fn floor_depth_matches_back_projection() {
        let k = Intrinsics::centered(32, 24, 30.0);
        let rays = Rays::new(&k);
        // floor 1 m below the camera (y down): n = (0, -1, 0), d = 1
        let floor = Plane::from_coefficients([0.0, -1.0, 0.0, 1.0]).unwrap();
        let z = rays.planes(&[floor]);
        for v in 0..24u32 {
            for u in 0..32u32 {
                let zi = z[(v * 32 + u) as usize];
                if v as f64 > k.cy {
                    let p = k.back_project(f64::from(u), f64::from(v), f64::from(zi));
                    assert!((p.y - 1.0).abs() < 1e-4, "{u} {v} {p:?}");
                } else {
                    assert!(zi.is_infinite());
                }
            }
        }
    }
}
