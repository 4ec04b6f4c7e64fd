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

    /// `prior + (((v_0 + v_1) + v_2) + ...)`.
    #[inline(always)]
    fn total(self, values: &[f32]) -> f32 {
        self.prior + values.iter().fold(0.0, |s, &v| s + v)
    }
}

/// What a [`Term`] being computed may ask of the evaluation.
#[derive(Debug)]
pub struct Bound<'b> {
    stop: Abandon,
    /// The sum of the slots before the term's.
    before: f32,
    /// The slots after the term's (0 where not yet computed).
    after: &'b [f32],
}

impl<'b> Bound<'b> {
    /// A bound that is never reached.
    #[cfg(test)]
    pub(crate) const NEVER: Bound<'static> = Bound {
        stop: Abandon::NEVER,
        before: 0.0,
        after: &[],
    };

    /// The bound of the term in `slot` of `values`.
    #[inline(always)]
    fn new(stop: Abandon, values: &'b [f32], slot: usize) -> Self {
        Bound {
            stop,
            before: values[..slot].iter().fold(0.0, |s, &v| s + v),
            after: &values[slot + 1..],
        }
    }

    /// Whether the total, with this term at `partial` (a lower bound of its
    /// value) and the terms not yet computed at 0, reaches the limit.
    #[inline(always)]
    #[must_use]
    pub fn reached(&self, partial: f32) -> bool {
        let sum = self.after.iter().fold(self.before + partial, |s, &v| s + v);
        self.stop.reached(self.stop.prior + sum)
    }
}

/// The values and stages of the terms of the evaluation under way (reused
/// buffers).
#[derive(Debug, Clone, Default)]
pub(crate) struct Slots {
    values: Vec<f32>,
    stages: Vec<Stage>,
}

/// The total of `terms` then `extra` (their slots in that order) for `at`:
/// `stop.prior + (((t_0 + t_1) + ...))` bit for bit, or, once a lower bound
/// of it reaches `stop.limit`, that lower bound (at least the limit). The
/// stages go in [`Stage::ORDER`], the limit checked after each.
pub(crate) fn evaluate(
    terms: &mut [&mut dyn Term],
    extra: &mut [&mut dyn Term],
    at: &Candidate<'_>,
    stop: Abandon,
    slots: &mut Slots,
) -> f32 {
    let Slots { values, stages } = slots;
    let first = terms.len();
    values.clear();
    values.resize(first + extra.len(), 0.0);
    stages.clear();
    stages.extend(terms.iter().map(|t| t.stage()));
    stages.extend(extra.iter().map(|t| t.stage()));
    for stage in Stage::ORDER {
        if !stages.contains(&stage) {
            continue;
        }
        for slot in 0..values.len() {
            if stages[slot] != stage {
                continue;
            }
            let term: &mut dyn Term = if slot < first {
                &mut *terms[slot]
            } else {
                &mut *extra[slot - first]
            };
            let v = term.value(at, &Bound::new(stop, values, slot));
            values[slot] = v;
        }
        let total = stop.total(values);
        if stop.reached(total) {
            return total;
        }
    }
    stop.total(values)
}
