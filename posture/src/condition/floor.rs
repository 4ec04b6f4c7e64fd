//! Floor plane estimation by sequential RANSAC (see [`estimate_floor`]).

use glam::{DVec3, Vec3};
use rand::{Rng, SeedableRng};

use crate::{Error, Plane};

/// Parameters of [`estimate_floor`].
///
/// The defaults suit a Kinect-class depth camera (range 0.5–6 m) that sees a
/// room from the side, upright or tilted down by up to 45 degrees.
#[derive(Debug, Clone, PartialEq)]
pub struct FloorParams {
    /// Maximum number of RANSAC hypotheses per plane (default 1000). The
    /// adaptive count stops earlier once a plane is found: with an inlier
    /// share of 0.2, 0.999 confidence needs 860 hypotheses.
    pub iterations: usize,
    /// Probability of drawing at least one all-inlier sample, used by the
    /// adaptive stop (default 0.999).
    pub confidence: f32,
    /// Largest point-to-plane distance of an inlier, metres (default 0.03).
    /// Kinect v1 depth noise grows with the square of the range, about 1.5 mm
    /// at 1 m to 4 cm at 5 m (Khoshelham & Elberink 2012); 3 cm is about 2
    /// sigma at 3.5 m, and least squares then averages it out.
    pub inlier_distance: f32,
    /// Smallest share of the (evaluated) points a plane must hold to count as
    /// the floor (default 0.05). In a side view of a room the visible floor is
    /// typically 10–40 % of the valid pixels.
    pub min_inlier_share: f32,
    /// The up direction the floor normal should be near, camera frame
    /// (default `(0, -1, 0)`: the image's y axis points down). Normalised here.
    pub expected_up: Vec3,
    /// Largest angle between the floor normal and `expected_up`, degrees
    /// (default 45): a camera tilted down by up to this much still finds the
    /// floor, while walls (90 degrees) are never taken.
    pub max_tilt_deg: f32,
    /// How many large planes to extract before picking the lowest (default 4:
    /// floor, and e.g. a table, a bed and a sofa).
    pub max_planes: usize,
    /// Least width of a candidate's inliers across their narrower principal
    /// direction, metres (default 0.8; the width of a uniform strip with the
    /// same spread, `sqrt(12)` standard deviations). A room camera sees metres
    /// of floor; a person's body is at most about 0.5 m wide.
    pub min_extent: f32,
    /// Largest share of the points more than three inlier distances below a
    /// plane for it to be the floor (default 0.05): below the floor there are
    /// only outliers (multipath, mixed pixels at edges), a few percent at most.
    pub max_below_share: f32,
    /// Hypotheses are scored on an evenly strided subset of at most this many
    /// points (default 8192); the final refinement and inlier count use all.
    pub max_eval_points: usize,
    /// Seed of [`estimate_floor_seeded`] (default 0x5EED_F100).
    pub seed: u64,
}

impl Default for FloorParams {
    fn default() -> Self {
        FloorParams {
            iterations: 1000,
            confidence: 0.999,
            inlier_distance: 0.03,
            min_inlier_share: 0.05,
            expected_up: Vec3::new(0.0, -1.0, 0.0),
            max_tilt_deg: 45.0,
            max_planes: 6,
            min_extent: 0.8,
            max_below_share: 0.05,
            max_eval_points: 8192,
            seed: 0x5EED_F100,
        }
    }
}

