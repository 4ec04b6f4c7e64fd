//! The prediction step of a tracked person (the paper's section 4): the
//! staged search from the predicted pose (and from the last pose moved
//! with the nodes' centroid), the
//! leg-swap refit, the polish, then the second opinions: a fresh search
//! for a poor fit, and a search turned about for a person walking
//! backwards.

use glam::Vec3;

use super::front::faces_camera;
use super::layout::{Full, ROOT, SCALES};
use super::memory::{Candidate, Memory};
use super::policy::{cheaper_start, check_cost, turned_is_kept, walks_backwards, Priors};
use super::search::{facing, Reach, Searcher};
use super::TrackStatus;
use crate::Error;

impl Searcher<'_> {
    /// The two starts of the prediction step for a frame whose nodes'
    /// centroid is `centroid`: the last pose of `memory` plus
    /// [`super::TrackerParams::velocity_damping`] of the change from the
    /// pose before (damped constant velocity); and the last pose, moved by
    /// the centroid's shift since the last frame when
    /// [`super::TrackerParams::centroid_start`] is on and the last frame
    /// showed the person (constant position, else).
    pub(super) fn prediction(&self, memory: &Memory, centroid: Vec3) -> (Full, Full) {
        let params = &self.engine.params;
        let prev = memory.prev.unwrap_or_else(|| memory.standing(Vec3::ZERO));
        let mut centre = prev;
        if let Some(p2) = memory.prev2 {
            for i in 0..SCALES {
                centre[i] += params.velocity_damping * (prev[i] - p2[i]);
            }
        }
        let mut moved = prev;
        if let Some(before) = memory.centroid.filter(|_| params.centroid_start) {
            let shift = centroid - before;
            for (k, d) in shift.to_array().into_iter().enumerate() {
                moved[ROOT + k] += d;
            }
        }
        (centre, moved)
    }

    /// Fits a frame of a tracked person from `memory` (`centroid` the
    /// nodes' centroid).
    pub fn predict(&mut self, memory: &Memory, centroid: Vec3) -> Result<Candidate, Error> {
        let params = &self.engine.params;
        let (centre, prev) = self.prediction(memory, centroid);
        let mut fit = self.refine(memory, centre, 0, TrackStatus::Tracked, Reach::Near)?;
        if params.prediction_starts > 1 && centre != prev {
            // The constant-position start (moved with the centroid),
            // searched from the same memory; the cheaper of the two fits
            // stands.
            let second = self.refine(memory, prev, 0, TrackStatus::Tracked, Reach::Near)?;
            fit = cheaper_start(fit, second);
        }
        if params.leg_swap {
            fit = self.leg_swap(fit, TrackStatus::Tracked)?;
        }
        let mut fit = self.polish(fit, TrackStatus::Tracked)?;
        let m = &mut fit.memory;
        m.since_recovery = m.since_recovery.saturating_add(1);
        let check = check_cost(
            fit.cost,
            m.typical_cost,
            params.recover_cost,
            params.recover_ratio,
        );
        m.typical_cost = check.typical;
        if !check.poor || m.since_recovery < params.recover_every {
            let fit = self.turn_if_walking_backwards(fit)?;
            let fit = self.face_camera(fit)?;
            // After the recovery decision: a limb refit must not make a
            // wrong body look good enough to keep.
            let fit = if fit.status.is_tracked() {
                self.proposal_refit(fit, TrackStatus::Tracked)?
            } else {
                fit
            };
            let fit = if fit.status.is_tracked() {
                self.arm_rescue(fit, TrackStatus::Tracked)?
            } else {
                fit
            };
            return self.measure_lengths(fit);
        }
        m.since_recovery = 0;
        self.second_opinion(fit, centroid)
    }

    /// A poor fit also gets a fresh search from a standing pose, and the
    /// better of the two is kept (a local search cannot leave a wrong
    /// basin). The fresh search covers every heading when
    /// [`super::TrackerParams::recover_ignores_heading`] is on, else the
    /// window around the fit's. The fresh search's trusted heading stays
    /// even when its fit does not (as the tracker has always done).
    pub(super) fn second_opinion(
        &mut self,
        mut fit: Candidate,
        centroid: Vec3,
    ) -> Result<Candidate, Error> {
        let mut again = if self.engine.params.recover_ignores_heading {
            self.fresh_search(&fit.memory, centroid, None)?
        } else {
            self.reacquire(&fit.memory, centroid)?
        };
        if again.cost < fit.cost {
            again.evaluations += fit.evaluations;
            return Ok(again);
        }
        fit.memory.last_heading = again.memory.last_heading;
        fit.memory.since_trusted = again.memory.since_trusted;
        fit.evaluations += again.evaluations;
        Ok(fit)
    }

    /// Keeps the walking direction of tracked frames; a person walking
    /// backwards (see [`super::TrackerParams::walk_flip_distance`]) is
    /// refitted from its pose turned about
    /// ([`Searcher::refit_turned_about`]: the joints kept, front and back
    /// exchanged), and the turned fit kept unless it costs clearly more ([`super::policy::WALK_FLIP_COST_RATIO`]); a fit that
    /// faces the camera is turned away only when the turned fit costs less
    /// (the priors disagree, [`super::policy::Priors`]).
    fn turn_if_walking_backwards(&mut self, mut fit: Candidate) -> Result<Candidate, Error> {
        let params = &self.engine.params;
        let limit = params.walk_flip_distance;
        if limit <= 0.0 || fit.status != TrackStatus::Tracked {
            fit.memory.walk.clear();
            return Ok(fit);
        }
        let body = &self.engine.body;
        let (forward, at) = facing(body, &fit.full);
        let walk = &mut fit.memory.walk;
        walk.push_back(at);
        while walk.len() > params.walk_window.max(2) {
            walk.pop_front();
        }
        let up = body.base() * Vec3::Z;
        if !walks_backwards(walk, up, forward, limit) {
            return Ok(fit);
        }
        walk.clear();
        let mut turned = self.refit_turned_about(&fit, TrackStatus::Tracked)?;
        turned.evaluations += fit.evaluations;
        // Turning a fit that faces the camera turns it away: the priors
        // disagree.
        let priors = if faces_camera(&fit.full) {
            Priors::Disagree
        } else {
            Priors::Agree
        };
        if turned_is_kept(turned.cost, fit.cost, priors) {
            turned.memory.prev2 = None;
            return Ok(turned);
        }
        Ok(Candidate {
            evaluations: turned.evaluations,
            ..fit
        })
    }
}
