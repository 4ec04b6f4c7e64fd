//! Invariants over random problems and parameters: positions never leave the
//! bounds, velocities never exceed the limit, the best cost never increases,
//! the reported best is a point inside the box with that cost.

use proptest::prelude::*;
use pso::functions::{rastrigin, rosenbrock, sphere};
use pso::{Boundary, Bounds, Control, FnProblem, Init, PsoParams, Topology};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

/// A box of 1..=6 dimensions with random centres and widths.
fn bounds() -> impl Strategy<Value = Bounds> {
    prop::collection::vec((-50.0..50.0f64, 0.01..40.0f64), 1..=6).prop_map(|dims| {
        let lower: Vec<f64> = dims.iter().map(|(c, w)| c - w).collect();
        let upper: Vec<f64> = dims.iter().map(|(c, w)| c + w).collect();
        Bounds::new(lower, upper).unwrap()
    })
}

/// Any valid parameter set (including the divergent `w > 1`) with its
/// velocity-limit fraction.
fn params() -> impl Strategy<Value = (PsoParams, f64)> {
    (
        1..12usize,
        0.0..1.3f64,
        0.0..3.0f64,
        0.0..3.0f64,
        0.01..1.5f64,
        any::<bool>(),
        0..3usize,
    )
        .prop_map(|(n, w, c1, c2, vfrac, reflect, ring)| {
            let params = PsoParams::default()
                .particles(n)
                .iterations(30)
                .inertia(w)
                .c1(c1)
                .c2(c2)
                .velocity_limit(vfrac)
                .boundary(if reflect {
                    Boundary::Reflect
                } else {
                    Boundary::Clamp
                })
                .topology(if ring == 0 {
                    Topology::Global
                } else {
                    Topology::Ring { k: ring }
                });
            (params, vfrac)
        })
}

/// One of the test functions, or one that is NaN on part of the space.
fn cost() -> impl Strategy<Value = fn(&[f64]) -> f64> {
    prop_oneof![
        Just(sphere as fn(&[f64]) -> f64),
        Just(rosenbrock as fn(&[f64]) -> f64),
        Just(rastrigin as fn(&[f64]) -> f64),
        Just((|x: &[f64]| if x[0] > 0.0 { f64::NAN } else { sphere(x) }) as fn(&[f64]) -> f64),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn swarm_invariants_hold(
        b in bounds(),
        (params, fraction) in params(),
        f in cost(),
        seed in any::<u64>(),
        warm in any::<bool>(),
    ) {
        let dim = b.dim();
        let (lower, upper) = (b.lower().to_vec(), b.upper().to_vec());
        let center: Vec<f64> = lower.iter().zip(&upper).map(|(l, u)| 0.5 * (l + u)).collect();
        let spread: Vec<f64> = lower.iter().zip(&upper).map(|(l, u)| 0.3 * (u - l)).collect();
        let init = if warm {
            Init::Around { center: &center, spread: &spread, keep_center: true }
        } else {
            Init::Uniform
        };
        let pso = params.build().unwrap();
        let mut problem = FnProblem::new(b.clone(), f);
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        let mut last_best = f64::INFINITY;
        let mut violations = Vec::new();
        let r = pso
            .minimize_with_observer(&mut problem, init, &mut rng, |info| {
                for (i, (x, v)) in info
                    .positions
                    .chunks_exact(dim)
                    .zip(info.velocities.chunks_exact(dim))
                    .enumerate()
                {
                    for j in 0..dim {
                        let vmax = fraction * (upper[j] - lower[j]);
                        if !(lower[j] <= x[j] && x[j] <= upper[j]) {
                            violations.push(format!("particle {i} x[{j}] = {}", x[j]));
                        }
                        if v[j].abs() > vmax {
                            violations.push(format!("particle {i} v[{j}] = {} > {vmax}", v[j]));
                        }
                    }
                }
                if info.best_cost > last_best {
                    violations.push(format!("best rose to {} from {last_best}", info.best_cost));
                }
                last_best = info.best_cost;
                Control::Continue
            })
            .unwrap();
        prop_assert!(violations.is_empty(), "{:?}", violations);
        prop_assert!(r.history.windows(2).all(|w| w[1] <= w[0]));
        prop_assert!(b.contains(&r.best_position));
        prop_assert!(!r.best_cost.is_nan());
        let recomputed = f(&r.best_position);
        if r.best_cost.is_finite() {
            prop_assert_eq!(recomputed, r.best_cost);
        }
        if warm {
            // particle 0 started at the centre: never worse than it
            let c = f(&center);
            if !c.is_nan() {
                prop_assert!(r.best_cost <= c);
            }
        }
    }
}