/// A [`FloorParams`] setting that breaks one of its invariants.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FloorParamsError {
    /// [`FloorParams::iterations`] or [`FloorParams::max_planes`] is zero.
    #[error("floor setting {name} must be at least 1")]
    ZeroCount {
        /// The setting.
        name: &'static str,
    },
    /// [`FloorParams::confidence`] outside `(0, 1)`.
    #[error("floor setting confidence must be in (0, 1), got {0}")]
    Confidence(f32),
    /// [`FloorParams::inlier_distance`] not finite and positive.
    #[error("floor setting inlier_distance must be finite and positive, got {0}")]
    InlierDistance(f32),
    /// [`FloorParams::min_inlier_share`] outside `(0, 1]`.
    #[error("floor setting min_inlier_share must be in (0, 1], got {0}")]
    MinInlierShare(f32),
    /// [`FloorParams::expected_up`] zero or not finite.
    #[error("floor setting expected_up must be a finite non-zero vector, got {0:?}")]
    ExpectedUp([f32; 3]),
    /// [`FloorParams::max_tilt_deg`] outside `(0, 90)` degrees.
    #[error("floor setting max_tilt_deg must be in (0, 90), got {0}")]
    MaxTilt(f32),
    /// [`FloorParams::min_extent`] negative or not finite.
    #[error("floor setting min_extent must be finite and non-negative, got {0}")]
    MinExtent(f32),
    /// [`FloorParams::max_below_share`] outside `[0, 1]`.
    #[error("floor setting max_below_share must be in [0, 1], got {0}")]
    MaxBelowShare(f32),
    /// [`FloorParams::max_eval_points`] below 3.
    #[error("floor setting max_eval_points must be at least 3, got {0}")]
    MaxEvalPoints(usize),
}

/// Floor settings whose invariants hold (made by [`FloorParams::check`]);
/// they read as the [`FloorParams`] they were checked from.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckedFloorParams(FloorParams);

impl std::ops::Deref for CheckedFloorParams {
    type Target = FloorParams;

    fn deref(&self) -> &FloorParams {
        &self.0
    }
}

impl FloorParams {
    /// Checks every setting into the checked form.
    ///
    /// # Errors
    /// The [`FloorParamsError`] of the first setting that breaks its
    /// invariant.
    pub fn check(self) -> Result<CheckedFloorParams, FloorParamsError> {
        self.invariants()?;
        Ok(CheckedFloorParams(self))
    }

    /// Checks every setting; see [`FloorParams::check`].
    ///
    /// # Errors
    /// [`Error::FloorParams`] naming the first broken invariant.
    pub fn validate(&self) -> Result<(), Error> {
        Ok(self.invariants()?)
    }

    fn invariants(&self) -> Result<(), FloorParamsError> {
        use FloorParamsError as E;
        if self.iterations == 0 {
            return Err(E::ZeroCount { name: "iterations" });
        }
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return Err(E::Confidence(self.confidence));
        }
        if !(self.inlier_distance.is_finite() && self.inlier_distance > 0.0) {
            return Err(E::InlierDistance(self.inlier_distance));
        }
        if !(self.min_inlier_share > 0.0 && self.min_inlier_share <= 1.0) {
            return Err(E::MinInlierShare(self.min_inlier_share));
        }
        if !self.expected_up.is_finite() || self.expected_up.length() < 1e-6 {
            return Err(E::ExpectedUp(self.expected_up.to_array()));
        }
        if !(self.max_tilt_deg > 0.0 && self.max_tilt_deg < 90.0) {
            return Err(E::MaxTilt(self.max_tilt_deg));
        }
        if self.max_planes == 0 {
            return Err(E::ZeroCount { name: "max_planes" });
        }
        if !(self.min_extent.is_finite() && self.min_extent >= 0.0) {
            return Err(E::MinExtent(self.min_extent));
        }
        if !(self.max_below_share >= 0.0 && self.max_below_share <= 1.0) {
            return Err(E::MaxBelowShare(self.max_below_share));
        }
        if self.max_eval_points < 3 {
            return Err(E::MaxEvalPoints(self.max_eval_points));
        }
        Ok(())
    }
}

/// The floor found by [`estimate_floor`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FloorEstimate {
    /// The floor plane, normal pointing up (towards `expected_up`).
    pub plane: Plane,
    /// Number of input points within `inlier_distance` of the plane.
    pub inliers: usize,
    /// `inliers` over the number of input points.
    pub inlier_share: f32,
    /// Angle between the plane's normal and `expected_up`, degrees: the
    /// camera's tilt from a level view when `expected_up` is `(0, -1, 0)`.
    pub tilt_deg: f32,
    /// Root-mean-square distance of the inliers from the plane, metres.
    pub rms: f32,
    /// How many large horizontal-ish planes were found (the floor among them).
    pub planes_found: usize,
}

