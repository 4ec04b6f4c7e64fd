//! Fitting the skeleton to each frame's evidence by particle swarm
//! optimisation (the paper's section 3.4 and section 4): an *initial step*
//! that finds the root pose and the 8 link lengths of a person in a T-pose
//! with the angles fixed, then a *prediction step* per frame that searches the
//! 20 angles and the root pose around the previous frame's solution.
//!
//! Beyond the paper: the initial step searches the person facing the camera
//! or showing either side to it (three searches; a person with their back
//! to the camera is fitted facing it, left and right swapped), and when the
//! T-pose fits poorly (a recording that starts without one) it also fits a
//! standing pose with an average adult's proportions and keeps it if that
//! explains the frame clearly better; the
//! prediction centre extrapolates the last two frames
//! (damped constant velocity), and a second start moves the last pose as
//! the nodes' centroid moved since the last frame; each frame is searched
//! in stages (root, trunk and head, then each limb) and the stages run
//! twice; a weak Gaussian prior
//! on the change from the prediction keeps poses the fitness cannot tell
//! apart from wandering; each predicted frame the legs are also refitted
//! swapped left for right, the fit is polished by a compass search, and an
//! arm or a leg is refitted where nodes that nothing explains propose; the
//! link lengths are searched as scale factors of an average adult of the
//! observed height (joint-centre widths for the shoulders and hips, so they
//! stay anthropometric); a fit whose cost is high
//! (absolutely, or against the running mean) also gets a fresh search from a
//! standing pose, within a heading window around the last trusted heading; a
//! fit whose cost stays high is declared lost, and a lost person is found
//! again from a standing pose without needing a T-pose.
//!
//! # The parts
//!
//! - `params`: [`TrackerParams`] and their check into
//!   [`CheckedTrackerParams`] ([`TrackerParamsError`]).
//! - `layout`: the parameter vector (angles, root, length scales; the
//!   limbs' angles from [`dh_skeleton::HumanModel::LIMB_ANGLES`]).
//! - `size`: the height and the average-adult base lengths.
//! - `problem`: the PSO problem of one search stage.
//! - `search`: one swarm run, the staged search, the leg-swap refit and
//!   the polish; `fresh`: the initial step and the fresh search from a
//!   standing pose; `predict`: the prediction step and its second opinions.
//! - `front`: a fit with its back to the camera refitted facing it;
//!   `lengths`: the body's lengths measured while tracking; `proposal`
//!   and `arms`: arms and legs refitted where nodes that no link explains
//!   propose, and lost arms rescued from typical poses;
//!   `outgrown`: a body too small for its graph, measured afresh.
//! - `policy`: which candidate is kept, and when a second opinion is due.
//! - `memory`: what is remembered from frame to frame. Every search reads
//!   a memory and returns a candidate carrying the memory it would leave;
//!   [`Tracker::step`] commits the kept one's, once per frame.
//! - `fit`: the result, [`Fit`], with its per-joint confidence.
//!
//! The arrows point one way: `predict` and `fresh` use `search`, which
//! uses `problem`, `policy` and `memory`; all use `layout`.

mod arms;
mod fit;
mod fresh;
mod front;
mod hips;
mod layout;
mod lengths;
mod memory;
mod outgrown;
mod params;
mod policy;
mod predict;
mod problem;
mod proposal;
mod search;
mod size;

use glam::Vec3;
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

use crate::body::{BodyModel, N_ANGLES, N_LENGTHS, N_ROOT};
use crate::fitness::{reference_terms, Evidence, ReferenceTerms, Silhouette};
use crate::{Error, Plane};
use layout::split;
use memory::{Candidate, Memory};
use policy::Priors;
use search::{Engine, Reach, Searcher};
use size::BodySize;

pub use fit::{Fit, TrackStatus};
pub use layout::tpose_angles;
pub use params::{CheckedTrackerParams, TrackerParams, TrackerParamsError, MAX_POLISH_ROUNDS};

/// The frame-to-frame skeleton tracker.
#[derive(Debug, Clone)]
pub struct Tracker {
    engine: Engine,
    rng: Pcg64Mcg,
    memory: Memory,
}

impl Tracker {
    /// A tracker for a scene whose up direction (camera frame) is `up`.
    ///
    /// # Errors
    /// The settings' errors (see [`TrackerParams::check`]), and
    /// [`TrackerParamsError::Up`] for an up direction that is zero or not
    /// finite.
    pub fn new(params: TrackerParams, up: Vec3) -> Result<Self, Error> {
        let params = params.check()?;
        let up = params::check_up(up)?;
        let rng = Pcg64Mcg::seed_from_u64(params.seed);
        Ok(Tracker {
            engine: Engine::new(params, up)?,
            rng,
            memory: Memory::default(),
        })
    }

