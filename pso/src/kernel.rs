//! The hot kernel: eqs. 20-21 for one particle (velocity update with inertia,
//! velocity limit, position step, boundary rule), written with plain
//! comparisons so the compiler vectorises it.
//!
//! On x86-64 the same source is also compiled with AVX2 enabled and chosen
//! at run time when the CPU has it (4 lanes instead of SSE2's 2). Both builds
//! perform the same IEEE operations in the same order (Rust never contracts
//! `a * b + c` into a fused multiply-add), so results are bit-identical
//! whichever runs; a test checks it.

use crate::params::Boundary;
use crate::stream::{unit_high, unit_low, Stream, LANES};

/// Constants of the velocity update.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Coefficients {
    /// Inertia weight.
    pub(crate) w: f64,
    /// Cognitive coefficient.
    pub(crate) c1: f64,
    /// Social coefficient.
    pub(crate) c2: f64,
}

/// The per-dimension box and velocity limit.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Space<'a> {
    pub(crate) lower: &'a [f64],
    pub(crate) upper: &'a [f64],
    pub(crate) vmax: &'a [f64],
    /// `-vmax`, stored so the kernel needs no sign flip.
    pub(crate) vmin: &'a [f64],
}

/// Eqs. 20-21 for one dimension: the velocity update with inertia, the
/// velocity limit, the position step and the boundary rule. Returns the new
/// `(x, v)`; `p` is the personal best, `g` the neighbourhood's best, `word`
/// holds the random weights `r1` (low half) and `r2` (high half).
#[inline(always)]
fn step_dim<const REFLECT: bool>(
    k: Coefficients,
    x: f64,
    v: f64,
    p: f64,
    g: f64,
    word: u64,
    lo: f64,
    hi: f64,
    vmax: f64,
    vmin: f64,
) -> (f64, f64) {
    let (r1, r2) = (unit_low(word), unit_high(word));
    // eq. 20 with inertia (Shi & Eberhart 1998)
    let mut v = k.w * v + k.c1 * r1 * (p - x) + k.c2 * r2 * (g - x);
    v = if v > vmax { vmax } else { v };
    v = if v < vmin { vmin } else { v };
    // eq. 21
    let nx = x + v;
    if REFLECT {
        // mirror at the violated bound, reverse the velocity component
        let m = if nx < lo { lo + lo - nx } else { nx };
        let m = if nx > hi { hi + hi - nx } else { m };
        let flip = if m == nx { v } else { -v };
        // a step longer than the range can still overshoot: clamp
        let m = if m < lo { lo } else { m };
        (if m > hi { hi } else { m }, flip)
    } else {
        // clamp, zero the velocity component (absorbing wall)
        let m = if nx < lo { lo } else { nx };
        let m = if m > hi { hi } else { m };
        (m, if m == nx { v } else { 0.0 })
    }
}

/// Eqs. 20-21 for one particle: one [`Stream`] step per group of [`LANES`]
/// dimensions (the spare weights of a last partial group are unused). The
/// full groups vectorise; the remainder runs the same arithmetic lane by lane.
#[inline(always)]
fn step_particle<const REFLECT: bool>(
    k: Coefficients,
    x: &mut [f64],
    v: &mut [f64],
    p: &[f64],
    g: &[f64],
    stream: &mut Stream,
    s: &Space<'_>,
) {
    let d = x.len();
    let (v, p, g) = (&mut v[..d], &p[..d], &g[..d]);
    let (lower, upper, vmax, vmin) = (&s.lower[..d], &s.upper[..d], &s.vmax[..d], &s.vmin[..d]);
    let full = d - d % LANES;
    let mut c = 0;
    while c < full {
        let words = stream.next();
        let e = c + LANES;
        let (x, v, p, g) = (&mut x[c..e], &mut v[c..e], &p[c..e], &g[c..e]);
        let (lower, upper, vmax, vmin) = (&lower[c..e], &upper[c..e], &vmax[c..e], &vmin[c..e]);
        for l in 0..LANES {
            let (nx, nv) = step_dim::<REFLECT>(
                k, x[l], v[l], p[l], g[l], words[l], lower[l], upper[l], vmax[l], vmin[l],
            );
            x[l] = nx;
            v[l] = nv;
        }
        c = e;
    }
    if full < d {
        let words = stream.next();
        for j in full..d {
            let (nx, nv) = step_dim::<REFLECT>(
                k,
                x[j],
                v[j],
                p[j],
                g[j],
                words[j - full],
                lower[j],
                upper[j],
                vmax[j],
                vmin[j],
            );
            x[j] = nx;
            v[j] = nv;
        }
    }
}

/// Which build of [`step_particle`] runs. The AVX2 choice can only be made
/// by [`Kernel::detect`], after the CPU reported the feature.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Kernel {
    avx2: bool,
}

impl Kernel {
    /// The fastest build this CPU supports.
    pub(crate) fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                return Self { avx2: true };
            }
        }
        Self::portable()
    }

    /// The baseline build (SSE2 on x86-64).
    pub(crate) fn portable() -> Self {
        Self { avx2: false }
    }

    /// One particle's step with the given boundary rule.
    #[inline(always)]
    pub(crate) fn step(
        self,
        boundary: Boundary,
        k: Coefficients,
        x: &mut [f64],
        v: &mut [f64],
        p: &[f64],
        g: &[f64],
        stream: &mut Stream,
        s: &Space<'_>,
    ) {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            #[allow(unsafe_code)]
            // SAFETY: `avx2` is true only when `detect` found the CPU feature,
            // which is all `step_avx2` requires; it is otherwise safe code.
            unsafe {
                step_avx2(boundary, k, x, v, p, g, stream, s);
            }
            return;
        }
        match boundary {
            Boundary::Clamp => step_particle::<false>(k, x, v, p, g, stream, s),
            Boundary::Reflect => step_particle::<true>(k, x, v, p, g, stream, s),
        }
    }
}

