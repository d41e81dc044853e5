//! One module per command; each has `Args` (clap) and `run`.

pub mod info;
pub mod interpolate;
pub mod plot;
pub mod render;
pub mod report;

use std::io::Write;

/// Prints to stdout like `println!`, but a closed pipe (`| head`) ends the
/// output quietly instead of panicking.
macro_rules! say {
    ($($arg:tt)*) => {
        $crate::cli::write_line(format_args!($($arg)*))
    };
}
pub(crate) use say;

pub fn write_line(text: std::fmt::Arguments<'_>) {
    let mut stdout = std::io::stdout().lock();
    if let Err(error) = writeln!(stdout, "{text}")
        && error.kind() == std::io::ErrorKind::BrokenPipe
    {
        std::process::exit(0);
    }
}

/// Milliseconds of a duration, for printing.
pub fn millis(duration: std::time::Duration) -> f64 {
    duration.as_secs_f64() * 1e3
}
