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

/// When a term is computed: the cost model computes the stages in this order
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

impl<'a> Candidate<'a> {
    /// The candidate `points` of a body `body_height` tall against
    /// `evidence` under `params`.
    #[must_use]
    pub fn new(
        params: &'a FitnessParams,
        body_height: f32,
        points: &'a [Vec3],
        evidence: &'a Evidence,
    ) -> Self {
        Candidate {
            params,
            body_height,
            points,
            evidence,
        }
    }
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

/// Terms whose values and stages [`evaluate`] keeps on the stack; more go
/// to the heap.
const INLINE_TERMS: usize = 8;

/// The total of `terms` then `extra` (their slots in that order) for `at`:
/// `stop.prior + (((t_0 + t_1) + ...))` bit for bit, or, once a lower bound
/// of it reaches `stop.limit`, that lower bound (at least the limit). The
/// stages go in [`Stage::ORDER`], the limit checked after each.
pub(crate) fn evaluate(
    terms: &mut [&mut dyn Term],
    extra: &mut [&mut dyn Term],
    at: &Candidate<'_>,
    stop: Abandon,
) -> f32 {
    let n = terms.len() + extra.len();
    if n <= INLINE_TERMS {
        let mut values = [0.0f32; INLINE_TERMS];
        let mut stages = [Stage::Joints; INLINE_TERMS];
        run(terms, extra, at, stop, &mut values[..n], &mut stages[..n])
    } else {
        let (mut values, mut stages) = (vec![0.0; n], vec![Stage::Joints; n]);
        run(terms, extra, at, stop, &mut values, &mut stages)
    }
}

/// [`evaluate`] with buffers for the values (zeros) and stages, one per
/// slot.
#[inline(always)]
fn run(
    terms: &mut [&mut dyn Term],
    extra: &mut [&mut dyn Term],
    at: &Candidate<'_>,
    stop: Abandon,
    values: &mut [f32],
    stages: &mut [Stage],
) -> f32 {
    let first = terms.len();
    let mut present = 0u8;
    for (slot, s) in stages.iter_mut().enumerate() {
        *s = match slot.checked_sub(first) {
            None => terms[slot].stage(),
            Some(k) => extra[k].stage(),
        };
        present |= 1 << *s as u8;
    }
    for stage in Stage::ORDER {
        if present & (1 << stage as u8) == 0 {
            continue;
        }
        for slot in 0..values.len() {
            if stages[slot] != stage {
                continue;
            }
            let term: &mut dyn Term = match slot.checked_sub(first) {
                None => &mut *terms[slot],
                Some(k) => &mut *extra[k],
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fitness::test_support::one_link_evidence;

    /// A term of a fixed value, counting its calls.
    struct Fixed {
        value: f32,
        stage: Stage,
        calls: usize,
    }

    impl Term for Fixed {
        fn stage(&self) -> Stage {
            self.stage
        }

        fn value(&mut self, _: &Candidate<'_>, _: &Bound<'_>) -> f32 {
            self.calls += 1;
            self.value
        }
    }

    #[test]
    fn the_total_sums_in_slot_order_and_stops_after_a_stage() {
        let params = FitnessParams::default();
        let ev = one_link_evidence(&[Vec3::ZERO]);
        let at = Candidate {
            params: &params,
            body_height: 1.7,
            points: &[],
            evidence: &ev,
        };
        // Eleven terms (more than the stack holds), the stages mixed.
        let stages = [Stage::Samples, Stage::Joints, Stage::Nodes];
        for limit in [f32::INFINITY, 1.0] {
            let mut terms: Vec<Fixed> = (0..11)
                .map(|k| Fixed {
                    value: 0.1 + 0.37 * k as f32,
                    stage: stages[k % 3],
                    calls: 0,
                })
                .collect();
            let expected = terms.iter().fold(0.0f32, |s, t| s + t.value);
            let (own, extra) = terms.split_at_mut(4);
            let mut own: Vec<&mut dyn Term> = own.iter_mut().map(|t| t as &mut dyn Term).collect();
            let mut extra: Vec<&mut dyn Term> =
                extra.iter_mut().map(|t| t as &mut dyn Term).collect();
            let stop = Abandon { prior: 0.5, limit };
            let v = evaluate(&mut own, &mut extra, &at, stop);
            drop((own, extra));
            if limit == f32::INFINITY {
                assert_eq!(v.to_bits(), (0.5 + expected).to_bits());
                assert!(terms.iter().all(|t| t.calls == 1));
            } else {
                // The joint terms alone pass the limit: nothing else runs.
                assert!(v >= limit && v < 0.5 + expected, "{v}");
                for t in &terms {
                    assert_eq!(t.calls, usize::from(t.stage == Stage::Joints));
                }
            }
        }
    }
}