/// [`step_particle`] compiled with AVX2. One call per particle: called per
/// swarm, the compiler no longer keeps the generator lanes in registers.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
#[target_feature(enable = "avx2")]
unsafe fn step_avx2(
    boundary: Boundary,
    k: Coefficients,
    x: &mut [f64],
    v: &mut [f64],
    p: &[f64],
    g: &[f64],
    stream: &mut Stream,
    s: &Space<'_>,
) {
    match boundary {
        Boundary::Clamp => step_particle::<false>(k, x, v, p, g, stream, s),
        Boundary::Reflect => step_particle::<true>(k, x, v, p, g, stream, s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FREE: Coefficients = Coefficients {
        w: 1.0,
        c1: 0.0,
        c2: 0.0,
    };

    fn kernels() -> [Kernel; 2] {
        [Kernel::portable(), Kernel::detect()]
    }

    fn stream() -> Stream {
        use rand::SeedableRng;
        Stream::from_rng(&mut rand_pcg::Pcg64Mcg::seed_from_u64(5))
    }

    #[test]
    fn clamp_zeroes_and_reflect_reverses_the_velocity() {
        let s = Space {
            lower: &[0.0, 0.0],
            upper: &[1.0, 1.0],
            vmax: &[0.5, 0.5],
            vmin: &[-0.5, -0.5],
        };
        let (p, g, r) = ([0.0; 2], [0.0; 2], &mut stream());
        for kernel in kernels() {
            let mut x = [0.9, 0.5];
            let mut v = [0.3, -0.2];
            kernel.step(Boundary::Clamp, FREE, &mut x, &mut v, &p, &g, r, &s);
            assert_eq!(x, [1.0, 0.3]);
            assert_eq!(v, [0.0, -0.2]);
            let mut x = [0.9, 0.1];
            let mut v = [0.3, -0.4];
            kernel.step(Boundary::Reflect, FREE, &mut x, &mut v, &p, &g, r, &s);
            approx::assert_abs_diff_eq!(x[..], [0.8, 0.3][..], epsilon = 1e-12);
            assert_eq!(v, [-0.3, 0.4]);
        }
    }

    #[test]
    fn velocity_is_limited_before_the_step() {
        let s = Space {
            lower: &[-5.0],
            upper: &[5.0],
            vmax: &[2.0],
            vmin: &[-2.0],
        };
        for kernel in kernels() {
            let (mut x, mut v) = ([0.0], [10.0]);
            kernel.step(
                Boundary::Clamp,
                FREE,
                &mut x,
                &mut v,
                &[0.0],
                &[0.0],
                &mut stream(),
                &s,
            );
            assert_eq!((x, v), ([2.0], [2.0]));
        }
    }

    #[test]
    fn every_build_gives_the_same_bits() {
        // 37 dimensions: full lane groups plus a padded remainder
        let d = 37;
        let mut seed = 0x1234_5678_u64;
        let mut next = || {
            seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            seed
        };
        let unit = |u: u64| (u >> 11) as f64 / (1u64 << 53) as f64;
        let lower: Vec<f64> = (0..d).map(|j| -1.0 - j as f64).collect();
        let upper: Vec<f64> = (0..d).map(|j| 1.0 + 0.5 * j as f64).collect();
        let vmax: Vec<f64> = (0..d).map(|j| 0.3 + 0.1 * j as f64).collect();
        let vmin: Vec<f64> = vmax.iter().map(|v| -v).collect();
        let s = Space {
            lower: &lower,
            upper: &upper,
            vmax: &vmax,
            vmin: &vmin,
        };
        let k = Coefficients {
            w: 0.7298,
            c1: 1.49618,
            c2: 1.49618,
        };
        for boundary in [Boundary::Clamp, Boundary::Reflect] {
            for _ in 0..50 {
                let span = |j: usize, u: f64| lower[j] + u * (upper[j] - lower[j]);
                let x0: Vec<f64> = (0..d).map(|j| span(j, unit(next()))).collect();
                let v0: Vec<f64> = (0..d)
                    .map(|j| 4.0 * (unit(next()) - 0.5) * vmax[j])
                    .collect();
                let p: Vec<f64> = (0..d).map(|j| span(j, unit(next()))).collect();
                let g: Vec<f64> = (0..d).map(|j| span(j, unit(next()))).collect();
                let words = stream();
                let run = |kernel: Kernel| {
                    let (mut x, mut v) = (x0.clone(), v0.clone());
                    let mut w = words.clone();
                    kernel.step(boundary, k, &mut x, &mut v, &p, &g, &mut w, &s);
                    (x, v)
                };
                let (a, b) = (run(Kernel::portable()), run(Kernel::detect()));
                let to_bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(to_bits(&a.0), to_bits(&b.0));
                assert_eq!(to_bits(&a.1), to_bits(&b.1));
            }
        }
    }
}
