//! The progress bar: on a terminal only, never in a pipe or with `--quiet`.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;

/// Whether a long command draws a progress bar.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Progress {
    /// A bar on standard error.
    Bar,
    /// None (`--quiet`, or standard error is not a terminal).
    Hidden,
}

impl Progress {
    /// [`Progress::Bar`] when standard error is a terminal, [`Progress::Hidden`] otherwise
    /// (a pipe, a file). `--quiet` is [`Progress::Hidden`] whatever this says.
    pub fn on_terminal() -> Self {
        if std::io::stderr().is_terminal() {
            Progress::Bar
        } else {
            Progress::Hidden
        }
    }
}

/// A bar of `len` steps labelled `what`, or a hidden one for [`Progress::Hidden`].
pub fn bar(len: u64, progress: Progress, what: &str) -> ProgressBar {
    if progress == Progress::Hidden {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(len);
    if let Ok(style) = ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({elapsed})") {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_message(what.to_string());
    pb
}
