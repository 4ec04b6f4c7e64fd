//! The `posture` command-line tool: `posture --help` lists the commands,
//! `posture <command> --help` each command's options and their defaults.
//!
//! ```text
//! posture track <sequence-dir> --out <dir> [--seed N] [--particles N] [--iterations N] [--starts 1|2]
//! posture evaluate <sequence-dir> [--out <dir>] [--seed N] [--skip N] [--particles N] [--iterations N] [--starts 1|2]
//! posture render <file.bvh> --out <sequence-dir> [render options]
//! posture convert <frames-dir> --out <sequence-dir> --fx F [--fy F] [--cx C] [--cy C] [--depth-scale S] [--fps F]
//! posture demo [--out <dir>]
//! ```

use std::process::ExitCode;

fn main() -> ExitCode {
    // args_os: a path that is not UTF-8 is a path like any other
    posture_examples::cli::main_with(std::env::args_os())
}
