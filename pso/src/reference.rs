//! A plain reference implementation of the swarm, written to be read against
//! the equations (Kennedy & Eberhart 1995; Shi & Eberhart 1998; the paper's
//! eqs. 20-21): one particle struct, branches instead of selects, the global
//! best recomputed by a full scan. It draws the same random numbers in the
//! same order as `swarm::run`, so the fast path must match it bit for bit.

use rand::Rng;

use crate::params::{Boundary, Topology, VelocityLimit};
use crate::stream::{unit_high, unit_low, Stream, LANES};
use crate::{Bounds, Init, PsoParams};

struct Particle {
    x: Vec<f64>,
    v: Vec<f64>,
    best_x: Vec<f64>,
    best_cost: f64,
}

fn initial_point<R: Rng + ?Sized>(init: &Init<'_>, bounds: &Bounds, rng: &mut R) -> Vec<f64> {
    (0..bounds.dim())
        .map(|j| {
            let (lo, hi) = (bounds.lower()[j], bounds.upper()[j]);
            let u: f64 = rng.random();
            match *init {
                Init::Uniform => (lo + u * (hi - lo)).min(hi),
                Init::Around { center, spread, .. } => {
                    (center[j] + spread[j] * (2.0 * u - 1.0)).clamp(lo, hi)
                }
            }
        })
        .collect()
}

fn cost_of(f: &dyn Fn(&[f64]) -> f64, x: &[f64]) -> f64 {
    let c = f(x);
    if c.is_nan() {
        f64::INFINITY
    } else {
        c
    }
}

