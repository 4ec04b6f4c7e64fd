//! Searches that start without a prediction: the initial step (a T-pose,
//! or a standing pose when the first frame shows none) and the fresh search
//! from a standing pose that finds a lost person again.

use glam::Vec3;

use super::layout::{root_entries, scales_of, Full, HEADING, LENGTH_GROUPS, SCALES};
use super::lengths::EAGER_FRAMES;
use super::memory::{Candidate, Memory};
use super::policy::standing_beats_tpose;
use super::search::{Found, Reach, Searcher, Stage};
use super::size::BodySize;
use super::{tpose_angles, TrackStatus};
use crate::anthropometry::SPINE_RADIUS;
use crate::body::{N_ANGLES, N_LENGTHS};
use crate::fitness::Evidence;
use crate::Error;

/// Headings (degrees from facing the camera, positive turning the person's
/// front towards the image's right, +x) the initial step searches around, each
/// +-46 degrees: the person facing the camera or showing either side. A
/// person turned away from the camera is not searched for: the fitness does
/// not tell front from back. Measured on rendered T-poses (`tracker_sweep`,
/// 3 seeds): seen from behind, the turned-away fit costs 0.65-0.7 of the
/// facing one, but seen from the front by a camera 2.6 m high looking down
/// 35 degrees, the (wrong) turned-away fit costs 0.67-0.72 of the right
/// one too. The sides, by contrast, are clear: seen from the side, the
/// wrong side costs 2-3 times the right one, and facing the camera 35-40
/// times.
const INIT_HEADINGS: [f32; 3] = [0.0, 90.0, -90.0];

/// Half-width (radians) of the headings a fresh search covers when no
/// recent heading is trusted (a person found again after a gap, or not yet
/// found): facing the camera or turned up to 110 degrees away from it. The
/// fitness does not tell front from back, so a search over every heading
/// returns a person facing the camera turned about (mirrored: left and right
/// swapped) about as often as not; people mostly face a camera that watches
/// them, and one walking away is turned about by the walking-direction check
/// ([`super::TrackerParams::walk_flip_distance`]).
const UNKNOWN_HEADING: f64 = 110.0 * std::f64::consts::PI / 180.0;

/// Width across the view, as a share of the person's height, above which
/// the shoulders' band of nodes counts as a person facing the camera (or
/// turned away) rather than a side (see [`shows_shoulder_width`]).
const FACING_WIDTH: f32 = 0.2;

/// Root position guess: the node centroid pushed back by the trunk's
/// half-depth (the nodes lie on the visible front surface).
pub(super) fn root_guess(size: &BodySize, centroid: Vec3) -> Vec3 {
    let back = centroid.normalize_or(Vec3::Z) * (SPINE_RADIUS * size.height);
    // The centroid of a standing body's visible surface is near the
    // hips' height plus a little; the search covers the rest.
    centroid + back
}

/// Whether the nodes between 55 % and 85 % of the person's height span
/// at least [`FACING_WIDTH`] of the height across the view: the
/// shoulders and arms of a person facing the camera (or turned away)
/// are about 0.26 H wide, a side seen from the camera about 0.15 H.
fn shows_shoulder_width(up: Vec3, ev: &Evidence, centroid: Vec3) -> bool {
    let across = up
        .cross(centroid.normalize_or(Vec3::Z))
        .normalize_or(Vec3::X);
    let n = ev.node_count();
    let heights: Vec<f32> = (0..n).map(|i| ev.node(i).dot(up)).collect();
    let (lo, hi) = ev.span_along(up);
    let tall = hi - lo;
    let mut xs: Vec<f32> = (0..n)
        .filter(|&i| (lo + 0.55 * tall..lo + 0.85 * tall).contains(&heights[i]))
        .map(|i| ev.node(i).dot(across))
        .collect();
    if xs.len() < 4 || tall <= 0.0 {
        return true;
    }
    xs.sort_by(f32::total_cmp);
    let k = xs.len() / 20;
    xs[xs.len() - 1 - k] - xs[k] >= FACING_WIDTH * tall
}

/// The length scales of a start from standing, where no T-pose measured
/// the body: an average adult's (the base lengths of [`BodySize`]).
const AVERAGE_ADULT: [f32; N_LENGTHS] = [1.0; N_LENGTHS];

