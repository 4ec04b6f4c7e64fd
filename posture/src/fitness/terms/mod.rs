//! The terms of the fitness, one file each.

pub(crate) mod collision;
pub(crate) mod coverage;
pub(crate) mod literal;
pub(crate) mod node;
pub(crate) mod stance;
