//! What a run returns and what the observer sees.

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum Termination {
    /// The iteration budget was used up.
    Iterations,
    /// The best cost reached [`PsoParams::target_cost`](crate::PsoParams::target_cost).
    TargetCost,
    /// The best cost did not decrease for
    /// [`PsoParams::stall_iterations`](crate::PsoParams::stall_iterations).
    Stalled,
    /// The observer returned [`Control::Stop`].
    Observer,
}

/// The outcome of a run.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[non_exhaustive]
pub struct PsoResult {
    /// The best position found (inside the bounds).
    pub best_position: Vec<f64>,
    /// Its cost (`+inf` if every evaluation was `+inf` or NaN).
    pub best_cost: f64,
    /// Cost evaluations, `particles * (iterations + 1)`.
    pub evaluations: usize,
    /// Velocity updates performed (not counting the initial evaluation).
    pub iterations: usize,
    /// What ended the run.
    pub termination: Termination,
    /// The best cost after initialisation (`history[0]`) and after each
    /// iteration (`history[k]`), so `history.len() == iterations + 1`.
    /// Never increasing.
    pub history: Vec<f64>,
    /// How many evaluations returned NaN (each treated as `+inf`).
    pub nan_costs: usize,
}

/// The observer's answer after each iteration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Control {
    /// Go on.
    #[default]
    Continue,
    /// End the run now ([`Termination::Observer`]).
    Stop,
}

/// The state of the swarm after an iteration, borrowed for the observer.
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub struct IterationInfo<'a> {
    /// The iteration just completed, from 1.
    pub iteration: usize,
    /// Evaluations so far.
    pub evaluations: usize,
    /// The best cost so far.
    pub best_cost: f64,
    /// Where it was found.
    pub best_position: &'a [f64],
    /// Number of dimensions.
    pub dim: usize,
    /// Current positions, `particles x dim`, row-major.
    pub positions: &'a [f64],
    /// Current velocities, same layout.
    pub velocities: &'a [f64],
    /// The costs of the current positions (NaN already replaced by `+inf`).
    /// For a problem that abandons evaluations
    /// ([`Problem::cost_batch_below`](crate::Problem::cost_batch_below)),
    /// an abandoned particle's entry is only known to be at least its
    /// previous personal best.
    pub costs: &'a [f64],
    /// NaN costs so far.
    pub nan_costs: usize,
}
