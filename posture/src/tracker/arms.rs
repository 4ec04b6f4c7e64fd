//! The arm refit from bottom-up proposals: an arm that the evidence says is
//! elsewhere ([`super::proposal::arm_proposals`]) is refitted from angles
//! that put its hand there, and the refit kept when the fitness is lower.

use super::layout::{singles, split, LIMBS};
use super::memory::Candidate;
use super::policy::improves;
use super::proposal::{arm_proposals, reach_with_arm};
use super::search::{Searcher, Stage};
use super::TrackStatus;
use crate::body::N_ANGLES;
use crate::Error;

impl Searcher<'_> {
    /// Refits each arm that the evidence proposes a new place for, from
    /// the angles inverse kinematics gives for it, with one limb stage;
    /// keeps each refit that lowers the fitness (see
    /// [`super::TrackerParams::arm_proposals`]). A fit found by a search that
    /// started as `status`.
    pub fn arm_refit(&mut self, fit: Candidate, status: TrackStatus) -> Result<Candidate, Error> {
        let size = fit.memory.size;
        let points = self.engine.points_of(&size, &fit.full);
        let proposals = arm_proposals(&self.engine.body, size.height, &points, self.ev);
        let angle_spread = f64::from(self.engine.params.angle_spread_deg.to_radians()) * 1.5;
        let mut fit = fit;
        for p in proposals {
            let (q, root, lengths) = split(&fit.full, &size.base_lengths);
            let (reached, _) = reach_with_arm(
                &self.engine.body,
                (&q, &lengths, &root),
                p.limb,
                &LIMBS[p.limb],
                self.angle_limits(),
                p.target,
            );
            let mut start = fit.full;
            start[..N_ANGLES].copy_from_slice(&reached);
            let free = singles(LIMBS[p.limb]);
            let found = self.stage(&size, &start, &free, angle_spread, 1.0, Stage::Limb(p.limb))?;
            let c = self.fitness_of(&size, &found.best);
            let evaluations = fit.evaluations + found.evaluations + 1;
            if improves(c, fit.cost) {
                fit = self.adopt(&fit.memory, found.best, c, status, evaluations);
            } else {
                fit.evaluations = evaluations;
            }
        }
        Ok(fit)
    }
}
