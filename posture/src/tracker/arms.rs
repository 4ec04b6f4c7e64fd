//! The limb refit from bottom-up proposals: an arm or a leg that the evidence
//! says is elsewhere ([`super::proposal::limb_proposals`]) is refitted from
//! angles that put its hand or foot there, and the refit kept when the
//! fitness is lower.
//! And the rescue of a lost arm: an arm that lies on the other arm (both
//! fitted to one raised arm) or by the head, while the real arm (a hand on
//! the hip, the arm hanging by the side) is explained by the trunk's
//! surface well enough that no node is left unexplained to propose it, is
//! refitted from a few typical arm poses, and the best refit kept when it
//! is clearly cheaper.

use super::layout::{singles, split, Full, LIMBS};
use super::memory::Candidate;
use super::policy::improves;
use super::proposal::{limb_proposals, reach_with_limb};
use super::search::{Searcher, Stage};
use super::TrackStatus;
use crate::body::N_ANGLES;
use crate::fitness::link_support;
use crate::Error;

/// An arm nearest to at most this many nodes (all its links together)
/// explains nothing of its own.
const IDLE_ARM_NODES: usize = 1;

/// The share by which a rescue's refit must lower the frame's cost to be
/// kept: the refits that found a lost arm in the suite's cases lowered it
/// by more (a margin of 3 % and one of 8 % kept the same ones there),
/// while without a margin refits that lowered it by noise moved arms away
/// from where they were (`benches/BENCHMARKS.md`, session 15).
const RESCUE_MARGIN: f32 = 0.08;

/// Starting angles (flexion, abduction, internal rotation, elbow flexion;
/// radians, the same for either arm) of the rescue's refits: hanging by the
/// side, the hand on the hip (elbow out), reaching forward, held out to the
/// side, raised, and across the chest.
const ARM_STARTS: [[f32; 4]; 6] = [
    [0.0, 0.15, 0.0, 0.2],
    [0.0, 0.7, 0.6, 1.7],
    [1.4, 0.0, 0.0, 0.2],
    [0.0, 1.5, 0.0, 0.2],
    [2.6, 0.3, 0.0, 0.3],
    [1.2, 0.0, 1.2, 1.6],
];

impl Searcher<'_> {
    /// Refits each limb that the evidence proposes a new place for, from
    /// the angles inverse kinematics gives for it, with one limb stage;
    /// keeps each refit that lowers the fitness: the arms with
    /// [`super::TrackerParams::arm_proposals`], the legs with
    /// [`super::TrackerParams::leg_proposals`]. A fit found by a search that
    /// started as `status`.
    pub fn proposal_refit(
        &mut self,
        fit: Candidate,
        status: TrackStatus,
    ) -> Result<Candidate, Error> {
        let params = &self.engine.params;
        let limbs: &[usize] = match (params.arm_proposals, params.leg_proposals) {
            (true, true) => &[0, 1, 2, 3],
            (true, false) => &[0, 1],
            (false, true) => &[2, 3],
            (false, false) => return Ok(fit),
        };
        let size = fit.memory.size;
        let points = self.engine.points_of(&size, &fit.full);
        let proposals = limb_proposals(&self.engine.body, size.height, &points, self.ev, limbs);
        let angle_spread = f64::from(self.engine.params.angle_spread_deg.to_radians()) * 1.5;
        let mut fit = fit;
        for p in proposals {
            let (q, root, lengths) = split(&fit.full, &size.base_lengths);
            let (reached, _) = reach_with_limb(
                &self.engine.body,
                (&q, &lengths, &root),
                p.limb,
                &LIMBS[p.limb],
                self.angle_limits(),
                p.target,
            );
            let mut start = fit.full;
            start[..N_ANGLES].copy_from_slice(&reached);
            let (refit, c) = self.refit_limb(&mut fit, &start, p.limb, angle_spread)?;
            if improves(c, fit.cost) {
                fit = self.adopt(&fit.memory, refit, c, status, fit.evaluations);
            }
        }
        Ok(fit)
    }

    /// Refits each arm from each of [`ARM_STARTS`] with one limb stage, and
    /// keeps the best refit when it lowers the fitness by [`RESCUE_MARGIN`]:
    /// every [`super::TrackerParams::arm_rescue_every`] frames, and whenever
    /// an arm's links are nearest to almost no node ([`IDLE_ARM_NODES`]). A
    /// kept refit is a jump, not a motion: the frame before is forgotten,
    /// so that the next prediction does not carry it on (without that, a
    /// kept refit of a dance swung the arm 1.4 m out over the next frames).
    /// A fit found by a search that started as `status`.
    pub fn arm_rescue(&mut self, fit: Candidate, status: TrackStatus) -> Result<Candidate, Error> {
        let every = self.engine.params.arm_rescue_every;
        if every == 0 {
            return Ok(fit);
        }
        let mut fit = fit;
        let due = fit.memory.since_rescue >= every;
        if due {
            fit.memory.since_rescue = 0;
        }
        let size = fit.memory.size;
        let body = &self.engine.body;
        let points = self.engine.points_of(&size, &fit.full);
        let support = link_support(
            &self.engine.params.fitness,
            body,
            size.height,
            &points,
            self.ev,
        );
        let unchanged = fit.full;
        let angle_spread = f64::from(self.engine.params.angle_spread_deg.to_radians()) * 1.5;
        for li in 0..2 {
            let nodes: usize = body.limb_links(li).iter().map(|&k| support.nodes[k]).sum();
            if nodes > IDLE_ARM_NODES && !due {
                continue;
            }
            let mut best: Option<(Full, f32)> = None;
            for angles in ARM_STARTS {
                let mut start = fit.full;
                for (&i, a) in LIMBS[li].iter().zip(angles) {
                    start[i] = a;
                }
                let (refit, c) = self.refit_limb(&mut fit, &start, li, angle_spread)?;
                if best.as_ref().is_none_or(|b| c < b.1) {
                    best = Some((refit, c));
                }
            }
            if let Some((full, c)) = best {
                if improves(c, fit.cost * (1.0 - RESCUE_MARGIN)) {
                    fit = self.adopt(&fit.memory, full, c, status, fit.evaluations);
                    fit.memory.prev2 = None;
                }
            }
        }
        // the confidence of an unchanged fit needs the same support
        if fit.full == unchanged {
            fit.support = Some(Box::new((unchanged, support)));
        }
        Ok(fit)
    }

    /// One limb stage of limb `li` from `start` (the rest of `fit`'s pose
    /// held), its result and cost; the evaluations are added to `fit`'s.
    fn refit_limb(
        &mut self,
        fit: &mut Candidate,
        start: &Full,
        li: usize,
        angle_spread: f64,
    ) -> Result<(Full, f32), Error> {
        let size = fit.memory.size;
        let free = singles(LIMBS[li]);
        let found = self.stage(&size, start, &free, angle_spread, 1.0, Stage::Limb(li))?;
        let c = self.fitness_of(&size, &found.best);
        fit.evaluations += found.evaluations + 1;
        Ok((found.best, c))
    }
}
