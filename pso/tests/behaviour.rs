//! Termination, warm start, NaN costs, the batch path, determinism and value
//! stability.

use pso::functions::{Rastrigin, Rosenbrock, Sphere};
use pso::{Bounds, Control, FnProblem, Init, Problem, PsoParams, PsoResult, Termination, Topology};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

fn rng(seed: u64) -> Pcg64Mcg {
    Pcg64Mcg::seed_from_u64(seed)
}

fn bits(r: &PsoResult) -> Vec<u64> {
    r.history
        .iter()
        .chain(&r.best_position)
        .map(|v| v.to_bits())
        .collect()
}

#[test]
fn the_budget_ends_the_run_by_default() {
    let pso = PsoParams::default()
        .particles(7)
        .iterations(25)
        .build()
        .unwrap();
    let r = pso
        .minimize(&mut Sphere { dim: 3 }, Init::Uniform, &mut rng(1))
        .unwrap();
    assert_eq!(r.termination, Termination::Iterations);
    assert_eq!(r.iterations, 25);
    assert_eq!(r.evaluations, 7 * 26);
    assert_eq!(r.history.len(), 26);
    assert_eq!(*r.history.last().unwrap(), r.best_cost);
    assert!(r.history.windows(2).all(|w| w[1] <= w[0]));
    assert_eq!(r.nan_costs, 0);
}

#[test]
fn zero_iterations_evaluates_the_initial_swarm_only() {
    let pso = PsoParams::default()
        .particles(5)
        .iterations(0)
        .build()
        .unwrap();
    let r = pso
        .minimize(&mut Sphere { dim: 2 }, Init::Uniform, &mut rng(1))
        .unwrap();
    assert_eq!((r.iterations, r.evaluations, r.history.len()), (0, 5, 1));
}

#[test]
fn a_target_cost_stops_early() {
    let pso = PsoParams::default()
        .iterations(10_000)
        .target_cost(1e-3)
        .build()
        .unwrap();
    let r = pso
        .minimize(&mut Sphere { dim: 5 }, Init::Uniform, &mut rng(2))
        .unwrap();
    assert_eq!(r.termination, Termination::TargetCost);
    assert!(r.best_cost <= 1e-3);
    assert!(r.iterations < 10_000);
    // the previous iteration had not reached it
    assert!(r.history[r.history.len() - 2] > 1e-3);
}

#[test]
fn a_target_met_by_the_initial_swarm_stops_at_iteration_zero() {
    let pso = PsoParams::default().target_cost(1e9).build().unwrap();
    let r = pso
        .minimize(&mut Sphere { dim: 2 }, Init::Uniform, &mut rng(2))
        .unwrap();
    assert_eq!((r.termination, r.iterations), (Termination::TargetCost, 0));
}

#[test]
fn a_flat_cost_stalls_after_n_iterations() {
    let mut flat = FnProblem::new(Bounds::uniform(3, -1.0, 1.0).unwrap(), |_: &[f64]| 1.0);
    let pso = PsoParams::default()
        .iterations(1000)
        .stall_iterations(12)
        .build()
        .unwrap();
    let r = pso.minimize(&mut flat, Init::Uniform, &mut rng(3)).unwrap();
    assert_eq!(r.termination, Termination::Stalled);
    assert_eq!(r.iterations, 12);
}

#[test]
fn the_observer_sees_every_iteration_and_can_stop() {
    let pso = PsoParams::default()
        .particles(4)
        .iterations(100)
        .build()
        .unwrap();
    let mut seen = Vec::new();
    let r = pso
        .minimize_with_observer(&mut Sphere { dim: 2 }, Init::Uniform, &mut rng(4), |info| {
            assert_eq!(info.positions.len(), 4 * 2);
            assert_eq!(info.velocities.len(), 4 * 2);
            assert_eq!(info.costs.len(), 4);
            assert_eq!(info.evaluations, 4 * (info.iteration + 1));
            seen.push((info.iteration, info.best_cost));
            if info.iteration == 9 {
                Control::Stop
            } else {
                Control::Continue
            }
        })
        .unwrap();
    assert_eq!(r.termination, Termination::Observer);
    assert_eq!(r.iterations, 9);
    assert_eq!(seen.len(), 9);
    assert!(seen.iter().enumerate().all(|(k, s)| s.0 == k + 1));
    assert_eq!(seen.last().unwrap().1, r.best_cost);
}