/// Estimates the floor plane from points in the camera frame (a whole depth
/// frame, or better a background frame without the person).
///
/// Sequential RANSAC (Fischler & Bolles 1981) keeping the lowest large
/// horizontal-ish plane:
///
/// 1. Hypotheses: planes through three random points (Fischler & Bolles
///    1981), normal turned towards [`FloorParams::expected_up`]; planes
///    tilted more than [`FloorParams::max_tilt_deg`] from it (walls) are
///    skipped. The number of hypotheses adapts to the best inlier share
///    found, `N = ln(1 - p) / ln(1 - w^3)` (Hartley & Zisserman 2004,
///    algorithm 4.5), capped by [`FloorParams::iterations`].
/// 2. The plane with the most inliers is refined by least squares (fit of
///    the height along the normal as a linear function of the two in-plane
///    coordinates, through the inliers' centroid), and its points are taken
///    out; step 1 repeats for up to [`FloorParams::max_planes`] planes, as
///    long as each holds at least [`FloorParams::min_inlier_share`]. A plane
///    whose inliers are narrower than [`FloorParams::min_extent`] (a slice
///    through the person, a chair seat) is no candidate.
/// 3. Of the planes found, the floor is the *lowest*: the one with the
///    fewest points below it (a table top has the floor under it; the floor
///    has only sensor noise). Ties go to the plane with more inliers. A
///    plane with more than [`FloorParams::max_below_share`] of the points
///    below it is never the floor (a table seen without the floor, a plane
///    slicing through walls).
///
/// Errors: invalid `params`; a non-finite point ([`Error::NonFinite`]);
/// fewer than 3 points ([`Error::TooFewPoints`]); no horizontal-ish plane
/// holding `min_inlier_share` of the points, wide enough and with few points
/// below ([`Error::NoFloor`]). The same points, parameters and RNG state give
/// the same plane.
///
/// # Example
///
/// ```
/// use glam::Vec3;
/// use posture::{estimate_floor_seeded, FloorParams};
///
/// // a level camera 1.1 m above the floor, a wall 4 m ahead
/// let mut points = Vec::new();
/// for i in 0..40 {
///     for j in 0..40 {
///         let (a, b) = (i as f32 * 0.1 - 2.0, j as f32 * 0.1);
///         points.push(Vec3::new(a, 1.1, 1.0 + 0.75 * b)); // floor
///         points.push(Vec3::new(a, 1.1 - 0.6 * b, 4.0)); // wall
///     }
/// }
/// let floor = estimate_floor_seeded(&points, &FloorParams::default())?;
/// assert!((floor.plane.height(Vec3::ZERO) - 1.1).abs() < 1e-3, "camera height");
/// assert!(floor.tilt_deg < 0.1);
/// # Ok::<(), posture::Error>(())
/// ```
pub fn estimate_floor<R: Rng + ?Sized>(
    points: &[Vec3],
    params: &FloorParams,
    rng: &mut R,
) -> Result<FloorEstimate, Error> {
    params.validate()?;
    if let Some(i) = points.iter().position(|p| !p.is_finite()) {
        return Err(Error::NonFinite {
            what: format!("floor input point {i}"),
        });
    }
    if points.len() < 3 {
        return Err(Error::TooFewPoints {
            what: "floor estimation",
            got: points.len(),
            needed: 3,
        });
    }
    let up = params.expected_up.normalize();
    let min_cos = params.max_tilt_deg.to_radians().cos();
    let dist = params.inlier_distance;

    let stride = points.len().div_ceil(params.max_eval_points);
    let sample: Vec<Vec3> = points.iter().copied().step_by(stride).collect();
    let needed = (params.min_inlier_share * sample.len() as f32).ceil() as usize;

    let mut remaining = sample.clone();
    let mut planes: Vec<(Plane, usize)> = Vec::new();
    let mut best_count = 0usize;
    for _ in 0..params.max_planes {
        let Some((plane, count)) = best_hypothesis(&remaining, params, up, min_cos, rng) else {
            break;
        };
        best_count = best_count.max(count);
        if count < needed.max(3) {
            break;
        }
        let plane = refine(&remaining, plane, dist, up).unwrap_or(plane);
        let count = remaining
            .iter()
            .filter(|p| plane.height(**p).abs() <= dist)
            .count();
        if inlier_width(&remaining, &plane, dist) >= params.min_extent {
            planes.push((plane, count));
        }
        // Take out a band twice as wide so the noise tail of this plane does
        // not come back as a second plane.
        remaining.retain(|p| plane.height(*p).abs() > 2.0 * dist);
        if remaining.len() < needed.max(3) {
            break;
        }
    }
    // The lowest plane: fewest points clearly below it; a plane with many
    // points below is a table, a bed or a slice through the scene.
    let below = |plane: &Plane| {
        sample
            .iter()
            .filter(|p| plane.height(**p) < -3.0 * dist)
            .count()
    };
    let max_below = (params.max_below_share * sample.len() as f32) as usize;
    let scored: Vec<(Plane, usize, usize)> = planes
        .iter()
        .map(|&(pl, n)| (pl, n, below(&pl)))
        .filter(|s| s.2 <= max_below)
        .collect();
    let Some(min_below) = scored.iter().map(|s| s.2).min() else {
        return Err(Error::NoFloor {
            best_share: best_count as f32 / sample.len() as f32,
            required_share: params.min_inlier_share,
            max_tilt_deg: params.max_tilt_deg,
        });
    };
    let tie = min_below + sample.len() / 100;
    let (chosen, _, _) = scored
        .iter()
        .filter(|s| s.2 <= tie)
        .max_by_key(|s| s.1)
        .copied()
        .unwrap_or(scored[0]);

    // Final refinement on all points.
    let plane = refine(points, chosen, dist, up).unwrap_or(chosen);
    let (inliers, sum_sq) = points.iter().fold((0usize, 0.0f64), |(n, s), p| {
        let h = plane.height(*p);
        if h.abs() <= dist {
            (n + 1, s + f64::from(h) * f64::from(h))
        } else {
            (n, s)
        }
    });
    let rms = if inliers > 0 {
        (sum_sq / inliers as f64).sqrt() as f32
    } else {
        0.0
    };
    let tilt_deg = plane.normal().dot(up).clamp(-1.0, 1.0).acos().to_degrees();
    Ok(FloorEstimate {
        plane,
        inliers,
        inlier_share: inliers as f32 / points.len() as f32,
        tilt_deg,
        rms,
        planes_found: planes.len(),
    })
}

