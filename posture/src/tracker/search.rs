//! The search stages: one PSO run over some entries of the parameter
//! vector, the staged search of a frame (trunk, then each limb), the
//! leg-swap refit and the compass-search polish. Each takes the memory it
//! starts from and returns a [`Candidate`]; none changes the tracker.

use glam::{Vec3, Vec3A};
use pso::{Bounds, Init, Pso, PsoParams};
use rand_pcg::Pcg64Mcg;

use super::layout::{
    singles, slot, split, swap_legs, Full, Slot, LEGS, LIMBS, ROOT, SCALES, TRUNK_ANGLES,
};
use super::memory::{Candidate, Memory};
use super::params::CheckedTrackerParams;
use super::policy::{improves, judge};
use super::problem::{MotionPrior, PoseCost, PoseProblem};
use super::size::BodySize;
use super::TrackStatus;
use crate::body::{BodyModel, N_ANGLES, N_ROOT};
use crate::fitness::{cost, Evidence, FitnessForm, PartialBase, Scratch};
use crate::Error;

/// Step of the root position in the polishing search per radian of angle
/// step ([`super::TrackerParams::polish_step_deg`]): 3 degrees go with
/// 1.6 cm.
const POLISH_METRES_PER_RAD: f32 = 0.3;

/// How far (radians) the wide first stage of a fresh search may turn the
/// heading its root search found: a quarter turn.
const FRESH_TURN: f64 = std::f64::consts::FRAC_PI_2;

/// How far [`Searcher::refine`] searches from its starting pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Reach {
    /// Around a prediction (tracking).
    Near,
    /// Three times wider, with the initial step's swarm for the trunk's
    /// first pass (fresh searches).
    Wide,
    /// As `Wide`, and the limbs' first pass with that swarm too (a
    /// standing start, whose limbs begin straight down).
    WideLimbs,
    /// As `Wide`, with the fresh searches' swarm for the trunk's first pass
    /// (see [`super::TrackerParams::fresh_particles`]).
    Fresh,
}

/// Which swarm a search uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Stage {
    Init,
    /// A fresh search's root or first trunk stage: as `Init`, with the
    /// fresh searches' swarm.
    Fresh,
    Body,
    /// One limb (index into `LIMBS`).
    Limb(usize),
    /// One limb searched with the initial step's swarm ([`Reach::WideLimbs`]).
    WideLimb(usize),
}

/// The best vector of one search, what it cost, and the evaluations spent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Found {
    /// The template with the free entries at the best point.
    pub best: Full,
    /// Fitness evaluations spent.
    pub evaluations: usize,
    /// The best cost (with the stage's motion prior, if any).
    pub cost: f32,
}

/// What the searches are made with: the settings, the body, the three
/// swarms and the relaxed anatomical limits. Fixed for the tracker's life.
#[derive(Debug, Clone)]
pub(super) struct Engine {
    pub params: CheckedTrackerParams,
    pub body: BodyModel,
    init_pso: Pso,
    fresh_pso: Pso,
    track_pso: Pso,
    limb_pso: Pso,
    angle_lo: [f32; N_ANGLES],
    angle_hi: [f32; N_ANGLES],
}

impl Engine {
    /// The engine of `params` for a scene whose up direction is `up`.
    pub fn new(params: CheckedTrackerParams, up: Vec3) -> Result<Self, Error> {
        let body = BodyModel::new(up);
        let init_pso = PsoParams::default()
            .particles(params.init_particles)
            .iterations(params.init_iterations)
            .build()?;
        let fresh_pso = PsoParams::default()
            .particles(params.fresh_particles)
            .iterations(params.fresh_iterations)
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
        Ok(Engine {
            params,
            body,
            init_pso,
            fresh_pso,
            track_pso,
            limb_pso,
            angle_lo,
            angle_hi,
        })
    }

