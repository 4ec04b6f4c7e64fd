//! The front-or-back choice of a fresh fit. The fitness sees a body's front
//! and back surfaces alike: a person facing the camera and the same person
//! turned about with left and right exchanged (their mirror image) leave
//! nearly the same graph and silhouette. A fresh search (no T-pose, or a
//! person found again after a gap) therefore lands turned away about as
//! often as facing the camera, and then tracks a mirrored body, every left
//! joint on the right, for as long as the person stays. People mostly face
//! a camera that watches them, so a fresh fit turned away is also refitted
//! facing the camera, and that is kept unless the evidence clearly says
//! otherwise. The same holds for a tracked person whose fit turned the
//! wrong way through side-on: a fit with its back to the camera is refitted
//! facing it every few frames; while the person walks forwards that way,
//! the refit must cost less to be kept.

use std::f32::consts::PI;

use glam::Vec3;

use super::layout::Full;
use super::layout::{swap_arms, swap_legs, HEADING, LEGS, LIMBS, TRUNK_ANGLES};
use super::memory::Candidate;
use super::policy::{front_is_kept, walks_forwards, Priors};
use super::search::{facing, Reach, Searcher};
use super::TrackStatus;
use crate::Error;

/// A fit turned more than this (radians) from facing the camera counts as
/// turned away: 100 degrees, past side-on.
const TURNED_AWAY: f32 = 100.0 * PI / 180.0;

/// Whether the root of `full` faces the camera (turned at most
/// [`TURNED_AWAY`] from it).
pub(super) fn faces_camera(full: &Full) -> bool {
    wrap(full[HEADING]).abs() <= TURNED_AWAY
}

/// The pose of `full` turned about: the same joints where they were, with
/// front and back exchanged and so left and right (the ambiguity the
/// fitness cannot settle). The root turns half a turn, the sides exchange
/// their angles (the model's sides mirror each other, [`swap_arms`]), and
/// what moved a joint forwards now moves it backwards, and what bent the
/// trunk to its left bends it to its right: the limbs' flexion and
/// internal rotation, the trunk's and the neck's angles and the root's two
/// tilts change sign. (Turning the root and swapping the sides alone put a
/// stride's forward leg behind: on UTKinect's walks such a start's refit
/// cost 2-3 times the turned fit it was to replace.)
///
/// Elbows and knees bend one way only, so a bent one cannot stay where it
/// was: it keeps its bend and moves to the other side of the line from the
/// limb's root to its end joint, which stays. For a limb bent in its
/// flexion plane with its two links of about one length, that makes the
/// turned flexion minus the old one plus the knee's bend, or minus the
/// elbow's (the knee bends the shank back, the elbow the forearm forward).
/// Without it, the turned start put the shank or forearm of every bent limb
/// where the bend pointed it the wrong way: the facing refits from it cost
/// 1.5-2 times the fit turned away on UTKinect's walks and were not kept,
/// and a walker fitted turned away stayed so for 50 frames and more
/// (`benches/BENCHMARKS.md`, session 19).
pub(super) fn turned_about(full: &Full) -> Full {
    let mut out = *full;
    swap_arms(&mut out);
    swap_legs(&mut out);
    out[HEADING] = wrap(wrap(full[HEADING]) + PI);
    for (k, limb) in LIMBS.iter().enumerate() {
        let bend = out[limb[3]];
        let rebend = if LEGS.contains(&k) { bend } else { -bend };
        out[limb[0]] = rebend - out[limb[0]];
        out[limb[2]] = -out[limb[2]];
    }
    for i in TRUNK_ANGLES.chain(HEADING + 1..HEADING + 3) {
        out[i] = -out[i];
    }
    out
}

/// `a` wrapped into `(-pi, pi]`.
fn wrap(a: f32) -> f32 {
    let w = (a + PI).rem_euclid(2.0 * PI) - PI;
    if w <= -PI {
        w + 2.0 * PI
    } else {
        w
    }
}

impl Searcher<'_> {
    /// The tracked fit `fit`, or its facing refit (see [`Self::prefer_front`])
    /// when it has its back to the camera and the last try is at least
    /// [`super::TrackerParams::front_every`] frames old. While the person
    /// walks forwards with their back to the camera (the walk of
    /// [`super::TrackerParams::walk_flip_distance`] over the memory's
    /// window) the priors disagree ([`Priors`]), and the refit is kept only
    /// when it costs less: an excuse that skipped the refit kept UTKinect
    /// people turned away for 20-50 frames, while their Kinect skeletons
    /// faced the camera. A kept refit starts a new velocity.
    pub fn face_camera(&mut self, mut fit: Candidate) -> Result<Candidate, Error> {
        let params = &self.engine.params;
        let every = params.front_every;
        if every == 0 || fit.status != TrackStatus::Tracked {
            return Ok(fit);
        }
        if faces_camera(&fit.full) || fit.memory.since_front < every {
            return Ok(fit);
        }
        let body = &self.engine.body;
        let (forward, _) = facing(body, &fit.full);
        let up = body.base() * Vec3::Z;
        let limit = params.walk_flip_distance;
        let walking_away = limit > 0.0 && walks_forwards(&fit.memory.walk, up, forward, limit);
        let priors = if walking_away {
            Priors::Disagree
        } else {
            Priors::Agree
        };
        fit.memory.since_front = 0;
        let turned = fit.full;
        let mut kept = self.prefer_front(fit, TrackStatus::Tracked, priors)?;
        if kept.full != turned {
            kept.memory.prev2 = None;
            kept.memory.walk.clear();
        }
        Ok(kept)
    }

    /// `fit` turned about ([`turned_about`]: the joints kept where a bend
    /// allows) and refitted there by a staged search that is wide in every
    /// limb: the start of every front-for-back refit. Its evaluations are
    /// the refit's alone.
    pub(super) fn refit_turned_about(
        &mut self,
        fit: &Candidate,
        status: TrackStatus,
    ) -> Result<Candidate, Error> {
        let start = turned_about(&fit.full);
        self.refine(&fit.memory, start, 0, status, Reach::WideLimbs)
    }

    /// The fresh fit `fit`, or, when it is turned away from the camera, its
    /// mirror image facing the camera refitted by a wide staged search,
    /// when that costs at most [`super::policy::FRONT_COST_RATIO`] times as
    /// much and still faces the camera.
    pub fn prefer_front(
        &mut self,
        fit: Candidate,
        status: TrackStatus,
        priors: Priors,
    ) -> Result<Candidate, Error> {
        if faces_camera(&fit.full) || fit.status == TrackStatus::NoPerson {
            return Ok(fit);
        }
        let front = self.refit_turned_about(&fit, status)?;
        let evaluations = fit.evaluations + front.evaluations;
        let faces = faces_camera(&front.full);
        if faces && front_is_kept(front.cost, fit.cost, priors) {
            return Ok(Candidate {
                evaluations,
                ..front
            });
        }
        Ok(Candidate { evaluations, ..fit })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headings_wrap_into_one_turn() {
        for (a, w) in [
            (0.0, 0.0),
            (PI, PI),
            (-PI, PI),
            (3.0 * PI, PI),
            (1.5 * PI, -0.5 * PI),
        ] {
            assert!((wrap(a) - w).abs() < 1e-5, "{a}: {}", wrap(a));
        }
    }
}