    /// The body model used.
    #[must_use]
    pub fn body(&self) -> &BodyModel {
        &self.engine.body
    }

    /// The settings in use.
    #[must_use]
    pub fn params(&self) -> &CheckedTrackerParams {
        &self.engine.params
    }

    /// The body height in use (metres).
    #[must_use]
    pub fn height(&self) -> f32 {
        self.memory.size.height
    }

    /// The current link lengths (metres).
    #[must_use]
    pub fn lengths(&self) -> [f32; N_LENGTHS] {
        self.memory.lengths()
    }

    /// The fewest points a cloud must have for the tracker to look for a
    /// person in its graph ([`TrackerParams::min_nodes`], and at least the
    /// two a graph starts from): a smaller cloud is nobody.
    #[must_use]
    pub fn min_points(&self) -> usize {
        self.engine.params.min_nodes.max(2)
    }

    /// The evidence the tracker fits a frame to: the graph's nodes and
    /// their degrees (weighted as the tracker's fitness weights them), the
    /// silhouette if any, and the floor when the person stands on it.
    ///
    /// # Errors
    /// Those of [`Evidence::new`] (nodes and degrees of different lengths,
    /// a non-finite node).
    pub fn evidence(
        &self,
        nodes: &[Vec3],
        degrees: &[usize],
        silhouette: Option<Silhouette>,
        ground: Option<Plane>,
    ) -> Result<Evidence, Error> {
        let weighting = self.engine.params.fitness.weighting;
        let ev = Evidence::new(nodes, degrees, weighting, silhouette)?;
        Ok(match ground {
            Some(floor) => ev.with_ground(floor),
            None => ev,
        })
    }

    /// Forgets the person (the next frame starts over).
    pub fn reset(&mut self) {
        self.memory = self.memory.forgotten();
    }

    /// Fits one frame. `height_hint` is the person's height estimated from
    /// the cloud (used before the lengths are known). The memory of past
    /// frames changes once, to the kept fit's.
    ///
    /// # Errors
    /// The searches' errors; the memory is then left as it was.
    pub fn step(&mut self, ev: &Evidence, height_hint: Option<f32>) -> Result<Fit, Error> {
        let start = self.memory.next_frame();
        let person = ev
            .centroid()
            .filter(|_| ev.node_count() >= self.engine.params.min_nodes);
        let mut kept = match person {
            None => {
                let m = start.without_person();
                let full = m.prev.unwrap_or_else(|| m.standing(Vec3::ZERO));
                m.candidate(full, f32::INFINITY, TrackStatus::NoPerson, 0)
            }
            Some(centroid) => {
                let up = self.engine.body.base() * Vec3::Z;
                let start = start.counting_outgrown(outgrown::extent(ev, up));
                let mut search = Searcher {
                    engine: &self.engine,
                    ev,
                    rng: &mut self.rng,
                };
                if start.scales.is_none() {
                    let mut m = start;
                    if let Some(h) = height_hint.filter(|h| h.is_finite()) {
                        m.size = BodySize::of_height(h);
                    }
                    let fit = search.initial_step(&m, centroid)?;
                    search.prefer_front(fit, TrackStatus::Initialised, Priors::Agree)?
                } else if start.lost || start.prev.is_none() {
                    let unknown = start
                        .heading_window(
                            self.engine.params.heading_memory,
                            self.engine.params.heading_window_deg.to_radians(),
                        )
                        .is_none();
                    let fit = search.reacquire(&start, centroid)?;
                    if unknown {
                        search.prefer_front(fit, TrackStatus::Reacquired, Priors::Agree)?
                    } else {
                        fit
                    }
                } else {
                    search.predict(&start, centroid)?
                }
            }
        };
        kept.memory.centroid = person;
        Ok(self.commit(ev, kept))
    }

    /// Makes the kept candidate's memory the tracker's, and returns its fit.
    fn commit(&mut self, ev: &Evidence, kept: Candidate) -> Fit {
        let fit = self.fit_of(ev, &kept);
        self.memory = kept.memory;
        fit
    }