    /// The fitted points (see [`BodyModel::points`]) of a full parameter
    /// vector.
    pub fn points_of(&self, size: &BodySize, full: &Full) -> Vec<Vec3> {
        let (q, root, lengths) = split(full, &size.base_lengths);
        let mut fk = Vec::new();
        let mut points = vec![Vec3::ZERO; self.body.point_count()];
        self.body.points(&q, &lengths, &root, &mut fk, &mut points);
        points
    }

    /// The fitness of a full parameter vector.
    pub fn fitness_of(&self, ev: &Evidence, size: &BodySize, full: &Full) -> f32 {
        let points = self.points_of(size, full);
        cost(
            &self.params.fitness,
            &self.body,
            size.height,
            &points,
            ev,
            &mut Scratch::default(),
        )
    }

    /// The fixed part of the cost of `template` when only limb `li` moves,
    /// where the fitness form allows a partial cost (not the literal one).
    fn limb_base(
        &self,
        ev: &Evidence,
        size: &BodySize,
        template: &Full,
        li: usize,
    ) -> Option<PartialBase> {
        let e = self;
        (e.params.fitness.form != FitnessForm::Literal).then(|| {
            PartialBase::new(
                &e.params.fitness,
                &e.body,
                size.height,
                &e.points_of(size, template),
                ev,
                &e.body.limb_links(li),
            )
        })
    }

    /// The cost of a stage over the entries `free` of `template`: the
    /// partial cost when only limb `limb` moves (see
    /// [`Engine::limb_base`]), plus `prior`, against `ev`.
    pub fn pose_cost<'b>(
        &'b self,
        ev: &'b Evidence,
        size: &BodySize,
        template: &Full,
        free: &'b [Vec<usize>],
        limb: Option<usize>,
        prior: Option<MotionPrior>,
    ) -> PoseCost<'b> {
        let e = self;
        PoseCost {
            body: &e.body,
            ev,
            fitness: &e.params.fitness,
            height: size.height,
            base_lengths: size.base_lengths,
            template: *template,
            free,
            partial: limb.and_then(|li| self.limb_base(ev, size, template, li)),
            prior,
        }
    }

    /// The relaxed anatomical limits of angle `i`.
    fn angle_bounds(&self, i: usize) -> (f64, f64) {
        (f64::from(self.angle_lo[i]), f64::from(self.angle_hi[i]))
    }
}

/// The searches of one frame: the engine, the frame's evidence and the
/// tracker's random stream.
pub(super) struct Searcher<'a> {
    pub engine: &'a Engine,
    pub ev: &'a Evidence,
    pub rng: &'a mut Pcg64Mcg,
}