/// Best cost history and best position of a reference run.
pub(crate) fn run<R: Rng + ?Sized>(
    params: &PsoParams,
    bounds: &Bounds,
    init: Init<'_>,
    rng: &mut R,
    f: &dyn Fn(&[f64]) -> f64,
) -> (Vec<f64>, Vec<f64>) {
    let (n, d) = (params.particles, bounds.dim());
    let (lower, upper) = (bounds.lower(), bounds.upper());
    let vmax: Vec<f64> = match &params.velocity_limit {
        VelocityLimit::Fraction(fr) => (0..d).map(|j| fr * (upper[j] - lower[j])).collect(),
        VelocityLimit::PerDim(v) => v.clone(),
    };
    let mut xs: Vec<Vec<f64>> = (0..n).map(|_| initial_point(&init, bounds, rng)).collect();
    if let Init::Around {
        center,
        keep_center: true,
        ..
    } = init
    {
        xs[0] = center.to_vec();
    }
    let mut swarm: Vec<Particle> = xs
        .into_iter()
        .map(|x| {
            let y = initial_point(&init, bounds, rng);
            let v = (0..d)
                .map(|j| (0.5 * (y[j] - x[j])).clamp(-vmax[j], vmax[j]))
                .collect();
            let c = cost_of(f, &x);
            Particle {
                best_x: x.clone(),
                x,
                v,
                best_cost: c,
            }
        })
        .collect();
    let mut best = 0;
    for i in 0..n {
        if swarm[i].best_cost < swarm[best].best_cost {
            best = i;
        }
    }
    let mut history = vec![swarm[best].best_cost];
    let mut stream = Stream::from_rng(rng);
    for _ in 0..params.iterations {
        // each particle's informant, from the bests before this iteration
        let informants: Vec<usize> = (0..n)
            .map(|i| match params.topology {
                Topology::Global => best,
                Topology::Ring { k } => {
                    let neighbours: Vec<usize> = if 2 * k + 1 >= n {
                        (0..n).collect()
                    } else {
                        (0..=2 * k).map(|o| (i + n - k + o) % n).collect()
                    };
                    let mut b = neighbours[0];
                    for &j in &neighbours {
                        if swarm[j].best_cost < swarm[b].best_cost {
                            b = j;
                        }
                    }
                    b
                }
            })
            .collect();
        let social: Vec<Vec<f64>> = informants
            .iter()
            .map(|&g| swarm[g].best_x.clone())
            .collect();
        for (p, g) in swarm.iter_mut().zip(&social) {
            // one stream step per group of LANES dimensions
            let mut words = [0u64; LANES];
            for j in 0..d {
                if j % LANES == 0 {
                    words = stream.next();
                }
                let u = words[j % LANES];
                let (r1, r2) = (unit_low(u), unit_high(u));
                // eq. 20 with inertia
                let mut v = params.inertia * p.v[j]
                    + params.c1 * r1 * (p.best_x[j] - p.x[j])
                    + params.c2 * r2 * (g[j] - p.x[j]);
                v = v.clamp(-vmax[j], vmax[j]);
                // eq. 21
                let mut x = p.x[j] + v;
                let (lo, hi) = (lower[j], upper[j]);
                match params.boundary {
                    Boundary::Clamp => {
                        if x < lo {
                            x = lo;
                            v = 0.0;
                        } else if x > hi {
                            x = hi;
                            v = 0.0;
                        }
                    }
                    Boundary::Reflect => {
                        if x < lo {
                            x = 2.0 * lo - x;
                            v = -v;
                        } else if x > hi {
                            x = 2.0 * hi - x;
                            v = -v;
                        }
                        x = x.clamp(lo, hi);
                    }
                }
                p.x[j] = x;
                p.v[j] = v;
            }
        }
        for p in &mut swarm {
            let c = cost_of(f, &p.x);
            if c < p.best_cost {
                p.best_cost = c;
                p.best_x = p.x.clone();
            }
        }
        for i in 0..n {
            if swarm[i].best_cost < swarm[best].best_cost {
                best = i;
            }
        }
        history.push(swarm[best].best_cost);
    }
    (history, swarm[best].best_x.clone())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::functions::{rastrigin, rosenbrock, sphere};
    use crate::{Control, FnProblem};
    use rand::SeedableRng;
    use rand_pcg::Pcg64Mcg;

    fn compare(params: PsoParams, bounds: Bounds, init: Init<'_>, f: fn(&[f64]) -> f64) {
        let seed = 17;
        let (history, best_x) = run(
            &params,
            &bounds,
            init,
            &mut Pcg64Mcg::seed_from_u64(seed),
            &f,
        );
        let pso = params.build().unwrap();
        let fast = pso
            .minimize_with_observer(
                &mut FnProblem::new(bounds, f),
                init,
                &mut Pcg64Mcg::seed_from_u64(seed),
                |_| Control::Continue,
            )
            .unwrap();
        assert_eq!(fast.history, history);
        assert_eq!(fast.best_position, best_x);
    }

    #[test]
    fn fast_path_matches_the_reference_bit_for_bit() {
        let b = Bounds::new(vec![-5.0, -1.0, 0.0, -3.0], vec![5.0, 2.0, 0.5, 3.0]).unwrap();
        let base = || PsoParams::default().particles(9).iterations(60);
        compare(base(), b.clone(), Init::Uniform, rosenbrock);
        compare(
            base().topology(Topology::Ring { k: 1 }),
            b.clone(),
            Init::Uniform,
            rastrigin,
        );
        compare(
            base().topology(Topology::Ring { k: 4 }),
            b.clone(),
            Init::Uniform,
            sphere,
        );
        // steps longer than the range: reflection then clamp
        compare(
            base().boundary(Boundary::Reflect).velocity_limit(1.7),
            b.clone(),
            Init::Uniform,
            rastrigin,
        );
        compare(
            PsoParams::paper_eq20().particles(5).iterations(40),
            b.clone(),
            Init::Uniform,
            sphere,
        );
        compare(
            base().velocity_limit(vec![0.3, 0.1, 0.01, 1.0]),
            b.clone(),
            Init::Around {
                center: &[4.9, 0.0, 0.25, -2.9],
                spread: &[0.5, 0.2, 0.0, 1.0],
                keep_center: true,
            },
            rosenbrock,
        );
        // NaN on part of the space
        compare(base(), b, Init::Uniform, |x| {
            if x[0] > 1.0 {
                f64::NAN
            } else {
                sphere(x)
            }
        });
    }
}