impl Searcher<'_> {
    /// The paper's initial step from `memory` (whose size is the person's):
    /// the root and the length scales of a T-pose, then its angles; when
    /// that fits poorly, also a standing pose with an average adult's
    /// proportions, kept when clearly cheaper. Without
    /// [`super::TrackerParams::tpose_init`], only the standing search.
    pub fn initial_step(&mut self, memory: &Memory, centroid: Vec3) -> Result<Candidate, Error> {
        let root = root_guess(&memory.size, centroid);
        if !self.engine.params.tpose_init {
            let m = Memory {
                scales: Some(AVERAGE_ADULT),
                eager_lengths: EAGER_FRAMES,
                ..memory.clone()
            };
            let template = m.standing(root);
            return self.refine(&m, template, 0, TrackStatus::Initialised, Reach::Wide);
        }
        let mut template = memory.standing(root);
        template[..N_ANGLES].copy_from_slice(&tpose_angles());
        // Root and lengths, angles fixed (the paper's initial step). The
        // lengths are searched in groups that a T-pose can tell apart: a
        // standing T-pose cannot say where along the straight trunk-and-leg
        // line the hip joint lies, so torso, thigh and shank share one
        // scale (and so do shoulder width, upper arm and forearm, along the
        // straight arm).
        let mut free = root_entries();
        for group in LENGTH_GROUPS {
            free.push(group.iter().map(|&l| SCALES + l).collect());
        }
        let mut found = self.search_headings(&memory.size, &template, &free, &INIT_HEADINGS)?;
        if self.engine.params.hips_from_parting {
            found.best = self.hips_to_parting(&memory.size, &found.best);
        }
        let m = Memory {
            scales: Some(scales_of(&found.best)),
            ..memory.clone()
        };
        // Then the angles and root with the lengths fixed.
        let tpose = self.refine(
            &m,
            found.best,
            found.evaluations,
            TrackStatus::Initialised,
            Reach::Wide,
        )?;
        if tpose.cost <= self.engine.params.recover_cost {
            return Ok(tpose);
        }
        let standing = self.standing_start(&tpose.memory, root, centroid)?;
        if standing_beats_tpose(standing.cost, tpose.cost) {
            let evaluations = standing.evaluations + tpose.evaluations;
            return Ok(Candidate {
                evaluations,
                ..standing
            });
        }
        Ok(Candidate {
            evaluations: tpose.evaluations + standing.evaluations,
            ..tpose
        })
    }

    /// The initial step's second try after a poor T-pose fit (`memory` the
    /// memory after it): the first frame may show no T-pose (a recording
    /// that starts mid-motion), and a T-pose fitted to a person with the
    /// arms down turns side-on, hiding the arms in depth. So a standing
    /// pose with an average adult's proportions at `root`, its hips raised
    /// to where the legs part ([`Searcher::hips_to_parting`], when
    /// [`super::TrackerParams::hips_from_parting`]).
    fn standing_start(
        &mut self,
        memory: &Memory,
        root: Vec3,
        centroid: Vec3,
    ) -> Result<Candidate, Error> {
        let mut m = Memory {
            scales: Some(AVERAGE_ADULT),
            eager_lengths: EAGER_FRAMES,
            ..memory.clone()
        };
        let standing = m.standing(root);
        // A standing person fits side-on nearly as well as facing the
        // camera (arms and legs can hide along the view), so the width of
        // the shoulders' band decides which to search.
        let up = self.engine.body.base() * Vec3::Z;
        let headings: &[f32] = if shows_shoulder_width(up, self.ev, centroid) {
            &INIT_HEADINGS[..1]
        } else {
            &INIT_HEADINGS[1..]
        };
        let mut found = self.search_headings(&m.size, &standing, &root_entries(), headings)?;
        if self.engine.params.hips_from_parting {
            found.best = self.hips_to_parting(&m.size, &found.best);
            m.scales = Some(scales_of(&found.best));
        }
        // The limbs start straight down, far from a stride or a swing: the
        // first pass searches each with the initial step's swarm.
        self.refine(
            &m,
            found.best,
            found.evaluations,
            TrackStatus::Initialised,
            Reach::WideLimbs,
        )
    }

    /// The initial step's search of the entries `free` of `template` (the
    /// root and perhaps length scales), once per heading of `headings`
    /// (degrees, see [`INIT_HEADINGS`]), each covering +-46 degrees: the
    /// best of them (`template` and an infinite cost for no headings), and
    /// the evaluations of all.
    fn search_headings(
        &mut self,
        size: &BodySize,
        template: &Full,
        free: &[Vec<usize>],
        headings: &[f32],
    ) -> Result<Found, Error> {
        let mut evaluations = 0;
        let mut best: Option<(Full, f32)> = None;
        for &heading_deg in headings {
            let mut start = *template;
            start[HEADING] = heading_deg.to_radians();
            let lo_hi = |i: usize| -> (f64, f64) {
                let c = f64::from(start[i]);
                match i {
                    _ if i < HEADING => (c - 0.5, c + 0.5),
                    HEADING => (c - 0.8, c + 0.8),
                    _ if i < SCALES => (-0.35, 0.35),
                    _ => (0.8, 1.25),
                }
            };
            let found = self.run(size, &start, free, lo_hi, None, Stage::Init)?;
            evaluations += found.evaluations;
            if best.is_none_or(|(_, c)| found.cost.total_cmp(&c).is_lt()) {
                best = Some((found.best, found.cost));
            }
        }
        let (best, cost) = best.unwrap_or((*template, f32::INFINITY));
        Ok(Found {
            best,
            evaluations,
            cost,
        })
    }

    /// A fresh search from a standing pose (root first, over every heading
    /// or within the heading window of `memory`, then the staged search
    /// and the polish), for a person lost or not yet found (and for a poor
    /// fit without [`super::TrackerParams::recover_ignores_heading`]).
    pub fn reacquire(&mut self, memory: &Memory, centroid: Vec3) -> Result<Candidate, Error> {
        let params = &self.engine.params;
        let window = memory.heading_window(
            params.heading_memory,
            params.heading_window_deg.to_radians(),
        );
        self.fresh_search(memory, centroid, window)
    }

    /// The fresh search of [`Searcher::reacquire`] with the heading range
    /// given: `Some((heading, half_width))` (radians) around a heading, or
    /// `None` for every heading (facing the camera or turned up to
    /// [`UNKNOWN_HEADING`] from it).
    pub(super) fn fresh_search(
        &mut self,
        memory: &Memory,
        centroid: Vec3,
        window: Option<(f32, f32)>,
    ) -> Result<Candidate, Error> {
        let root = root_guess(&memory.size, centroid);
        let mut template = memory.standing(root);
        // Root only from a standing pose: over every heading, or around the
        // window's.
        if let Some((h, _)) = window {
            template[HEADING] = h;
        }
        let lo_hi = |i: usize| -> (f64, f64) {
            let c = f64::from(template[i]);
            match (i, window) {
                _ if i < HEADING => (c - 0.6, c + 0.6),
                (HEADING, Some((h, w))) => (f64::from(h - w), f64::from(h + w)),
                (HEADING, None) => (-UNKNOWN_HEADING, UNKNOWN_HEADING),
                _ => (-1.7, 1.7),
            }
        };
        let found = self.run(
            &memory.size,
            &template,
            &root_entries(),
            lo_hi,
            None,
            Stage::Fresh,
        )?;
        let m = Memory {
            prev2: None,
            ..memory.clone()
        };
        let fit = self.refine(
            &m,
            found.best,
            found.evaluations,
            TrackStatus::Reacquired,
            Reach::Fresh,
        )?;
        // Polished too, so that it competes fairly with a polished
        // prediction.
        self.polish(fit, TrackStatus::Reacquired)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_root_guess_lies_behind_the_centroid_by_the_trunks_half_depth() {
        let size = BodySize::of_height(1.8);
        let c = Vec3::new(0.2, 0.1, 3.0);
        let g = root_guess(&size, c);
        assert!(((g - c).length() - 0.06 * 1.8).abs() < 1e-6);
        assert!((g - c).normalize().dot(c.normalize()) > 0.999);
    }
}
