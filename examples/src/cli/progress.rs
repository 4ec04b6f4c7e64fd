//! The progress bar of `track` and `evaluate` (indicatif): frames done,
//! rate and time left on a terminal; nothing at all when stderr is not a
//! terminal (a log file gets no carriage-return updates) or with `--quiet`.

use std::io::IsTerminal;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// A progress bar over the frames of a run.
#[derive(Debug)]
pub struct Progress {
    bar: Option<ProgressBar>,
}

impl Progress {
    /// A bar for `total` frames on stderr, or a silent one when `quiet`,
    /// when stderr is not a terminal, or for fewer than 20 frames.
    #[must_use]
    pub fn new(total: usize, quiet: bool) -> Self {
        if quiet || total < 20 || !std::io::stderr().is_terminal() {
            return Progress { bar: None };
        }
        let bar = ProgressBar::with_draw_target(
            Some(total as u64),
            ProgressDrawTarget::stderr_with_hz(4),
        );
        // The template is a constant known to be valid; fall back to the
        // default style rather than fail a run over a bar.
        if let Ok(style) = ProgressStyle::with_template(
            "[{bar:24}] {pos}/{len} frames  {per_sec:.1}  {elapsed} elapsed, {eta} left",
        ) {
            bar.set_style(style.progress_chars("#> "));
        }
        bar.enable_steady_tick(Duration::from_millis(500));
        Progress { bar: Some(bar) }
    }

    /// `done` frames of the total are finished.
    pub fn set(&self, done: usize) {
        if let Some(b) = &self.bar {
            b.set_position(done as u64);
        }
    }

    /// Prints a line above the bar (or on stderr when there is none).
    pub fn warn(&self, msg: &str) {
        match &self.bar {
            Some(b) => b.suspend(|| eprintln!("{msg}")),
            None => eprintln!("{msg}"),
        }
    }

    /// Removes the bar (leaving the final count on screen).
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish();
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let Some(b) = &self.bar {
            if !b.is_finished() {
                b.abandon();
            }
        }
    }
}
