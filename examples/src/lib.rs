//! The `posture` command-line tool and the examples that reproduce the
//! paper's figures. The library part holds the subcommands and a small
//! raster drawing module so that the binary, the examples and the tests share
//! them.
//!
//! Dependencies: `plotters` draws the figures' plots (bitmap back end only, no
//! system fonts), `png` writes the raster pictures, `serde_json` the tool's
//! JSON lines.

pub mod cli;
pub mod demo;
pub mod draw;
pub mod figures;
pub mod render;
