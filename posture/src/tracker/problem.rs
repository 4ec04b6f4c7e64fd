//! The PSO problem of a search stage: the fitness (with the stage's motion
//! prior) over some entries of a full parameter vector, the rest fixed.

use glam::{Vec3, Vec3A};
use pso::{Bounds, Problem};

use super::layout::{split, Full, LIMBS};
use crate::body::{BodyModel, PartialPose, PointsBatch, N_ANGLES, N_LENGTHS, N_ROOT};
use crate::fitness::{
    cost_below, cost_partial_below, Abandon, Evidence, FitnessParams, PartialBase, Scratch,
};

/// A Gaussian prior on the change from a stage's starting point (see
/// [`super::TrackerParams::motion_prior`]).
#[derive(Debug, Clone)]
pub(super) struct MotionPrior {
    pub centre: Vec<f64>,
    pub inv_spread: Vec<f64>,
    pub weight: f64,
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

/// What a stage's cost is made of: the fitness of the template with the
/// free entries replaced, plus the prior.
pub(super) struct PoseCost<'a> {
    pub body: &'a BodyModel,
    pub ev: &'a Evidence,
    pub fitness: &'a FitnessParams,
    /// The body's height (metres).
    pub height: f32,
    /// The base lengths the scales multiply.
    pub base_lengths: [f32; N_LENGTHS],
    /// The fixed entries.
    pub template: Full,
    /// The free entries: each group takes one value.
    pub free: &'a [Vec<usize>],
    /// The fixed part of the cost when only a limb moves.
    pub partial: Option<PartialBase>,
    /// The motion prior, when the stage has one.
    pub prior: Option<MotionPrior>,
}

impl PoseCost<'_> {
    /// The full parameter vector of the free entries `x`.
    fn full(&self, x: &[f64]) -> Full {
        let mut full = self.template;
        for (group, &v) in self.free.iter().zip(x) {
            for &i in group {
                full[i] = v as f32;
            }
        }
        full
    }

    /// The cost of `x` whose fitted points are `points`: exact when below
    /// `limit`, otherwise possibly a lower bound that is at least `limit`.
    fn score(&self, points: &[Vec3], x: &[f64], limit: f32, scratch: &mut Scratch) -> f32 {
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
                scratch,
                base,
                stop,
            ),
            None => cost_below(
                self.fitness,
                self.body,
                self.height,
                points,
                self.ev,
                scratch,
                stop,
            ),
        }
    }

    /// The fitted points of `x` into `points` (`fk` a buffer).
    fn points(&self, x: &[f64], fk: &mut Vec<Vec3A>, points: &mut [Vec3]) {
        let (q, root, lengths) = split(&self.full(x), &self.base_lengths);
        self.body.points(&q, &lengths, &root, fk, points);
    }
}

/// How [`PoseProblem`]'s batched evaluation computes the fitted points.
#[derive(Debug, Clone)]
pub(super) enum LimbFk {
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
    pub fn of(free: &[Vec<usize>]) -> Self {
        let limb = LIMBS
            .iter()
            .position(|limb| !free.is_empty() && free.iter().flatten().all(|i| limb.contains(i)));
        limb.map_or(LimbFk::Whole, LimbFk::Limb)
    }
}

/// Buffers of [`PoseProblem`]'s evaluations: the fitness's scratch, one
/// pose's fitted points, and a swarm's poses and their fitted points.
#[derive(Debug, Clone, Default)]
struct Buffers {
    scratch: Scratch,
    fk: Vec<Vec3A>,
    points: Vec<Vec3>,
    angles: Vec<[f32; N_ANGLES]>,
    lengths: Vec<[f32; N_LENGTHS]>,
    roots: Vec<[f32; N_ROOT]>,
    batch_fk: PointsBatch,
    batch_points: Vec<Vec3>,
}

/// A PSO problem over some entries of a full parameter vector.
pub(super) struct PoseProblem<'a> {
    cost: PoseCost<'a>,
    bounds: Bounds,
    limb_fk: LimbFk,
    buf: Buffers,
}

impl<'a> PoseProblem<'a> {
    /// The problem of `cost` within `bounds`, its buffers empty.
    pub fn new(cost: PoseCost<'a>, bounds: Bounds) -> Self {
        let buf = Buffers {
            points: vec![Vec3::ZERO; cost.body.point_count()],
            ..Buffers::default()
        };
        PoseProblem {
            limb_fk: LimbFk::of(cost.free),
            cost,
            bounds,
            buf,
        }
    }

    /// The box of the free entries.
    pub fn bounds_ref(&self) -> &Bounds {
        &self.bounds
    }

    /// The cost of `x` (with the motion prior).
    pub fn eval(&mut self, x: &[f64]) -> f32 {
        self.eval_below(x, f32::INFINITY)
    }

