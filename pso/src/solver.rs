//! The validated solver and its entry points.

use rand::Rng;

use crate::{Bounds, Control, Init, IterationInfo, Problem, PsoError, PsoParams, PsoResult};

/// A particle swarm optimiser with validated parameters, made by
/// [`PsoParams::build`]. Holds no run state: one `Pso` can run any number of
/// problems, from any number of threads.
#[derive(Debug, Clone, PartialEq)]
pub struct Pso {
    pub(crate) params: PsoParams,
}

/// The problem's dimension and bounds, checked against each other.
pub(crate) fn checked_space<P: Problem + ?Sized>(problem: &P) -> Result<Bounds, PsoError> {
    let dim = problem.dim();
    if dim == 0 {
        return Err(PsoError::ZeroDimensions);
    }
    let bounds = problem.bounds();
    if bounds.dim() != dim {
        return Err(PsoError::DimensionMismatch {
            problem: dim,
            bounds: bounds.dim(),
        });
    }
    Ok(bounds)
}

impl Pso {
    /// The parameters this solver was built from.
    #[must_use]
    pub fn params(&self) -> &PsoParams {
        &self.params
    }

    /// Minimises `problem` from `init`. Every random number comes from `rng`:
    /// it draws the initial positions and velocities, then one word that
    /// seeds the internal stream of the iteration loop, so the same seed
    /// gives a bit-identical result. The swarm is evaluated with
    /// [`Problem::cost_batch_below`] (by default [`Problem::cost_batch`])
    /// once per iteration, the personal bests as the limits
    /// (`particles * (iterations + 1)` evaluations in all).
    ///
    /// # Errors
    /// [`PsoError::ZeroDimensions`], [`PsoError::DimensionMismatch`],
    /// [`PsoError::VelocityLimitLength`], and the `Init*` variants for a bad
    /// warm start.
    pub fn minimize<P, R>(
        &self,
        problem: &mut P,
        init: Init<'_>,
        rng: &mut R,
    ) -> Result<PsoResult, PsoError>
    where
        P: Problem + ?Sized,
        R: Rng + ?Sized,
    {
        self.minimize_with_observer(problem, init, rng, |_| Control::Continue)
    }

    /// As [`Pso::minimize`], calling `observer` after every iteration
    /// (progress, plots, early stop with [`Control::Stop`]).
    ///
    /// # Errors
    /// As [`Pso::minimize`].
    pub fn minimize_with_observer<P, R, O>(
        &self,
        problem: &mut P,
        init: Init<'_>,
        rng: &mut R,
        observer: O,
    ) -> Result<PsoResult, PsoError>
    where
        P: Problem + ?Sized,
        R: Rng + ?Sized,
        O: FnMut(&IterationInfo<'_>) -> Control,
    {
        let bounds = checked_space(problem)?;
        crate::swarm::run(
            &self.params,
            &bounds,
            init,
            rng,
            |pos, limits, costs| problem.cost_batch_below(pos, limits, costs),
            observer,
        )
    }
}

#[cfg(feature = "rayon")]
impl Pso {
    /// As [`Pso::minimize`], evaluating the particles in parallel with rayon
    /// (one [`Problem::cost`] call per particle; `cost_batch` is not used).
    /// Every random number is drawn outside the parallel part, so the result
    /// is bit-identical to [`Pso::minimize`] whenever `cost_batch` agrees
    /// with `cost` (as the default does).
    ///
    /// # Errors
    /// As [`Pso::minimize`].
    pub fn minimize_parallel<P, R>(
        &self,
        problem: &P,
        init: Init<'_>,
        rng: &mut R,
    ) -> Result<PsoResult, PsoError>
    where
        P: Problem + Sync + ?Sized,
        R: Rng + ?Sized,
    {
        self.minimize_parallel_with_observer(problem, init, rng, |_| Control::Continue)
    }

    /// As [`Pso::minimize_parallel`] with an observer.
    ///
    /// # Errors
    /// As [`Pso::minimize`].
    pub fn minimize_parallel_with_observer<P, R, O>(
        &self,
        problem: &P,
        init: Init<'_>,
        rng: &mut R,
        observer: O,
    ) -> Result<PsoResult, PsoError>
    where
        P: Problem + Sync + ?Sized,
        R: Rng + ?Sized,
        O: FnMut(&IterationInfo<'_>) -> Control,
    {
        use rayon::prelude::*;
        let bounds = checked_space(problem)?;
        let dim = bounds.dim();
        crate::swarm::run(
            &self.params,
            &bounds,
            init,
            rng,
            |pos, _limits, costs| {
                pos.par_chunks_exact(dim)
                    .zip(costs.par_iter_mut())
                    .for_each(|(x, c)| *c = problem.cost(x));
            },
            observer,
        )
    }
}
