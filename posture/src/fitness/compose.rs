//! The fitness's own terms composed by the cost model: the whole cost, the
//! partial cost (only a few links move, the rest fixed in a
//! [`PartialBase`]), and [`CostModel`], the checked form of the constants
//! that also takes terms from outside.

use glam::Vec3;

use super::model::{evaluate, Abandon, Candidate, Term};
use super::segments::{fill_segments, nearest_cylinder, Segments, OUTSIDE};
use super::terms::collision::CollisionTerm;
use super::terms::coverage::{coverage_sums, CoverageTerm};
use super::terms::literal::LiteralTerm;
use super::terms::node::NodeTerm;
use super::terms::stance::StanceTerm;
use super::{Evidence, FitnessForm, FitnessParams, FitnessParamsError};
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

/// `stop.prior + cost(..)` bit for bit, or, once a lower bound of that
/// total reaches `stop.limit`, that lower bound (at least the limit): the
/// terms composed by the cost model, cheapest first.
pub(crate) fn cost_below(
    params: &FitnessParams,
    body: &BodyModel,
    body_height: f32,
    points: &[Vec3],
    ev: &Evidence,
    scratch: &mut Scratch,
    stop: Abandon,
) -> f32 {
    let at = Candidate::new(params, body_height, points, ev);
    own_cost(&at, Moving::All(body), scratch, &mut [], stop)
}

/// The links the fitness's own terms score.
#[derive(Clone, Copy)]
enum Moving<'a> {
    /// All of the body's.
    All(&'a BodyModel),
    /// The moving links of a partial cost, the rest fixed in the base.
    Part(&'a PartialBase),
}

/// The fitness's own terms of `at` (their slots in the order data,
/// collision, stance, coverage), then `extra`, through the cost model.
/// The whole cost's data term is eq. 23 as printed for
/// [`FitnessForm::Literal`], the nodes' distances to all links otherwise; a
/// partial cost's is the distances to the moving links min-merged with the
/// base's, and its coverage adds the moving links' samples to the base's.
fn own_cost(
    at: &Candidate<'_>,
    moving: Moving<'_>,
    scratch: &mut Scratch,
    extra: &mut [&mut dyn Term],
    stop: Abandon,
) -> f32 {
    let Scratch { best, segments } = scratch;
    match moving {
        Moving::All(body) => {
            let links = body.links();
            let nodes = NodeTerm {
                links,
                init: None,
                best,
                segments,
            };
            let coverage = CoverageTerm {
                links: body.coverage_order().iter().filter_map(|&k| links.get(k)),
                n_links: links.len(),
                fixed: (0.0, 0),
            };
            let literal = at.params.form == FitnessForm::Literal;
            with_terms(at, nodes, literal, coverage, extra, stop)
        }
        Moving::Part(base) => {
            let nodes = NodeTerm {
                links: &base.moving,
                init: Some(&base.best),
                best,
                segments,
            };
            let coverage = CoverageTerm {
                links: base.moving.iter(),
                n_links: base.moving.len(),
                fixed: (base.coverage_sum, base.coverage_count),
            };
            with_terms(at, nodes, false, coverage, extra, stop)
        }
    }
}

/// [`own_cost`] once its data and coverage terms are set up.
fn with_terms<'a, I: Iterator<Item = &'a Link> + Clone>(
    at: &Candidate<'_>,
    mut nodes: NodeTerm<'_>,
    literal: bool,
    mut coverage: CoverageTerm<I>,
    extra: &mut [&mut dyn Term],
    stop: Abandon,
) -> f32 {
    let mut printed = LiteralTerm;
    let data: &mut dyn Term = if literal { &mut printed } else { &mut nodes };
    let terms: &mut [&mut dyn Term] =
        &mut [data, &mut CollisionTerm, &mut StanceTerm, &mut coverage];
    evaluate(terms, extra, at, stop)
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
    let at = Candidate::new(params, body_height, points, ev);
    own_cost(&at, Moving::Part(base), scratch, &mut [], stop)
}

/// The fitness's constants, checked, with the body they score: the
/// fitness's own terms, to which [`CostModel::cost_with`] adds terms from
/// outside (see [`Term`]).
#[derive(Debug, Clone, Copy)]
pub struct CostModel<'m> {
    params: FitnessParams,
    body: &'m BodyModel,
}

impl<'m> CostModel<'m> {
    /// The model of `body` under `params`, once they pass
    /// [`FitnessParams::check`].
    pub fn new(params: &FitnessParams, body: &'m BodyModel) -> Result<Self, FitnessParamsError> {
        params.check()?;
        Ok(CostModel {
            params: *params,
            body,
        })
    }

    /// The constants.
    #[must_use]
    pub fn params(&self) -> &FitnessParams {
        &self.params
    }

    /// [`cost`] of `points`.
    #[must_use]
    pub fn cost(
        &self,
        body_height: f32,
        points: &[Vec3],
        ev: &Evidence,
        scratch: &mut Scratch,
    ) -> f32 {
        cost(&self.params, self.body, body_height, points, ev, scratch)
    }

    /// `stop.prior` plus the fitness's own terms plus `extra` (their slots
    /// after the fitness's own, each computed in its [`Stage`](super::Stage)),
    /// or, once a lower bound of that total reaches `stop.limit`, that lower
    /// bound.
    #[must_use]
    pub fn cost_with(
        &self,
        extra: &mut [&mut dyn Term],
        body_height: f32,
        points: &[Vec3],
        ev: &Evidence,
        scratch: &mut Scratch,
        stop: Abandon,
    ) -> f32 {
        let at = Candidate::new(&self.params, body_height, points, ev);
        own_cost(&at, Moving::All(self.body), scratch, extra, stop)
    }

    /// As [`CostModel::cost_with`] for a pose that differs from `base`'s
    /// only in its moving links ([`cost_partial`] plus `extra`).
    #[allow(clippy::too_many_arguments)]
    #[must_use]
    pub fn cost_partial_with(
        &self,
        extra: &mut [&mut dyn Term],
        body_height: f32,
        points: &[Vec3],
        ev: &Evidence,
        scratch: &mut Scratch,
        base: &PartialBase,
        stop: Abandon,
    ) -> f32 {
        let at = Candidate::new(&self.params, body_height, points, ev);
        own_cost(&at, Moving::Part(base), scratch, extra, stop)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fitness::test_support::{jittered_body, standing_scene};
    use crate::fitness::NodeWeighting;

    #[test]
    fn an_abandoned_cost_is_a_lower_bound_at_the_limit_and_otherwise_exact() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(11);
        let body = BodyModel::new(Vec3::NEG_Y);
        let n = body.point_count();
        let params = FitnessParams::default();
        let (nodes, degrees, sil, floor) = standing_scene(&body, |_| 2);
        let ev = Evidence::new(&nodes, &degrees, NodeWeighting::InverseDegree, Some(sil))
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
