//! One module per command; each has `Args` (clap) and `run`.

pub mod info;
pub mod interpolate;
pub mod report;

/// Milliseconds of a duration, for printing.
pub fn millis(duration: std::time::Duration) -> f64 {
    duration.as_secs_f64() * 1e3
}
