//! Every run-time error variant (the parameter ones are unit tests of
//! `params.rs`, the bounds ones of `bounds.rs`).

use pso::{Bounds, FnProblem, Init, Problem, PsoError, PsoParams};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

fn square() -> FnProblem<fn(&[f64]) -> f64> {
    FnProblem::new(
        Bounds::new(vec![-1.0, 0.0], vec![1.0, 4.0]).unwrap(),
        pso::functions::sphere,
    )
}

fn run(init: Init<'_>) -> Result<pso::PsoResult, PsoError> {
    let pso = PsoParams::default().iterations(3).build().unwrap();
    pso.minimize(&mut square(), init, &mut Pcg64Mcg::seed_from_u64(0))
}

/// A problem whose `dim` and `bounds` disagree.
struct Liar(usize);

impl Problem for Liar {
    fn dim(&self) -> usize {
        self.0
    }
    fn bounds(&self) -> Bounds {
        Bounds::uniform(2, 0.0, 1.0).unwrap()
    }
    fn cost(&self, _: &[f64]) -> f64 {
        0.0
    }
}

#[test]
fn problem_dimension_zero_or_disagreeing_with_its_bounds() {
    let pso = PsoParams::default().build().unwrap();
    let mut rng = Pcg64Mcg::seed_from_u64(0);
    assert_eq!(
        pso.minimize(&mut Liar(0), Init::Uniform, &mut rng),
        Err(PsoError::ZeroDimensions)
    );
    assert_eq!(
        pso.minimize(&mut Liar(3), Init::Uniform, &mut rng),
        Err(PsoError::DimensionMismatch {
            problem: 3,
            bounds: 2
        })
    );
}

#[test]
fn per_dimension_velocity_limit_of_the_wrong_length() {
    let pso = PsoParams::default()
        .velocity_limit(vec![0.1, 0.2, 0.3])
        .build()
        .unwrap();
    let r = pso.minimize(
        &mut square(),
        Init::Uniform,
        &mut Pcg64Mcg::seed_from_u64(0),
    );
    assert_eq!(
        r,
        Err(PsoError::VelocityLimitLength {
            expected: 2,
            found: 3
        })
    );
}

#[test]
fn warm_start_vectors_of_the_wrong_length() {
    let r = run(Init::Around {
        center: &[0.0],
        spread: &[0.1, 0.1],
        keep_center: false,
    });
    assert_eq!(
        r,
        Err(PsoError::InitLength {
            what: "center",
            expected: 2,
            found: 1
        })
    );
    let r = run(Init::Around {
        center: &[0.0, 1.0],
        spread: &[0.1, 0.1, 0.1],
        keep_center: false,
    });
    assert_eq!(
        r,
        Err(PsoError::InitLength {
            what: "spread",
            expected: 2,
            found: 3
        })
    );
}

#[test]
fn warm_start_centre_outside_the_bounds_names_the_dimension() {
    let r = run(Init::Around {
        center: &[0.0, 5.0],
        spread: &[0.1, 0.1],
        keep_center: true,
    });
    assert_eq!(
        r,
        Err(PsoError::InitCenterOutOfBounds {
            dim: 1,
            value: 5.0,
            lower: 0.0,
            upper: 4.0
        })
    );
    let r = run(Init::Around {
        center: &[f64::NAN, 1.0],
        spread: &[0.1, 0.1],
        keep_center: true,
    });
    assert!(matches!(
        r,
        Err(PsoError::InitCenterOutOfBounds { dim: 0, .. })
    ));
}

#[test]
fn warm_start_spread_negative_or_not_finite() {
    for bad in [-0.5, f64::NAN, f64::INFINITY] {
        let r = run(Init::Around {
            center: &[0.0, 1.0],
            spread: &[0.1, bad],
            keep_center: false,
        });
        assert!(
            matches!(r, Err(PsoError::InvalidInitSpread { dim: 1, .. })),
            "{r:?}"
        );
    }
}

#[test]
fn errors_say_what_was_wrong() {
    let e = Bounds::new(vec![0.0, 2.0], vec![1.0, 1.0]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "bounds of dimension 1 are invalid: lower 2, upper 1 (need finite lower < upper)"
    );
}
