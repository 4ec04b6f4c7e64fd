//! The crate's error type: one variant per broken rule.

/// Everything that can be wrong with a problem, its bounds, the parameters or
/// the initial swarm. Each variant names what was wrong and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PsoError {
    /// The lower and upper bound vectors have different lengths.
    #[error("bounds have {lower} lower values but {upper} upper values")]
    BoundsLengthMismatch {
        /// Length of the lower bound vector.
        lower: usize,
        /// Length of the upper bound vector.
        upper: usize,
    },
    /// The search space has no dimensions.
    #[error("the search space has zero dimensions")]
    ZeroDimensions,
    /// A dimension's bounds are not finite or not ordered (`lower < upper`).
    #[error("bounds of dimension {dim} are invalid: lower {lower}, upper {upper} (need finite lower < upper)")]
    InvalidBounds {
        /// Index of the offending dimension.
        dim: usize,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },
    /// [`Problem::dim`](crate::Problem::dim) disagrees with the length of
    /// [`Problem::bounds`](crate::Problem::bounds).
    #[error("the problem reports {problem} dimensions but its bounds have {bounds}")]
    DimensionMismatch {
        /// What `Problem::dim` returned.
        problem: usize,
        /// The dimension of the bounds.
        bounds: usize,
    },
    /// The swarm has no particles.
    #[error("the swarm needs at least one particle")]
    ZeroParticles,
    /// The inertia weight `w` is negative or not finite.
    #[error("inertia weight must be finite and >= 0, got {value}")]
    InvalidInertia {
        /// The rejected value.
        value: f64,
    },
    /// An acceleration coefficient (`c1` or `c2`) is negative or not finite.
    #[error("acceleration coefficient {name} must be finite and >= 0, got {value}")]
    InvalidCoefficient {
        /// `"c1"` (cognitive) or `"c2"` (social).
        name: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A velocity limit is not finite and positive. `dim` is `None` for a
    /// fraction-of-range limit, the dimension's index for a per-dimension one.
    #[error("velocity limit must be finite and > 0, got {value} (dimension {dim:?})")]
    InvalidVelocityLimit {
        /// The dimension of a per-dimension limit, `None` for a fraction.
        dim: Option<usize>,
        /// The rejected value.
        value: f64,
    },
    /// A per-dimension velocity limit has the wrong length for the problem.
    #[error(
        "per-dimension velocity limit has {found} values, the problem has {expected} dimensions"
    )]
    VelocityLimitLength {
        /// The problem's dimension.
        expected: usize,
        /// The number of limits given.
        found: usize,
    },
    /// A ring topology with zero neighbours on each side.
    #[error("ring topology needs k >= 1 neighbours on each side")]
    InvalidRingSize,
    /// The target cost is NaN.
    #[error("target cost must not be NaN")]
    InvalidTargetCost,
    /// The stall criterion would stop after zero iterations.
    #[error("stall_iterations must be at least 1")]
    ZeroStallIterations,
    /// A warm-start vector (`"center"` or `"spread"`) has the wrong length.
    #[error("init {what} has {found} values, the problem has {expected} dimensions")]
    InitLength {
        /// `"center"` or `"spread"`.
        what: &'static str,
        /// The problem's dimension.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// A warm-start centre lies outside the bounds (or is not finite).
    #[error("init center[{dim}] = {value} is outside the bounds [{lower}, {upper}]")]
    InitCenterOutOfBounds {
        /// Index of the offending dimension.
        dim: usize,
        /// The centre's value there.
        value: f64,
        /// The lower bound there.
        lower: f64,
        /// The upper bound there.
        upper: f64,
    },
    /// A warm-start spread is negative or not finite.
    #[error("init spread[{dim}] must be finite and >= 0, got {value}")]
    InvalidInitSpread {
        /// Index of the offending dimension.
        dim: usize,
        /// The rejected value.
        value: f64,
    },
}
