//! The coverage term (ERRATA 16): the mean penalty of samples along the
//! links that fall outside the person's silhouette or float in front of the
//! observed surface.

use glam::Vec3;

use super::super::model::{Bound, Candidate, Stage, Term};
use super::super::silhouette::{SampleLanes, LANES};
use super::super::simd::Simd;
use super::super::{Evidence, FitnessParams};
use crate::body::Link;

/// Sum and count of the coverage penalties of samples along `links`, in
/// that order (the coverage term of ERRATA 16 is their mean). After each
/// batch of samples, `stop` sees the running sum; when it returns true the
/// sum so far is returned, with the count of the links' samples begun.
#[inline(always)]
pub(crate) fn coverage_sums<'a>(
    params: &FitnessParams,
    links: impl Iterator<Item = &'a Link>,
    body_height: f32,
    points: &[Vec3],
    ev: &Evidence,
    stop: impl FnMut(f32) -> bool,
) -> (f32, usize) {
    Simd::detect().coverage_sums(params, links, body_height, points, ev, stop)
}

/// [`coverage_sums`] one sample at a time, the batches scored by
/// `simd`'s [`Simd::penalty_sum`]: the portable twin of
/// [`Simd::coverage_sums`].
#[inline(always)]
pub(crate) fn coverage_sums_portable<'a>(
    simd: Simd,
    params: &FitnessParams,
    links: impl Iterator<Item = &'a Link>,
    body_height: f32,
    points: &[Vec3],
    ev: &Evidence,
    mut stop: impl FnMut(f32) -> bool,
) -> (f32, usize) {
    let s = params.samples_per_link;
    let mut count = 0;
    let inv_scale = 1.0 / params.coverage_scale;
    let mut sum = 0.0f32;
    let mut lanes = SampleLanes::default();
    let mut n = 0;
    // The samples' places along a link, once (a valid `samples_per_link`
    // is at most 16; unvalidated larger counts get theirs one at a time).
    let place = |k: usize| (k as f32 + 0.5) / s as f32;
    let mut places = [0.0f32; 16];
    for (k, t) in places.iter_mut().enumerate() {
        *t = place(k);
    }
    for l in links {
        count += s;
        let a = points[l.from];
        let ab = points[l.to] - a;
        let rho = l.kind.radius_ratio() * body_height;
        for k in 0..s {
            let t = places.get(k).copied().unwrap_or_else(|| place(k));
            let p = a + ab * t;
            (lanes.x[n], lanes.y[n], lanes.z[n], lanes.rho[n]) = (p.x, p.y, p.z, rho);
            n += 1;
            if n == LANES {
                sum += simd.penalty_sum(&ev.silhouette, &lanes, n, inv_scale);
                n = 0;
                if stop(sum) {
                    return (sum, count);
                }
            }
        }
    }
    if n > 0 {
        sum += simd.penalty_sum(&ev.silhouette, &lanes, n, inv_scale);
    }
    (sum, count)
}

/// The coverage term (ERRATA 16) as a [`Term`]: `coverage_weight` times the
/// mean penalty of the samples along `links` together with `fixed` (a sum
/// and a count of samples already scored, see
/// [`PartialBase`](crate::fitness::PartialBase)). It reports its running
/// value to the bound after every batch of samples.
pub(crate) struct CoverageTerm<I> {
    /// The links whose samples are scored, in order.
    pub(crate) links: I,
    /// How many links `links` yields.
    pub(crate) n_links: usize,
    /// Sum and count of the samples of links that do not move.
    pub(crate) fixed: (f32, usize),
}

impl<'a, I: Iterator<Item = &'a Link> + Clone> Term for CoverageTerm<I> {
    fn stage(&self) -> Stage {
        Stage::Samples
    }

    fn value(&mut self, at: &Candidate<'_>, bound: &Bound<'_>) -> f32 {
        let params = at.params;
        if params.coverage_weight == 0.0 {
            return 0.0;
        }
        let count = self.fixed.1 + self.n_links * params.samples_per_link;
        let value = |sum: f32| {
            let coverage = if count == 0 {
                0.0
            } else {
                (self.fixed.0 + sum) / count as f32
            };
            params.coverage_weight * coverage
        };
        // The fixed links' coverage alone may be enough.
        if bound.reached(value(0.0)) {
            return value(0.0);
        }
        let links = self.links.clone();
        let (sum, _) = coverage_sums(params, links, at.body_height, at.points, at.evidence, |s| {
            bound.reached(value(s))
        });
        value(sum)
    }
}