/// [`estimate_floor`] with a [`rand_pcg::Pcg64Mcg`] seeded from
/// [`FloorParams::seed`].
pub fn estimate_floor_seeded(
    points: &[Vec3],
    params: &FloorParams,
) -> Result<FloorEstimate, Error> {
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(params.seed);
    estimate_floor(points, params, &mut rng)
}

/// One RANSAC run: the horizontal-ish plane through three points of `pts`
/// with the most inliers, and that count. `None` when no hypothesis was
/// horizontal-ish (or `pts` has fewer than 3 points).
fn best_hypothesis<R: Rng + ?Sized>(
    pts: &[Vec3],
    params: &FloorParams,
    up: Vec3,
    min_cos: f32,
    rng: &mut R,
) -> Option<(Plane, usize)> {
    let n = pts.len();
    if n < 3 {
        return None;
    }
    let log_fail = (1.0 - f64::from(params.confidence)).ln();
    let mut best: Option<(Plane, usize)> = None;
    let mut budget = params.iterations;
    let mut it = 0;
    while it < budget {
        it += 1;
        let i = rng.random_range(0..n);
        let j = rng.random_range(0..n);
        let k = rng.random_range(0..n);
        if i == j || j == k || i == k {
            continue;
        }
        let (a, b, c) = (pts[i], pts[j], pts[k]);
        let cross = (b - a).cross(c - a);
        let scale = (b - a).length() * (c - a).length();
        if cross.length() <= 1e-6 * scale {
            continue; // collinear or coincident: no plane
        }
        let mut normal = cross.normalize();
        if normal.dot(up) < 0.0 {
            normal = -normal;
        }
        if normal.dot(up) < min_cos {
            continue; // a wall or a steep slope
        }
        let d = -normal.dot(a);
        let count = pts
            .iter()
            .filter(|p| (normal.dot(**p) + d).abs() <= params.inlier_distance)
            .count();
        if best.is_none_or(|(_, c)| count > c) {
            if let Ok(plane) = Plane::from_point_normal(a, normal) {
                best = Some((plane, count));
                // Adaptive stop (Hartley & Zisserman 2004, algorithm 4.5).
                let w = count as f64 / n as f64;
                let p_good = w * w * w;
                if p_good >= 1.0 {
                    budget = it;
                } else if p_good > 0.0 {
                    let needed = (log_fail / (1.0 - p_good).ln()).ceil();
                    if needed.is_finite() && needed >= 0.0 {
                        budget = budget.min((needed as usize).max(it));
                    }
                }
            }
        }
    }
    best
}

