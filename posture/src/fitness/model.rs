//! The composition of the terms into one cost, whole or partial (one limb
//! moving), with early abandoning.

use glam::Vec3;

use super::segments::{fill_segments, nearest_cylinder, Segments, OUTSIDE};
use super::terms::collision::collision_term;
use super::terms::coverage::coverage_sums;
use super::terms::literal::literal_term;
use super::terms::node::{data_term, score_nodes};
use super::terms::stance::stance_term;
use super::{Evidence, FitnessForm, FitnessParams};
use crate::body::{BodyModel, Link};

/// Reusable buffers of one evaluator (one per thread).
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    pub(crate) best: Vec<f32>,
    pub(crate) segments: Segments,
}

/// Scores a pose (its fitted points, see [`BodyModel::points`]) against the
/// evidence. `body_height` scales the link radii. Lower is better.
#[must_use]
pub fn cost(
    params: &FitnessParams,
    body: &BodyModel,
    body_height: f32,
    points: &[Vec3],
    ev: &Evidence,
    scratch: &mut Scratch,
) -> f32 {
    cost_below(
        params,
        body,
        body_height,
        points,
        ev,
        scratch,
        Abandon::NEVER,
    )
}

/// When a cost evaluation may stop early (early abandoning, as in
/// nearest-neighbour search over sums of non-negative terms: Rakthanmanon
/// et al., *Searching and mining trillions of time series subsequences
/// under dynamic time warping*, KDD 2012). The evaluation returns
/// `prior + cost`, needed exactly only when below `limit`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Abandon {
    /// Added to the cost first (the tracker's motion prior).
    pub prior: f32,
    /// The total is needed exactly only below this (`+inf`: always).
    pub limit: f32,
}

impl Abandon {
    /// The exact cost, always.
    pub const NEVER: Abandon = Abandon {
        prior: 0.0,
        limit: f32::INFINITY,
    };

    /// Whether a lower bound `lb` of the total reaches the limit.
    #[inline(always)]
    pub(crate) fn reached(self, lb: f32) -> bool {
        lb >= self.limit && self.limit < f32::INFINITY
    }
}

/// `stop.prior + cost(..)` bit for bit, or, once a lower bound of that
/// total reaches `stop.limit`, that lower bound (at least the limit). Every
/// term is non-negative, and replacing the terms not yet computed by 0 in
/// the same sum gives a lower bound: floating-point addition and
/// multiplication by a non-negative factor are monotone. The terms go
/// cheapest first: collision and stance, the node term, then the coverage
/// samples eight at a time.
pub(crate) fn cost_below(
    params: &FitnessParams,
    body: &BodyModel,
    body_height: f32,
    points: &[Vec3],
    ev: &Evidence,
    scratch: &mut Scratch,
    stop: Abandon,
) -> f32 {
    let (collision, stance) = match cheap_terms(params, points, body_height, ev, stop) {
        Ok(terms) => terms,
        Err(lb) => return lb,
    };
    let data = match params.form {
        FitnessForm::Literal => literal_term(params, points, ev),
        FitnessForm::Axis | FitnessForm::Surface => {
            data_term(params, body.links(), body_height, points, ev, scratch)
        }
    };
    let links = body.links();
    let order = body.coverage_order().iter().filter_map(|&k| links.get(k));
    let node_part = data + collision + stance;
    let n = links.len();
    with_coverage(
        params,
        order,
        n,
        body_height,
        points,
        ev,
        stop,
        node_part,
        (0.0, 0),
    )
}

/// The part of a pose's cost that a search over a few links leaves fixed:
/// the per-node distances to the other links and their coverage penalty.
/// With it, [`cost_partial`] evaluates only the moving links (a limb's
/// search then costs a fraction of a full evaluation).
#[derive(Debug, Clone, Default)]
pub struct PartialBase {
    moving: Vec<Link>,
    best: Vec<f32>,
    coverage_sum: f32,
    coverage_count: usize,
}

