//! The `posture` command-line tool.
//!
//! ```text
//! posture track <sequence-dir> --out <dir> [--seed N] [--particles N] [--iterations N] [--starts 1|2]
//! posture evaluate <sequence-dir> [--out <dir>] [--seed N] [--skip N] [--particles N] [--iterations N] [--starts 1|2]
//! posture render <file.bvh> --out <sequence-dir> [render options]
//! posture convert <frames-dir> --out <sequence-dir> --fx F [--fy F] [--cx C] [--cy C] [--depth-scale S]
//! posture demo [--out <dir>]
//! ```

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use posture_examples::cli::{self, Args, CliError};

fn usage() -> &'static str {
    "usage:
  posture track <sequence-dir> --out <dir> [--seed N] [--particles N] [--iterations N] [--starts 1|2]
  posture evaluate <sequence-dir> [--out <dir>] [--seed N] [--skip N] [--particles N] [--iterations N] [--starts 1|2]
  posture render <file.bvh> --out <sequence-dir> [--width W] [--height H] [--focal F]
        [--distance M] [--camera-height M] [--yaw DEG] [--pitch DEG] [--body-scale S]
        [--girth-scale S] [--noise kinect|none] [--seed N] [--step N] [--start N] [--frames N]
        [--hold N] [--blend N] [--wall M] [--no-floor] [--truth in-view|all]
  posture convert <frames-dir> --out <sequence-dir> --fx F [--fy F] [--cx C] [--cy C]
        [--depth-scale S] [--fps F]
  posture demo [--out <dir>]"
}

fn main() -> ExitCode {
    let raw: Vec<String> = std::env::args().skip(1).collect();
    if raw.is_empty() || raw.iter().any(|a| a == "-h" || a == "--help") {
        println!("{}", usage());
        return if raw.is_empty() {
            ExitCode::from(2)
        } else {
            ExitCode::SUCCESS
        };
    }
    let command = raw[0].clone();
    let result = Args::parse(&raw[1..]).and_then(|args| match command.as_str() {
        "track" => cli::track(&args),
        "evaluate" => cli::evaluate(&args),
        "render" => cli::render(&args),
        "convert" => cli::convert(&args),
        "demo" => cli::demo(&args, &default_out(&args)),
        other => Err(CliError::Usage(format!("unknown command {other:?}"))),
    });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(CliError::Usage(msg)) => {
            eprintln!("posture: {msg}\n{}", usage());
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("posture: {e}");
            ExitCode::from(1)
        }
    }
}

fn default_out(args: &Args) -> PathBuf {
    args.value("out")
        .map_or_else(|| Path::new("out").to_path_buf(), PathBuf::from)
}
