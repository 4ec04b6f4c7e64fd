//! Depth rasterisation of triangles into the same depth buffer the ray
//! caster fills (`render.rs`).
//!
//! Each triangle is projected with the pinhole intrinsics; the pixels
//! `(u, v)` of its bounding box whose centre lies inside it (edge functions,
//! Pineda, "A parallel algorithm for polygon rasterization", SIGGRAPH 1988)
//! get the depth of the triangle's plane along that pixel's ray. That depth
//! is exact: the inverse depth `1/z` is affine in the image over a plane, so
//! interpolating `1/z` by the screen-space barycentric weights gives the
//! `z` a ray cast through `(u, v)` would hit. A z-buffer keeps the nearest.
//! A triangle with a corner nearer than [`NEAR`] is skipped (the body is
//! metres away; nothing is clipped), as are triangles of zero image area.
//! Pixels on a shared edge may be written by both triangles; with a
//! minimum that is harmless, so no tie rule is needed. The order of the
//! triangles does not change the result.

use glam::Vec3;

use super::render::NEAR;
use posture::Intrinsics;

/// Rasterises `triangles` (corners indexing `vertices`, camera frame,
/// metres) into the row-major depth buffer `z` of the camera `k`, keeping
/// the nearest depth per pixel.
pub(crate) fn rasterise(k: &Intrinsics, vertices: &[Vec3], triangles: &[[u32; 3]], z: &mut [f32]) {
    let (w, h) = (k.width as usize, k.height as usize);
    debug_assert_eq!(z.len(), w * h);
    let (fx, fy, cx, cy) = (k.fx as f32, k.fy as f32, k.cx as f32, k.cy as f32);
    let project = |p: Vec3| (fx * p.x / p.z + cx, fy * p.y / p.z + cy, 1.0 / p.z);
    for t in triangles {
        let Some(c) = corners(vertices, t) else {
            continue;
        };
        if !c.iter().all(|p| p.is_finite() && p.z >= NEAR) {
            continue;
        }
        let [a, b, d] = c.map(project);
        let area = edge(a, b, d.0, d.1);
        if area.is_nan() || area.abs() <= 1e-12 {
            continue;
        }
        let lo_u = a.0.min(b.0).min(d.0).ceil().max(0.0);
        let hi_u = a.0.max(b.0).max(d.0).floor().min(w as f32 - 1.0);
        let lo_v = a.1.min(b.1).min(d.1).ceil().max(0.0);
        let hi_v = a.1.max(b.1).max(d.1).floor().min(h as f32 - 1.0);
        if !(lo_u <= hi_u && lo_v <= hi_v) {
            continue;
        }
        let inv = 1.0 / area;
        for v in lo_v as usize..=hi_v as usize {
            let py = v as f32;
            let row = v * w;
            for u in lo_u as usize..=hi_u as usize {
                let px = u as f32;
                let w0 = edge(b, d, px, py) * inv;
                let w1 = edge(d, a, px, py) * inv;
                let w2 = edge(a, b, px, py) * inv;
                if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                    continue;
                }
                let depth = 1.0 / (w0 * a.2 + w1 * b.2 + w2 * d.2);
                let zi = &mut z[row + u];
                if depth >= NEAR && depth < *zi {
                    *zi = depth;
                }
            }
        }
    }
}

fn corners(vertices: &[Vec3], t: &[u32; 3]) -> Option<[Vec3; 3]> {
    Some([
        *vertices.get(t[0] as usize)?,
        *vertices.get(t[1] as usize)?,
        *vertices.get(t[2] as usize)?,
    ])
}

