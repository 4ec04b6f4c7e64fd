//! A branch-free f32 sine and cosine that the compiler can vectorise.
//!
//! `std`'s `f32::sin_cos` calls libm once per value and does not vectorise;
//! the fast and batched FK paths need 20 of them per pose. This one rounds
//! `x * 2 / pi` to the nearest integer `k` with the float "magic number"
//! trick, reduces `r = x - k pi / 2` with a three-part Cody–Waite split of
//! `pi / 2` (the constants of Cephes' `sinf`, doubled), evaluates Taylor
//! polynomials of degree 9 (sine) and 8 (cosine) on `|r| <= pi / 4`, where
//! their truncation error is below 3e-8, and picks the quadrant from the low
//! bits of `k` with bit operations only. Non-finite input gives NaN. The
//! reduction is exact enough for `|x| < 1e4` (absolute error below 3e-7).

/// 1.5 * 2^23: adding it rounds an f32 to an integer held in the low bits.
const ROUND_MAGIC: f32 = 12_582_912.0;
const FRAC_2_PI: f32 = std::f32::consts::FRAC_2_PI;
/// `pi / 2 = P1 + P2 + P3`, `P1` and `P2` with short mantissas so that
/// `k * P1` and `k * P2` are exact.
const P1: f32 = 1.570_312_5;
const P2: f32 = 4.837_513e-4;
const P3: f32 = 7.549_79e-8;

const S3: f32 = -1.0 / 6.0;
const S5: f32 = 1.0 / 120.0;
const S7: f32 = -1.0 / 5040.0;
const S9: f32 = 1.0 / 362_880.0;
const C2: f32 = -0.5;
const C4: f32 = 1.0 / 24.0;
const C6: f32 = -1.0 / 720.0;
const C8: f32 = 1.0 / 40_320.0;

/// `(sin x, cos x)`, absolute error below 3e-7 for `|x| < 1e4` (see the
/// module docs); a non-finite `x` gives NaN. The FK paths' sine and cosine,
/// public for code that builds its own rotations next to them (libm's
/// `f32::sin_cos` is a call per value and does not vectorise).
///
/// ```
/// let (s, c) = dh_skeleton::sin_cos(0.5);
/// assert!((s - 0.5f32.sin()).abs() < 3e-7 && (c - 0.5f32.cos()).abs() < 3e-7);
/// ```
#[inline(always)]
#[must_use]
pub fn sin_cos(x: f32) -> (f32, f32) {
    let shifted = x * FRAC_2_PI + ROUND_MAGIC;
    let quadrant = shifted.to_bits() & 3;
    let k = shifted - ROUND_MAGIC;
    let r = ((x - k * P1) - k * P2) - k * P3;
    let r2 = r * r;
    let s = r + r * r2 * (S3 + r2 * (S5 + r2 * (S7 + r2 * S9)));
    let c = 1.0 + r2 * (C2 + r2 * (C4 + r2 * (C6 + r2 * C8)));
    // Quadrant 1 and 3 swap sine and cosine; the sign bits follow the quadrant.
    let swap = (quadrant & 1).wrapping_neg();
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let sin_bits = (sb & !swap) | (cb & swap);
    let cos_bits = (cb & !swap) | (sb & swap);
    let sin_sign = (quadrant & 2) << 30;
    let cos_sign = (quadrant.wrapping_add(1) & 2) << 30;
    (
        f32::from_bits(sin_bits ^ sin_sign),
        f32::from_bits(cos_bits ^ cos_sign),
    )
}

/// [`sin_cos`] on `N` lanes at once (vectorised by the compiler).
#[inline(always)]
pub(crate) fn sin_cos_lanes<const N: usize>(x: &[f32; N]) -> ([f32; N], [f32; N]) {
    let mut s = [0.0; N];
    let mut c = [0.0; N];
    for i in 0..N {
        let (si, ci) = sin_cos(x[i]);
        s[i] = si;
        c[i] = ci;
    }
    (s, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_std_over_a_wide_range() {
        let mut worst = 0.0f64;
        for i in -400_000..=400_000 {
            let x = i as f32 * 2.5e-3; // -1000 .. 1000 rad
            let (s, c) = sin_cos(x);
            let (es, ec) = f64::from(x).sin_cos();
            worst = worst
                .max((f64::from(s) - es).abs())
                .max((f64::from(c) - ec).abs());
        }
        assert!(worst < 3e-7, "worst error {worst}");
    }

    #[test]
    fn lanes_equal_scalar_and_nan_propagates() {
        let x = [0.0, 1.0, -2.5, 3.2, 100.0, -7.0, f32::NAN, f32::INFINITY];
        let (s, c) = sin_cos_lanes(&x);
        for i in 0..6 {
            assert_eq!((s[i], c[i]), sin_cos(x[i]));
        }
        assert!(s[6].is_nan() && c[6].is_nan() && s[7].is_nan() && c[7].is_nan());
    }
}