/// The width of the inliers of `plane` across their narrower principal
/// in-plane direction: `sqrt(12)` times the square root of the smaller
/// eigenvalue of their 2-D covariance (the width of a uniform strip).
fn inlier_width(pts: &[Vec3], plane: &Plane, dist: f32) -> f32 {
    let n = plane.normal().as_dvec3();
    let (e1, e2) = n.any_orthonormal_pair();
    let flat: Vec<(f64, f64)> = pts
        .iter()
        .filter(|p| plane.height(**p).abs() <= dist)
        .map(|p| (p.as_dvec3().dot(e1), p.as_dvec3().dot(e2)))
        .collect();
    if flat.len() < 3 {
        return 0.0;
    }
    let m = flat.len() as f64;
    let (mu, mv) = flat
        .iter()
        .fold((0.0, 0.0), |(a, b), (u, v)| (a + u / m, b + v / m));
    let (mut suu, mut suv, mut svv) = (0.0, 0.0, 0.0);
    for (u, v) in &flat {
        let (du, dv) = (u - mu, v - mv);
        suu += du * du / m;
        suv += du * dv / m;
        svv += dv * dv / m;
    }
    let half_trace = 0.5 * (suu + svv);
    let disc = (0.25 * (suu - svv) * (suu - svv) + suv * suv).sqrt();
    let minor = (half_trace - disc).max(0.0);
    (12.0 * minor).sqrt() as f32
}

