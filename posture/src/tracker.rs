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
//! (damped constant velocity); each frame is searched in stages (root, trunk
//! and head, then each limb) and the stages run twice; a weak Gaussian prior
//! on the change from the prediction keeps poses the fitness cannot tell
//! apart from wandering; each predicted frame the legs are also refitted
//! swapped left for right, and the fit is polished by a compass search; the
//! link lengths are searched as scale factors of an average adult of the
//! observed height (joint-centre widths for the shoulders and hips, so they
//! stay anthropometric); a fit whose cost is high
//! (absolutely, or against the running mean) also gets a fresh search from a
//! standing pose, within a heading window around the last trusted heading; a
//! fit whose cost stays high is declared lost, and a lost person is found
//! again from a standing pose without needing a T-pose.

use glam::{Vec3, Vec3A};
use pso::{Bounds, Init, Problem, Pso, PsoParams};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

use crate::body::{BodyModel, PartialPose, PointsBatch, N_ANGLES, N_LENGTHS, N_ROOT};
use crate::fitness::{
    cost, cost_below, cost_partial_below, Abandon, Evidence, FitnessForm, FitnessParams,
    PartialBase, Scratch,
};
use crate::proposal::{arm_proposals, reach_with_arm};
use crate::Error;
use dh_skeleton::HumanModel;

/// Index of the root parameters in a full parameter vector.
const ROOT: usize = N_ANGLES;
/// Index of the length scales in a full parameter vector.
const SCALES: usize = N_ANGLES + N_ROOT;
/// Length of a full parameter vector: angles, root, length scales.
const FULL: usize = N_ANGLES + N_ROOT + N_LENGTHS;
/// The angles of each limb (left arm, right arm, left leg, right leg).
const LIMBS: [[usize; 4]; 4] = [
    [0, 1, 2, 3],
    [4, 5, 6, 7],
    [12, 13, 14, 15],
    [16, 17, 18, 19],
];

/// How far [`Tracker::refine`] searches from its starting pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Reach {
    /// Around a prediction (tracking).
    Near,
    /// Three times wider, with the initial step's swarm for the trunk's
    /// first pass (fresh searches).
    Wide,
    /// As `Wide`, and the limbs' first pass with that swarm too (a
    /// standing start, whose limbs begin straight down).
    WideLimbs,
}

/// Which swarm a search uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stage {
    Init,
    Body,
    /// One limb (index into `LIMBS`).
    Limb(usize),
    /// One limb searched with the initial step's swarm ([`Reach::WideLimbs`]).
    WideLimb(usize),
}

/// Step of the root position in the polishing search per radian of angle
/// step ([`TrackerParams::polish_step_deg`]): 3 degrees go with 1.6 cm.
const POLISH_METRES_PER_RAD: f32 = 0.3;

/// Walking counts as backwards when its direction is within about 45
/// degrees of the body's back (cosine).
const WALK_BACKWARDS_COS: f32 = 0.7;

/// A fit turned about for walking backwards is kept when it costs at most
/// this multiple of the unturned one (front and back fit about alike).
const WALK_FLIP_COST_RATIO: f32 = 1.2;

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

/// The initial step keeps a standing fit with an average adult's
/// proportions instead of the T-pose fit when it costs less than this share
/// of the T-pose fit's cost (the first frame was no T-pose).
const STANDING_START_RATIO: f32 = 0.8;

/// Width across the view, as a share of the person's height, above which
/// the shoulders' band of nodes counts as a person facing the camera (or
/// turned away) rather than a side (see `Tracker::shows_shoulder_width`).
const FACING_WIDTH: f32 = 0.2;

/// Length slots that share one scale in the initial step: head (l1),
/// shoulder width (l2), arm (l3, l4), torso and legs (l5, l7, l8), hip width
/// (l6).
const LENGTH_GROUPS: [&[usize]; 5] = [&[0], &[1], &[2, 3], &[4, 6, 7], &[5]];

/// Shoulder joint half-distance as a share of body height. Winter's 0.259 H
/// shoulder width (the `dh-skeleton` default for `l2`) is a breadth across
/// the deltoids; the glenohumeral joint centres lie about 4 cm inside each
/// side, about 0.21 H apart.
pub const SHOULDER_HALF_WIDTH: f32 = 0.105;

/// Hip joint half-distance as a share of body height. Winter's 0.191 H hip
/// width (the `dh-skeleton` default for `l6`) is the breadth across the
/// greater trochanters; the hip joint centres sit about 6-7 cm inside them,
/// about 0.11 H apart.
pub const HIP_HALF_WIDTH: f32 = 0.055;

/// Hip-joint-centre to shoulder-joint-centre distance (`l5`, the torso) as
/// a share of body height. Winter's 0.288 H (the `dh-skeleton` default) runs
/// from the greater trochanter (0.530 H) to the acromion (0.818 H); the
/// glenohumeral joint centres lie about 4-5 cm below the acromion, so the
/// joint centres are about 0.26 H apart. The initial step cannot tell the
/// torso from the legs (they share one scale), so this split is what places
/// the hips: measured in `benches/BENCHMARKS.md`.
pub const TORSO_LENGTH: f32 = 0.26;

