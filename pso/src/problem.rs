//! What the solver minimises: the [`Problem`] trait and a closure adapter.

use crate::Bounds;

/// A cost to minimise over a box.
///
/// The solver calls [`Problem::bounds`] once per run and
/// [`Problem::cost_batch`] once per iteration with the whole swarm, so an
/// implementation can evaluate all particles together (structure of arrays,
/// SIMD, its own threads). The default `cost_batch` loops over
/// [`Problem::cost`].
///
/// A cost may be `+inf` (infeasible). A NaN cost is treated as `+inf` and
/// counted in [`PsoResult::nan_costs`](crate::PsoResult::nan_costs); it never
/// becomes a best.
pub trait Problem {
    /// Number of dimensions of a position.
    fn dim(&self) -> usize;

    /// The search box; called once per run. Its dimension must equal
    /// [`Problem::dim`].
    fn bounds(&self) -> Bounds;

    /// The cost of one position (`x.len() == self.dim()`).
    fn cost(&self, x: &[f64]) -> f64;

    /// The costs of the whole swarm at once: `positions` is
    /// `particles x dim`, row-major, and `costs` has one entry per particle.
    /// The default loops over [`Problem::cost`].
    fn cost_batch(&mut self, positions: &[f64], costs: &mut [f64]) {
        let dim = self.dim();
        for (x, c) in positions.chunks_exact(dim).zip(costs.iter_mut()) {
            *c = self.cost(x);
        }
    }

    /// As [`Problem::cost_batch`], for a solver that only needs particle
    /// `i`'s cost exactly when it is below `limits[i]` (the particle's
    /// personal best; `+inf` in the first iteration). Where the cost is at
    /// least `limits[i]`, an implementation may stop evaluating and write
    /// any value that is at least `limits[i]`: the solver compares the cost
    /// with the personal best strictly (`cost < best`) and uses it for
    /// nothing else, so the run is bit-identical. This is early abandoning,
    /// as in nearest-neighbour search over sums of non-negative terms
    /// (Rakthanmanon et al., *Searching and mining trillions of time series
    /// subsequences under dynamic time warping*, KDD 2012): a cost summed
    /// from non-negative terms can stop once the partial sum reaches the
    /// limit. [`IterationInfo::costs`](crate::IterationInfo::costs) then
    /// holds those values for the abandoned particles, and a NaN the
    /// evaluation would have reached is not counted.
    ///
    /// The default ignores the limits and calls [`Problem::cost_batch`].
    fn cost_batch_below(&mut self, positions: &[f64], limits: &[f64], costs: &mut [f64]) {
        let _ = limits;
        self.cost_batch(positions, costs);
    }
}

impl<P: Problem + ?Sized> Problem for &mut P {
    fn dim(&self) -> usize {
        (**self).dim()
    }
    fn bounds(&self) -> Bounds {
        (**self).bounds()
    }
    fn cost(&self, x: &[f64]) -> f64 {
        (**self).cost(x)
    }
    fn cost_batch(&mut self, positions: &[f64], costs: &mut [f64]) {
        (**self).cost_batch(positions, costs);
    }
    fn cost_batch_below(&mut self, positions: &[f64], limits: &[f64], costs: &mut [f64]) {
        (**self).cost_batch_below(positions, limits, costs);
    }
}

/// A [`Problem`] made of bounds and a closure `Fn(&[f64]) -> f64`.
///
/// ```
/// use pso::{Bounds, FnProblem, Problem};
/// let p = FnProblem::new(Bounds::uniform(2, -1.0, 1.0)?, |x: &[f64]| x[0] + x[1]);
/// assert_eq!(p.dim(), 2);
/// assert_eq!(p.cost(&[0.25, 0.5]), 0.75);
/// # Ok::<(), pso::PsoError>(())
/// ```
#[derive(Debug, Clone)]
pub struct FnProblem<F> {
    bounds: Bounds,
    f: F,
}

impl<F: Fn(&[f64]) -> f64> FnProblem<F> {
    /// Wraps `f` over `bounds`.
    #[must_use]
    pub fn new(bounds: Bounds, f: F) -> Self {
        Self { bounds, f }
    }
}

impl<F: Fn(&[f64]) -> f64> Problem for FnProblem<F> {
    fn dim(&self) -> usize {
        self.bounds.dim()
    }
    fn bounds(&self) -> Bounds {
        self.bounds.clone()
    }
    fn cost(&self, x: &[f64]) -> f64 {
        (self.f)(x)
    }
}
