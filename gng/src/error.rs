//! The crate's error type.

/// Everything that can go wrong in this crate: one variant per broken
/// parameter rule and per kind of bad input. Nothing in the crate panics on
/// user input; it returns one of these instead.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GngError {
    /// `Gng<D>` was instantiated with `D = 0`.
    #[error("the dimension D must be at least 1")]
    ZeroDimension,
    /// `max_nodes` is below 2 (the network starts with two nodes).
    #[error("max_nodes must be at least 2, got {max_nodes}")]
    MaxNodesTooSmall {
        /// The value given.
        max_nodes: usize,
    },
    /// `max_nodes` does not fit the `u32` node indices.
    #[error("max_nodes must be at most {limit}, got {max_nodes}")]
    MaxNodesTooLarge {
        /// The value given.
        max_nodes: usize,
        /// The largest value allowed.
        limit: usize,
    },
    /// `lambda` (the insertion period) is 0.
    #[error("lambda (signals between insertions) must be at least 1")]
    ZeroLambda,
    /// `age_max` is 0: every edge would be removed as soon as it ages.
    #[error("age_max must be at least 1")]
    ZeroAgeMax,
    /// A rate that must lie in a closed interval lies outside it or is NaN.
    #[error("parameter {name} must lie in [{min}, {max}], got {value}")]
    RateOutOfRange {
        /// The parameter's field name.
        name: &'static str,
        /// The value given.
        value: f32,
        /// Smallest allowed value.
        min: f32,
        /// Largest allowed value.
        max: f32,
    },
    /// The insertion error threshold is negative or not finite.
    #[error("the insertion error threshold must be finite and >= 0, got {threshold}")]
    InvalidInsertionThreshold {
        /// The value given.
        threshold: f32,
    },
    /// The `ScaledSum` factor of a new-node rule is negative or not finite.
    #[error("the {name} ScaledSum factor must be finite and >= 0, got {factor}")]
    InvalidInheritFactor {
        /// Which rule (`new_node_error` or `new_node_utility`).
        name: &'static str,
        /// The value given.
        factor: f32,
    },
    /// The GNG-U removal constant `k` is not finite or not positive.
    #[error("the utility constant k must be finite and > 0, got {k}")]
    InvalidUtilityK {
        /// The value given.
        k: f32,
    },
    /// The utility check period `kappa` is 0.
    #[error("kappa (signals between utility checks) must be at least 1")]
    ZeroKappa,
    /// The distance weight vector has the wrong length for `D`.
    #[error("the weight vector has {found} entries, the dimension is {expected}")]
    WeightLengthMismatch {
        /// `D`.
        expected: usize,
        /// Length of the vector given.
        found: usize,
    },
    /// A distance weight is not finite, not positive, or above 1e6.
    #[error("distance weight {index} must lie in (0, 1e6], got {value}")]
    InvalidWeight {
        /// Coordinate index.
        index: usize,
        /// The value given.
        value: f32,
    },
    /// The grid density parameter is not finite or not positive.
    #[error("grid nodes_per_cell must be finite and > 0, got {value}")]
    InvalidGridDensity {
        /// The value given.
        value: f32,
    },
    /// A signal passed to `step` has a NaN or infinite coordinate.
    #[error("signal coordinate {coord} is not finite ({value})")]
    NonFiniteSignal {
        /// Coordinate index.
        coord: usize,
        /// The offending value.
        value: f32,
    },
    /// A point of a point set has a NaN or infinite coordinate.
    #[error("point {point}, coordinate {coord} is not finite ({value})")]
    NonFinitePoint {
        /// Index of the point in the set.
        point: usize,
        /// Coordinate index.
        coord: usize,
        /// The offending value.
        value: f32,
    },
    /// A point set is empty.
    #[error("the point set is empty")]
    EmptyPointSet,
    /// The operation needs at least one node, and the network has none.
    #[error("the network has no nodes yet")]
    EmptyNetwork,
    /// `Stop::Nodes(n)` asks for more nodes than `max_nodes` allows.
    #[error("cannot grow to {nodes} nodes: max_nodes is {max_nodes}")]
    StopAboveMaxNodes {
        /// The requested node count.
        nodes: usize,
        /// The configured maximum.
        max_nodes: usize,
    },
    /// `Stop::QuantisationError` has a negative or non-finite target.
    #[error("the quantisation error target must be finite and >= 0, got {target}")]
    InvalidQuantisationTarget {
        /// The value given.
        target: f32,
    },
    /// A coordinate is finite but so large that squared distances could
    /// overflow.
    #[error("coordinate {coord} (point {point:?}) is {value}, beyond the limit of +-{limit}")]
    CoordinateTooLarge {
        /// Index of the point in its set, `None` for a single signal.
        point: Option<usize>,
        /// Coordinate index.
        coord: usize,
        /// The offending value.
        value: f32,
        /// The largest magnitude allowed.
        limit: f32,
    },
}