    /// The public fit of a candidate (with the size of its memory).
    fn fit_of(&self, ev: &Evidence, c: &Candidate) -> Fit {
        let size = &c.memory.size;
        let (angles, root, lengths) = split(&c.full, &size.base_lengths);
        let points = self.engine.points_of(size, &c.full);
        let e = &self.engine;
        let confidence = fit::confidence(
            &e.params.fitness,
            &e.body,
            size.height,
            c.status,
            &points,
            ev,
            c.support_of(),
        );
        Fit {
            status: c.status,
            angles,
            root,
            lengths,
            points,
            cost: c.cost,
            evaluations: c.evaluations,
            confidence,
        }
    }

    /// The angles and root of the last fitted pose, if any.
    #[must_use]
    pub fn last_pose(&self) -> Option<([f32; N_ANGLES], [f32; N_ROOT])> {
        let full = self.memory.prev?;
        let (q, root, _) = split(&full, &self.memory.size.base_lengths);
        Some((q, root))
    }

    /// Makes a pose the last fitted one: the next frame's search is
    /// predicted from it (constant position), as after a tracked frame, and
    /// its heading is trusted. The lengths stay the tracker's current ones;
    /// before the first frame (no initial step yet) they become an average
    /// adult's of the tracker's height (1.7 m unless a frame set it), the
    /// initial step is skipped, and later height hints are not used. Useful
    /// to start tracking from a pose known otherwise, or to test the search.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a NaN or infinite angle or root entry.
    pub fn set_pose(
        &mut self,
        angles: &[f32; N_ANGLES],
        root: &[f32; N_ROOT],
    ) -> Result<(), Error> {
        let full = self.memory.pose_vector(angles, root)?;
        self.memory = self.memory.posed(&full);
        Ok(())
    }

    /// The fitness of a pose (angles and root, with the tracker's current
    /// lengths, an average adult's before the first frame) against `ev`:
    /// the cost the tracker minimises, lower is better.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a NaN or infinite angle or root entry.
    pub fn score(
        &self,
        ev: &Evidence,
        angles: &[f32; N_ANGLES],
        root: &[f32; N_ROOT],
    ) -> Result<f32, Error> {
        let full = self.memory.pose_vector(angles, root)?;
        Ok(self.engine.fitness_of(ev, &self.memory.size, &full))
    }

    /// The fitness of a pose (as [`Tracker::score`]) term by term, by the
    /// plain reference fitness ([`crate::fitness::reference_terms`]): which
    /// terms make one pose cheaper than another. Its total agrees with
    /// [`Tracker::score`] within [`crate::fitness::DATA_TOLERANCE`] and
    /// the weighted [`crate::fitness::COVERAGE_TOLERANCE`].
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a NaN or infinite angle or root entry.
    pub fn terms(
        &self,
        ev: &Evidence,
        angles: &[f32; N_ANGLES],
        root: &[f32; N_ROOT],
    ) -> Result<ReferenceTerms, Error> {
        let full = self.memory.pose_vector(angles, root)?;
        let size = &self.memory.size;
        let points = self.engine.points_of(size, &full);
        let mut nodes = Vec::new();
        let e = &self.engine;
        Ok(reference_terms(
            &e.params.fitness,
            &e.body,
            size.height,
            &points,
            &ev.reference(&mut nodes),
        ))
    }

    /// The prediction step's staged local search (trunk, then each limb,
    /// [`TrackerParams::refine_passes`] times, then the polish of
    /// [`TrackerParams::polish_rounds`]) started from the given pose rather
    /// than from the prediction, with the tracker's current lengths; one
    /// start, and no leg-swap check, so that it stays near that pose.
    /// The tracker's memory of past frames is left as it was; only its
    /// random stream advances (search a clone to keep the tracking of a
    /// sequence unchanged). Useful to ask where the fitness's nearest
    /// optimum to some pose lies, e.g. one fitted to ground truth.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a NaN or infinite angle or root entry, and
    /// the search's errors.
    pub fn search_from(
        &mut self,
        ev: &Evidence,
        angles: &[f32; N_ANGLES],
        root: &[f32; N_ROOT],
    ) -> Result<Fit, Error> {
        let full = self.memory.pose_vector(angles, root)?;
        let mut search = Searcher {
            engine: &self.engine,
            ev,
            rng: &mut self.rng,
        };
        let fit = search.refine(&self.memory, full, 0, TrackStatus::Tracked, Reach::Near)?;
        let fit = search.polish(fit, TrackStatus::Tracked)?;
        Ok(self.fit_of(ev, &fit))
    }
}

#[cfg(test)]
mod tests;
