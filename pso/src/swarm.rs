//! The optimiser's engine: buffers allocated once per run, then the
//! synchronous iteration loop of Kennedy & Eberhart 1995 in the
//! inertia-weight form of Shi & Eberhart 1998. The paper's eq. 20 is the
//! velocity update with `w = 1` and eq. 21 the position step (ERRATA 12-13:
//! the "best velocities" of eq. 20 are best positions, and eq. 21 updates the
//! whole position vector, not only the angles). Initial velocities follow
//! SPSO 2007 (half the difference to a second random point).

use rand::Rng;

use crate::kernel::{Coefficients, Kernel, Space};
use crate::params::{Topology, VelocityLimit};
use crate::stream::Stream;
use crate::{Bounds, Control, Init, IterationInfo, PsoError, PsoParams, PsoResult, Termination};

/// Resolves the velocity limit to absolute per-dimension values.
fn resolve_vmax(limit: &VelocityLimit, bounds: &Bounds) -> Result<Vec<f64>, PsoError> {
    match limit {
        VelocityLimit::Fraction(f) => Ok(bounds
            .lower()
            .iter()
            .zip(bounds.upper())
            .map(|(lo, hi)| f * (hi - lo))
            .collect()),
        VelocityLimit::PerDim(v) if v.len() == bounds.dim() => Ok(v.clone()),
        VelocityLimit::PerDim(v) => Err(PsoError::VelocityLimitLength {
            expected: bounds.dim(),
            found: v.len(),
        }),
    }
}

/// One point drawn from the initial distribution into `out`.
fn draw_initial<R: Rng + ?Sized>(init: &Init<'_>, bounds: &Bounds, rng: &mut R, out: &mut [f64]) {
    let (lower, upper) = (bounds.lower(), bounds.upper());
    match *init {
        Init::Uniform => {
            for j in 0..out.len() {
                let u: f64 = rng.random();
                out[j] = (lower[j] + u * (upper[j] - lower[j])).min(upper[j]);
            }
        }
        Init::Around { center, spread, .. } => {
            for j in 0..out.len() {
                let u: f64 = rng.random();
                let x = center[j] + spread[j] * (2.0 * u - 1.0);
                out[j] = x.clamp(lower[j], upper[j]);
            }
        }
    }
}

/// Index of the best personal best among `i-k ..= i+k` (mod `n`); ties go
/// to the lowest offset.
fn ring_best(pbest_cost: &[f64], i: usize, k: usize) -> usize {
    let n = pbest_cost.len();
    if 2 * k + 1 >= n {
        let mut best = 0;
        for j in 1..n {
            if pbest_cost[j] < pbest_cost[best] {
                best = j;
            }
        }
        return best;
    }
    let mut best = (i + n - k) % n;
    for o in 1..=2 * k {
        let j = (i + n - k + o) % n;
        if pbest_cost[j] < pbest_cost[best] {
            best = j;
        }
    }
    best
}

/// Replaces NaN by `+inf`; returns how many there were.
fn sanitize(costs: &mut [f64]) -> usize {
    let mut nans = 0;
    for c in costs.iter_mut() {
        if c.is_nan() {
            *c = f64::INFINITY;
            nans += 1;
        }
    }
    nans
}

