//! The subcommands of the `posture` tool, kept in the library so that the
//! examples and tests can call them. The command line is parsed by `clap`
//! (derive): [`Cli`] is the whole tool, one struct per subcommand.
//!
//! Exit codes (the convention of most Unix tools): 0 success, 1 a failure
//! (an unreadable input, an unwritable output), 2 a usage error (a bad
//! option or value, an `--out` that is refused), 130 interrupted by Ctrl-C
//! or SIGTERM after writing the frames done so far.

use std::ffi::OsString;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Args, Parser, Subcommand};
use posture::run::RunParams;
use posture::TrackerParams;

mod batch;
mod convert;
mod outdir;
mod outputs;
mod overlay;
mod progress;
mod sink;
mod smooth;
mod track;

pub use convert::{convert, ConvertArgs};
pub use outdir::{check_out_dir, FrameRecord, OutputFiles, OUTPUT_FILES, OVERLAY_DIR};
pub use outputs::{
    FrameStatus, OutputOpts, RunInfo, FRAMES_HEADER, LENGTH_NAMES, TRACKED_JOINTS_HEADER,
};
pub use overlay::overlay;
pub use progress::Progress;
pub use smooth::{JointSmoother, OneEuroParams, SmoothError};
pub use track::{
    condition_json, evaluate, evaluation_json, track, track_with_progress, EvaluateArgs, TrackArgs,
};

pub use crate::render::RenderArgs;

/// The text after every command's help: exit codes and the `--out` policy.
const AFTER_HELP: &str = "\
Outputs: an --out folder is checked before any work: it must not be a file, \
must be writable, and must be neither the input sequence, nor inside it, nor \
a folder holding a sequence. An --out that already holds the outputs of an \
earlier run (joints.csv, labels.csv, events.csv, frames.csv, run.json, \
motion.bvh, overlay/) is refused unless --force is \
given; with --force the new files are written under temporary names and \
replace the old ones (all of them, also those this run does not write) \
only once all of them are complete, so a failed or interrupted run never \
leaves files of two runs side by side. With several sequences, each one's \
outputs go into DIR/<sequence folder name>/.

Exit codes: 0 success, 1 failure (unreadable input, unwritable output), \
2 usage error or refused --out, 130 interrupted (Ctrl-C or SIGTERM; the \
frames done so far are written).";

/// Unsupervised human posture recognition from depth cameras: a GNG-U2
/// graph per frame, a 15-joint skeleton fitted by particle swarm
/// optimisation, posture labels and fall events.
#[derive(Debug, Parser)]
#[command(name = "posture", version, propagate_version = true, after_help = AFTER_HELP)]
pub struct Cli {
    /// Print nothing on stderr but errors and warnings (no progress bar).
    #[arg(short, long, global = true)]
    pub quiet: bool,
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Track sequence folders: joints.csv (with each joint's confidence),
    /// labels.csv, events.csv, frames.csv (time, status, cost) and run.json
    /// (floor, link lengths) in --out, and one JSON line on stdout per
    /// sequence.
    #[command(after_help = AFTER_HELP)]
    Track(TrackArgs),
    /// Track a sequence folder and score it against its joints.csv and
    /// labels.csv: MPJPE, PCK@10cm, per-joint error, label accuracy, falls.
    #[command(after_help = AFTER_HELP)]
    Evaluate(EvaluateArgs),
    /// Render a synthetic depth sequence (with ground truth) from a BVH clip.
    Render(RenderArgs),
    /// Turn a folder of raw 16-bit PNG depth frames named with a trailing
    /// number (e.g. fall-01-cam0-d-002.png) into a sequence folder.
    Convert(ConvertArgs),
    /// Render the bundled CMU walk, track it, print the evaluation and draw
    /// a few frames (demo.png).
    Demo(DemoArgs),
}

/// Options of the tracker shared by `track` and `evaluate`.
#[derive(Debug, Clone, Args)]
pub struct RunOpts {
    /// Seed of the tracker (the GNG uses seed + 1); the same seed gives
    /// bit-identical outputs.
    #[arg(long, default_value_t = TrackerParams::default().seed)]
    pub seed: u64,
    /// Particles of the swarm per frame.
    #[arg(long, default_value_t = TrackerParams::default().particles,
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=4096))]
    pub particles: usize,
    /// Swarm iterations per frame.
    #[arg(long, default_value_t = TrackerParams::default().iterations,
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=4096))]
    pub iterations: usize,
    /// Starting points of each frame's search: 1 (the velocity prediction)
    /// or 2 (also the previous pose).
    #[arg(long, default_value_t = TrackerParams::default().prediction_starts,
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=2))]
    pub starts: usize,
}

impl Default for RunOpts {
    fn default() -> Self {
        let t = TrackerParams::default();
        RunOpts {
            seed: t.seed,
            particles: t.particles,
            iterations: t.iterations,
            starts: t.prediction_starts,
        }
    }
}

/// Options of `posture demo`.
#[derive(Debug, Clone, Args)]
pub struct DemoArgs {
    /// Folder for the rendered sequence (demo-sequence/) and demo.png; a
    /// second run replaces them.
    #[arg(long, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
    /// Seed of the rendering noise and of the tracker.
    #[arg(long, default_value_t = 0x5eed)]
    pub seed: u64,
}

