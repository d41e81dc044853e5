//! The headline figures: which N each motion's headline figures are at
//! ([`Headline`]), the error figures and timings at that N, and each
//! candidate's worst moment there. The report's summary and reviews, the
//! summary charts and the thumbnails all read them from here.

use serde::Serialize;

use crate::analysis::ErrorFigures;
use crate::candidate::Candidate;
use crate::interpolation::Scheme;
use crate::spec::Spec;
use crate::timing::SchemeTiming;

/// The N a motion's headline figures are at, and where the spec uses it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Headline {
    pub motion: String,
    pub n: usize,
    /// "the graphs' N", "the videos' N" or "the smallest analysed N".
    pub source: String,
}

impl Headline {
    /// "N = 20, the graphs' N".
    pub fn label(&self) -> String {
        format!("N = {}, {}", self.n, self.source)
    }
}

/// The N of a set of error figures over a uniform schedule (adaptive keys
/// have a section of their own).
pub fn figures_n(figures: &ErrorFigures) -> Option<usize> {
    figures.uniform_n()
}

/// The N of a timing.
pub fn timing_n(timing: &SchemeTiming) -> usize {
    timing.dropped
}

/// The label a set of error figures is listed under (the scheme's title).
pub fn figures_label(figures: &ErrorFigures) -> &str {
    figures.scheme.title()
}

/// N of figures known to be over a uniform schedule (see [`figures_n`]).
pub fn n_of(figures: &ErrorFigures) -> usize {
    figures_n(figures).unwrap_or_default()
}

/// A scheme's figures among a headline case's.
pub fn scheme_in<'a>(group: &[&'a ErrorFigures], scheme: Scheme) -> Option<&'a ErrorFigures> {
    group
        .iter()
        .copied()
        .find(|figures| figures.scheme == Candidate::Scheme(scheme))
}

/// Each measured motion's headline N: its graphs' N (the first), else its
/// videos', else its smallest analysed N.
pub fn headlines(spec: &Spec, errors: &[ErrorFigures]) -> Vec<Headline> {
    spec.motions
        .iter()
        .enumerate()
        .filter_map(|(index, motion)| {
            let graphs = spec.graphs.iter().filter(|graph| graph.motion == index);
            let videos = spec.videos.iter().filter(|video| video.motion == index);
            let (n, source) = graphs
                .filter_map(|graph| Some((graph.schedule.uniform_n()?, "the graphs' N")))
                .chain(videos.filter_map(|video| {
                    Some((
                        video.scheme.as_ref()?.schedule.uniform_n()?,
                        "the videos' N",
                    ))
                }))
                .next()
                .or_else(|| {
                    errors
                        .iter()
                        .filter(|figures| figures.motion == motion.name)
                        .filter_map(|figures| {
                            Some((figures_n(figures)?, "the smallest analysed N"))
                        })
                        .min()
                })?;
            Some(Headline {
                motion: motion.name.clone(),
                n,
                source: source.to_string(),
            })
        })
        .collect()
}

/// The error figures of a headline case, one per scheme measured.
pub fn at_headline<'a>(errors: &'a [ErrorFigures], headline: &Headline) -> Vec<&'a ErrorFigures> {
    errors
        .iter()
        .filter(|figures| {
            figures.motion == headline.motion && figures_n(figures) == Some(headline.n)
        })
        .collect()
}

/// The timing of `label` on a headline case, if it was timed there.
pub fn timing_at<'a>(
    timings: &'a [SchemeTiming],
    headline: &Headline,
    label: &str,
) -> Option<&'a SchemeTiming> {
    timings.iter().find(|timing| {
        timing.motion == headline.motion
            && timing_n(timing) == headline.n
            && timing.scheme.title() == label
    })
}

/// The frame where `label` is furthest off at its headline N, over every
/// motion: the largest joint-position error.
pub fn worst_moment(
    errors: &[ErrorFigures],
    headlines: &[Headline],
    label: &str,
) -> Option<WorstMoment> {
    headlines
        .iter()
        .filter_map(|headline| {
            let own = at_headline(errors, headline)
                .into_iter()
                .find(|f| figures_label(f) == label)?;
            Some(WorstMoment {
                motion: headline.motion.clone(),
                n: headline.n,
                frame: own.worst_frame,
                bone: own.joint_position_cm.max_bone.clone().unwrap_or_default(),
                cm: own.joint_position_cm.max,
            })
        })
        .max_by(|x, y| x.cm.total_cmp(&y.cm))
}

/// A scheme's worst frame on a motion at that motion's headline N.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WorstMoment {
    pub motion: String,
    pub n: usize,
    pub frame: usize,
    pub bone: String,
    pub cm: f64,
}
