//! Computation time of the schemes, measured in-process: each scheme is run
//! repeatedly on a motion and the median and spread reported, with the
//! machine they ran on.

use std::time::{Duration, Instant};

use serde::Serialize;

use crate::interpolation::{Keyframes, Scheme, interpolate};
use crate::motion::Motion;

/// The machine the timings were taken on.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Machine {
    pub cpu: String,
    pub cores: usize,
    pub os: String,
}

impl Machine {
    /// This machine (CPU model from /proc/cpuinfo where there is one).
    pub fn this() -> Machine {
        let cpu = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|text| {
                text.lines()
                    .find(|line| line.starts_with("model name"))
                    .and_then(|line| line.split_once(':'))
                    .map(|(_, name)| name.trim().to_string())
            })
            .unwrap_or_else(|| std::env::consts::ARCH.to_string());
        Machine {
            cpu,
            cores: std::thread::available_parallelism().map_or(1, |cores| cores.get()),
            os: std::env::consts::OS.to_string(),
        }
    }
}

/// Repeated timings of one scheme on one motion.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SchemeTiming {
    pub motion: String,
    pub scheme: Scheme,
    pub dropped: usize,
    /// Frames the scheme computed in each run.
    pub frames: usize,
    pub runs: usize,
    pub median_ms: f64,
    pub min_ms: f64,
    pub max_ms: f64,
    /// Median time per interpolated frame, nanoseconds.
    pub median_ns_per_frame: f64,
}

/// Runs the scheme at least `min_runs` times and until `budget` is spent
/// (at most `max_runs`), after one warm-up run.
pub fn time_scheme(
    motion_name: &str,
    input: &Motion,
    keys: &Keyframes,
    scheme: Scheme,
    dropped: usize,
    budget: Duration,
) -> SchemeTiming {
    const MIN_RUNS: usize = 5;
    const MAX_RUNS: usize = 200;
    std::hint::black_box(interpolate(input, keys, scheme));
    let started = Instant::now();
    let mut runs_ms = Vec::new();
    while runs_ms.len() < MIN_RUNS || (started.elapsed() < budget && runs_ms.len() < MAX_RUNS) {
        let run = Instant::now();
        std::hint::black_box(interpolate(std::hint::black_box(input), keys, scheme));
        runs_ms.push(run.elapsed().as_secs_f64() * 1e3);
    }
    runs_ms.sort_by(f64::total_cmp);
    let median_ms = if runs_ms.len() % 2 == 1 {
        runs_ms[runs_ms.len() / 2]
    } else {
        0.5 * (runs_ms[runs_ms.len() / 2 - 1] + runs_ms[runs_ms.len() / 2])
    };
    let frames = keys.interpolated_count();
    SchemeTiming {
        motion: motion_name.to_string(),
        scheme,
        dropped,
        frames,
        runs: runs_ms.len(),
        median_ms,
        min_ms: runs_ms[0],
        max_ms: *runs_ms.last().expect("at least one run"),
        median_ns_per_frame: median_ms * 1e6 / frames.max(1) as f64,
    }
}
