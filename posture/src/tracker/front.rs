//! The front-or-back choice of a fresh fit. The fitness sees a body's front
//! and back surfaces alike: a person facing the camera and the same person
//! turned about with left and right exchanged (their mirror image) leave
//! nearly the same graph and silhouette. A fresh search (no T-pose, or a
//! person found again after a gap) therefore lands turned away about as
//! often as facing the camera, and then tracks a mirrored body, every left
//! joint on the right, for as long as the person stays. People mostly face
//! a camera that watches them, so a fresh fit turned away is also refitted
//! facing the camera, and that is kept unless the evidence clearly says
//! otherwise.

use std::f32::consts::PI;

use super::layout::{swap_arms, swap_legs, HEADING};
use super::memory::Candidate;
use super::policy::front_is_kept;
use super::search::{Reach, Searcher};
use super::TrackStatus;
use crate::Error;

/// A fit turned more than this (radians) from facing the camera counts as
/// turned away: 100 degrees, past side-on.
const TURNED_AWAY: f32 = 100.0 * PI / 180.0;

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
    /// The fresh fit `fit`, or, when it is turned away from the camera, its
    /// mirror image facing the camera refitted by a wide staged search,
    /// when that costs at most [`super::policy::FRONT_COST_RATIO`] times as
    /// much and still faces the camera.
    pub fn prefer_front(
        &mut self,
        fit: Candidate,
        status: TrackStatus,
    ) -> Result<Candidate, Error> {
        let heading = wrap(fit.full[HEADING]);
        if heading.abs() <= TURNED_AWAY || fit.status == TrackStatus::NoPerson {
            return Ok(fit);
        }
        let mut start = fit.full;
        swap_arms(&mut start);
        swap_legs(&mut start);
        start[HEADING] = wrap(heading + PI);
        let front = self.refine(&fit.memory, start, 0, status, Reach::WideLimbs)?;
        let evaluations = fit.evaluations + front.evaluations;
        let faces = wrap(front.full[HEADING]).abs() <= TURNED_AWAY;
        if faces && front_is_kept(front.cost, fit.cost) {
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
