//! One module per command; each has `Args` (clap) and `run`.

pub mod compare;
pub mod convert;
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

/// The exit status for a failed command: 3 for a candidate measured above
/// `compare --max-rms-cm`, 1 for every other error.
pub fn exit_status(error: &anyhow::Error) -> std::process::ExitCode {
    match error.downcast_ref::<compare::AboveBound>() {
        Some(_) => std::process::ExitCode::from(compare::ABOVE_BOUND_STATUS),
        None => std::process::ExitCode::FAILURE,
    }
}

/// Milliseconds of a duration, for printing.
pub fn millis(duration: std::time::Duration) -> f64 {
    duration.as_secs_f64() * 1e3
}

/// An error and its causes, each said once (a cause that its error's own
/// message already quotes is not repeated), with control characters from
/// user text (file contents, paths) escaped so they cannot reach the terminal.
pub fn error_message(error: &anyhow::Error) -> String {
    let mut message = String::new();
    for cause in error.chain() {
        let text = cause.to_string();
        if message.contains(&text) {
            continue;
        }
        if !message.is_empty() {
            message.push_str(": ");
        }
        message.push_str(&text);
    }
    escape_controls(&message)
}

/// `text` with every control character written as an escape (`\u{1b}`).
pub fn escape_controls(text: &str) -> String {
    text.chars()
        .map(|c| match c.is_control() {
            true => c.escape_default().to_string(),
            false => c.to_string(),
        })
        .collect()
}
