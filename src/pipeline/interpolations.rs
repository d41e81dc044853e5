//! The interpolations a run shows and measures: each case (motion, scheme,
//! schedule) resolved to its keys and interpolated once, shared by every
//! graph, video and figure that uses it.

use std::collections::HashMap;

use anyhow::{Context, Result};
use rayon::prelude::*;

use crate::candidate::Candidate;
use crate::interpolation::{Keyframes, interpolate};
use crate::motion::Motion;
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
    /// Resolves the keys of these cases (adaptive ones are selected here)
    /// and interpolates them, in parallel.
    pub fn for_cases(spec: &Spec, cases: &[AnalysisCase]) -> Result<Interpolations> {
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
                let interpolated = interpolate_case(spec, case).with_context(|| {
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
fn interpolate_case(spec: &Spec, case: &AnalysisCase) -> Result<Interpolated> {
    let motion = &spec.motions[case.motion];
    Ok(match &case.scheme {
        Candidate::Scheme(scheme) => {
            let keys = case
                .schedule
                .keys_for(&motion.skeleton, &motion.motion, *scheme)?;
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
