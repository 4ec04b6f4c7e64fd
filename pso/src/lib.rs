//! A reproducible, bounded particle swarm optimiser.
//!
//! Particle swarm optimisation (Kennedy & Eberhart 1995) in the inertia-weight
//! form of Shi & Eberhart 1998, with the constriction defaults of Clerc &
//! Kennedy 2002 (`w = 0.7298`, `c1 = c2 = 1.49618`), a per-dimension velocity
//! limit (default half the range) and box bounds (clamp with the velocity
//! component zeroed, or reflect). This is section 3.4 of the posture paper
//! (eqs. 20-21); its literal eq. 20 (no inertia, ERRATA 12) is the opt-in
//! preset [`PsoParams::paper_eq20`].
//!
//! ("ERRATA n" is item n of the workspace's `docs/errata.md`.)
//!
//! - **Problem apart from solver**: implement [`Problem`] (dimension, bounds,
//!   cost; optionally [`Problem::cost_batch`] to evaluate the whole swarm in
//!   one call, and [`Problem::cost_batch_below`] to stop evaluating a
//!   particle once its cost reaches its personal best) or wrap a closure in
//!   [`FnProblem`].
//! - **Validated once**: [`PsoParams`] is a builder; [`PsoParams::build`]
//!   checks every rule into a [`Pso`] (one [`PsoError`] variant per rule).
//! - **Reproducible**: the RNG is passed in; it draws the initial swarm and
//!   seeds the solver's internal iteration stream (four lock-step
//!   xoshiro256++ generators, which the update kernel runs in vector
//!   registers; the kernel is also compiled for AVX2 and picked at run time
//!   on CPUs that have it, with bit-identical results). The same seed
//!   gives bit-identical results, with or without the `rayon` feature's
//!   `Pso::minimize_parallel`, which draws every random number outside the
//!   parallel evaluation.
//! - **Warm start**: [`Init::Around`] starts the swarm around a known
//!   position, optionally keeping one particle exactly at it.
//! - **Termination** by iterations, a target cost, a stall count, or the
//!   observer ([`Pso::minimize_with_observer`]); [`PsoResult`] says which.
//! - **No allocation inside the iteration loop**: every buffer is allocated
//!   once per run.
//! - **NaN costs** count as `+inf`, are counted in [`PsoResult::nan_costs`]
//!   and never become a best.
//!
//! ```
//! use pso::{functions::Rosenbrock, Init, PsoParams, Termination};
//! use rand::SeedableRng;
//!
//! let pso = PsoParams::clerc_kennedy_2002()
//!     .particles(30)
//!     .iterations(2000)
//!     .target_cost(1e-6)
//!     .build()?;
//! let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
//! let result = pso.minimize(&mut Rosenbrock { dim: 2 }, Init::Uniform, &mut rng)?;
//! assert_eq!(result.termination, Termination::TargetCost);
//! assert!(result.best_cost <= 1e-6);
//! assert!((result.best_position[0] - 1.0).abs() < 1e-2);
//! assert_eq!(result.history.len(), result.iterations + 1);
//! assert_eq!(result.evaluations, 30 * (result.iterations + 1));
//!
//! // the same seed, the same run
//! let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
//! let again = pso.minimize(&mut Rosenbrock { dim: 2 }, Init::Uniform, &mut rng)?;
//! assert_eq!(again, result);
//! # Ok::<(), pso::PsoError>(())
//! ```
//!
//! The crate's only `unsafe` is the call into that AVX2 build, made after
//! the CPU reported the feature (`src/kernel.rs`).
//!
//! Dependencies: `rand` (the `Rng` trait the caller's generator implements),
//! `thiserror` (the error enum), optional `rayon` (parallel evaluation) and
//! `serde` (serialising parameters and results).

mod bounds;
mod error;
pub mod functions;
mod init;
mod kernel;
mod params;
mod problem;
#[cfg(test)]
mod reference;
mod result;
mod solver;
mod stream;
mod swarm;

pub use bounds::Bounds;
pub use error::PsoError;
pub use init::Init;
pub use params::{Boundary, PsoParams, Topology, VelocityLimit};
pub use problem::{FnProblem, Problem};
pub use result::{Control, IterationInfo, PsoResult, Termination};
pub use solver::Pso;

/// The README's example, run as a doctest (so the README cannot go stale).
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