    /// The cost of `x` (with the motion prior), exact when below `limit`;
    /// otherwise possibly a lower bound that is at least `limit` (see
    /// [`Problem::cost_batch_below`]).
    pub fn eval_below(&mut self, x: &[f64], limit: f32) -> f32 {
        let b = &mut self.buf;
        self.cost.points(x, &mut b.fk, &mut b.points);
        self.cost.score(&b.points, x, limit, &mut b.scratch)
    }

    /// Prepares the template of a limb stage (see [`LimbFk`]) once.
    fn prepare_limb(&mut self) {
        if let LimbFk::Limb(li) = self.limb_fk {
            let (q, root, lengths) = split(&self.cost.template, &self.cost.base_lengths);
            self.limb_fk = match self.cost.body.partial_pose(&LIMBS[li], &q, &lengths, &root) {
                Ok(p) => LimbFk::Ready(Box::new(p)),
                Err(_) => LimbFk::Whole,
            };
        }
    }

    /// The whole swarm's fitted points at once (the batched FK) into the
    /// batch buffers.
    fn batch_points(&mut self, positions: &[f64]) {
        let d = self.cost.free.len();
        let (c, b) = (&self.cost, &mut self.buf);
        b.angles.clear();
        b.lengths.clear();
        b.roots.clear();
        if let LimbFk::Ready(partial) = &self.limb_fk {
            // Only the limb's angles differ from the template: only its
            // frames are computed, bit for bit as the whole FK would.
            for x in positions.chunks_exact(d) {
                let (q, _, _) = split(&c.full(x), &c.base_lengths);
                b.angles.push(q);
            }
            c.body
                .points_batch_partial(partial, &b.angles, &mut b.batch_fk, &mut b.batch_points);
        } else {
            for x in positions.chunks_exact(d) {
                let (q, root, lengths) = split(&c.full(x), &c.base_lengths);
                b.angles.push(q);
                b.lengths.push(lengths);
                b.roots.push(root);
            }
            c.body.points_batch(
                &b.angles,
                &b.lengths,
                &b.roots,
                &mut b.batch_fk,
                &mut b.batch_points,
            );
        }
    }
}

impl Problem for PoseProblem<'_> {
    fn dim(&self) -> usize {
        self.cost.free.len()
    }

    fn bounds(&self) -> Bounds {
        self.bounds.clone()
    }

    fn cost(&self, x: &[f64]) -> f64 {
        // Buffers of its own: `cost` does not take the problem mutably.
        let mut fk = Vec::new();
        let mut points = vec![Vec3::ZERO; self.cost.body.point_count()];
        self.cost.points(x, &mut fk, &mut points);
        let cost = self
            .cost
            .score(&points, x, f32::INFINITY, &mut Scratch::default());
        f64::from(cost)
    }

    fn cost_batch_below(&mut self, positions: &[f64], limits: &[f64], costs: &mut [f64]) {
        let d = self.cost.free.len();
        self.prepare_limb();
        self.batch_points(positions);
        let per = self.cost.body.point_count();
        let (c, b) = (&self.cost, &mut self.buf);
        for (i, ((x, cost), &limit)) in positions
            .chunks_exact(d)
            .zip(costs.iter_mut())
            .zip(limits)
            .enumerate()
        {
            let points = &b.batch_points[i * per..(i + 1) * per];
            // The limits are personal bests, costs of this problem: f32
            // values (or infinite), so the conversion is exact.
            *cost = f64::from(c.score(points, x, limit as f32, &mut b.scratch));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::layout::{singles, ROOT, SCALES, TRUNK_ANGLES};
    use super::*;

    #[test]
    fn only_a_stage_over_one_limbs_angles_takes_the_limb_fk() {
        for (li, limb) in LIMBS.iter().enumerate() {
            assert!(matches!(LimbFk::of(&singles(*limb)), LimbFk::Limb(l) if l == li));
            // part of a limb too
            assert!(matches!(LimbFk::of(&singles(limb[..2].to_vec())), LimbFk::Limb(l) if l == li));
        }
        let whole = |idx: &[usize]| matches!(LimbFk::of(&singles(idx.to_vec())), LimbFk::Whole);
        // two limbs, a limb with the root or a length scale, the trunk
        // stage, nothing free
        assert!(whole(&[LIMBS[0][0], LIMBS[1][0]]));
        assert!(whole(&[LIMBS[2][0], ROOT]));
        assert!(whole(&[LIMBS[3][1], SCALES]));
        let trunk: Vec<usize> = (ROOT..SCALES).chain(TRUNK_ANGLES).collect();
        assert!(whole(&trunk));
        assert!(whole(&[]));
    }
}