impl PartialBase {
    /// The fixed part of `points`' cost when only the links listed in
    /// `moving` (indices into [`BodyModel::links`]) change.
    #[must_use]
    pub fn new(
        params: &FitnessParams,
        body: &BodyModel,
        body_height: f32,
        points: &[Vec3],
        ev: &Evidence,
        moving: &[usize],
    ) -> Self {
        let fixed: Vec<Link> = body
            .links()
            .iter()
            .enumerate()
            .filter(|(k, _)| !moving.contains(k))
            .map(|(_, l)| *l)
            .collect();
        let moving: Vec<Link> = moving
            .iter()
            .filter_map(|&k| body.links().get(k).copied())
            .collect();
        let mut segs = Segments::default();
        fill_segments(params, &fixed, body_height, points, &mut segs);
        let mut best = vec![OUTSIDE; ev.stored_len()];
        nearest_cylinder(&segs, ev, None, &mut best);
        let (coverage_sum, coverage_count) =
            coverage_sums(params, fixed.iter(), body_height, points, ev, |_| false);
        PartialBase {
            moving,
            best,
            coverage_sum,
            coverage_count,
        }
    }
}

/// The cost of a pose that differs from the [`PartialBase`]'s only in its
/// moving links; equal to [`cost`] (within rounding) for the
/// [`FitnessForm::Axis`] and [`FitnessForm::Surface`] forms.
#[must_use]
pub fn cost_partial(
    params: &FitnessParams,
    body_height: f32,
    points: &[Vec3],
    ev: &Evidence,
    scratch: &mut Scratch,
    base: &PartialBase,
) -> f32 {
    cost_partial_below(
        params,
        body_height,
        points,
        ev,
        scratch,
        base,
        Abandon::NEVER,
    )
}

/// [`cost_partial`] with early abandoning, as [`cost_below`] is [`cost`].
pub(crate) fn cost_partial_below(
    params: &FitnessParams,
    body_height: f32,
    points: &[Vec3],
    ev: &Evidence,
    scratch: &mut Scratch,
    base: &PartialBase,
    stop: Abandon,
) -> f32 {
    let (collision, stance) = match cheap_terms(params, points, body_height, ev, stop) {
        Ok(terms) => terms,
        Err(lb) => return lb,
    };
    let data = if ev.node_count() == 0 {
        0.0
    } else {
        fill_segments(
            params,
            &base.moving,
            body_height,
            points,
            &mut scratch.segments,
        );
        debug_assert_eq!(base.best.len(), ev.stored_len(), "base from other evidence");
        scratch.best.resize(ev.stored_len(), OUTSIDE);
        nearest_cylinder(&scratch.segments, ev, Some(&base.best), &mut scratch.best);
        score_nodes(params, &scratch.best, ev)
    };
    let node_part = data + collision + stance;
    let fixed = (base.coverage_sum, base.coverage_count);
    let (moving, n) = (base.moving.iter(), base.moving.len());
    with_coverage(
        params,
        moving,
        n,
        body_height,
        points,
        ev,
        stop,
        node_part,
        fixed,
    )
}

/// The collision and stance terms of `points`, or, when they alone (the
/// node term and the coverage at 0) reach `stop`'s limit, that lower bound.
fn cheap_terms(
    params: &FitnessParams,
    points: &[Vec3],
    body_height: f32,
    ev: &Evidence,
    stop: Abandon,
) -> Result<(f32, f32), f32> {
    let collision = collision_term(params, points, body_height);
    let stance = stance_term(params, points, body_height, ev);
    // (0 + collision) + stance: the total with the node term at 0.
    let lb = stop.prior + (collision + stance);
    if stop.reached(lb) {
        Err(lb)
    } else {
        Ok((collision, stance))
    }
}

