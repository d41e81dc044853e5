//! A keyframe study: error against key count for uniform and adaptive keys,
//! per scheme (the rate–distortion curve), and how many keys each needs to
//! keep every joint within a few bounds.

use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{Budget, Problem, Proof, Selection, SelectionError, is_exact, seed_budgets};
use crate::interpolation::{Keyframes, Scheme};
use crate::motion::Motion;
use crate::skeleton::Skeleton;

/// The joint-position error of a schedule over all frames, cm.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Error {
    pub rms_cm: f64,
    pub max_cm: f64,
}

/// One key count of the rate–distortion curve, for one scheme: adaptive keys
/// against the assignment's uniform schedule with about as many keys.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct KeyCountResult {
    pub scheme: Scheme,
    /// The adaptive keys' count.
    pub keys: usize,
    pub adaptive: Error,
    /// Whether the adaptive keys are proven optimal ("optimal") or not.
    #[serde(default)]
    pub proof: Proof,
    /// N of the uniform schedule and its key count (frames after its last
    /// key are copied).
    pub uniform_n: usize,
    pub uniform_keys: usize,
    pub uniform: Error,
}

/// The keys a scheme needs to keep every joint within `bound_cm`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BoundKeys {
    pub scheme: Scheme,
    pub bound_cm: f64,
    /// Adaptive keys ([`super::select_keys`] with the bound).
    pub adaptive: usize,
    /// Whether that count is proven the fewest ("optimal") or not.
    #[serde(default)]
    pub proof: Proof,
    /// The fewest keys of a uniform schedule within the bound, and its N;
    /// `None` when not even N = 1 is.
    pub uniform: Option<(usize, usize)>,
}

/// A study's results.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StudyResult {
    pub points: Vec<KeyCountResult>,
    pub bounds: Vec<BoundKeys>,
}

/// N of the assignment's schedule whose key count is closest to `keys` (of
/// two equally close, the one with fewer keys).
pub fn n_for_key_count(frame_count: usize, keys: usize) -> usize {
    let last = frame_count.saturating_sub(1);
    let count = |n: usize| last / (n + 1) + 1;
    // The N just below and just above `keys` keys.
    let more = (last / keys.saturating_sub(1).max(1)).saturating_sub(1);
    let fewer = more + 1;
    if count(more).abs_diff(keys) < count(fewer).abs_diff(keys) {
        more
    } else {
        fewer
    }
}

/// Runs a study on `motion`: uniform and adaptive keys at each key count,
/// and the keys needed for each bound, for every scheme (in parallel).
pub fn keyframe_study(
    skeleton: &Skeleton,
    motion: &Motion,
    schemes: &[Scheme],
    key_counts: &[usize],
    bounds_cm: &[f64],
) -> Result<StudyResult, SelectionError> {
    let watch = StudyWatch {
        progress: &indicatif::ProgressBar::hidden(),
        stop: &AtomicBool::new(false),
    };
    keyframe_study_with_progress(skeleton, motion, schemes, key_counts, bounds_cm, watch)
}

/// How a caller follows a study it runs beside other work.
#[derive(Clone, Copy)]
pub struct StudyWatch<'a> {
    /// Counts the cases done (one per scheme and key count or bound); the
    /// study sets its length.
    pub progress: &'a indicatif::ProgressBar,
    /// Raised by the caller when the study's result is no longer wanted
    /// (another stage failed): the study then ends at its next case with
    /// [`SelectionError::Stopped`].
    pub stop: &'a AtomicBool,
}

impl StudyWatch<'_> {
    /// An error if the caller has asked the study to stop.
    fn go_on(&self) -> Result<(), SelectionError> {
        match self.stop.load(Ordering::Relaxed) {
            true => Err(SelectionError::Stopped),
            false => Ok(()),
        }
    }
}