/// Runs the swarm. `eval(positions, limits, costs)` evaluates all particles
/// (see [`Problem::cost_batch_below`](crate::Problem::cost_batch_below) for
/// the limits); it is the only part that may run in parallel, every random
/// number is drawn here.
pub(crate) fn run<R, E, O>(
    params: &PsoParams,
    bounds: &Bounds,
    init: Init<'_>,
    rng: &mut R,
    mut eval: E,
    mut observer: O,
) -> Result<PsoResult, PsoError>
where
    R: Rng + ?Sized,
    E: FnMut(&[f64], &[f64], &mut [f64]),
    O: FnMut(&IterationInfo<'_>) -> Control,
{
    init.validate(bounds)?;
    let vmax = resolve_vmax(&params.velocity_limit, bounds)?;
    let vmin: Vec<f64> = vmax.iter().map(|v| -v).collect();
    let space = Space {
        lower: bounds.lower(),
        upper: bounds.upper(),
        vmax: &vmax,
        vmin: &vmin,
    };
    let n = params.particles;
    let d = bounds.dim();
    let coeffs = Coefficients {
        w: params.inertia,
        c1: params.c1,
        c2: params.c2,
    };
    let kernel = Kernel::detect();

    // every buffer of the run, allocated once
    let mut pos = vec![0.0; n * d];
    let mut vel = vec![0.0; n * d];
    let mut costs = vec![0.0; n];
    let mut pbest_cost = vec![f64::INFINITY; n];
    let mut nbest = vec![0usize; n];
    let mut history = Vec::with_capacity(params.iterations + 1);

    // initial swarm: positions, then velocities (y - x) / 2 with y drawn from
    // the same distribution (SPSO 2007), within the limit
    for row in pos.chunks_exact_mut(d) {
        draw_initial(&init, bounds, rng, row);
    }
    if let Init::Around {
        center,
        keep_center: true,
        ..
    } = init
    {
        pos[..d].copy_from_slice(center);
    }
    for (i, row) in vel.chunks_exact_mut(d).enumerate() {
        draw_initial(&init, bounds, rng, row);
        for j in 0..d {
            let v = 0.5 * (row[j] - pos[i * d + j]);
            row[j] = v.clamp(-vmax[j], vmax[j]);
        }
    }

    eval(&pos, &pbest_cost, &mut costs);
    let mut nan_costs = sanitize(&mut costs);
    let mut pbest_pos = pos.clone();
    pbest_cost.copy_from_slice(&costs);
    let mut best = 0;
    for i in 1..n {
        if pbest_cost[i] < pbest_cost[best] {
            best = i;
        }
    }
    history.push(pbest_cost[best]);

    let finish = |pbest_pos: &[f64],
                  pbest_cost: &[f64],
                  best: usize,
                  iterations: usize,
                  termination: Termination,
                  history: Vec<f64>,
                  nan_costs: usize| PsoResult {
        best_position: pbest_pos[best * d..(best + 1) * d].to_vec(),
        best_cost: pbest_cost[best],
        evaluations: n * (iterations + 1),
        iterations,
        termination,
        history,
        nan_costs,
    };

    if params.target_cost.is_some_and(|t| pbest_cost[best] <= t) {
        return Ok(finish(
            &pbest_pos,
            &pbest_cost,
            best,
            0,
            Termination::TargetCost,
            history,
            nan_costs,
        ));
    }

    // the iteration stream, seeded from the caller's generator
    let mut stream = Stream::from_rng(rng);
    let mut stall = 0;
    for iteration in 1..=params.iterations {
        // neighbourhood bests from the previous iteration (synchronous update)
        match params.topology {
            Topology::Global => nbest.fill(best),
            Topology::Ring { k } => {
                for (i, b) in nbest.iter_mut().enumerate() {
                    *b = ring_best(&pbest_cost, i, k);
                }
            }
        }
        for i in 0..n {
            let row = i * d..(i + 1) * d;
            let g = nbest[i] * d;
            let (x, v, p) = (
                &mut pos[row.clone()],
                &mut vel[row.clone()],
                &pbest_pos[row],
            );
            let g = &pbest_pos[g..g + d];
            kernel.step(params.boundary, coeffs, x, v, p, g, &mut stream, &space);
        }

        // Each cost matters only below the particle's personal best.
        eval(&pos, &pbest_cost, &mut costs);
        nan_costs += sanitize(&mut costs);
        let previous = pbest_cost[best];
        for i in 0..n {
            if costs[i] < pbest_cost[i] {
                pbest_cost[i] = costs[i];
                pbest_pos[i * d..(i + 1) * d].copy_from_slice(&pos[i * d..(i + 1) * d]);
                if costs[i] < pbest_cost[best] {
                    best = i;
                }
            }
        }
        history.push(pbest_cost[best]);
        stall = if pbest_cost[best] < previous {
            0
        } else {
            stall + 1
        };

        let control = observer(&IterationInfo {
            iteration,
            evaluations: n * (iteration + 1),
            best_cost: pbest_cost[best],
            best_position: &pbest_pos[best * d..(best + 1) * d],
            dim: d,
            positions: &pos,
            velocities: &vel,
            costs: &costs,
            nan_costs,
        });
        let termination = if params.target_cost.is_some_and(|t| pbest_cost[best] <= t) {
            Some(Termination::TargetCost)
        } else if params.stall_iterations.is_some_and(|s| stall >= s) {
            Some(Termination::Stalled)
        } else if control == Control::Stop {
            Some(Termination::Observer)
        } else {
            None
        };
        if let Some(termination) = termination {
            return Ok(finish(
                &pbest_pos,
                &pbest_cost,
                best,
                iteration,
                termination,
                history,
                nan_costs,
            ));
        }
    }
    Ok(finish(
        &pbest_pos,
        &pbest_cost,
        best,
        params.iterations,
        Termination::Iterations,
        history,
        nan_costs,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ring_best_looks_k_each_side_and_wraps() {
        let c = [5.0, 4.0, 3.0, 9.0, 9.0, 1.0];
        assert_eq!(ring_best(&c, 0, 1), 5); // neighbours 5, 0, 1
        assert_eq!(ring_best(&c, 3, 1), 2); // 2, 3, 4
        assert_eq!(ring_best(&c, 2, 1), 2); // 1, 2, 3
        assert_eq!(ring_best(&c, 3, 3), 5); // whole swarm
    }

    #[test]
    fn sanitize_counts_nan_and_keeps_others() {
        let mut c = [1.0, f64::NAN, f64::INFINITY, f64::NAN];
        assert_eq!(sanitize(&mut c), 2);
        assert_eq!(c, [1.0, f64::INFINITY, f64::INFINITY, f64::INFINITY]);
    }
}