/// Records every batch it is asked to evaluate.
struct Recorder {
    bounds: Bounds,
    batches: Vec<Vec<f64>>,
}

impl Problem for Recorder {
    fn dim(&self) -> usize {
        self.bounds.dim()
    }
    fn bounds(&self) -> Bounds {
        self.bounds.clone()
    }
    fn cost(&self, x: &[f64]) -> f64 {
        pso::functions::sphere(x)
    }
    fn cost_batch(&mut self, positions: &[f64], costs: &mut [f64]) {
        self.batches.push(positions.to_vec());
        for (x, c) in positions.chunks_exact(self.dim()).zip(costs) {
            *c = self.cost(x);
        }
    }
}

#[test]
fn the_solver_evaluates_the_whole_swarm_in_one_batch_per_iteration() {
    let mut p = Recorder {
        bounds: Bounds::uniform(3, -1.0, 1.0).unwrap(),
        batches: Vec::new(),
    };
    let pso = PsoParams::default()
        .particles(6)
        .iterations(4)
        .build()
        .unwrap();
    pso.minimize(&mut p, Init::Uniform, &mut rng(5)).unwrap();
    assert_eq!(p.batches.len(), 5);
    assert!(p.batches.iter().all(|b| b.len() == 6 * 3));
}

/// The sphere summed term by term and abandoned once the partial sum
/// reaches the limit (the early abandoning that `cost_batch_below` allows:
/// the terms are non-negative, so a partial sum is a lower bound); records
/// the limits it was given and how many evaluations it abandoned.
struct Abandoning {
    dim: usize,
    limits: Vec<Vec<f64>>,
    abandoned: usize,
}

impl Problem for Abandoning {
    fn dim(&self) -> usize {
        self.dim
    }
    fn bounds(&self) -> Bounds {
        Sphere { dim: self.dim }.bounds()
    }
    fn cost(&self, x: &[f64]) -> f64 {
        pso::functions::sphere(x)
    }
    fn cost_batch_below(&mut self, positions: &[f64], limits: &[f64], costs: &mut [f64]) {
        self.limits.push(limits.to_vec());
        for ((x, c), &limit) in positions.chunks_exact(self.dim).zip(costs).zip(limits) {
            let mut sum = 0.0;
            for (k, v) in x.iter().enumerate() {
                sum += v * v;
                if sum >= limit && k + 1 < x.len() {
                    self.abandoned += 1;
                    break;
                }
            }
            *c = sum;
        }
    }
}

#[test]
fn abandoning_evaluations_at_the_personal_best_changes_nothing() {
    let pso = PsoParams::default()
        .particles(10)
        .iterations(40)
        .build()
        .unwrap();
    let mut abandoning = Abandoning {
        dim: 6,
        limits: Vec::new(),
        abandoned: 0,
    };
    let pruned = pso
        .minimize(&mut abandoning, Init::Uniform, &mut rng(9))
        .unwrap();
    let exact = pso
        .minimize(&mut Sphere { dim: 6 }, Init::Uniform, &mut rng(9))
        .unwrap();
    assert_eq!(bits(&pruned), bits(&exact));
    assert_eq!(pruned.best_cost.to_bits(), exact.best_cost.to_bits());
    // The first batch has no personal bests; later ones have.
    assert!(abandoning.limits[0].iter().all(|l| l.is_infinite()));
    assert!(abandoning.limits[1..]
        .iter()
        .flatten()
        .all(|l| l.is_finite()));
    assert!(
        abandoning.abandoned > 10 * 40 / 4,
        "{}",
        abandoning.abandoned
    );
}

#[test]
fn warm_start_stays_around_the_centre_and_keeps_it() {
    let center = [0.5, -0.95, 0.0];
    let spread = [0.1, 0.1, 0.0];
    let mut p = Recorder {
        bounds: Bounds::uniform(3, -1.0, 1.0).unwrap(),
        batches: Vec::new(),
    };
    let pso = PsoParams::default()
        .particles(20)
        .iterations(0)
        .build()
        .unwrap();
    let init = Init::Around {
        center: &center,
        spread: &spread,
        keep_center: true,
    };
    let r = pso.minimize(&mut p, init, &mut rng(6)).unwrap();
    let first = &p.batches[0];
    assert_eq!(&first[..3], &center);
    for x in first.chunks_exact(3) {
        approx::assert_abs_diff_eq!(x[0], 0.5, epsilon = 0.1);
        // clamped at the lower bound -1
        assert!((-1.0..=-0.85).contains(&x[1]));
        assert_eq!(x[2], 0.0);
    }
    assert!(first.chunks_exact(3).any(|x| x[0] != 0.5));
    // never worse than the warm start
    assert!(r.best_cost <= pso::functions::sphere(&center));
}

