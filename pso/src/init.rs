//! How the swarm starts: uniformly over the box, or around a known position
//! (warm start, e.g. the previous frame's solution).

use crate::{Bounds, PsoError};

/// The initial positions of the swarm.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub enum Init<'a> {
    /// Each coordinate uniform over its bounds.
    #[default]
    Uniform,
    /// `center + U(-spread, spread)` per coordinate, clamped to the bounds.
    /// With `keep_center`, particle 0 sits exactly at `center`.
    Around {
        /// The position to search around (inside the bounds).
        center: &'a [f64],
        /// Half-width of the initial box per dimension (finite, `>= 0`).
        spread: &'a [f64],
        /// Put particle 0 exactly at `center`, so the result is never worse
        /// than the warm start.
        keep_center: bool,
    },
}

impl Init<'_> {
    /// Checks lengths and values against the bounds.
    pub(crate) fn validate(&self, bounds: &Bounds) -> Result<(), PsoError> {
        let Init::Around { center, spread, .. } = *self else {
            return Ok(());
        };
        let dim = bounds.dim();
        for (what, v) in [("center", center), ("spread", spread)] {
            if v.len() != dim {
                return Err(PsoError::InitLength {
                    what,
                    expected: dim,
                    found: v.len(),
                });
            }
        }
        for (j, (&c, (&lower, &upper))) in center
            .iter()
            .zip(bounds.lower().iter().zip(bounds.upper()))
            .enumerate()
        {
            // NaN fails both comparisons.
            if !(lower <= c && c <= upper) {
                return Err(PsoError::InitCenterOutOfBounds {
                    dim: j,
                    value: c,
                    lower,
                    upper,
                });
            }
        }
        if let Some((j, &value)) = spread
            .iter()
            .enumerate()
            .find(|(_, s)| !s.is_finite() || **s < 0.0)
        {
            return Err(PsoError::InvalidInitSpread { dim: j, value });
        }
        Ok(())
    }
}
