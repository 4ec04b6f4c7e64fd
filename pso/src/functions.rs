//! Standard test functions (as used in Clerc & Kennedy 2002 and the CEC
//! benchmark suites), each with its usual search box. All have their global
//! minimum 0: at the origin (Sphere, Rastrigin) or at `(1, .., 1)`
//! (Rosenbrock).

use crate::{Bounds, Problem};

/// `f(x) = sum x_j^2` on `[-100, 100]^dim`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sphere {
    /// Number of dimensions (at least 1).
    pub dim: usize,
}

/// `f(x) = sum_{j<dim-1} 100 (x_{j+1} - x_j^2)^2 + (1 - x_j)^2` on
/// `[-30, 30]^dim` (Rosenbrock 1960).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rosenbrock {
    /// Number of dimensions (at least 2 for a non-trivial function).
    pub dim: usize,
}

/// `f(x) = 10 dim + sum x_j^2 - 10 cos(2 pi x_j)` on `[-5.12, 5.12]^dim`
/// (Rastrigin 1974).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rastrigin {
    /// Number of dimensions (at least 1).
    pub dim: usize,
}

/// The box `[lo, hi]^dim`. A zero `dim` gives one dimension, so the solver's
/// own check ([`PsoError::DimensionMismatch`](crate::PsoError)) reports it.
fn cube(dim: usize, lo: f64, hi: f64) -> Bounds {
    Bounds::uniform(dim.max(1), lo, hi).expect("finite ordered constants")
}

/// Sphere cost of `x`.
#[must_use]
pub fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

/// Rosenbrock cost of `x`.
#[must_use]
pub fn rosenbrock(x: &[f64]) -> f64 {
    x.windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            100.0 * (b - a * a).powi(2) + (1.0 - a).powi(2)
        })
        .sum()
}

/// Rastrigin cost of `x`.
#[must_use]
pub fn rastrigin(x: &[f64]) -> f64 {
    let tau = std::f64::consts::TAU;
    x.iter()
        .map(|v| v * v - 10.0 * (tau * v).cos() + 10.0)
        .sum()
}

impl Problem for Sphere {
    fn dim(&self) -> usize {
        self.dim
    }
    fn bounds(&self) -> Bounds {
        cube(self.dim, -100.0, 100.0)
    }
    fn cost(&self, x: &[f64]) -> f64 {
        sphere(x)
    }
}

impl Problem for Rosenbrock {
    fn dim(&self) -> usize {
        self.dim
    }
    fn bounds(&self) -> Bounds {
        cube(self.dim, -30.0, 30.0)
    }
    fn cost(&self, x: &[f64]) -> f64 {
        rosenbrock(x)
    }
}

impl Problem for Rastrigin {
    fn dim(&self) -> usize {
        self.dim
    }
    fn bounds(&self) -> Bounds {
        cube(self.dim, -5.12, 5.12)
    }
    fn cost(&self, x: &[f64]) -> f64 {
        rastrigin(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minima_are_zero_where_documented() {
        assert_eq!(sphere(&[0.0; 5]), 0.0);
        assert_eq!(rosenbrock(&[1.0; 5]), 0.0);
        approx::assert_abs_diff_eq!(rastrigin(&[0.0; 5]), 0.0, epsilon = 1e-12);
        assert_eq!(rosenbrock(&[0.0, 0.0]), 1.0);
        approx::assert_abs_diff_eq!(rastrigin(&[0.5]), 20.25, epsilon = 1e-12);
    }
}