/// Settings of the tracker.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackerParams {
    /// The fitness.
    pub fitness: FitnessParams,
    /// Particles of the initial step.
    pub init_particles: usize,
    /// Iterations of the initial step.
    pub init_iterations: usize,
    /// Particles per frame of the prediction step.
    pub particles: usize,
    /// Iterations per frame of the prediction step.
    pub iterations: usize,
    /// Particles of each limb's search in the prediction step.
    pub limb_particles: usize,
    /// Iterations of each limb's search in the prediction step.
    pub limb_iterations: usize,
    /// The prediction step's swarms (trunk and limbs) stop after this many
    /// iterations in a row without a lower best cost, before their
    /// iteration budget; 0 (the default) runs every iteration.
    pub stall_iterations: usize,
    /// Half-width of the initial spread of each angle around the prediction
    /// (degrees).
    pub angle_spread_deg: f32,
    /// Half-width of the initial spread of the root position (metres).
    pub translation_spread: f32,
    /// Half-width of the initial spread of the root rotations (degrees).
    pub rotation_spread_deg: f32,
    /// How far each anatomical limit is relaxed for the optimiser (degrees;
    /// human-model.md suggests 5–10).
    pub limit_margin_deg: f32,
    /// Share of the last frame-to-frame change added to the prediction
    /// (0: previous pose, 1: constant velocity).
    pub velocity_damping: f32,
    /// A fit with a cost above this is declared lost.
    pub lost_cost: f32,
    /// A tracked fit with a cost above this also gets a fresh search from a
    /// standing pose; the better of the two is kept. A T-pose fit of the
    /// initial step above it is compared with a standing fit (see
    /// [`TrackerParams::tpose_init`]).
    pub recover_cost: f32,
    /// A tracked fit whose cost exceeds this multiple of the running mean
    /// cost of recent frames also gets the fresh search (a relative test
    /// that works whatever the scene's usual cost level).
    pub recover_ratio: f32,
    /// At most one such fresh search in this many frames (it costs about
    /// ten frames' worth of evaluations).
    pub recover_every: usize,
    /// Half-width (degrees) of the heading range a fresh search covers
    /// around the last trusted heading. The fitness sees the body's front
    /// and back surfaces alike, so a search over every heading often
    /// returns the person turned about; people do not turn that fast.
    pub heading_window_deg: f32,
    /// For this many frames after the last trusted fit the heading window
    /// applies; afterwards (a person who left and came back) every heading
    /// is searched.
    pub heading_memory: usize,
    /// Weight of the motion prior: each stage's cost in the prediction step
    /// gains this times the mean over its parameters of `(change from the
    /// stage's starting point / search spread)^2`, a Gaussian prior on the
    /// frame-to-frame change (the MAP reading of tracking). The initial step
    /// and the first root-and-trunk stage of a fresh search from a standing
    /// pose have none; the fresh search's later stages search wider, so
    /// theirs is weaker. Where the fitness cannot tell poses apart (a
    /// limb against the trunk, the trunk's heading) it keeps the pose from
    /// wandering. 0 disables it.
    pub motion_prior: f32,
    /// Starting points of the prediction step's search: 1 searches from the
    /// constant-velocity prediction only (`velocity_damping`); 2 (the
    /// default) also searches, from the same state, from the previous pose
    /// (constant position) and keeps the fit that costs less: two motion
    /// models, as in multiple-model trackers (Blom & Bar-Shalom 1988), for
    /// a body that keeps moving and one that stops or turns back, where a
    /// single local search stays in the basin its prediction fell into: the
    /// fitness has deeper optima near the truth than one search finds (see
    /// `benches/BENCHMARKS.md`, sessions 6-7). Each start costs a frame's
    /// search; the default swarms are sized for two.
    pub prediction_starts: usize,
    /// Each predicted frame (the prediction step), also refit both legs
    /// starting from the kept fit with the left and right legs' angles
    /// exchanged, and keep that when it costs less. Where the legs pass
    /// each other in a stride (a walk seen from the side), a local search
    /// can follow the wrong leg; the swapped fit, once the legs part, then
    /// sits in another basin that the search does not leave for ten frames
    /// or more, with both feet 40-85 cm off.
    /// 145 evaluations a frame with the default swarms, all but one of a
    /// limb's share of the cost (`benches/BENCHMARKS.md`, session 9).
    pub leg_swap: bool,
    /// Rounds of the compass search that polishes the fit of each predicted
    /// frame and of each fresh search from a standing pose: in each round
    /// every angle and root coordinate in turn moves one step up, else
    /// down, when that lowers the cost, and the steps halve from round to
    /// round (see `benches/BENCHMARKS.md`, session 9). Default 4: the
    /// fourth round gained 0.16 cm once the coverage term was smooth
    /// (session 10). 0 disables it; at most 20.
    pub polish_rounds: usize,
    /// First step of that search (degrees for the angles; the root
    /// position moves 0.3 m per radian, 1.6 cm for 3 degrees).
    pub polish_step_deg: f32,
    /// Passes of the staged search per frame (trunk, then each limb); a
    /// second pass, with half the spreads, refits the trunk with the limbs
    /// where they now are.
    pub refine_passes: usize,
    /// Fewer GNG nodes than this: no person.
    pub min_nodes: usize,
    /// A person tracked as walking backwards this far (metres, over the last
    /// `walk_window` tracked frames) is searched afresh turned about, and
    /// kept so when that fits about as well. The fitness does not tell a
    /// person's front from their back, and the initial step assumes the
    /// person does not have their back to the camera; people walk forwards.
    /// 0 disables it.
    pub walk_flip_distance: f32,
    /// Tracked frames over which the walking direction is measured.
    pub walk_window: usize,
    /// Try a T-pose in the first frame with a person (the paper's initial
    /// step, which also measures the link lengths); a T-pose fit costing
    /// more than [`TrackerParams::recover_cost`] is compared with a
    /// standing fit, kept if that costs less than 0.8 of it (the frame
    /// shows no T-pose). When false, the lengths of an average adult of the
    /// observed height are used and the search starts from standing.
    pub tpose_init: bool,
    /// Seed of the tracker's random numbers.
    pub seed: u64,
}

impl Default for TrackerParams {
    fn default() -> Self {
        TrackerParams {
            fitness: FitnessParams::default(),
            init_particles: 48,
            init_iterations: 80,
            particles: 12,
            iterations: 12,
            limb_particles: 8,
            limb_iterations: 8,
            stall_iterations: 0,
            angle_spread_deg: 12.0,
            translation_spread: 0.06,
            rotation_spread_deg: 8.0,
            limit_margin_deg: 7.5,
            velocity_damping: 0.5,
            lost_cost: 0.55,
            recover_cost: 0.3,
            recover_ratio: 1.5,
            recover_every: 6,
            heading_window_deg: 60.0,
            heading_memory: 30,
            refine_passes: 2,
            prediction_starts: 2,
            leg_swap: true,
            polish_rounds: 4,
            polish_step_deg: 3.0,
            motion_prior: 0.01,
            min_nodes: 20,
            walk_flip_distance: 0.6,
            walk_window: 30,
            tpose_init: true,
            seed: 0x5eed,
        }
    }
}

impl TrackerParams {
    /// Checks the settings.
    pub fn validate(&self) -> Result<(), Error> {
        self.fitness.validate()?;
        let positive = |name: &'static str, v: usize| {
            if v == 0 {
                Err(Error::InvalidParameter {
                    name,
                    reason: "must be at least 1".into(),
                })
            } else {
                Ok(())
            }
        };
        positive("init_particles", self.init_particles)?;
        positive("init_iterations", self.init_iterations)?;
        positive("particles", self.particles)?;
        positive("iterations", self.iterations)?;
        positive("limb_particles", self.limb_particles)?;
        positive("limb_iterations", self.limb_iterations)?;
        positive("refine_passes", self.refine_passes)?;
        if !(1..=2).contains(&self.prediction_starts) {
            return Err(Error::InvalidParameter {
                name: "prediction_starts",
                reason: format!("must be 1 or 2, got {}", self.prediction_starts),
            });
        }
        positive("walk_window", self.walk_window)?;
        if self.polish_rounds > 20 {
            return Err(Error::InvalidParameter {
                name: "polish_rounds",
                reason: format!("must be at most 20, got {}", self.polish_rounds),
            });
        }
        for (name, v) in [
            ("polish_step_deg", self.polish_step_deg),
            ("angle_spread_deg", self.angle_spread_deg),
            ("translation_spread", self.translation_spread),
            ("rotation_spread_deg", self.rotation_spread_deg),
            ("lost_cost", self.lost_cost),
            ("recover_cost", self.recover_cost),
            ("recover_ratio", self.recover_ratio),
            ("heading_window_deg", self.heading_window_deg),
        ] {
            if !v.is_finite() || v <= 0.0 {
                return Err(Error::InvalidParameter {
                    name,
                    reason: format!("must be finite and > 0, got {v}"),
                });
            }
        }
        for (name, v) in [
            ("limit_margin_deg", self.limit_margin_deg),
            ("velocity_damping", self.velocity_damping),
            ("motion_prior", self.motion_prior),
            ("walk_flip_distance", self.walk_flip_distance),
        ] {
            if !v.is_finite() || v < 0.0 {
                return Err(Error::InvalidParameter {
                    name,
                    reason: format!("must be finite and >= 0, got {v}"),
                });
            }
        }
        Ok(())
    }
}

/// What the tracker did in a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrackStatus {
    /// The initial step ran (lengths estimated) in this frame.
    Initialised,
    /// The pose was predicted from the previous frame.
    Tracked,
    /// The person was found again after being lost.
    Reacquired,
    /// The fit failed (cost above `lost_cost`); the skeleton is the best guess.
    Lost,
    /// Too few nodes: no person in view.
    NoPerson,
}

impl TrackStatus {
    /// Whether the frame has a trusted skeleton.
    #[must_use]
    pub fn is_tracked(self) -> bool {
        matches!(
            self,
            TrackStatus::Initialised | TrackStatus::Tracked | TrackStatus::Reacquired
        )
    }
}

/// One frame's fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// What happened.
    pub status: TrackStatus,
    /// The 20 angles (radians).
    pub angles: [f32; N_ANGLES],
    /// The root parameters.
    pub root: [f32; N_ROOT],
    /// The link lengths (metres).
    pub lengths: [f32; N_LENGTHS],
    /// The fitted points (16 joints, then rib points), camera frame.
    pub points: Vec<Vec3>,
    /// The best cost.
    pub cost: f32,
    /// Fitness evaluations spent.
    pub evaluations: usize,
}

