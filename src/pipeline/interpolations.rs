//! The interpolations a run shows and measures: each case (motion, scheme,
//! schedule) resolved to its keys and interpolated once, shared by every
//! graph, video and figure that uses it. A case's adaptive keys are kept in
//! the reuse manifest, so that a later run with the same inputs, scheme and
//! budget takes them instead of selecting them again.

use std::collections::HashMap;

use anyhow::{Context, Result};
use rayon::prelude::*;

use crate::candidate::Candidate;
use crate::interpolation::{Keyframes, Scheme, interpolate};
use crate::motion::Motion;
use crate::reuse::{OutputKind, Reuse};
use crate::schedule::Schedule;
use crate::spec::{AnalysisCase, Spec};

/// A case's keyframes (its schedule resolved for its scheme) and the
/// motion they interpolate to.
pub struct Interpolated {
    pub keys: Keyframes,
    pub motion: Motion,
}

/// Interpolated motions, computed once per case (motion, scheme, schedule)
/// and shared by every graph, video and figure that uses them.
#[derive(Default)]
pub struct Interpolations {
    results: HashMap<AnalysisCase, Interpolated>,
}

impl Interpolations {
    /// Resolves the keys of these cases (adaptive ones are selected here,
    /// or taken from `reuse`) and interpolates them, in parallel.
    pub fn for_cases(spec: &Spec, cases: &[AnalysisCase], reuse: &Reuse) -> Result<Interpolations> {
        let mut wanted: Vec<&AnalysisCase> = Vec::new();
        for case in cases {
            if !wanted.contains(&case) {
                wanted.push(case);
            }
        }
        let results = wanted
            .into_par_iter()
            .map(|case| {
                let motion = &spec.motions[case.motion];
                let interpolated = interpolate_case(spec, case, reuse).with_context(|| {
                    format!(
                        "motion '{}', {} with {}",
                        motion.name,
                        case.scheme,
                        case.schedule.label()
                    )
                })?;
                Ok((case.clone(), interpolated))
            })
            .collect::<Result<_>>()?;
        Ok(Interpolations { results })
    }

    /// A case's keys and result.
    ///
    /// # Panics
    /// If the case was not among those computed.
    pub fn get(&self, case: &AnalysisCase) -> &Interpolated {
        &self.results[case]
    }
}

/// A case's keys, and its scheme's result on them (or its file's motion).
fn interpolate_case(spec: &Spec, case: &AnalysisCase, reuse: &Reuse) -> Result<Interpolated> {
    let motion = &spec.motions[case.motion];
    Ok(match &case.scheme {
        Candidate::Scheme(scheme) => {
            let keys = case_keys(spec, case, *scheme, reuse)?;
            let result = interpolate(&motion.motion, &keys, *scheme);
            Interpolated {
                keys,
                motion: result,
            }
        }
        Candidate::File(file) => {
            let dropped = case
                .schedule
                .uniform_n()
                .context("a motion file goes with uniform keys (the spec checks this)")?;
            Interpolated {
                keys: Keyframes::uniform(motion.motion.frame_count(), dropped)?,
                motion: spec.file_result(case.motion, file).clone(),
            }
        }
    })
}

/// A case's keys for `scheme`: adaptive ones as an earlier run with the
/// same inputs, scheme and budget recorded them, else selected now (and
/// recorded).
fn case_keys(spec: &Spec, case: &AnalysisCase, scheme: Scheme, reuse: &Reuse) -> Result<Keyframes> {
    let motion = &spec.motions[case.motion];
    let select = || {
        case.schedule
            .keys_for(&motion.skeleton, &motion.motion, scheme)
    };
    let Schedule::Adaptive(budget) = case.schedule else {
        return Ok(select()?);
    };
    let kind = OutputKind::AdaptiveKeys;
    let name = format!("{}/{scheme}/{}", motion.name, case.schedule.label());
    let key = reuse.adaptive_keys_key(spec, case.motion, scheme, budget);
    let frame_count = motion.motion.frame_count();
    let earlier = reuse.reuse_results::<Vec<usize>>(kind, &name, key.as_ref());
    if let Some(keys) = earlier.and_then(|frames| Keyframes::explicit(frame_count, frames).ok()) {
        return Ok(keys);
    }
    let keys = select()?;
    let kept = serde_json::to_value(keys.frames()).ok();
    reuse.record(kind, &name, key, &[], &[], kept);
    Ok(keys)
}