impl Searcher<'_> {
    /// The fitness of a full parameter vector.
    pub fn fitness_of(&self, size: &BodySize, full: &Full) -> f32 {
        self.engine.fitness_of(self.ev, size, full)
    }

    /// The anatomical angle limits relaxed by the margin (lower, upper).
    pub fn angle_limits(&self) -> (&[f32; N_ANGLES], &[f32; N_ANGLES]) {
        (&self.engine.angle_lo, &self.engine.angle_hi)
    }

    /// Makes `full`, which costs `cost`, the fit of a search that started as
    /// `status` from `memory`: judged, and adopted into the memory.
    pub(super) fn adopt(
        &self,
        memory: &Memory,
        full: Full,
        cost: f32,
        status: TrackStatus,
        evaluations: usize,
    ) -> Candidate {
        let status = judge(status, cost, self.engine.params.lost_cost);
        memory
            .adopted(&full, status)
            .candidate(full, cost, status, evaluations)
    }

    /// Searches angles and root around `centre` (lengths fixed), in stages
    /// (hierarchical PSO, as in partitioned-sampling trackers): first the
    /// root, trunk and head with the limbs as predicted, then each limb on
    /// its own with the trunk fixed. Each stage is a small search that
    /// converges in few evaluations, where one 26-dimensional swarm would
    /// need many more. The fit becomes the last pose of the memory it
    /// returns, and the memory's last pose the one before while tracking.
    pub fn refine(
        &mut self,
        memory: &Memory,
        mut centre: Full,
        evaluations: usize,
        status: TrackStatus,
        reach: Reach,
    ) -> Result<Candidate, Error> {
        let params = &self.engine.params;
        let size = memory.size;
        let wide = reach != Reach::Near;
        for i in 0..N_ANGLES {
            centre[i] = centre[i].clamp(self.engine.angle_lo[i], self.engine.angle_hi[i]);
        }
        let k = if wide { 3.0 } else { 1.0 };
        let angle_spread = f64::from(params.angle_spread_deg.to_radians()) * k;
        let mut total = evaluations;
        let mut best = centre;
        let mut best_cost = f32::INFINITY;
        for pass in 0..params.refine_passes {
            // Later passes start from a fit that is already close.
            let shrink = if pass == 0 { 1.0 } else { 0.5 };
            let (k, angle_spread) = (k * shrink, angle_spread * shrink);
            // Stage 1: root, trunk, head.
            let trunk = singles((ROOT..SCALES).chain(TRUNK_ANGLES));
            let stage = if reach == Reach::Fresh && pass == 0 {
                Stage::Fresh
            } else if wide && pass == 0 {
                Stage::Init
            } else {
                Stage::Body
            };
            let found = self.stage(&size, &best, &trunk, angle_spread, k, stage)?;
            total += found.evaluations;
            best = found.best;
            // Stage 2: each limb.
            for (li, limb) in LIMBS.iter().enumerate() {
                let which = if reach == Reach::WideLimbs && pass == 0 {
                    Stage::WideLimb(li)
                } else {
                    Stage::Limb(li)
                };
                let free = singles(*limb);
                let found = self.stage(&size, &best, &free, angle_spread * 1.5, k, which)?;
                total += found.evaluations;
                best = found.best;
                best_cost = found.cost;
            }
        }
        if self.engine.params.motion_prior > 0.0 {
            // The stages' costs include the prior; report the fitness alone.
            best_cost = self.fitness_of(&size, &best);
            total += 1;
        }
        let mut fit = self.adopt(memory, best, best_cost, status, total);
        fit.memory.prev2 = if fit.status == TrackStatus::Tracked {
            memory.prev
        } else {
            None
        };
        Ok(fit)
    }

    /// One stage of [`Searcher::refine`]: bounds from the anatomical limits
    /// and the centre, spreads from the settings.
    pub fn stage(
        &mut self,
        size: &BodySize,
        centre: &Full,
        free: &[Vec<usize>],
        angle_spread: f64,
        k: f64,
        which: Stage,
    ) -> Result<Found, Error> {
        let engine = self.engine;
        let c = *centre;
        let lo_hi = move |i: usize| -> (f64, f64) {
            let ci = f64::from(c[i]);
            match slot(i) {
                Slot::Angle => engine.angle_bounds(i),
                Slot::Position => (ci - 0.5, ci + 0.5),
                // The wide first stage of a fresh search starts from a
                // heading its root search chose; turning the body about
                // there only trades front for back, which the fitness
                // cannot tell apart (a mirrored fit).
                Slot::Heading if matches!(which, Stage::Init | Stage::Fresh) => {
                    (ci - FRESH_TURN, ci + FRESH_TURN)
                }
                Slot::Heading => (ci - std::f64::consts::PI, ci + std::f64::consts::PI),
                Slot::Tilt | Slot::Scale => (-1.9, 1.9),
            }
        };
        let p = &engine.params;
        let spread: Vec<f64> = free
            .iter()
            .map(|g| match slot(g[0]) {
                Slot::Angle => angle_spread,
                Slot::Position => f64::from(p.translation_spread) * k,
                _ => f64::from(p.rotation_spread_deg.to_radians()) * k,
            })
            .collect();
        self.run(size, centre, free, lo_hi, Some(&spread), which)
    }

    /// The motion prior of a stage `which` that starts at `centre` with the
    /// spreads `spread`, if it has one: the root searches of the initial
    /// step and of the fresh searches (`Stage::Init`, `Stage::Fresh`) have
    /// no prediction;
    /// their later stages, searched wider, have a weaker prior.
    fn prior(&self, which: Stage, centre: &[f64], spread: Option<&[f64]>) -> Option<MotionPrior> {
        let weight = self.engine.params.motion_prior;
        match (which, spread) {
            (Stage::Body | Stage::Limb(_) | Stage::WideLimb(_), Some(s)) if weight > 0.0 => {
                Some(MotionPrior {
                    centre: centre.to_vec(),
                    inv_spread: s.iter().map(|v| 1.0 / v.max(1e-9)).collect(),
                    weight: f64::from(weight),
                })
            }
            _ => None,
        }
    }

    /// One PSO run over `free` entries of `template` within the bounds
    /// `lo_hi` of each entry, starting around the template (`spread` per
    /// free entry, else half the box).
    pub fn run(
        &mut self,
        size: &BodySize,
        template: &Full,
        free: &[Vec<usize>],
        lo_hi: impl Fn(usize) -> (f64, f64),
        spread: Option<&[f64]>,
        which: Stage,
    ) -> Result<Found, Error> {
        let (lo, hi): (Vec<f64>, Vec<f64>) = free.iter().map(|g| lo_hi(g[0])).unzip();
        let centre: Vec<f64> = free
            .iter()
            .zip(lo.iter().zip(&hi))
            .map(|(g, (&l, &h))| f64::from(template[g[0]]).clamp(l, h))
            .collect();
        let bounds = Bounds::new(lo, hi)?;
        let limb = match which {
            Stage::Limb(li) | Stage::WideLimb(li) => Some(li),
            _ => None,
        };
        let prior = self.prior(which, &centre, spread);
        let cost = self
            .engine
            .pose_cost(self.ev, size, template, free, limb, prior);
        let mut problem = PoseProblem::new(cost, bounds);
        let e = self.engine;
        let pso = match which {
            Stage::Init | Stage::WideLimb(_) => &e.init_pso,
            Stage::Fresh => &e.fresh_pso,
            Stage::Body => &e.track_pso,
            Stage::Limb(_) => &e.limb_pso,
        };
        let half_box: Vec<f64>;
        let spread = match spread {
            Some(s) => s,
            None => {
                let b = problem.bounds_ref();
                half_box = b
                    .lower()
                    .iter()
                    .zip(b.upper())
                    .map(|(l, h)| (h - l) * 0.5)
                    .collect();
                &half_box
            }
        };
        let result = pso.minimize(
            &mut problem,
            Init::Around {
                center: &centre,
                spread,
                keep_center: true,
            },
            &mut *self.rng,
        )?;
        let mut best = *template;
        for (g, &v) in free.iter().zip(&result.best_position) {
            for &i in g {
                best[i] = v as f32;
            }
        }
        Ok(Found {
            best,
            evaluations: result.evaluations,
            cost: result.best_cost as f32,
        })
    }

    /// Refits both legs from the kept fit with the left and right legs'
    /// angles exchanged, and keeps that when it costs less (see
    /// [`super::TrackerParams::leg_swap`]); a fit found by a search that
    /// started as `status`.
    pub fn leg_swap(&mut self, fit: Candidate, status: TrackStatus) -> Result<Candidate, Error> {
        let size = fit.memory.size;
        let mut best = fit.full;
        swap_legs(&mut best);
        let angle_spread = f64::from(self.engine.params.angle_spread_deg.to_radians()) * 1.5;
        let mut total = 0;
        for li in LEGS {
            let free = singles(LIMBS[li]);
            let found = self.stage(&size, &best, &free, angle_spread, 1.0, Stage::Limb(li))?;
            total += found.evaluations;
            best = found.best;
        }
        let c = self.fitness_of(&size, &best);
        total += 1;
        let evaluations = fit.evaluations + total;
        if !improves(c, fit.cost) {
            return Ok(Candidate { evaluations, ..fit });
        }
        let mut memory = fit.memory;
        if let Some(p2) = memory.prev2.as_mut() {
            swap_legs(p2);
        }
        Ok(self.adopt(&memory, best, c, status, evaluations))
    }

    /// Polishes the kept fit by a compass search (the exploratory moves of
    /// Hooke & Jeeves 1961, without their pattern moves; Kolda, Lewis &
    /// Torczon 2003): each parameter in turn is moved a step up, else down,
    /// and the move kept when the cost falls; the steps halve each round.
    /// The root, trunk and head go first (whole cost), then each limb (only
    /// its links move, so only their part of the cost is recomputed). A
    /// swarm of a few dozen particles ends near an optimum, not in it: this
    /// finishes the descent. The polished fit is one of a search that
    /// started as `status`.
    pub fn polish(&mut self, fit: Candidate, status: TrackStatus) -> Result<Candidate, Error> {
        let rounds = self.engine.params.polish_rounds;
        if rounds == 0 {
            return Ok(fit);
        }
        let size = fit.memory.size;
        let mut best = fit.full;
        let mut evaluations = fit.evaluations;
        let trunk: Vec<usize> = TRUNK_ANGLES.chain(ROOT..SCALES).collect();
        let mut step = self.engine.params.polish_step_deg.to_radians();
        for _ in 0..rounds {
            for group in 0..=LIMBS.len() {
                let (idx, limb): (&[usize], _) = match group {
                    0 => (&trunk, None),
                    g => (&LIMBS[g - 1], Some(g - 1)),
                };
                let moved = self.compass(&size, &best, idx, limb, step)?;
                best = moved.best;
                evaluations += moved.evaluations;
            }
            step *= 0.5;
        }
        let cost = self.fitness_of(&size, &best);
        if !improves(cost, fit.cost) {
            return Ok(Candidate {
                evaluations: evaluations + 1,
                ..fit
            });
        }
        Ok(self.adopt(&fit.memory, best, cost, status, evaluations + 1))
    }

    /// One round of [`Searcher::polish`] over the entries `idx` of `start`
    /// (angles step `step` radians, positions `step * POLISH_METRES_PER_RAD`
    /// metres); `limb` names the limb when only its links move. The
    /// result's cost is the last kept move's (exact: a move is kept only
    /// when its cost is below the current one, which an abandoned
    /// evaluation never is).
    fn compass(
        &self,
        size: &BodySize,
        start: &Full,
        idx: &[usize],
        limb: Option<usize>,
        step: f32,
    ) -> Result<Found, Error> {
        let free = singles(idx.iter().copied());
        let (lo, hi): (Vec<f64>, Vec<f64>) = idx
            .iter()
            .map(|&i| match slot(i) {
                Slot::Angle => self.engine.angle_bounds(i),
                _ => {
                    let c = f64::from(start[i]);
                    (c - 1.0, c + 1.0)
                }
            })
            .unzip();
        let cost = self
            .engine
            .pose_cost(self.ev, size, start, &free, limb, None);
        let mut problem = PoseProblem::new(cost, Bounds::new(lo.clone(), hi.clone())?);
        let mut x: Vec<f64> = idx.iter().map(|&i| f64::from(start[i])).collect();
        let mut c = problem.eval(&x);
        let mut evaluations = 1;
        for k in 0..x.len() {
            let h = f64::from(if slot(idx[k]) == Slot::Position {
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
        Ok(Found {
            best,
            evaluations,
            cost: c,
        })
    }
}

/// The unit direction of the body's front across the floor (`up` the
/// floor's normal) for the root of `full`, and the root's position.
pub(super) fn facing(body: &BodyModel, full: &Full) -> (Vec3, Vec3) {
    let mut root = [0.0f32; N_ROOT];
    root.copy_from_slice(&full[ROOT..SCALES]);
    let tf = body.root_transform(&root);
    let up = body.base() * Vec3::Z;
    let forward = Vec3::from(tf.matrix3 * Vec3A::X);
    let forward = (forward - up * forward.dot(up)).normalize_or_zero();
    (forward, tf.translation.into())
}
