//! Particle swarm optimisation (work in progress).

/// Errors of the `pso` crate (placeholder until the crate lands).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PsoError {}