/// The tracker's memory of past fits, saved around a trial search (see
/// `Tracker::saved_state`).
#[derive(Debug, Clone, Copy)]
struct SavedState {
    prev: Option<[f32; FULL]>,
    prev2: Option<[f32; FULL]>,
    lost: bool,
    last_heading: Option<f32>,
    since_trusted: usize,
    scales: Option<[f32; N_LENGTHS]>,
}

/// A PSO problem over some entries of a full parameter vector.
struct PoseProblem<'a> {
    body: &'a BodyModel,
    ev: &'a Evidence,
    fitness: &'a FitnessParams,
    height: f32,
    base_lengths: [f32; N_LENGTHS],
    template: [f32; FULL],
    free: &'a [Vec<usize>],
    bounds: Bounds,
    scratch: Scratch,
    fk: Vec<Vec3A>,
    points: Vec<Vec3>,
    batch: BatchScratch,
    /// The fixed part of the cost when only a limb moves.
    partial: Option<PartialBase>,
    /// The motion prior, when the stage has one.
    prior: Option<MotionPrior>,
    /// The forward kinematics of the batched evaluation.
    limb_fk: LimbFk,
}

/// How [`PoseProblem`]'s batched evaluation computes the fitted points.
#[derive(Debug, Clone)]
enum LimbFk {
    /// The whole body ([`BodyModel::points_batch`]): the free entries are
    /// not only one limb's angles (or its template could not be prepared).
    Whole,
    /// Only limb `LIMBS[.0]`'s angles are free; its template is prepared at
    /// the first batched evaluation.
    Limb(usize),
    /// Only the limb's frames ([`BodyModel::points_batch_partial`]), the
    /// rest from the template.
    Ready(Box<PartialPose>),
}

impl LimbFk {
    /// The limb whose angles are all of the free entries `free`, if any.
    fn of(free: &[Vec<usize>]) -> Self {
        let limb = LIMBS
            .iter()
            .position(|limb| !free.is_empty() && free.iter().flatten().all(|i| limb.contains(i)));
        limb.map_or(LimbFk::Whole, LimbFk::Limb)
    }
}

/// A Gaussian prior on the change from a stage's starting point (see
/// [`TrackerParams::motion_prior`]).
#[derive(Debug, Clone)]
struct MotionPrior {
    centre: Vec<f64>,
    inv_spread: Vec<f64>,
    weight: f64,
}

impl MotionPrior {
    fn cost(&self, x: &[f64]) -> f32 {
        let sum: f64 = x
            .iter()
            .zip(&self.centre)
            .zip(&self.inv_spread)
            .map(|((a, c), k)| ((a - c) * k).powi(2))
            .sum();
        (self.weight * sum / x.len().max(1) as f64) as f32
    }
}

impl<'a> PoseProblem<'a> {
    /// A problem over the entries `free` of `template` (the body's height
    /// and base lengths in `size`), its buffers empty.
    fn new(
        body: &'a BodyModel,
        ev: &'a Evidence,
        fitness: &'a FitnessParams,
        size: (f32, [f32; N_LENGTHS]),
        template: [f32; FULL],
        free: &'a [Vec<usize>],
        bounds: Bounds,
        partial: Option<PartialBase>,
        prior: Option<MotionPrior>,
    ) -> Self {
        PoseProblem {
            body,
            ev,
            fitness,
            height: size.0,
            base_lengths: size.1,
            template,
            free,
            bounds,
            scratch: Scratch::default(),
            fk: Vec::new(),
            points: vec![Vec3::ZERO; body.point_count()],
            batch: BatchScratch::default(),
            partial,
            prior,
            limb_fk: LimbFk::of(free),
        }
    }
}

impl PoseProblem<'_> {
    fn eval(&mut self, x: &[f64]) -> f32 {
        self.eval_below(x, f32::INFINITY)
    }

    /// The cost of `x` (with the motion prior), exact when below `limit`;
    /// otherwise possibly a lower bound that is at least `limit` (see
    /// [`Problem::cost_batch_below`]).
    fn eval_below(&mut self, x: &[f64], limit: f32) -> f32 {
        let full = self.full(x);
        let (q, root, lengths) = split(&full, &self.base_lengths);
        self.body
            .points(&q, &lengths, &root, &mut self.fk, &mut self.points);
        self.score(None, x, limit)
    }

    /// Prepares the template of a limb stage (see [`LimbFk`]) once.
    fn prepare_limb(&mut self) {
        if let LimbFk::Limb(li) = self.limb_fk {
            let (q, root, lengths) = split(&self.template, &self.base_lengths);
            self.limb_fk = match self.body.partial_pose(&LIMBS[li], &q, &lengths, &root) {
                Ok(p) => LimbFk::Ready(Box::new(p)),
                Err(_) => LimbFk::Whole,
            };
        }
    }

    /// The full parameter vector of the free entries `x`.
    fn full(&self, x: &[f64]) -> [f32; FULL] {
        let mut full = self.template;
        for (group, &v) in self.free.iter().zip(x) {
            for &i in group {
                full[i] = v as f32;
            }
        }
        full
    }

    /// The cost of `x` whose fitted points are `self.points`, or pose
    /// `batched` of `self.batch.points` (see [`PoseProblem::eval_below`]).
    fn score(&mut self, batched: Option<usize>, x: &[f64], limit: f32) -> f32 {
        let points = match batched {
            Some(i) => {
                let per = self.body.point_count();
                &self.batch.points[i * per..(i + 1) * per]
            }
            None => &self.points[..],
        };
        let stop = Abandon {
            prior: self.prior.as_ref().map_or(0.0, |p| p.cost(x)),
            limit,
        };
        match &self.partial {
            Some(base) => cost_partial_below(
                self.fitness,
                self.height,
                points,
                self.ev,
                &mut self.scratch,
                base,
                stop,
            ),
            None => cost_below(
                self.fitness,
                self.body,
                self.height,
                points,
                self.ev,
                &mut self.scratch,
                stop,
            ),
        }
    }
}

/// Buffers of [`PoseProblem`]'s batched evaluation: the poses of a swarm
/// and their fitted points.
#[derive(Debug, Clone, Default)]
struct BatchScratch {
    angles: Vec<[f32; N_ANGLES]>,
    lengths: Vec<[f32; N_LENGTHS]>,
    roots: Vec<[f32; N_ROOT]>,
    fk: PointsBatch,
    points: Vec<Vec3>,
}

impl Problem for PoseProblem<'_> {
    fn dim(&self) -> usize {
        self.free.len()
    }

    fn bounds(&self) -> Bounds {
        self.bounds.clone()
    }

    fn cost(&self, x: &[f64]) -> f64 {
        let mut me = PoseProblem::new(
            self.body,
            self.ev,
            self.fitness,
            (self.height, self.base_lengths),
            self.template,
            self.free,
            self.bounds.clone(),
            self.partial.clone(),
            self.prior.clone(),
        );
        f64::from(me.eval(x))
    }

    fn cost_batch_below(&mut self, positions: &[f64], limits: &[f64], costs: &mut [f64]) {
        let d = self.free.len();
        self.prepare_limb();
        // The whole swarm's forward kinematics at once (the batched FK).
        let mut b = std::mem::take(&mut self.batch);
        b.angles.clear();
        b.lengths.clear();
        b.roots.clear();
        if let LimbFk::Ready(partial) = &self.limb_fk {
            // Only the limb's angles differ from the template: only its
            // frames are computed, bit for bit as the whole FK would.
            for x in positions.chunks_exact(d) {
                let (q, _, _) = split(&self.full(x), &self.base_lengths);
                b.angles.push(q);
            }
            self.body
                .points_batch_partial(partial, &b.angles, &mut b.fk, &mut b.points);
        } else {
            for x in positions.chunks_exact(d) {
                let (q, root, lengths) = split(&self.full(x), &self.base_lengths);
                b.angles.push(q);
                b.lengths.push(lengths);
                b.roots.push(root);
            }
            self.body
                .points_batch(&b.angles, &b.lengths, &b.roots, &mut b.fk, &mut b.points);
        }
        self.batch = b;
        for (i, ((x, c), &limit)) in positions
            .chunks_exact(d)
            .zip(costs.iter_mut())
            .zip(limits)
            .enumerate()
        {
            // The limits are personal bests, costs of this problem: f32
            // values (or infinite), so the conversion is exact.
            *c = f64::from(self.score(Some(i), x, limit as f32));
        }
    }
}