/// What can go wrong in the tool.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad command line, or an `--out` that is refused.
    #[error("{0}")]
    Usage(String),
    /// The library failed.
    #[error(transparent)]
    Posture(#[from] posture::Error),
    /// The synthetic depth camera failed.
    #[error(transparent)]
    Synth(#[from] posture_synth::Error),
    /// Some sequences of a batch failed (each has its line on stdout).
    #[error("{0}")]
    Batch(String),
    /// Writing output failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
}

impl CliError {
    /// An [`CliError::Io`] for a path.
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        CliError::Io {
            path: path.into(),
            source,
        }
    }
}

/// How a command ended when it did not fail.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Everything was done.
    Complete,
    /// Stopped by Ctrl-C or SIGTERM; what was done is written.
    Interrupted,
}

/// Exit code of a run stopped by a signal (128 + SIGINT).
pub const EXIT_INTERRUPTED: u8 = 130;

/// The run settings from the common options.
pub fn run_params(opts: &RunOpts) -> Result<RunParams, CliError> {
    let mut r = RunParams::default();
    let p = &mut r.pipeline;
    p.tracker.seed = opts.seed;
    p.seed = opts.seed.wrapping_add(1);
    p.tracker.particles = opts.particles;
    p.tracker.iterations = opts.iterations;
    p.tracker.prediction_starts = opts.starts;
    if !(1..=2).contains(&p.tracker.prediction_starts) {
        return Err(CliError::Usage(format!(
            "--starts must be 1 (the velocity prediction) or 2 (also the previous pose; the default), got {}",
            p.tracker.prediction_starts
        )));
    }
    Ok(r)
}

/// Set by the Ctrl-C / SIGTERM handler: the run stops before its next frame.
static STOP: AtomicBool = AtomicBool::new(false);

/// Whether Ctrl-C or SIGTERM was received.
#[must_use]
pub fn interrupted() -> bool {
    STOP.load(Ordering::Relaxed)
}

/// Asks a run in progress to stop before its next frame and write what it
/// has done, as Ctrl-C does (for tests and embedding programs).
pub fn request_stop() {
    STOP.store(true, Ordering::Relaxed);
}

/// Installs the Ctrl-C / SIGTERM handler: the first signal stops the run
/// after the frame in progress (the outputs are then written whole); a
/// second one ends the process at once. Installing twice is harmless.
fn install_signal_handler() {
    let _ = ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::Relaxed) {
            std::process::exit(i32::from(EXIT_INTERRUPTED));
        }
    });
}

/// Runs a parsed command line.
pub fn run(cli: &Cli) -> Result<Outcome, CliError> {
    let quiet = cli.quiet;
    match &cli.command {
        Command::Track(a) => track(a, quiet),
        Command::Evaluate(a) => evaluate(a, quiet),
        Command::Render(a) => crate::render::render_command(a).map(|()| Outcome::Complete),
        Command::Convert(a) => convert(a).map(|()| Outcome::Complete),
        Command::Demo(a) => crate::demo::run(&a.out, a.seed).map(|()| Outcome::Complete),
    }
}

/// The whole tool: parses `args` (the program name first; any bytes, also
/// not UTF-8), runs the command, prints errors and returns the exit code.
pub fn main_with<I, T>(args: I) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            // help and version go to stdout with status 0, errors to stderr with 2
            let _ = e.print();
            return ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(2));
        }
    };
    install_signal_handler();
    match run(&cli) {
        Ok(Outcome::Complete) => ExitCode::SUCCESS,
        Ok(Outcome::Interrupted) => ExitCode::from(EXIT_INTERRUPTED),
        Err(CliError::Usage(msg)) => {
            eprintln!("posture: {msg}\n(run `posture --help` or `posture <command> --help`)");
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("posture: {e}");
            ExitCode::from(1)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    fn parse(list: &[&str]) -> Result<Cli, clap::Error> {
        Cli::try_parse_from(std::iter::once("posture").chain(list.iter().copied()))
    }

    #[test]
    fn the_command_line_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn starts_sets_the_tracker_and_rejects_other_counts() {
        let Command::Track(a) = parse(&["track", "seq", "--out", "o", "--starts", "1"])
            .unwrap()
            .command
        else {
            panic!("not track");
        };
        let r = run_params(&a.run).unwrap();
        assert_eq!(r.pipeline.tracker.prediction_starts, 1);
        let r = run_params(&RunOpts::default()).unwrap();
        assert_eq!(r.pipeline.tracker.prediction_starts, 2);
        for bad in ["0", "3", "two"] {
            let e = parse(&["track", "seq", "--out", "o", "--starts", bad]).unwrap_err();
            assert!(e.to_string().contains("starts"), "--starts {bad}: {e}");
        }
    }

    #[test]
    fn defaults_of_the_parser_are_the_library_defaults() {
        let Command::Evaluate(a) = parse(&["evaluate", "seq"]).unwrap().command else {
            panic!("not evaluate");
        };
        let d = RunOpts::default();
        assert_eq!(
            (a.run.seed, a.run.particles, a.run.iterations, a.run.starts),
            (d.seed, d.particles, d.iterations, d.starts)
        );
    }

    #[test]
    fn equals_form_short_quiet_and_quiet_after_the_command_parse() {
        let c = parse(&["-q", "track", "seq", "--out=dir"]).unwrap();
        assert!(c.quiet);
        let Command::Track(a) = c.command else {
            panic!("not track")
        };
        assert_eq!(a.out, PathBuf::from("dir"));
        assert_eq!(a.sequences, vec![PathBuf::from("seq")]);
        assert!(parse(&["track", "seq", "--out", "o", "-q"]).unwrap().quiet);
        // -q is never a second sequence folder
        assert!(parse(&["track", "seq", "-q", "--out", "o"]).is_ok());
    }
}