#[test]
fn nan_costs_count_as_worst_and_never_become_the_best() {
    // NaN on the left half; the minimum on the right is at x = 0.5
    let mut p = FnProblem::new(Bounds::uniform(2, -1.0, 1.0).unwrap(), |x: &[f64]| {
        if x[0] < 0.0 {
            f64::NAN
        } else {
            (x[0] - 0.5).powi(2) + x[1] * x[1]
        }
    });
    let pso = PsoParams::default()
        .particles(10)
        .iterations(50)
        .build()
        .unwrap();
    let mut nan_seen = 0;
    let r = pso
        .minimize_with_observer(&mut p, Init::Uniform, &mut rng(7), |info| {
            assert!(info.costs.iter().all(|c| !c.is_nan()));
            nan_seen = info.nan_costs;
            Control::Continue
        })
        .unwrap();
    assert!(r.nan_costs > 0);
    assert!(r.nan_costs >= nan_seen);
    assert!(r.best_cost.is_finite());
    assert!(r.best_position[0] >= 0.0);
    assert!(r.history.iter().all(|h| !h.is_nan()));
}

#[test]
fn an_all_nan_cost_gives_an_infinite_best_not_nan() {
    let mut p = FnProblem::new(Bounds::uniform(2, -1.0, 1.0).unwrap(), |_: &[f64]| f64::NAN);
    let pso = PsoParams::default()
        .particles(3)
        .iterations(5)
        .build()
        .unwrap();
    let r = pso.minimize(&mut p, Init::Uniform, &mut rng(8)).unwrap();
    assert_eq!(r.best_cost, f64::INFINITY);
    assert_eq!(r.nan_costs, r.evaluations);
    assert!(p.bounds().contains(&r.best_position));
}

#[test]
fn the_same_seed_gives_bit_identical_runs_and_another_seed_does_not() {
    let pso = PsoParams::default()
        .iterations(200)
        .topology(Topology::Ring { k: 2 })
        .build()
        .unwrap();
    let a = pso
        .minimize(&mut Rastrigin { dim: 8 }, Init::Uniform, &mut rng(9))
        .unwrap();
    let b = pso
        .minimize(&mut Rastrigin { dim: 8 }, Init::Uniform, &mut rng(9))
        .unwrap();
    let c = pso
        .minimize(&mut Rastrigin { dim: 8 }, Init::Uniform, &mut rng(10))
        .unwrap();
    assert_eq!(bits(&a), bits(&b));
    assert_ne!(bits(&a), bits(&c));
}

#[test]
fn value_stability_pinned_best_cost() {
    // Pins the whole chain (rand_pcg stream, initialisation, xoshiro256++ lanes,
    // update order): a change here changes every seeded result downstream.
    // Rosenbrock uses only + - *, so the value is the same on every IEEE
    // platform (no libm call).
    let pso = PsoParams::default()
        .particles(10)
        .iterations(20)
        .build()
        .unwrap();
    let r = pso
        .minimize(&mut Rosenbrock { dim: 4 }, Init::Uniform, &mut rng(42))
        .unwrap();
    assert_eq!(
        r.best_cost.to_bits(),
        PINNED_ROSENBROCK4_BITS,
        "{}",
        r.best_cost
    );
}

/// `best_cost` of [`value_stability_pinned_best_cost`], recorded from the
/// implementation when the stream was fixed.
const PINNED_ROSENBROCK4_BITS: u64 = 4_665_542_412_074_981_688; // 8022.104679083735

#[cfg(feature = "rayon")]
#[test]
fn parallel_evaluation_is_bit_identical_to_serial() {
    for topology in [Topology::Global, Topology::Ring { k: 1 }] {
        let pso = PsoParams::default()
            .particles(16)
            .iterations(100)
            .topology(topology)
            .build()
            .unwrap();
        let serial = pso
            .minimize(&mut Rastrigin { dim: 6 }, Init::Uniform, &mut rng(11))
            .unwrap();
        let parallel = pso
            .minimize_parallel(&Rastrigin { dim: 6 }, Init::Uniform, &mut rng(11))
            .unwrap();
        assert_eq!(bits(&serial), bits(&parallel));
        assert_eq!(serial, parallel);
    }
}