fn split(
    full: &[f32; FULL],
    base_lengths: &[f32; N_LENGTHS],
) -> ([f32; N_ANGLES], [f32; N_ROOT], [f32; N_LENGTHS]) {
    let mut q = [0.0; N_ANGLES];
    q.copy_from_slice(&full[..N_ANGLES]);
    let mut root = [0.0; N_ROOT];
    root.copy_from_slice(&full[ROOT..ROOT + N_ROOT]);
    let mut l = [0.0; N_LENGTHS];
    for i in 0..N_LENGTHS {
        l[i] = base_lengths[i] * full[SCALES + i];
    }
    (q, root, l)
}

/// The T-pose angles: both shoulders abducted 90 degrees, all else zero.
#[must_use]
pub fn tpose_angles() -> [f32; N_ANGLES] {
    let mut q = [0.0f32; N_ANGLES];
    q[1] = std::f32::consts::FRAC_PI_2; // left shoulder abduction
    q[5] = std::f32::consts::FRAC_PI_2; // right shoulder abduction
    q
}

/// The frame-to-frame skeleton tracker.
#[derive(Debug, Clone)]
pub struct Tracker {
    params: TrackerParams,
    body: BodyModel,
    init_pso: Pso,
    track_pso: Pso,
    limb_pso: Pso,
    rng: Pcg64Mcg,
    /// Average-adult lengths for the observed height, and the height.
    height: f32,
    base_lengths: [f32; N_LENGTHS],
    /// Estimated length scales (after the initial step).
    scales: Option<[f32; N_LENGTHS]>,
    prev: Option<[f32; FULL]>,
    prev2: Option<[f32; FULL]>,
    lost: bool,
    /// Frames since the last fresh search.
    since_recovery: usize,
    /// Running mean of the cost of recent tracked frames.
    typical_cost: Option<f32>,
    /// Heading of the last trusted fit, and frames since it.
    last_heading: Option<f32>,
    since_trusted: usize,
    angle_lo: [f32; N_ANGLES],
    angle_hi: [f32; N_ANGLES],
    /// Root positions of the recent tracked frames (walking direction).
    walk: std::collections::VecDeque<Vec3>,
}

impl Tracker {
    /// A tracker for a scene whose up direction (camera frame) is `up`.
    pub fn new(params: TrackerParams, up: Vec3) -> Result<Self, Error> {
        params.validate()?;
        if !up.is_finite() || up.length_squared() < 1e-12 {
            return Err(Error::InvalidParameter {
                name: "up",
                reason: format!("not a direction: {up:?}"),
            });
        }
        let body = BodyModel::new(up);
        let init_pso = PsoParams::default()
            .particles(params.init_particles)
            .iterations(params.init_iterations)
            .build()?;
        let stall = |p: PsoParams| match params.stall_iterations {
            0 => p,
            n => p.stall_iterations(n),
        };
        let track_pso = stall(
            PsoParams::default()
                .particles(params.particles)
                .iterations(params.iterations),
        )
        .build()?;
        let limb_pso = stall(
            PsoParams::default()
                .particles(params.limb_particles)
                .iterations(params.limb_iterations),
        )
        .build()?;
        let margin = params.limit_margin_deg.to_radians();
        let limits = body.human().angle_limits();
        let mut angle_lo = [0.0f32; N_ANGLES];
        let mut angle_hi = [0.0f32; N_ANGLES];
        for i in 0..N_ANGLES {
            angle_lo[i] = limits[i].0 as f32 - margin;
            angle_hi[i] = limits[i].1 as f32 + margin;
        }
        let rng = Pcg64Mcg::seed_from_u64(params.seed);
        let mut t = Tracker {
            params,
            body,
            init_pso,
            track_pso,
            limb_pso,
            rng,
            height: 1.7,
            base_lengths: [0.0; N_LENGTHS],
            scales: None,
            prev: None,
            prev2: None,
            lost: false,
            since_recovery: 0,
            typical_cost: None,
            last_heading: None,
            since_trusted: 0,
            angle_lo,
            angle_hi,
            walk: std::collections::VecDeque::new(),
        };
        t.set_height(1.7);
        Ok(t)
    }

    fn set_height(&mut self, h: f32) {
        self.height = h.clamp(1.0, 2.2);
        let l = HumanModel::average_adult_lengths(f64::from(self.height));
        for i in 0..N_LENGTHS {
            self.base_lengths[i] = l[i] as f32;
        }
        // Joint-centre widths and torso rather than body breadths and
        // landmark heights (see the constants).
        self.base_lengths[1] = SHOULDER_HALF_WIDTH * self.height;
        self.base_lengths[4] = TORSO_LENGTH * self.height;
        self.base_lengths[5] = HIP_HALF_WIDTH * self.height;
    }

    /// The body model used.
    #[must_use]
    pub fn body(&self) -> &BodyModel {
        &self.body
    }

    /// The body height in use (metres).
    #[must_use]
    pub fn height(&self) -> f32 {
        self.height
    }

    /// The current link lengths (metres).
    #[must_use]
    pub fn lengths(&self) -> [f32; N_LENGTHS] {
        let s = self.scales.unwrap_or([1.0; N_LENGTHS]);
        std::array::from_fn(|i| self.base_lengths[i] * s[i])
    }

    /// Forgets the person (the next frame starts over).
    pub fn reset(&mut self) {
        self.prev = None;
        self.prev2 = None;
        self.scales = None;
        self.typical_cost = None;
        self.last_heading = None;
        self.lost = false;
        self.walk.clear();
    }

    /// Fits one frame. `height_hint` is the person's height estimated from
    /// the cloud (used before the lengths are known).
    pub fn step(&mut self, ev: &Evidence, height_hint: Option<f32>) -> Result<Fit, Error> {
        self.since_trusted = self.since_trusted.saturating_add(1);
        let Some(centroid) = ev
            .centroid()
            .filter(|_| ev.node_count() >= self.params.min_nodes)
        else {
            self.prev2 = None;
            self.lost = self.prev.is_some() || self.lost;
            return Ok(self.no_person());
        };
        if self.scales.is_none() {
            if let Some(h) = height_hint.filter(|h| h.is_finite()) {
                self.set_height(h);
            }
            return self.initial_step(ev, centroid);
        }
        if self.lost || self.prev.is_none() {
            return self.reacquire(ev, centroid);
        }
        self.predict(ev, centroid)
    }

