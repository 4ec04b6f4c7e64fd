//! A summary of the person's foreground cloud relative to the floor.

use glam::{Vec2, Vec3};

use crate::Plane;

/// Quantile used as the top of the body: robust to a few stray points.
const TOP_QUANTILE: f32 = 0.98;
/// Quantile used as the bottom of the body.
const BOTTOM_QUANTILE: f32 = 0.02;
/// Fewest finite points for a summary.
const MIN_CLOUD_POINTS: usize = 10;
/// Vertical extent below which the aspect is computed with this value, so a
/// flat cloud does not give an infinite aspect (metres).
const MIN_VERTICAL_EXTENT: f32 = 0.05;

/// Height and shape of a foreground cloud above the floor: the fall
/// detector's fallback when no plausible skeleton is available.
///
///
/// The features are those of depth-only fall detectors: the height of the
/// top of the body above the floor and its fall velocity (Kepski & Kwolek
/// 2014; Stone & Skubic 2015), and the shape of the body's bounding box, a
/// lying body being much wider than tall (Mastorakis & Makris 2014; the
/// height/width ratio of Kwolek & Kepski 2014's UR Fall features).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CloudSummary {
    /// Number of finite points summarised.
    pub point_count: usize,
    /// Height above the floor of the top of the cloud (the 98th percentile
    /// of the point heights, robust to a few stray points), metres.
    pub top_height: f32,
    /// Height of its bottom (the 2nd percentile), metres.
    pub bottom_height: f32,
    /// Mean height of the points above the floor, metres.
    pub centroid_height: f32,
    /// The centroid of the points, camera frame.
    pub centroid: Vec3,
    /// `top_height - bottom_height`, metres.
    pub vertical_extent: f32,
    /// Extent along the major horizontal axis (the direction in the floor
    /// plane of largest spread), between the 2nd and 98th percentiles, metres.
    pub horizontal_extent: f32,
    /// `horizontal_extent / vertical_extent` (the latter at least 5 cm): about
    /// 0.3–0.6 standing, above 2 lying.
    pub aspect: f32,
}

impl CloudSummary {
    /// Summarises the person's points relative to `floor`. Non-finite points
    /// are skipped; `None` when fewer than 10 finite points remain (an empty
    /// frame, or the person out of view).
    #[must_use]
    pub fn from_points(points: &[Vec3], floor: &Plane) -> Option<CloudSummary> {
        let finite: Vec<Vec3> = points.iter().copied().filter(|p| p.is_finite()).collect();
        if finite.len() < MIN_CLOUD_POINTS {
            return None;
        }
        let n = floor.normal();
        let (e1, e2) = n.any_orthonormal_pair();
        let mut heights = Vec::with_capacity(finite.len());
        let mut flat = Vec::with_capacity(finite.len());
        let mut sum = glam::DVec3::ZERO;
        for p in &finite {
            heights.push(floor.height(*p));
            flat.push(Vec2::new(p.dot(e1), p.dot(e2)));
            sum += p.as_dvec3();
        }
        let count = finite.len();
        let centroid = (sum / count as f64).as_vec3();
        let centroid_height = floor.height(centroid);

        // Major horizontal axis from the 2x2 covariance (closed form).
        let mean = flat.iter().fold(Vec2::ZERO, |a, q| a + *q) / count as f32;
        let (mut sxx, mut sxy, mut syy) = (0.0f32, 0.0f32, 0.0f32);
        for q in &flat {
            let d = *q - mean;
            sxx += d.x * d.x;
            sxy += d.x * d.y;
            syy += d.y * d.y;
        }
        let angle = 0.5 * (2.0 * sxy).atan2(sxx - syy);
        let axis = Vec2::new(angle.cos(), angle.sin());
        let mut along: Vec<f32> = flat.iter().map(|q| q.dot(axis)).collect();

        let top_height = quantile(&mut heights, TOP_QUANTILE);
        let bottom_height = quantile(&mut heights, BOTTOM_QUANTILE);
        let horizontal_extent =
            quantile(&mut along, TOP_QUANTILE) - quantile(&mut along, BOTTOM_QUANTILE);
        let vertical_extent = top_height - bottom_height;
        Some(CloudSummary {
            point_count: count,
            top_height,
            bottom_height,
            centroid_height,
            centroid,
            vertical_extent,
            horizontal_extent,
            aspect: horizontal_extent / vertical_extent.max(MIN_VERTICAL_EXTENT),
        })
    }
}

/// The `q` quantile of finite values (nearest rank); `values` is reordered.
fn quantile(values: &mut [f32], q: f32) -> f32 {
    let k = ((values.len() - 1) as f32 * q).round() as usize;
    let (_, v, _) = values.select_nth_unstable_by(k, f32::total_cmp);
    *v
}

#[cfg(test)]
mod tests {
    use super::*;

    fn floor() -> Plane {
        Plane::from_coefficients([0.0, -1.0, 0.0, 1.2]).unwrap()
    }

    /// A box of points: `w` wide along x, `h` tall, 0.3 deep, on the floor.
    fn slab(w: f32, h: f32) -> Vec<Vec3> {
        let mut out = Vec::new();
        for i in 0..=20 {
            for j in 0..=20 {
                for k in 0..=3 {
                    let x = w * (i as f32 / 20.0 - 0.5);
                    let y = 1.2 - h * j as f32 / 20.0;
                    out.push(Vec3::new(x, y, 3.0 + 0.1 * k as f32));
                }
            }
        }
        out
    }

    #[test]
    fn standing_and_lying_boxes() {
        let stand = CloudSummary::from_points(&slab(0.5, 1.7), &floor()).unwrap();
        assert!((stand.top_height - 1.7).abs() < 0.05, "{stand:?}");
        assert!(stand.bottom_height < 0.05 && (stand.centroid_height - 0.85).abs() < 0.01);
        assert!((stand.horizontal_extent - 0.5).abs() < 0.05, "{stand:?}");
        assert!(stand.aspect < 0.4);
        let lie = CloudSummary::from_points(&slab(1.7, 0.3), &floor()).unwrap();
        assert!(
            (lie.top_height - 0.3).abs() < 0.02 && lie.aspect > 4.0,
            "{lie:?}"
        );
    }

    #[test]
    fn too_few_or_non_finite_points() {
        assert!(CloudSummary::from_points(&[], &floor()).is_none());
        let mut pts = vec![Vec3::new(f32::NAN, 0.0, 1.0); 100];
        assert!(CloudSummary::from_points(&pts, &floor()).is_none());
        pts.extend(slab(0.5, 1.0));
        let s = CloudSummary::from_points(&pts, &floor()).unwrap();
        assert_eq!(s.point_count, 21 * 21 * 4);
        assert!(s.top_height.is_finite() && s.aspect.is_finite());
    }
}