/// [`keyframe_study`], followed by `watch`.
pub fn keyframe_study_with_progress(
    skeleton: &Skeleton,
    motion: &Motion,
    schemes: &[Scheme],
    key_counts: &[usize],
    bounds_cm: &[f64],
    watch: StudyWatch<'_>,
) -> Result<StudyResult, SelectionError> {
    let progress = watch.progress;
    progress.set_length((schemes.len() * (key_counts.len() + bounds_cm.len())) as u64);
    progress.set_message("cases");
    // The input is posed once per scheme and shared by all its selections.
    let problems: Vec<Problem<'_>> = schemes
        .par_iter()
        .map(|&scheme| Problem::new(skeleton, motion, scheme))
        .collect();
    let cases: Vec<(&Problem<'_>, Budget)> = problems
        .iter()
        .flat_map(|problem| {
            let counts = key_counts.iter().map(|&count| Budget::Keys(count));
            let bounds = bounds_cm.iter().map(|&bound| Budget::MaxErrorCm(bound));
            counts.chain(bounds).map(move |budget| (problem, budget))
        })
        .collect();
    let selections = select_all(&cases, watch)?;
    let mut points = Vec::new();
    let mut bounds = Vec::new();
    for (&(problem, budget), adaptive) in cases.iter().zip(selections) {
        match budget {
            Budget::Keys(count) => points.push(key_count_result(problem, count, &adaptive)?),
            Budget::MaxErrorCm(bound_cm) => bounds.push(BoundKeys {
                scheme: problem.scheme,
                bound_cm,
                adaptive: adaptive.keys.len(),
                proof: adaptive.proof,
                uniform: uniform_within(problem, bound_cm)?,
            }),
        }
    }
    Ok(StudyResult { points, bounds })
}

/// Every case's selection, in the order of `cases`: first the exact
/// searches, each once and in parallel (the exact schemes' cases and the
/// seeds of the others, [`seed_budgets`] of their exact counterpart); then
/// every case, whose exact searches are then found done (they are shared,
/// see [`super::shared`]).
fn select_all(
    cases: &[(&Problem<'_>, Budget)],
    watch: StudyWatch<'_>,
) -> Result<Vec<Selection>, SelectionError> {
    let counterpart = |problem: &Problem<'_>| {
        let linear = problem.exact_counterpart()?;
        cases
            .iter()
            .map(|&(other, _)| other)
            .find(|other| other.scheme == linear)
    };
    let mut searches: Vec<(&Problem<'_>, Budget)> = Vec::new();
    for &(problem, budget) in cases {
        let needed: Vec<(&Problem<'_>, Budget)> = if is_exact(problem.scheme) {
            vec![(problem, budget)]
        } else if let Some(linear) = counterpart(problem) {
            seed_budgets(budget)
                .into_iter()
                .map(|seed| (linear, seed))
                .collect()
        } else {
            Vec::new()
        };
        for search in needed {
            if !searches
                .iter()
                .any(|&(p, b)| p.scheme == search.0.scheme && b == search.1)
            {
                searches.push(search);
            }
        }
    }
    searches.par_iter().try_for_each(|&(problem, budget)| {
        watch.go_on()?;
        problem.select(budget).map(drop)
    })?;
    cases
        .par_iter()
        .map(|&(problem, budget)| {
            watch.go_on()?;
            let selection = problem.select(budget)?;
            watch.progress.inc(1);
            Ok(selection)
        })
        .collect()
}

/// Adaptive keys at `count` against the uniform schedule with the closest count.
fn key_count_result(
    problem: &Problem<'_>,
    count: usize,
    adaptive: &Selection,
) -> Result<KeyCountResult, SelectionError> {
    let frames = problem.frame_count();
    let uniform_n = n_for_key_count(frames, count);
    let uniform_keys = Keyframes::uniform(frames, uniform_n)?;
    let uniform = problem.error_of(&uniform_keys)?;
    Ok(KeyCountResult {
        scheme: problem.scheme,
        keys: count,
        adaptive: Error {
            rms_cm: adaptive.rms_cm,
            max_cm: adaptive.max_cm,
        },
        proof: adaptive.proof,
        uniform_n,
        uniform_keys: uniform_keys.len(),
        uniform: Error {
            rms_cm: uniform.rms_cm,
            max_cm: uniform.max_cm,
        },
    })
}

/// The largest N whose uniform schedule keeps every joint within the bound
/// (found by bisection, as the error grows with N), as (keys, N).
fn uniform_within(
    problem: &Problem<'_>,
    bound_cm: f64,
) -> Result<Option<(usize, usize)>, SelectionError> {
    let frames = problem.frame_count();
    let within = |n: usize| -> Result<Option<usize>, SelectionError> {
        let keys = Keyframes::uniform(frames, n)?;
        let error = problem.error_of(&keys)?;
        Ok((error.max_cm <= bound_cm).then_some(keys.len()))
    };
    if within(1)?.is_none() {
        return Ok(None);
    }
    // Invariant: `low` is within the bound, `high` is not (or past the end).
    let (mut low, mut high) = (1, frames.saturating_sub(1).max(2));
    while high - low > 1 {
        let middle = low + (high - low) / 2;
        if within(middle)?.is_some() {
            low = middle;
        } else {
            high = middle;
        }
    }
    Ok(within(low)?.map(|keys| (keys, low)))
}
