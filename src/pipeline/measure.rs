//! What the report measures: the error figures of every analysis case, and
//! each scheme's time.

use std::time::Duration;

use anyhow::Result;
use rayon::prelude::*;

use super::Interpolations;
use crate::analysis::{ErrorFigures, error_figures};
use crate::interpolation::{Keyframes, Scheme};
use crate::spec::Spec;
use crate::timing::{SchemeTiming, time_scheme};

/// Error figures for every analysis case of the spec (in parallel).
pub fn analyse(spec: &Spec, interpolations: &Interpolations) -> Vec<ErrorFigures> {
    spec.analysis_cases()
        .into_par_iter()
        .map(|case| {
            let motion = &spec.motions[case.motion];
            let interpolated = interpolations.get(&case);
            error_figures(
                &motion.skeleton,
                &motion.name,
                &motion.motion,
                &interpolated.motion,
                &interpolated.keys,
                case.scheme,
                case.schedule,
            )
        })
        .collect()
}

/// Time to spend timing each scheme (after a warm-up run).
pub const TIMING_BUDGET: Duration = Duration::from_millis(150);

/// Times every scheme on each motion at each N that the spec's graphs
/// and videos use (one after another, so runs do not disturb each other).
/// Adaptive schedules are not timed: interpolating costs the same per
/// frame whichever frames are keys; selecting them is timed by the bench.
pub fn time_schemes(spec: &Spec) -> Result<Vec<SchemeTiming>> {
    let mut settings: Vec<(usize, usize)> = Vec::new();
    let graphs = spec
        .graphs
        .iter()
        .map(|graph| (graph.motion, graph.schedule));
    let videos = spec.videos.iter().filter_map(|video| {
        let overlay = video.scheme.as_ref()?;
        Some((video.motion, overlay.schedule))
    });
    for (motion, schedule) in graphs.chain(videos) {
        if let Some(dropped) = schedule.uniform_n()
            && !settings.contains(&(motion, dropped))
        {
            settings.push((motion, dropped));
        }
    }
    let mut timings = Vec::new();
    for (motion_index, dropped) in settings {
        let motion = &spec.motions[motion_index];
        let keys = Keyframes::uniform(motion.motion.frame_count(), dropped)?;
        for scheme in Scheme::ALL {
            timings.push(time_scheme(
                &motion.name,
                &motion.motion,
                &keys,
                scheme,
                dropped,
                TIMING_BUDGET,
            ));
        }
    }
    Ok(timings)
}