/// Least-squares refinement of `plane` on the points within `dist` of it
/// (two rounds): the height `w` along the normal is fitted as `w = a u + b v
/// + c` over in-plane coordinates `(u, v)` centred on the inliers' centroid.
/// `None` when fewer than 3 inliers or a degenerate (collinear) inlier set.
fn refine(pts: &[Vec3], plane: Plane, dist: f32, up: Vec3) -> Option<Plane> {
    let mut plane = plane;
    for _ in 0..2 {
        let n = plane.normal().as_dvec3();
        let (e1, e2) = n.any_orthonormal_pair();
        let mut count = 0usize;
        let mut sum = DVec3::ZERO;
        for p in pts.iter().filter(|p| plane.height(**p).abs() <= dist) {
            sum += p.as_dvec3();
            count += 1;
        }
        if count < 3 {
            return None;
        }
        let centroid = sum / count as f64;
        let (mut suu, mut suv, mut svv, mut suw, mut svw) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for p in pts.iter().filter(|p| plane.height(**p).abs() <= dist) {
            let q = p.as_dvec3() - centroid;
            let (u, v, w) = (q.dot(e1), q.dot(e2), q.dot(n));
            suu += u * u;
            suv += u * v;
            svv += v * v;
            suw += u * w;
            svw += v * w;
        }
        let det = suu * svv - suv * suv;
        if det.abs() <= 1e-12 * (suu * svv).max(1e-300) {
            return None;
        }
        let a = (suw * svv - svw * suv) / det;
        let b = (svw * suu - suw * suv) / det;
        let mut normal = (n - a * e1 - b * e2).normalize().as_vec3();
        if normal.dot(up) < 0.0 {
            normal = -normal;
        }
        plane = Plane::from_point_normal(centroid.as_vec3(), normal).ok()?;
    }
    Some(plane)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_pcg::Pcg64Mcg;

    #[test]
    fn rejects_bad_input() {
        let params = FloorParams::default();
        let mut rng = Pcg64Mcg::seed_from_u64(1);
        assert!(matches!(
            estimate_floor(&[], &params, &mut rng),
            Err(Error::TooFewPoints {
                got: 0,
                needed: 3,
                ..
            })
        ));
        let pts = [Vec3::ZERO, Vec3::X, Vec3::new(f32::NAN, 0.0, 1.0), Vec3::Z];
        assert!(matches!(
            estimate_floor(&pts, &params, &mut rng),
            Err(Error::NonFinite { .. })
        ));
        let bad = FloorParams {
            max_tilt_deg: 95.0,
            ..FloorParams::default()
        };
        assert!(matches!(
            estimate_floor(&[Vec3::ZERO; 5], &bad, &mut rng),
            Err(Error::FloorParams(FloorParamsError::MaxTilt(95.0)))
        ));
        for bad in [
            FloorParams {
                iterations: 0,
                ..FloorParams::default()
            },
            FloorParams {
                confidence: 1.0,
                ..FloorParams::default()
            },
            FloorParams {
                inlier_distance: f32::NAN,
                ..FloorParams::default()
            },
            FloorParams {
                min_inlier_share: 0.0,
                ..FloorParams::default()
            },
            FloorParams {
                expected_up: Vec3::ZERO,
                ..FloorParams::default()
            },
            FloorParams {
                min_extent: f32::NAN,
                ..FloorParams::default()
            },
            FloorParams {
                max_planes: 0,
                ..FloorParams::default()
            },
            FloorParams {
                max_eval_points: 2,
                ..FloorParams::default()
            },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
        }
        use FloorParamsError as E;
        let with = |f: &dyn Fn(&mut FloorParams)| {
            let mut p = FloorParams::default();
            f(&mut p);
            p.check().map(|_| ())
        };
        assert_eq!(with(&|_| ()), Ok(()));
        assert_eq!(
            with(&|p| p.iterations = 0),
            Err(E::ZeroCount { name: "iterations" })
        );
        assert_eq!(with(&|p| p.confidence = 1.0), Err(E::Confidence(1.0)));
        assert!(matches!(
            with(&|p| p.inlier_distance = f32::NAN),
            Err(E::InlierDistance(v)) if v.is_nan()
        ));
        assert_eq!(
            with(&|p| p.min_inlier_share = 0.0),
            Err(E::MinInlierShare(0.0))
        );
        assert_eq!(
            with(&|p| p.expected_up = Vec3::ZERO),
            Err(E::ExpectedUp([0.0; 3]))
        );
        assert_eq!(
            with(&|p| p.max_planes = 0),
            Err(E::ZeroCount { name: "max_planes" })
        );
        assert_eq!(with(&|p| p.min_extent = -1.0), Err(E::MinExtent(-1.0)));
        assert_eq!(
            with(&|p| p.max_below_share = 2.0),
            Err(E::MaxBelowShare(2.0))
        );
        assert_eq!(with(&|p| p.max_eval_points = 2), Err(E::MaxEvalPoints(2)));
    }

    #[test]
    fn coincident_points_are_no_floor() {
        let pts = vec![Vec3::new(0.0, 1.0, 2.0); 50];
        let err = estimate_floor_seeded(&pts, &FloorParams::default()).unwrap_err();
        assert!(
            matches!(err, Error::NoFloor { best_share, .. } if best_share == 0.0),
            "{err}"
        );
    }

    #[test]
    fn a_flat_grid_is_found_exactly() {
        // floor 1.3 m below a level camera: y = 1.3
        let pts: Vec<Vec3> = (0..40)
            .flat_map(|i| {
                (0..40).map(move |k| Vec3::new(-2.0 + 0.1 * i as f32, 1.3, 1.0 + 0.1 * k as f32))
            })
            .collect();
        let est = estimate_floor_seeded(&pts, &FloorParams::default()).unwrap();
        assert!(
            est.plane
                .normal()
                .abs_diff_eq(Vec3::new(0.0, -1.0, 0.0), 1e-5),
            "{est:?}"
        );
        assert!((est.plane.offset() - 1.3).abs() < 1e-5, "{est:?}");
        assert_eq!(est.inliers, pts.len());
        assert!(est.tilt_deg < 0.01 && est.rms < 1e-5);
    }
}
