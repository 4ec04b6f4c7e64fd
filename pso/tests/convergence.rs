//! Convergence at a fixed budget (40 particles x 1,000 iterations) on 30-D
//! test functions, over several seeds, with the default parameters
//! (Clerc & Kennedy 2002). A uniformly random point scores about 3e5 on
//! Sphere, 1e7 on Rosenbrock and 500 on Rastrigin.

use pso::functions::{Rastrigin, Rosenbrock, Sphere};
use pso::{Init, Problem, PsoParams};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

const SEEDS: u64 = 5;

fn bests<P: Problem>(mut problem: P) -> Vec<f64> {
    let pso = PsoParams::default()
        .particles(40)
        .iterations(1000)
        .build()
        .unwrap();
    (0..SEEDS)
        .map(|seed| {
            let mut rng = Pcg64Mcg::seed_from_u64(seed);
            let r = pso.minimize(&mut problem, Init::Uniform, &mut rng).unwrap();
            assert!(problem.bounds().contains(&r.best_position));
            assert_eq!(r.best_cost, problem.cost(&r.best_position));
            r.best_cost
        })
        .collect()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn sphere_30d_converges_to_the_origin() {
    let b = bests(Sphere { dim: 30 });
    assert!(b.iter().all(|&c| c < 1e-8), "{b:?}");
}

#[test]
fn rosenbrock_30d_reaches_the_valley() {
    let b = bests(Rosenbrock { dim: 30 });
    assert!(mean(&b) < 100.0, "{b:?}");
    assert!(b.iter().all(|&c| c < 200.0), "{b:?}");
}

#[test]
fn rastrigin_30d_beats_random_search_by_far() {
    let b = bests(Rastrigin { dim: 30 });
    assert!(mean(&b) < 100.0, "{b:?}");
    assert!(b.iter().all(|&c| c < 150.0), "{b:?}");
}

#[test]
fn paper_eq20_without_inertia_is_far_worse_on_sphere() {
    // ERRATA 12: the literal eq. 20 (w = 1) does not converge; the default does
    let run = |params: PsoParams| {
        let pso = params.particles(40).iterations(300).build().unwrap();
        let mut rng = Pcg64Mcg::seed_from_u64(3);
        pso.minimize(&mut Sphere { dim: 30 }, Init::Uniform, &mut rng)
            .unwrap()
            .best_cost
    };
    let literal = run(PsoParams::paper_eq20());
    let default = run(PsoParams::default());
    assert!(
        default * 1e3 < literal,
        "default {default}, eq. 20 {literal}"
    );
}
