//! Progress of long key selections: a bar on stderr, drawn only when stderr
//! is a terminal (indicatif's own test, as the video bars use it), so that a
//! pipe, a log or CI (`CI=true`) sees nothing there; the stage's one line
//! goes to stdout from the caller once it is done.

use indicatif::{ProgressBar, ProgressStyle};

/// A bar for `stage` over `cases` cases: the stage, cases done, the rate and
/// the time left.
pub fn stage_bar(stage: &str, cases: usize) -> ProgressBar {
    let bar = ProgressBar::new(cases as u64);
    bar.set_style(
        ProgressStyle::with_template("{prefix:>24} [{bar:40}] {pos}/{len} {msg} {eta} left")
            .expect("the template is valid")
            .progress_chars("=> "),
    );
    bar.set_prefix(stage.to_string());
    bar
}
