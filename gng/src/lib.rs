//! Growing Neural Gas, GNG-U and GNG-U2 (work in progress).

/// Errors of the `gng` crate (placeholder until the crate lands).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GngError {}