/// `stop.prior + (node_part + coverage_weight * coverage)`, the coverage
/// the mean penalty of the samples along `links` (`n_links` of them)
/// together with `fixed` (a sum and a count of samples already scored), or
/// the partial total once it reaches `stop`'s limit (see [`cost_below`]).
fn with_coverage<'a>(
    params: &FitnessParams,
    links: impl Iterator<Item = &'a Link>,
    n_links: usize,
    body_height: f32,
    points: &[Vec3],
    ev: &Evidence,
    stop: Abandon,
    node_part: f32,
    fixed: (f32, usize),
) -> f32 {
    if params.coverage_weight == 0.0 {
        return stop.prior + node_part;
    }
    let count = fixed.1 + n_links * params.samples_per_link;
    let total = |sum: f32| {
        let coverage = if count == 0 {
            0.0
        } else {
            (fixed.0 + sum) / count as f32
        };
        stop.prior + (node_part + params.coverage_weight * coverage)
    };
    // The node term with the fixed links' coverage alone may be enough.
    if stop.reached(total(0.0)) {
        return total(0.0);
    }
    let (sum, _) = coverage_sums(params, links, body_height, points, ev, |sum| {
        stop.reached(total(sum))
    });
    total(sum)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fitness::test_support::jittered_body;
    use crate::fitness::{NodeWeighting, Silhouette};
    use crate::{Intrinsics, Plane};

    #[test]
    fn an_abandoned_cost_is_a_lower_bound_at_the_limit_and_otherwise_exact() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(11);
        let body = BodyModel::new(Vec3::NEG_Y);
        let n = body.point_count();
        let params = FitnessParams::default();
        // Evidence: nodes around a standing body, its silhouette (the
        // projected link samples) and the floor below its feet.
        let truth = jittered_body(&mut rng, n, 0.0);
        let mut nodes = Vec::new();
        for l in body.links() {
            for k in 0..6 {
                let t = k as f32 / 5.0;
                nodes.push(truth[l.from].lerp(truth[l.to], t) + Vec3::new(0.0, 0.0, -0.05));
            }
        }
        let k = Intrinsics::centered(80, 60, 50.0);
        let (pixels, points): (Vec<_>, Vec<_>) = nodes
            .iter()
            .filter_map(|&p| {
                let (u, v) = k.project(p)?;
                Some(((u as u32, v as u32), p))
            })
            .unzip();
        let sil = Silhouette::new(&k, &pixels, &points, 1).unwrap();
        let floor = Plane::from_point_normal(Vec3::new(0.0, 0.0, 0.0), Vec3::Y).unwrap();
        let ev = Evidence::new(
            &nodes,
            &vec![2; nodes.len()],
            NodeWeighting::InverseDegree,
            Some(sil),
        )
        .unwrap()
        .with_ground(floor);
        let moving = body.limb_links(0);
        let mut scratch = Scratch::default();
        let (mut exact_seen, mut abandoned) = (0, 0);
        for _ in 0..400 {
            let pose = jittered_body(&mut rng, n, 0.12);
            let base = PartialBase::new(
                &params,
                &body,
                1.7,
                &jittered_body(&mut rng, n, 0.05),
                &ev,
                &moving,
            );
            let prior = rng.random_range(0.0..0.05f32);
            let full = prior + cost(&params, &body, 1.7, &pose, &ev, &mut scratch);
            let part = prior + cost_partial(&params, 1.7, &pose, &ev, &mut scratch, &base);
            for (exact, which) in [(full, 0), (part, 1)] {
                let limit = exact * rng.random_range(0.6..1.4f32);
                let stop = Abandon { prior, limit };
                let v = if which == 0 {
                    cost_below(&params, &body, 1.7, &pose, &ev, &mut scratch, stop)
                } else {
                    cost_partial_below(&params, 1.7, &pose, &ev, &mut scratch, &base, stop)
                };
                if v < limit {
                    assert_eq!(v.to_bits(), exact.to_bits(), "below the limit: exact");
                    exact_seen += 1;
                } else {
                    assert!(v <= exact, "{v} above the cost {exact}");
                    abandoned += usize::from(v < exact);
                }
                // Without a limit: the cost itself.
                let never = Abandon {
                    prior,
                    limit: f32::INFINITY,
                };
                let w = if which == 0 {
                    cost_below(&params, &body, 1.7, &pose, &ev, &mut scratch, never)
                } else {
                    cost_partial_below(&params, 1.7, &pose, &ev, &mut scratch, &base, never)
                };
                assert_eq!(w.to_bits(), exact.to_bits());
            }
        }
        assert!(
            exact_seen > 100 && abandoned > 100,
            "{exact_seen} exact, {abandoned} abandoned"
        );
    }
}