    /// The angles and root of the last fitted pose, if any.
    #[must_use]
    pub fn last_pose(&self) -> Option<([f32; N_ANGLES], [f32; N_ROOT])> {
        let full = self.prev?;
        let (q, root, _) = split(&full, &self.base_lengths);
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
        let full = self.pose_vector(angles, root)?;
        self.scales.get_or_insert([1.0; N_LENGTHS]);
        self.prev = Some(full);
        self.prev2 = None;
        self.lost = false;
        self.last_heading = Some(full[ROOT + 3]);
        self.since_trusted = 0;
        self.walk.clear();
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
        let full = self.pose_vector(angles, root)?;
        Ok(self.fitness_of(ev, &full))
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
        let full = self.pose_vector(angles, root)?;
        let saved = self.saved_state();
        let fit = self
            .refine(ev, full, 0, TrackStatus::Tracked, Reach::Near)
            .and_then(|fit| self.polish(ev, fit, TrackStatus::Tracked));
        self.restore_state(saved);
        fit
    }

    /// The full parameter vector of a pose with the current lengths.
    fn pose_vector(
        &self,
        angles: &[f32; N_ANGLES],
        root: &[f32; N_ROOT],
    ) -> Result<[f32; FULL], Error> {
        if !angles.iter().chain(root).all(|v| v.is_finite()) {
            return Err(Error::NonFinite {
                what: "pose (angles or root)".into(),
            });
        }
        let mut full = self.standing_template(Vec3::ZERO);
        full[..N_ANGLES].copy_from_slice(angles);
        full[ROOT..SCALES].copy_from_slice(root);
        Ok(full)
    }

    fn no_person(&self) -> Fit {
        let full = self
            .prev
            .unwrap_or_else(|| self.standing_template(Vec3::ZERO));
        self.make_fit(TrackStatus::NoPerson, &full, f32::INFINITY, 0)
    }

    /// Root position guess: the node centroid pushed back by the trunk's
    /// half-depth (the nodes lie on the visible front surface).
    fn root_guess(&self, centroid: Vec3) -> Vec3 {
        let back = centroid.normalize_or(Vec3::Z) * (0.06 * self.height);
        // The centroid of a standing body's visible surface is near the
        // hips' height plus a little; the search covers the rest.
        centroid + back
    }

    fn standing_template(&self, root_pos: Vec3) -> [f32; FULL] {
        let mut full = [0.0f32; FULL];
        full[ROOT] = root_pos.x;
        full[ROOT + 1] = root_pos.y;
        full[ROOT + 2] = root_pos.z;
        let s = self.scales.unwrap_or([1.0; N_LENGTHS]);
        full[SCALES..].copy_from_slice(&s);
        full
    }

    fn initial_step(&mut self, ev: &Evidence, centroid: Vec3) -> Result<Fit, Error> {
        let root = self.root_guess(centroid);
        if !self.params.tpose_init {
            let template = self.standing_template(root);
            self.scales = Some([1.0; N_LENGTHS]);
            return self.refine(ev, template, 0, TrackStatus::Initialised, Reach::Wide);
        }
        let mut template = self.standing_template(root);
        template[..N_ANGLES].copy_from_slice(&tpose_angles());
        // Root and lengths, angles fixed (the paper's initial step). The
        // lengths are searched in groups that a T-pose can tell apart: a
        // standing T-pose cannot say where along the straight trunk-and-leg
        // line the hip joint lies, so torso, thigh and shank share one
        // scale (and so do upper arm and forearm).
        let mut free: Vec<Vec<usize>> = (ROOT..SCALES).map(|i| vec![i]).collect();
        for group in LENGTH_GROUPS {
            free.push(group.iter().map(|&l| SCALES + l).collect());
        }
        let (template, evaluations) = self.search_headings(ev, &template, &free, &INIT_HEADINGS)?;
        self.scales = Some(template[SCALES..].try_into().unwrap_or([1.0; N_LENGTHS]));
        // Then the angles and root with the lengths fixed.
        let tpose = self.refine(
            ev,
            template,
            evaluations,
            TrackStatus::Initialised,
            Reach::Wide,
        )?;
        if tpose.cost <= self.params.recover_cost {
            return Ok(tpose);
        }
        // A poor fit: the first frame may show no T-pose (a recording that
        // starts mid-motion), and a T-pose fitted to a person with the arms
        // down turns side-on, hiding the arms in depth. So also fit a
        // standing pose with an average adult's proportions, and keep it
        // when it explains the frame clearly better.
        let saved = self.saved_state();
        self.scales = Some([1.0; N_LENGTHS]);
        let standing = self.standing_template(root);
        let free: Vec<Vec<usize>> = (ROOT..SCALES).map(|i| vec![i]).collect();
        // A standing person fits side-on nearly as well as facing the
        // camera (arms and legs can hide along the view), so the width of
        // the shoulders' band decides which to search.
        let headings: &[f32] = if self.shows_shoulder_width(ev, centroid) {
            &INIT_HEADINGS[..1]
        } else {
            &INIT_HEADINGS[1..]
        };
        let (template, evaluations) = self.search_headings(ev, &standing, &free, headings)?;
        // The limbs start straight down, far from a stride or a swing: the
        // first pass searches each with the initial step's swarm.
        let mut fit = self.refine(
            ev,
            template,
            evaluations,
            TrackStatus::Initialised,
            Reach::WideLimbs,
        )?;
        if fit.cost < STANDING_START_RATIO * tpose.cost {
            fit.evaluations += tpose.evaluations;
            return Ok(fit);
        }
        self.restore_state(saved);
        Ok(Fit {
            evaluations: tpose.evaluations + fit.evaluations,
            ..tpose
        })
    }

    /// What a trial search may change and a rejected one must put back.
    fn saved_state(&self) -> SavedState {
        SavedState {
            prev: self.prev,
            prev2: self.prev2,
            lost: self.lost,
            last_heading: self.last_heading,
            since_trusted: self.since_trusted,
            scales: self.scales,
        }
    }

    fn restore_state(&mut self, s: SavedState) {
        self.prev = s.prev;
        self.prev2 = s.prev2;
        self.lost = s.lost;
        self.last_heading = s.last_heading;
        self.since_trusted = s.since_trusted;
        self.scales = s.scales;
    }

    /// Whether the nodes between 55 % and 85 % of the person's height span
    /// at least [`FACING_WIDTH`] of the height across the view: the
    /// shoulders and arms of a person facing the camera (or turned away)
    /// are about 0.26 H wide, a side seen from the camera about 0.15 H.
    fn shows_shoulder_width(&self, ev: &Evidence, centroid: Vec3) -> bool {
        let up = self.body.base() * Vec3::Z;
        let across = up
            .cross(centroid.normalize_or(Vec3::Z))
            .normalize_or(Vec3::X);
        let n = ev.node_count();
        let heights: Vec<f32> = (0..n).map(|i| ev.node(i).dot(up)).collect();
        let (lo, hi) = heights
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &h| {
                (a.min(h), b.max(h))
            });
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

    /// The initial step's search of the entries `free` of `template` (the
    /// root and perhaps length scales), once per heading of `headings`
    /// (degrees, see [`INIT_HEADINGS`]), each covering +-46 degrees.
    /// Returns the best and the evaluations spent.
    fn search_headings(
        &mut self,
        ev: &Evidence,
        template: &[f32; FULL],
        free: &[Vec<usize>],
        headings: &[f32],
    ) -> Result<([f32; FULL], usize), Error> {
        let mut evaluations = 0;
        let mut best: Option<([f32; FULL], f32)> = None;
        for &heading_deg in headings {
            let mut start = *template;
            start[ROOT + 3] = heading_deg.to_radians();
            let lo_hi = |i: usize| -> (f64, f64) {
                let c = f64::from(start[i]);
                match i {
                    _ if i < ROOT + 3 => (c - 0.5, c + 0.5),
                    _ if i == ROOT + 3 => (c - 0.8, c + 0.8),
                    _ if i < SCALES => (-0.35, 0.35),
                    _ => (0.8, 1.25),
                }
            };
            let (found, evals, cost) = self.run(ev, &start, free, lo_hi, None, Stage::Init)?;
            evaluations += evals;
            if best.is_none_or(|(_, c)| cost.total_cmp(&c).is_lt()) {
                best = Some((found, cost));
            }
        }
        Ok((best.map_or(*template, |(b, _)| b), evaluations))
    }

