//! Per-dimension box bounds of the search space.

use crate::PsoError;

/// A box `lower[j] <= x[j] <= upper[j]`, validated: finite values,
/// `lower[j] < upper[j]` in every dimension, at least one dimension.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Bounds {
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl Bounds {
    /// Checks and builds the box.
    ///
    /// # Errors
    /// [`PsoError::BoundsLengthMismatch`] if the vectors differ in length,
    /// [`PsoError::ZeroDimensions`] if they are empty, and
    /// [`PsoError::InvalidBounds`] naming the first dimension whose bounds are
    /// not finite or not `lower < upper`.
    pub fn new(lower: Vec<f64>, upper: Vec<f64>) -> Result<Self, PsoError> {
        if lower.len() != upper.len() {
            return Err(PsoError::BoundsLengthMismatch {
                lower: lower.len(),
                upper: upper.len(),
            });
        }
        if lower.is_empty() {
            return Err(PsoError::ZeroDimensions);
        }
        for (dim, (&lo, &hi)) in lower.iter().zip(&upper).enumerate() {
            // `!(lo < hi)` also rejects NaN.
            if !lo.is_finite() || !hi.is_finite() || lo >= hi {
                return Err(PsoError::InvalidBounds {
                    dim,
                    lower: lo,
                    upper: hi,
                });
            }
        }
        Ok(Self { lower, upper })
    }

    /// The same interval `[lower, upper]` in each of `dim` dimensions.
    ///
    /// # Errors
    /// As [`Bounds::new`].
    pub fn uniform(dim: usize, lower: f64, upper: f64) -> Result<Self, PsoError> {
        Self::new(vec![lower; dim], vec![upper; dim])
    }

    /// Number of dimensions.
    #[must_use]
    pub fn dim(&self) -> usize {
        self.lower.len()
    }

    /// Lower bounds, one per dimension.
    #[must_use]
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }

    /// Upper bounds, one per dimension.
    #[must_use]
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }

    /// Whether `x` has the right length and lies inside the box (inclusive).
    #[must_use]
    pub fn contains(&self, x: &[f64]) -> bool {
        x.len() == self.dim()
            && x.iter()
                .zip(self.lower.iter().zip(&self.upper))
                .all(|(&v, (&lo, &hi))| lo <= v && v <= hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_a_valid_box() {
        let b = Bounds::new(vec![-1.0, 0.0], vec![1.0, 2.0]).unwrap();
        assert_eq!(b.dim(), 2);
        assert_eq!(b.lower(), &[-1.0, 0.0]);
        assert_eq!(b.upper(), &[1.0, 2.0]);
        assert!(b.contains(&[0.0, 2.0]));
        assert!(!b.contains(&[0.0, 2.5]));
        assert!(!b.contains(&[0.0]));
    }

    #[test]
    fn rejects_length_mismatch() {
        assert_eq!(
            Bounds::new(vec![0.0], vec![1.0, 2.0]),
            Err(PsoError::BoundsLengthMismatch { lower: 1, upper: 2 })
        );
    }

    #[test]
    fn rejects_empty() {
        assert_eq!(Bounds::new(vec![], vec![]), Err(PsoError::ZeroDimensions));
        assert_eq!(Bounds::uniform(0, 0.0, 1.0), Err(PsoError::ZeroDimensions));
    }

    #[test]
    fn rejects_unordered_or_non_finite_naming_the_dimension() {
        let err = Bounds::new(vec![0.0, 1.0], vec![1.0, 1.0]).unwrap_err();
        assert!(matches!(err, PsoError::InvalidBounds { dim: 1, .. }));
        let err = Bounds::new(vec![0.0, 3.0], vec![1.0, 2.0]).unwrap_err();
        assert!(matches!(err, PsoError::InvalidBounds { dim: 1, .. }));
        let err = Bounds::new(vec![f64::NAN], vec![1.0]).unwrap_err();
        assert!(matches!(err, PsoError::InvalidBounds { dim: 0, .. }));
        let err = Bounds::new(vec![0.0], vec![f64::INFINITY]).unwrap_err();
        assert!(matches!(err, PsoError::InvalidBounds { dim: 0, .. }));
    }
}
