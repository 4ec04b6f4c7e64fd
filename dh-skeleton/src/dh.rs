//! The standard (distal) Denavit–Hartenberg transform, eq. 19 of the paper.

use nalgebra::Matrix4;

/// The standard (distal) Denavit–Hartenberg link transform
/// (Denavit & Hartenberg 1955; the seed paper's eqs. 18–19, read as ERRATA
/// item 10 says):
///
/// `A = Rz(theta) Tz(d) Tx(a) Rx(alpha)`
///
/// ```text
/// | cos θ   -sin θ cos α    sin θ sin α   a cos θ |
/// | sin θ    cos θ cos α   -cos θ sin α   a sin θ |
/// |   0         sin α          cos α         d    |
/// |   0           0              0           1    |
/// ```
///
/// The result maps coordinates of frame `i` into frame `i - 1`. Angles in
/// radians. Non-finite inputs give non-finite entries (no panic).
///
/// ```
/// use dh_skeleton::dh_transform;
/// let a = dh_transform(std::f64::consts::FRAC_PI_2, 0.1, 0.5, 0.0);
/// // the x axis of the new frame is the old y axis; its origin at (0, 0.5, 0.1)
/// assert!((a[(1, 0)] - 1.0).abs() < 1e-12);
/// assert!((a[(1, 3)] - 0.5).abs() < 1e-12 && (a[(2, 3)] - 0.1).abs() < 1e-12);
/// ```
#[must_use]
pub fn dh_transform(theta: f64, d: f64, a: f64, alpha: f64) -> Matrix4<f64> {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    Matrix4::new(
        ct,
        -st * ca,
        st * sa,
        a * ct,
        st,
        ct * ca,
        -ct * sa,
        a * st,
        0.0,
        sa,
        ca,
        d,
        0.0,
        0.0,
        0.0,
        1.0,
    )
}