    fn reacquire(&mut self, ev: &Evidence, centroid: Vec3) -> Result<Fit, Error> {
        let root = self.root_guess(centroid);
        let mut template = self.standing_template(root);
        // Root only from a standing pose: over every heading, or around the
        // last trusted one while it is recent.
        let window = self.heading_window();
        if let Some((h, _)) = window {
            template[ROOT + 3] = h;
        }
        let free: Vec<Vec<usize>> = (ROOT..SCALES).map(|i| vec![i]).collect();
        let lo_hi = |i: usize| -> (f64, f64) {
            let c = f64::from(template[i]);
            match (i, window) {
                _ if i < ROOT + 3 => (c - 0.6, c + 0.6),
                (_, Some((h, w))) if i == ROOT + 3 => (f64::from(h - w), f64::from(h + w)),
                _ if i == ROOT + 3 => (-std::f64::consts::PI, std::f64::consts::PI),
                _ => (-1.7, 1.7),
            }
        };
        let (best, evals, _) = self.run(ev, &template, &free, lo_hi, None, Stage::Init)?;
        self.prev2 = None;
        let fit = self.refine(ev, best, evals, TrackStatus::Reacquired, Reach::Wide)?;
        // Polished too, so that it competes fairly with a polished
        // prediction (`predict`, `turn_if_walking_backwards`).
        self.polish(ev, fit, TrackStatus::Reacquired)
    }

    /// The heading and half-width (radians) a fresh search covers: around
    /// the last trusted heading while it is recent, else `None` (all).
    fn heading_window(&self) -> Option<(f32, f32)> {
        let heading = self.last_heading?;
        (self.since_trusted <= self.params.heading_memory)
            .then_some((heading, self.params.heading_window_deg.to_radians()))
    }

    fn predict(&mut self, ev: &Evidence, centroid: Vec3) -> Result<Fit, Error> {
        let prev = self
            .prev
            .unwrap_or_else(|| self.standing_template(Vec3::ZERO));
        let mut centre = prev;
        if let Some(p2) = self.prev2 {
            for i in 0..SCALES {
                centre[i] += self.params.velocity_damping * (prev[i] - p2[i]);
            }
        }
        let before = self.saved_state();
        let mut fit = self.refine(ev, centre, 0, TrackStatus::Tracked, Reach::Near)?;
        if self.params.prediction_starts > 1 && centre != prev {
            // The constant-position start, searched from the same state;
            // the cheaper of the two fits stands.
            let first = self.saved_state();
            self.restore_state(before);
            let second = self.refine(ev, prev, 0, TrackStatus::Tracked, Reach::Near)?;
            let evaluations = fit.evaluations + second.evaluations;
            if second.cost < fit.cost {
                fit = second;
            } else {
                self.restore_state(first);
            }
            fit.evaluations = evaluations;
        }
        if self.params.leg_swap {
            fit = self.try_leg_swap(ev, fit, TrackStatus::Tracked)?;
        }
        fit = self.polish(ev, fit, TrackStatus::Tracked)?;
        self.since_recovery = self.since_recovery.saturating_add(1);
        let typical = self.typical_cost.unwrap_or(fit.cost);
        let poor =
            fit.cost > self.params.recover_cost || fit.cost > self.params.recover_ratio * typical;
        if !poor {
            // Running mean over about ten good frames.
            self.typical_cost = Some(typical + 0.1 * (fit.cost - typical));
        }
        if !poor || self.since_recovery < self.params.recover_every {
            let fit = self.turn_if_walking_backwards(ev, centroid, fit)?;
            // After the recovery decision: an arm refit must not make a
            // wrong body look good enough to keep.
            return self.try_arm_proposals(ev, fit, TrackStatus::Tracked);
        }
        self.since_recovery = 0;
        // A poor fit: also search afresh from a standing pose and keep the
        // better of the two (a local search cannot leave a wrong basin).
        let saved = (self.prev, self.prev2, self.lost);
        let mut again = self.reacquire(ev, centroid)?;
        if again.cost < fit.cost {
            again.evaluations += fit.evaluations;
            return Ok(again);
        }
        (self.prev, self.prev2, self.lost) = saved;
        fit.evaluations += again.evaluations;
        Ok(fit)
    }

    /// Polishes the kept fit by a compass search (the exploratory moves of
    /// Hooke & Jeeves 1961, without their pattern moves; Kolda, Lewis &
    /// Torczon 2003): each parameter in turn is moved a step up, else down,
    /// and the move kept when the cost falls; the steps halve each round.
    /// The root, trunk and head go first (whole cost), then each limb (only
    /// its links move, so only their part of the cost is recomputed). A
    /// swarm of a few dozen particles ends near an optimum, not in it: this
    /// finishes the descent.
    fn polish(&mut self, ev: &Evidence, fit: Fit, status: TrackStatus) -> Result<Fit, Error> {
        let rounds = self.params.polish_rounds;
        let Some(mut best) = self.prev.filter(|_| rounds > 0) else {
            return Ok(fit);
        };
        let mut evaluations = fit.evaluations;
        let trunk: Vec<usize> = (8..12).chain(ROOT..SCALES).collect();
        let mut step = self.params.polish_step_deg.to_radians();
        for _ in 0..rounds {
            for group in 0..=LIMBS.len() {
                let (idx, limb): (&[usize], _) = match group {
                    0 => (&trunk, None),
                    g => (&LIMBS[g - 1], Some(g - 1)),
                };
                let (b, evals) = self.compass(ev, &best, idx, limb, step)?;
                best = b;
                evaluations += evals;
            }
            step *= 0.5;
        }
        let cost = self.fitness_of(ev, &best);
        if cost.is_nan() || cost >= fit.cost {
            return Ok(Fit {
                evaluations: evaluations + 1,
                ..fit
            });
        }
        Ok(self.adopt(best, cost, status, evaluations + 1))
    }

    /// One round of [`Tracker::polish`] over the entries `idx` of `start`
    /// (angles step `step` radians, positions `step * POLISH_METRES_PER_RAD`
    /// metres); `limb` names the limb when only its links move.
    fn compass(
        &self,
        ev: &Evidence,
        start: &[f32; FULL],
        idx: &[usize],
        limb: Option<usize>,
        step: f32,
    ) -> Result<([f32; FULL], usize), Error> {
        let free: Vec<Vec<usize>> = idx.iter().map(|&i| vec![i]).collect();
        let (lo, hi): (Vec<f64>, Vec<f64>) = idx
            .iter()
            .map(|&i| {
                if i < N_ANGLES {
                    (f64::from(self.angle_lo[i]), f64::from(self.angle_hi[i]))
                } else {
                    let c = f64::from(start[i]);
                    (c - 1.0, c + 1.0)
                }
            })
            .unzip();
        let partial = limb.and_then(|li| self.limb_base(ev, start, li));
        let mut problem = PoseProblem::new(
            &self.body,
            ev,
            &self.params.fitness,
            (self.height, self.base_lengths),
            *start,
            &free,
            Bounds::new(lo.clone(), hi.clone())?,
            partial,
            None,
        );
        let mut x: Vec<f64> = idx.iter().map(|&i| f64::from(start[i])).collect();
        let mut c = problem.eval(&x);
        let mut evaluations = 1;
        for k in 0..x.len() {
            let h = f64::from(if (ROOT..ROOT + 3).contains(&idx[k]) {
                step * POLISH_METRES_PER_RAD
            } else {
                step
            });
            let old = x[k];
            for sign in [1.0, -1.0] {
                x[k] = (old + sign * h).clamp(lo[k], hi[k]);
                // Only a cost below the current one is kept.
                let cx = problem.eval_below(&x, c);
                evaluations += 1;
                if cx < c {
                    c = cx;
                    break;
                }
                x[k] = old;
            }
        }
        let mut best = *start;
        for (&i, &v) in idx.iter().zip(&x) {
            best[i] = v as f32;
        }
        Ok((best, evaluations))
    }