/// Twice the signed area of the image triangle `a, b, (px, py)`.
fn edge(a: (f32, f32, f32), b: (f32, f32, f32), px: f32, py: f32) -> f32 {
    (b.0 - a.0) * (py - a.1) - (b.1 - a.1) * (px - a.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Depth along the ray through pixel `(u, v)` to the triangle's plane,
    /// if the ray passes inside it (Möller and Trumbore 1997).
    fn ray_depth(k: &Intrinsics, u: usize, v: usize, t: [Vec3; 3]) -> Option<f32> {
        let dir = k.back_project(u as f64, v as f64, 1.0);
        let (e1, e2) = (t[1] - t[0], t[2] - t[0]);
        let p = dir.cross(e2);
        let det = e1.dot(p);
        if det.abs() < 1e-12 {
            return None;
        }
        let s = -t[0];
        let a = s.dot(p) / det;
        let q = s.cross(e1);
        let b = dir.dot(q) / det;
        let eps = 1e-4;
        if a < -eps || b < -eps || a + b > 1.0 + eps {
            return None;
        }
        Some(e2.dot(q) / det * dir.z)
    }

    #[test]
    fn a_triangle_renders_the_depth_a_ray_cast_gives() {
        let k = Intrinsics::centered(64, 48, 60.0);
        let tri = [
            Vec3::new(-0.5, -0.4, 2.0),
            Vec3::new(0.6, -0.2, 2.6),
            Vec3::new(0.0, 0.5, 3.1),
        ];
        let mut z = vec![f32::INFINITY; k.pixel_count()];
        rasterise(&k, &tri, &[[0, 1, 2]], &mut z);
        let mut hits = 0;
        for v in 0..48 {
            for u in 0..64 {
                let got = z[v * 64 + u];
                match ray_depth(&k, u, v, tri) {
                    Some(d) if got.is_finite() => {
                        assert!((got - d).abs() < 1e-4, "{u} {v}: {got} against {d}");
                        hits += 1;
                    }
                    Some(_) => {} // a pixel on the edge, within the ray's tolerance
                    None => assert!(got.is_infinite(), "{u} {v} lit outside"),
                }
            }
        }
        assert!(hits > 150, "{hits}");
        // the winding does not matter (to rounding)
        let mut z2 = vec![f32::INFINITY; k.pixel_count()];
        rasterise(&k, &tri, &[[0, 2, 1]], &mut z2);
        let same = z
            .iter()
            .zip(&z2)
            .all(|(a, b)| a == b || (a - b).abs() < 1e-5);
        assert!(same, "the other winding renders other pixels");
    }

    #[test]
    fn out_of_view_behind_and_degenerate_triangles_draw_nothing() {
        let k = Intrinsics::centered(32, 24, 30.0);
        let v = [
            Vec3::new(100.0, 0.0, 3.0), // far off to the side
            Vec3::new(101.0, 0.0, 3.0),
            Vec3::new(100.0, 1.0, 3.0),
            Vec3::new(0.0, 0.0, -2.0), // behind
            Vec3::new(1.0, 0.0, -2.0),
            Vec3::new(0.0, 1.0, 2.0),
            Vec3::new(0.0, 0.0, 2.0), // collinear
            Vec3::new(0.1, 0.1, 2.0),
            Vec3::new(0.2, 0.2, 2.0),
            Vec3::new(f32::NAN, 0.0, 2.0),
        ];
        let tris = [
            [0, 1, 2],
            [3, 4, 5],
            [6, 7, 8],
            [6, 6, 6],
            [9, 7, 8],
            [0, 1, 99],
        ];
        let mut z = vec![f32::INFINITY; k.pixel_count()];
        rasterise(&k, &v, &tris, &mut z);
        assert!(z.iter().all(|d| d.is_infinite()));
        // a huge triangle around the camera's view fills the image
        let big = [
            Vec3::new(-50.0, -50.0, 5.0),
            Vec3::new(50.0, -50.0, 5.0),
            Vec3::new(0.0, 80.0, 5.0),
        ];
        rasterise(&k, &big, &[[0, 1, 2]], &mut z);
        assert!(z.iter().all(|d| (d - 5.0).abs() < 1e-4));
    }
}
