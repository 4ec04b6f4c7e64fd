//! The composition of the terms into one cost, written once: a [`Term`]
//! interface and [`evaluate`], which computes the terms cheapest stage
//! first and stops once a lower bound of the total reaches the limit
//! (early abandoning, as in nearest-neighbour search over sums of
//! non-negative terms: Rakthanmanon et al., *Searching and mining trillions
//! of time series subsequences under dynamic time warping*, KDD 2012).
//!
//! Every term is non-negative, so replacing the terms not yet computed by 0
//! in the same sum gives a lower bound of the total: floating-point addition
//! and multiplication by a non-negative factor are monotone. The total is
//! `prior + (((t_0 + t_1) + t_2) + ...)` in the terms' order (their *slots*),
//! whichever order they are computed in, so it does not depend on the
//! stages.

use glam::Vec3;

use super::{Evidence, FitnessParams};

/// When a term is computed: [`evaluate`] computes the stages in this order
/// (the cheapest first) and checks the limit after each.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Stage {
    /// A few dozen operations on the joints (collision, stance).
    Joints,
    /// A pass over the GNG nodes (the data term).
    Nodes,
    /// Samples projected into the silhouette (the coverage term).
    Samples,
}

impl Stage {
    /// Every stage, in the order they are computed.
    pub const ORDER: [Stage; 3] = [Stage::Joints, Stage::Nodes, Stage::Samples];
}

/// What a term sees of one evaluation: the pose (its fitted points, see
/// [`BodyModel::points`](crate::body::BodyModel::points)), the body height
/// that scales the link radii, the evidence and the constants.
#[derive(Debug, Clone, Copy)]
pub struct Candidate<'a> {
    /// The fitness's constants.
    pub params: &'a FitnessParams,
    /// Body height (metres).
    pub body_height: f32,
    /// The pose's fitted points.
    pub points: &'a [Vec3],
    /// The frame's evidence.
    pub evidence: &'a Evidence,
}

/// One term of the fitness: a non-negative cost of a [`Candidate`].
///
/// A term that adds its value up in steps may report each partial value (a
/// lower bound of its value) to [`Bound::reached`], and return it as soon
/// as that says the total has reached the limit: the rest is not needed.
pub trait Term {
    /// When the term is computed.
    fn stage(&self) -> Stage;

    /// The term's value for `at`, at least 0; a partial value (a lower bound
    /// of it) once `bound` has said the limit is reached.
    fn value(&mut self, at: &Candidate<'_>, bound: &Bound<'_>) -> f32;
}

/// When a cost evaluation may stop early: it returns `prior + cost`, needed
/// exactly only when below `limit`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Abandon {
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

    /// `prior + (((v_0 + v_1) + v_2) + ...)` with slot `slot` (if any) set
    /// to `partial`.
    #[inline(always)]
    fn total(self, values: &[f32], slot: Option<(usize, f32)>) -> f32 {
        let mut sum = 0.0f32;
        for (k, &v) in values.iter().enumerate() {
            sum += match slot {
                Some((s, partial)) if s == k => partial,
                _ => v,
            };
        }
        self.prior + sum
    }
}

/// What a [`Term`] being computed may ask of the evaluation.
#[derive(Debug)]
pub struct Bound<'b> {
    stop: Abandon,
    values: &'b [f32],
    slot: usize,
}

impl Bound<'_> {
    /// A bound that is never reached.
    #[cfg(test)]
    pub(crate) const NEVER: Bound<'static> = Bound {
        stop: Abandon::NEVER,
        values: &[],
        slot: 0,
    };

    /// Whether the total, with this term at `partial` (a lower bound of its
    /// value) and the terms not yet computed at 0, reaches the limit.
    #[inline(always)]
    #[must_use]
    pub fn reached(&self, partial: f32) -> bool {
        self.stop
            .reached(self.stop.total(self.values, Some((self.slot, partial))))
    }
}

/// The total of `terms` then `extra` (their slots in that order) for `at`:
/// `stop.prior + (((t_0 + t_1) + ...))` bit for bit, or, once a lower bound
/// of it reaches `stop.limit`, that lower bound (at least the limit). The
/// stages go in [`Stage::ORDER`], the limit checked after each; `values`
/// is a buffer for the terms' values.
pub(crate) fn evaluate(
    terms: &mut [&mut dyn Term],
    extra: &mut [&mut dyn Term],
    at: &Candidate<'_>,
    stop: Abandon,
    values: &mut Vec<f32>,
) -> f32 {
    values.clear();
    values.resize(terms.len() + extra.len(), 0.0);
    let first = terms.len();
    for stage in Stage::ORDER {
        for (slot, term) in terms.iter_mut().enumerate() {
            compute(&mut **term, stage, slot, at, stop, values);
        }
        for (k, term) in extra.iter_mut().enumerate() {
            compute(&mut **term, stage, first + k, at, stop, values);
        }
        let total = stop.total(values, None);
        if stop.reached(total) {
            return total;
        }
    }
    stop.total(values, None)
}

/// `term`'s value into `values[slot]` when it is computed in `stage`.
#[inline(always)]
fn compute(
    term: &mut dyn Term,
    stage: Stage,
    slot: usize,
    at: &Candidate<'_>,
    stop: Abandon,
    values: &mut [f32],
) {
    if term.stage() == stage {
        let bound = Bound { stop, values, slot };
        let v = term.value(at, &bound);
        values[slot] = v;
    }
}