    /// Refits each arm that the evidence proposes a new place for
    /// ([`crate::proposal::arm_proposals`]: nodes that no link explains,
    /// within the arm's reach) from angles that put its hand there, and
    /// keeps the refit when the fitness is lower.
    fn try_arm_proposals(
        &mut self,
        ev: &Evidence,
        mut fit: Fit,
        status: TrackStatus,
    ) -> Result<Fit, Error> {
        let Some(mut kept) = self.prev else {
            return Ok(fit);
        };
        let proposals = arm_proposals(&self.body, self.height, &fit.points, ev);
        let angle_spread = f64::from(self.params.angle_spread_deg.to_radians()) * 1.5;
        let mut evaluations = fit.evaluations;
        for p in proposals {
            let (q, root, lengths) = split(&kept, &self.base_lengths);
            let (reached, _) = reach_with_arm(
                &self.body,
                (&q, &lengths, &root),
                p.limb,
                &LIMBS[p.limb],
                (&self.angle_lo, &self.angle_hi),
                p.target,
            );
            let mut start = kept;
            start[..N_ANGLES].copy_from_slice(&reached);
            let free: Vec<Vec<usize>> = LIMBS[p.limb].iter().map(|&i| vec![i]).collect();
            let (b, evals, _) =
                self.stage(ev, &start, &free, angle_spread, 1.0, Stage::Limb(p.limb))?;
            let c = self.fitness_of(ev, &b);
            evaluations += evals + 1;
            if c.is_finite() && c < fit.cost {
                fit = self.adopt(b, c, status, evaluations);
                kept = b;
            }
        }
        fit.evaluations = evaluations;
        Ok(fit)
    }

    /// Refits both legs from the kept pose with the left and right legs'
    /// angles exchanged and keeps that when it costs less.
    fn try_leg_swap(&mut self, ev: &Evidence, fit: Fit, status: TrackStatus) -> Result<Fit, Error> {
        let Some(kept) = self.prev else {
            return Ok(fit);
        };
        let swap = |p: &mut [f32; FULL]| {
            for j in 0..4 {
                p.swap(LIMBS[2][j], LIMBS[3][j]);
            }
        };
        let mut best = kept;
        swap(&mut best);
        let angle_spread = f64::from(self.params.angle_spread_deg.to_radians()) * 1.5;
        let mut total = 0;
        for li in [2, 3] {
            let free: Vec<Vec<usize>> = LIMBS[li].iter().map(|&i| vec![i]).collect();
            let (b, evals, _) = self.stage(ev, &best, &free, angle_spread, 1.0, Stage::Limb(li))?;
            total += evals;
            best = b;
        }
        let c = self.fitness_of(ev, &best);
        total += 1;
        let evaluations = fit.evaluations + total;
        if c.is_nan() || c >= fit.cost {
            return Ok(Fit { evaluations, ..fit });
        }
        if let Some(p2) = self.prev2.as_mut() {
            swap(p2);
        }
        Ok(self.adopt(best, c, status, evaluations))
    }

    /// Makes `full`, which costs `cost`, the frame's fit, found by a search
    /// that started as `status`: lost when it costs more than
    /// [`TrackerParams::lost_cost`], and a tracked fit's heading trusted
    /// (the end of [`Tracker::refine`], the leg-swap check and the polish).
    fn adopt(
        &mut self,
        full: [f32; FULL],
        cost: f32,
        status: TrackStatus,
        evaluations: usize,
    ) -> Fit {
        let status = if cost > self.params.lost_cost {
            TrackStatus::Lost
        } else {
            status
        };
        self.lost = status == TrackStatus::Lost;
        if status.is_tracked() {
            self.last_heading = Some(full[ROOT + 3]);
            self.since_trusted = 0;
        }
        self.prev = Some(full);
        self.make_fit(status, &full, cost, evaluations)
    }

    /// Keeps the walking direction of tracked frames; a person walking
    /// backwards (see [`TrackerParams::walk_flip_distance`]) is searched
    /// afresh turned about, and the turned fit kept unless it costs clearly
    /// more ([`WALK_FLIP_COST_RATIO`]).
    fn turn_if_walking_backwards(
        &mut self,
        ev: &Evidence,
        centroid: Vec3,
        fit: Fit,
    ) -> Result<Fit, Error> {
        let limit = self.params.walk_flip_distance;
        if limit <= 0.0 || fit.status != TrackStatus::Tracked {
            self.walk.clear();
            return Ok(fit);
        }
        let tf = self.body.root_transform(&fit.root);
        self.walk.push_back(tf.translation.into());
        while self.walk.len() > self.params.walk_window.max(2) {
            self.walk.pop_front();
        }
        let (Some(&first), Some(&last)) = (self.walk.front(), self.walk.back()) else {
            return Ok(fit);
        };
        let up = self.body.base() * Vec3::Z;
        let d = last - first;
        let d = d - up * d.dot(up);
        let forward = Vec3::from(tf.matrix3 * Vec3A::X);
        let forward = (forward - up * forward.dot(up)).normalize_or_zero();
        if d.length() < limit || forward.dot(d) > -WALK_BACKWARDS_COS * d.length() {
            return Ok(fit);
        }
        self.walk.clear();
        let Some(heading) = self.prev.map(|p| p[ROOT + 3]) else {
            return Ok(fit);
        };
        let saved = self.saved_state();
        self.last_heading = Some(heading + std::f32::consts::PI);
        self.since_trusted = 0;
        let mut turned = self.reacquire(ev, centroid)?;
        turned.evaluations += fit.evaluations;
        if turned.cost <= WALK_FLIP_COST_RATIO * fit.cost {
            self.prev2 = None;
            return Ok(turned);
        }
        self.restore_state(saved);
        Ok(Fit {
            evaluations: turned.evaluations,
            ..fit
        })
    }

    /// Searches angles and root around `centre` (lengths fixed), in stages
    /// (hierarchical PSO, as in partitioned-sampling trackers): first the
    /// root, trunk and head with the limbs as predicted, then each limb on
    /// its own with the trunk fixed. Each stage is a small search that
    /// converges in few evaluations, where one 26-dimensional swarm would
    /// need many more.
    fn refine(
        &mut self,
        ev: &Evidence,
        mut centre: [f32; FULL],
        evaluations: usize,
        status: TrackStatus,
        reach: Reach,
    ) -> Result<Fit, Error> {
        let wide = reach != Reach::Near;
        for i in 0..N_ANGLES {
            centre[i] = centre[i].clamp(self.angle_lo[i], self.angle_hi[i]);
        }
        let k = if wide { 3.0 } else { 1.0 };
        let angle_spread = f64::from(self.params.angle_spread_deg.to_radians()) * k;
        let mut total = evaluations;
        let mut best = centre;
        let mut best_cost = f32::INFINITY;
        for pass in 0..self.params.refine_passes {
            // Later passes start from a fit that is already close.
            let shrink = if pass == 0 { 1.0 } else { 0.5 };
            let (k, angle_spread) = (k * shrink, angle_spread * shrink);
            // Stage 1: root, trunk, head.
            let trunk: Vec<Vec<usize>> = (ROOT..SCALES).chain(8..12).map(|i| vec![i]).collect();
            let stage = if wide && pass == 0 {
                Stage::Init
            } else {
                Stage::Body
            };
            let (b, evals, _) = self.stage(ev, &best, &trunk, angle_spread, k, stage)?;
            total += evals;
            best = b;
            // Stage 2: each limb.
            for (li, limb) in LIMBS.iter().enumerate() {
                let free: Vec<Vec<usize>> = limb.iter().map(|&i| vec![i]).collect();
                let which = if reach == Reach::WideLimbs && pass == 0 {
                    Stage::WideLimb(li)
                } else {
                    Stage::Limb(li)
                };
                let (b, evals, c) = self.stage(ev, &best, &free, angle_spread * 1.5, k, which)?;
                total += evals;
                best = b;
                best_cost = c;
            }
        }
        if self.params.motion_prior > 0.0 {
            // The stages' costs include the prior; report the fitness alone.
            best_cost = self.fitness_of(ev, &best);
            total += 1;
        }
        let last = self.prev;
        let fit = self.adopt(best, best_cost, status, total);
        self.prev2 = if fit.status == TrackStatus::Tracked {
            last
        } else {
            None
        };
        Ok(fit)
    }

    /// One stage of [`Tracker::refine`]: bounds from the anatomical limits
    /// and the centre, spreads from the settings.
    fn stage(
        &mut self,
        ev: &Evidence,
        centre: &[f32; FULL],
        free: &[Vec<usize>],
        angle_spread: f64,
        k: f64,
        which: Stage,
    ) -> Result<([f32; FULL], usize, f32), Error> {
        let (lo_a, hi_a) = (self.angle_lo, self.angle_hi);
        let c = *centre;
        let lo_hi = move |i: usize| -> (f64, f64) {
            if i < N_ANGLES {
                (f64::from(lo_a[i]), f64::from(hi_a[i]))
            } else if i < ROOT + 3 {
                (f64::from(c[i]) - 0.5, f64::from(c[i]) + 0.5)
            } else if i == ROOT + 3 {
                (
                    f64::from(c[i]) - std::f64::consts::PI,
                    f64::from(c[i]) + std::f64::consts::PI,
                )
            } else {
                (-1.9, 1.9)
            }
        };
        let spread: Vec<f64> = free
            .iter()
            .map(|g| {
                let i = g[0];
                if i < N_ANGLES {
                    angle_spread
                } else if i < ROOT + 3 {
                    f64::from(self.params.translation_spread) * k
                } else {
                    f64::from(self.params.rotation_spread_deg.to_radians()) * k
                }
            })
            .collect();
        self.run(ev, centre, free, lo_hi, Some(&spread), which)
    }

    /// The fixed part of the cost of `template` when only limb `li` moves,
    /// where the fitness form allows a partial cost (not the literal one).
    fn limb_base(&self, ev: &Evidence, template: &[f32; FULL], li: usize) -> Option<PartialBase> {
        (self.params.fitness.form != FitnessForm::Literal).then(|| {
            PartialBase::new(
                &self.params.fitness,
                &self.body,
                self.height,
                &self.points_of(template),
                ev,
                &self.body.limb_links(li),
            )
        })
    }

    /// One PSO run over `free` entries of `template`; returns the best full
    /// vector, the evaluations and the best cost.
    fn run(
        &mut self,
        ev: &Evidence,
        template: &[f32; FULL],
        free: &[Vec<usize>],
        lo_hi: impl Fn(usize) -> (f64, f64),
        spread: Option<&[f64]>,
        which: Stage,
    ) -> Result<([f32; FULL], usize, f32), Error> {
        let (lo, hi): (Vec<f64>, Vec<f64>) = free.iter().map(|g| lo_hi(g[0])).unzip();
        let centre: Vec<f64> = free
            .iter()
            .zip(lo.iter().zip(&hi))
            .map(|(g, (&l, &h))| f64::from(template[g[0]]).clamp(l, h))
            .collect();
        let bounds = Bounds::new(lo, hi)?;
        let partial = match which {
            Stage::Limb(li) | Stage::WideLimb(li) => self.limb_base(ev, template, li),
            _ => None,
        };
        // The root searches of the initial step and of the fresh searches
        // (`Stage::Init`) have no prediction; their later stages, searched
        // wider, have a weaker prior.
        let prior = match (which, spread) {
            (Stage::Body | Stage::Limb(_) | Stage::WideLimb(_), Some(s))
                if self.params.motion_prior > 0.0 =>
            {
                Some(MotionPrior {
                    centre: centre.clone(),
                    inv_spread: s.iter().map(|v| 1.0 / v.max(1e-9)).collect(),
                    weight: f64::from(self.params.motion_prior),
                })
            }
            _ => None,
        };
        let mut problem = PoseProblem::new(
            &self.body,
            ev,
            &self.params.fitness,
            (self.height, self.base_lengths),
            *template,
            free,
            bounds,
            partial,
            prior,
        );
        let pso = match which {
            Stage::Init => &self.init_pso,
            Stage::Body => &self.track_pso,
            Stage::Limb(_) => &self.limb_pso,
            Stage::WideLimb(_) => &self.init_pso,
        };
        let default_spread: Vec<f64>;
        let spread = match spread {
            Some(s) => s,
            None => {
                let b = problem.bounds.clone();
                default_spread = b
                    .lower()
                    .iter()
                    .zip(b.upper())
                    .map(|(l, h)| (h - l) * 0.5)
                    .collect();
                &default_spread
            }
        };
        let result = pso.minimize(
            &mut problem,
            Init::Around {
                center: &centre,
                spread,
                keep_center: true,
            },
            &mut self.rng,
        )?;
        let mut best = *template;
        for (g, &v) in free.iter().zip(&result.best_position) {
            for &i in g {
                best[i] = v as f32;
            }
        }
        Ok((best, result.evaluations, result.best_cost as f32))
    }

    /// The fitness of a full parameter vector.
    fn fitness_of(&self, ev: &Evidence, full: &[f32; FULL]) -> f32 {
        let points = self.points_of(full);
        cost(
            &self.params.fitness,
            &self.body,
            self.height,
            &points,
            ev,
            &mut Scratch::default(),
        )
    }

    /// The fitted points (see [`BodyModel::points`]) of a full parameter
    /// vector.
    fn points_of(&self, full: &[f32; FULL]) -> Vec<Vec3> {
        let (q, root, lengths) = split(full, &self.base_lengths);
        let mut fk = Vec::new();
        let mut points = vec![Vec3::ZERO; self.body.point_count()];
        self.body.points(&q, &lengths, &root, &mut fk, &mut points);
        points
    }

    fn make_fit(
        &self,
        status: TrackStatus,
        full: &[f32; FULL],
        cost: f32,
        evaluations: usize,
    ) -> Fit {
        let (angles, root, lengths) = split(full, &self.base_lengths);
        let points = self.points_of(full);
        Fit {
            status,
            angles,
            root,
            lengths,
            points,
            cost,
            evaluations,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_a_stage_over_one_limbs_angles_takes_the_limb_fk() {
        let groups = |idx: &[usize]| idx.iter().map(|&i| vec![i]).collect::<Vec<_>>();
        for (li, limb) in LIMBS.iter().enumerate() {
            assert!(matches!(LimbFk::of(&groups(limb)), LimbFk::Limb(l) if l == li));
            // part of a limb too
            assert!(matches!(LimbFk::of(&groups(&limb[..2])), LimbFk::Limb(l) if l == li));
        }
        let whole = |idx: &[usize]| matches!(LimbFk::of(&groups(idx)), LimbFk::Whole);
        // two limbs, a limb with the root or a length scale, the trunk
        // stage, nothing free
        assert!(whole(&[LIMBS[0][0], LIMBS[1][0]]));
        assert!(whole(&[LIMBS[2][0], ROOT]));
        assert!(whole(&[LIMBS[3][1], SCALES]));
        let trunk: Vec<usize> = (ROOT..SCALES).chain(8..12).collect();
        assert!(whole(&trunk));
        assert!(whole(&[]));
    }
}
