//! The review of each scheme: how it did, its strengths and weaknesses,
//! where it fails and why, and the frame it shows. Every sentence is phrased
//! from this run's numbers, like [`super::narrative`]'s; the summary lines
//! at the top are [`super::summary_lines`]'.

use serde::Serialize;

use super::narrative::{euler_failure_cause, largest_input_jump};
use super::phrasing::{cm_pair, number_list, ordinal, percent_range};
use crate::analysis::ErrorFigures;
use crate::candidate::{Candidate, FileCandidate};
use crate::headline::{
    Headline, WorstMoment, at_headline, figures_label, figures_n, n_of, scheme_in, timing_at,
    timing_n, worst_moment,
};
use crate::interpolation::Scheme;
use crate::layout::thumbnail_name;
use crate::spec::Spec;
use crate::timing::SchemeTiming;

/// What the review of a scheme says, and the frame it shows.
#[derive(Clone, Debug, Serialize)]
pub struct SchemeReview {
    pub label: String,
    pub scheme: Option<Scheme>,
    /// How it computes a frame (the registry's line).
    pub method: Option<String>,
    /// How well it did, in numbers.
    pub results: Vec<String>,
    pub strengths: Vec<String>,
    pub weaknesses: Vec<String>,
    /// Where it fails: frame, bone and cause.
    pub failures: Vec<String>,
    /// Its worst moment at a headline N, for a thumbnail.
    pub worst: Option<WorstMoment>,
    /// The thumbnail of that moment (relative path), when on disk.
    pub thumbnail: Option<String>,
}

/// The folder name of a review's thumbnail (see [`thumbnail_name`]).
pub fn thumbnail_folder_name(review: &SchemeReview) -> String {
    thumbnail_name(&review.label, review.scheme)
}

impl SchemeReview {
    /// Every sentence of the review, in the order the report shows them.
    pub fn sentences(&self) -> impl Iterator<Item = &String> {
        self.results
            .iter()
            .chain(&self.strengths)
            .chain(&self.weaknesses)
            .chain(&self.failures)
    }
}

/// What the reviews read from.
pub struct ReviewInput<'a> {
    pub spec: &'a Spec,
    pub errors: &'a [ErrorFigures],
    pub timings: &'a [SchemeTiming],
    pub headlines: &'a [Headline],
}

impl ReviewInput<'_> {
    /// Every figure of `label` on `motion`, by increasing N.
    pub(super) fn series(&self, motion: &str, label: &str) -> Vec<&ErrorFigures> {
        let mut series: Vec<&ErrorFigures> = self
            .errors
            .iter()
            .filter(|figures| {
                figures.motion == motion
                    && figures_label(figures) == label
                    && figures_n(figures).is_some()
            })
            .collect();
        series.sort_by_key(|figures| n_of(figures));
        series
    }
}

/// One review per registry scheme that was measured, then one per motion
/// file (`{ file, label }` candidate), in the spec's order.
pub fn scheme_reviews(input: &ReviewInput<'_>) -> Vec<SchemeReview> {
    let mut reviews: Vec<SchemeReview> = Scheme::ALL
        .into_iter()
        .filter_map(|scheme| review(input, scheme.title(), Some(scheme)))
        .collect();
    let mut files: Vec<&FileCandidate> = Vec::new();
    for figures in input.errors {
        if let Candidate::File(file) = &figures.scheme
            && !files.iter().any(|known| known.label == file.label)
        {
            files.push(file);
        }
    }
    files.sort_by_key(|file| file.slot);
    for file in files {
        if let Some(mut review) = review(input, &file.label, None) {
            review.method = Some(Candidate::File(file.clone()).method());
            reviews.push(review);
        }
    }
    reviews
}

/// The review of one candidate: a registry scheme, or (`scheme` `None`) a
/// motion from a file listed under `label`.
pub fn review(
    input: &ReviewInput<'_>,
    label: &str,
    scheme: Option<Scheme>,
) -> Option<SchemeReview> {
    if !input
        .errors
        .iter()
        .any(|figures| figures_label(figures) == label)
    {
        return None;
    }
    let mut review = SchemeReview {
        label: label.to_string(),
        scheme,
        method: scheme.map(|scheme| scheme.info().method.to_string()),
        results: Vec::new(),
        strengths: Vec::new(),
        weaknesses: Vec::new(),
        failures: Vec::new(),
        worst: worst_moment(input.errors, input.headlines, label),
        thumbnail: None,
    };
    for headline in input.headlines {
        let group = at_headline(input.errors, headline);
        let Some(own) = group.iter().copied().find(|f| figures_label(f) == label) else {
            continue;
        };
        review
            .results
            .push(result_sentence(input, headline, &group, own));
        review
            .results
            .extend(growth_sentence(input, headline, label));
        rank_notes(&mut review, headline, &group, own);
        time_notes(&mut review, input, headline);
        review.failures.push(failure_sentence(input, headline, own));
    }
    if let Some(scheme) = scheme {
        counterpart_notes(&mut review, input, scheme);
        representation_notes(&mut review, input, scheme);
        alternative_notes(&mut review, input, scheme);
    }
    dominant_bone_notes(&mut review, input);
    Some(review)
}

/// 1-based rank of `own` in `group` by RMS joint-position error.
fn position_rank(group: &[&ErrorFigures], own: &ErrorFigures) -> usize {
    1 + group
        .iter()
        .filter(|other| other.joint_position_cm.rms < own.joint_position_cm.rms)
        .count()
}

/// "On dance at N = 20 (the graphs' N): 2.64 cm RMS …, 1st of 5 …".
fn result_sentence(
    input: &ReviewInput<'_>,
    headline: &Headline,
    group: &[&ErrorFigures],
    own: &ErrorFigures,
) -> String {
    let mut sentence = format!(
        "On {} at N = {} ({}): {:.2} cm RMS and {:.1} cm largest joint-position error, {:.2}° RMS joint angle, ranked {} of {} by RMS joint-position error (1st: closest)",
        headline.motion,
        headline.n,
        headline.source,
        own.joint_position_cm.rms,
        own.joint_position_cm.max,
        own.joint_angle_degrees.rms,
        ordinal(position_rank(group, own)),
        group.len()
    );
    if let Some(timing) = timing_at(input.timings, headline, figures_label(own)) {
        sentence += &format!(
            "; {:.2} ms to interpolate its {} frames",
            timing.median_ms, timing.frames
        );
    }
    sentence + "."
}

/// "RMS joint-position error grows from 0.24 cm at N = 5 to 7.84 cm at N = 40 (×33)."
fn growth_sentence(input: &ReviewInput<'_>, headline: &Headline, label: &str) -> Option<String> {
    let series = input.series(&headline.motion, label);
    let (first, last) = (series.first()?, series.last()?);
    if series.len() < 2 {
        return None;
    }
    let factor = last.joint_position_cm.rms / first.joint_position_cm.rms.max(1e-12);
    Some(format!(
        "Over N = {} to {} on {} its RMS joint-position error grows from {:.2} cm to {:.2} cm (×{factor:.0}).",
        n_of(first),
        n_of(last),
        headline.motion,
        first.joint_position_cm.rms,
        last.joint_position_cm.rms
    ))
}

/// Closest or furthest of all on a headline case, by position and by angle.
fn rank_notes(
    review: &mut SchemeReview,
    headline: &Headline,
    group: &[&ErrorFigures],
    own: &ErrorFigures,
) {
    if group.len() < 2 {
        return;
    }
    let others = || {
        group
            .iter()
            .filter(|other| figures_label(other) != review.label)
    };
    let next = others().min_by(|x, y| x.joint_position_cm.rms.total_cmp(&y.joint_position_cm.rms));
    let rank = position_rank(group, own);
    let case = format!("{} at N = {}", headline.motion, headline.n);
    if let (1, Some(next)) = (rank, next) {
        let (mine, theirs) = cm_pair(own.joint_position_cm.rms, next.joint_position_cm.rms);
        review.strengths.push(format!(
            "Closest to the input of all schemes on {case}: {mine} cm RMS joint-position error against {theirs} cm for the next best, {}.",
            figures_label(next)
        ));
    } else if rank == group.len()
        && let Some(best) = next
    {
        review.weaknesses.push(format!(
            "Furthest from the input of all schemes on {case}: {:.2} cm RMS joint-position error, {:.1}× the best ({}, {:.2} cm).",
            own.joint_position_cm.rms,
            own.joint_position_cm.rms / best.joint_position_cm.rms.max(1e-12),
            figures_label(best),
            best.joint_position_cm.rms
        ));
    }
    let best_angle = group.iter().min_by(|x, y| {
        x.joint_angle_degrees
            .rms
            .total_cmp(&y.joint_angle_degrees.rms)
    });
    if best_angle.is_some_and(|best| figures_label(best) == review.label) {
        review.strengths.push(format!(
            "The smallest RMS joint-angle error on {case}: {:.2}°.",
            own.joint_angle_degrees.rms
        ));
    }
}

/// Fastest, or many times slower than the fastest, on a headline case.
fn time_notes(review: &mut SchemeReview, input: &ReviewInput<'_>, headline: &Headline) {
    let Some(own) = timing_at(input.timings, headline, &review.label) else {
        return;
    };
    let fastest = input
        .timings
        .iter()
        .filter(|timing| timing.motion == headline.motion && timing_n(timing) == headline.n)
        .min_by(|x, y| x.median_ms.total_cmp(&y.median_ms));
    let Some(fastest) = fastest else { return };
    let ratio = own.median_ms / fastest.median_ms.max(1e-9);
    let case = format!("{} at N = {}", headline.motion, headline.n);
    if fastest.scheme.title() == review.label {
        review.strengths.push(format!(
            "The fastest to compute on {case}: {:.2} ms for {} frames ({:.0} ns a frame).",
            own.median_ms, own.frames, own.median_ns_per_frame
        ));
    } else if ratio >= 3.0 {
        review.weaknesses.push(format!(
            "Slower to compute on {case}: {:.2} ms, {ratio:.1}× the fastest ({}, {:.2} ms).",
            own.median_ms,
            fastest.scheme.title(),
            fastest.median_ms
        ));
    }
}

/// Against the linear scheme of the same representation, over every N.
fn counterpart_notes(review: &mut SchemeReview, input: &ReviewInput<'_>, scheme: Scheme) {
    let Some(linear) = scheme.linear_counterpart() else {
        return;
    };
    for headline in input.headlines {
        let own = input.series(&headline.motion, scheme.title());
        let base = input.series(&headline.motion, linear.title());
        let changes: Vec<(usize, f64)> = own
            .iter()
            .filter_map(|mine| {
                let other = base.iter().find(|b| figures_n(b) == figures_n(mine))?;
                let change = mine.joint_position_cm.rms / other.joint_position_cm.rms.max(1e-12);
                Some((n_of(mine), 100.0 * (change - 1.0)))
            })
            .collect();
        let Some(ns) = number_list(changes.iter().map(|(n, _)| *n)) else {
            continue;
        };
        let low = changes.iter().map(|c| c.1).fold(f64::INFINITY, f64::min);
        let high = changes
            .iter()
            .map(|c| c.1)
            .fold(f64::NEG_INFINITY, f64::max);
        let range = percent_range(low.abs().min(high.abs()), low.abs().max(high.abs()));
        if high < 0.0 {
            review.strengths.push(format!(
                "A smooth curve through the keys pays off against {} (its linear counterpart): {range} less RMS joint-position error on {} over N = {ns}.",
                linear.title(),
                headline.motion
            ));
        } else if low > 0.0 {
            review.weaknesses.push(format!(
                "No closer than {} (its linear counterpart) on {}: {range} more RMS joint-position error over N = {ns}.",
                linear.title(),
                headline.motion
            ));
        }
    }
}

/// Euler against quaternion rotations: the bone where the Euler scheme's worst
/// angle error most exceeds its quaternion counterpart's, on each headline case.
fn representation_notes(review: &mut SchemeReview, input: &ReviewInput<'_>, scheme: Scheme) {
    let pairs: Vec<(Scheme, Scheme)> = if scheme.uses_quaternions() {
        Scheme::ALL
            .into_iter()
            .filter(|euler| euler.quaternion_counterpart() == Some(scheme))
            .map(|euler| (euler, scheme))
            .collect()
    } else {
        scheme
            .quaternion_counterpart()
            .map(|q| (scheme, q))
            .into_iter()
            .collect()
    };
    for (euler, quaternion) in pairs {
        for headline in input.headlines {
            let group = at_headline(input.errors, headline);
            let find = |scheme| scheme_in(&group, scheme);
            let (Some(e), Some(q)) = (find(euler), find(quaternion)) else {
                continue;
            };
            let Some((gap, bone, other)) = largest_bone_gap(e, q) else {
                continue;
            };
            if gap < 20.0 {
                continue;
            }
            if scheme == euler {
                let mut sentence = format!(
                    "Fails visibly on {} at N = {}: at frame {} it turns {} {:.0}° away from the input, while {}'s worst for that bone is {:.0}°",
                    headline.motion,
                    headline.n,
                    bone.max_frame,
                    bone.bone,
                    bone.max_degrees,
                    quaternion.title(),
                    other.max_degrees
                );
                match euler_failure_cause(
                    input.spec,
                    &headline.motion,
                    headline.n,
                    &bone.bone,
                    bone.max_frame,
                ) {
                    Some(cause) => sentence += &format!("; {cause}."),
                    None => sentence += ".",
                }
                review.failures.push(sentence);
            } else {
                review.strengths.push(format!(
                    "No gimbal lock or long way round: on {} at N = {} its worst error for {} is {:.0}°, where {} (the same root translation on Euler angles) turns it {:.0}° away at frame {}.",
                    headline.motion, headline.n, bone.bone, other.max_degrees, euler.title(), bone.max_degrees, bone.max_frame
                ));
            }
        }
    }
}

pub(super) fn largest_bone_gap<'a>(
    euler: &'a ErrorFigures,
    quaternion: &'a ErrorFigures,
) -> Option<(
    f64,
    &'a crate::analysis::BoneError,
    &'a crate::analysis::BoneError,
)> {
    euler
        .bones
        .iter()
        .filter_map(|bone| {
            let other = quaternion.bones.iter().find(|o| o.bone == bone.bone)?;
            Some((bone.max_degrees - other.max_degrees, bone, other))
        })
        .max_by(|x, y| x.0.total_cmp(&y.0))
}

/// A scheme that differs from an earlier one only in its rotation curve.
fn alternative_notes(review: &mut SchemeReview, input: &ReviewInput<'_>, scheme: Scheme) {
    let Some(base) = scheme.rotation_alternative_of() else {
        return;
    };
    for headline in input.headlines {
        let group = at_headline(input.errors, headline);
        let find = |scheme| scheme_in(&group, scheme);
        let (Some(own), Some(other)) = (find(scheme), find(base)) else {
            continue;
        };
        let change =
            100.0 * (own.joint_position_cm.rms / other.joint_position_cm.rms.max(1e-12) - 1.0);
        let time = timing_at(input.timings, headline, scheme.title())
            .zip(timing_at(input.timings, headline, base.title()))
            .map(|(mine, theirs)| mine.median_ms / theirs.median_ms.max(1e-9));
        let mut sentence = format!(
            "Against {} (the same root translation, another rotation curve) on {} at N = {}: {change:+.0}% RMS joint-position error ({:.2} cm against {:.2} cm)",
            base.title(),
            headline.motion,
            headline.n,
            own.joint_position_cm.rms,
            other.joint_position_cm.rms
        );
        if let Some(ratio) = time {
            sentence += &format!(" at {ratio:.2}× its computation time");
        }
        sentence += ".";
        let better = change <= 1.0 && time.is_none_or(|ratio| ratio < 1.0);
        if better {
            review.strengths.push(sentence);
        } else {
            review.weaknesses.push(sentence);
        }
    }
}

/// A bone that carries most of the scheme's angle error because its input
/// jumps faster than any keyframe scheme can follow.
fn dominant_bone_notes(review: &mut SchemeReview, input: &ReviewInput<'_>) {
    for headline in input.headlines {
        let group = at_headline(input.errors, headline);
        let Some(own) = group
            .iter()
            .copied()
            .find(|f| figures_label(f) == review.label)
        else {
            continue;
        };
        let Some(top) = own.bones.first() else {
            continue;
        };
        let total: f64 = own
            .bones
            .iter()
            .map(|b| b.rms_degrees * b.rms_degrees)
            .sum();
        let share = 100.0 * top.rms_degrees * top.rms_degrees / total.max(1e-12);
        if share <= 25.0 {
            continue;
        }
        let mut sentence = format!(
            "{share:.0}% of its squared joint-angle error on {} at N = {} is in {} alone",
            headline.motion, headline.n, top.bone
        );
        if let Some((jump, frame)) = largest_input_jump(input.spec, &headline.motion, &top.bone)
            && jump > 45.0
        {
            sentence += &format!(
                ", whose input turns by up to {jump:.0}° from one frame to the next (frame {frame}): a jump no keyframe scheme can follow"
            );
        }
        review.weaknesses.push(sentence + ".");
    }
}

/// "Worst frame on martial-arts at N = 40: 2359, where lradius is 59.8 cm …".
fn failure_sentence(input: &ReviewInput<'_>, headline: &Headline, own: &ErrorFigures) -> String {
    let position = &own.joint_position_cm;
    let angle = &own.joint_angle_degrees;
    let sentence = format!(
        "Its worst frame on {} at N = {} is {}: {} ends {:.1} cm from the input; its largest joint-angle error is {:.0}° in {} at frame {}",
        headline.motion,
        headline.n,
        own.worst_frame,
        position.max_bone.as_deref().unwrap_or("a joint"),
        position.max,
        angle.max,
        angle.max_bone.as_deref().unwrap_or("a bone"),
        angle.max_frame
    );
    let bone = angle.max_bone.as_deref().unwrap_or("");
    let quaternions = own.scheme.scheme().is_some_and(Scheme::uses_quaternions);
    let cause = if quaternions {
        long_arc_cause(
            input.spec,
            &headline.motion,
            headline.n,
            bone,
            angle.max_frame,
        )
    } else {
        euler_failure_cause(
            input.spec,
            &headline.motion,
            headline.n,
            bone,
            angle.max_frame,
        )
        .or_else(|| {
            long_arc_cause(
                input.spec,
                &headline.motion,
                headline.n,
                bone,
                angle.max_frame,
            )
        })
    };
    match cause {
        Some(cause) => sentence + "; " + &cause + ".",
        None => sentence + ".",
    }
}

/// Why any scheme misses a bone at a frame: the input turns a long way
/// between the keys around it, or jumps from one frame to the next nearby.
fn long_arc_cause(
    spec: &Spec,
    motion: &str,
    dropped: usize,
    bone: &str,
    frame: usize,
) -> Option<String> {
    let motion = spec.motions.iter().find(|m| m.name == motion)?;
    let index = motion.skeleton.bone_index(bone)?;
    let step = dropped + 1;
    let (before, after) = (frame / step * step, (frame / step + 1) * step);
    let frames = motion.motion.frame_count();
    let rotation = |f: usize| motion.motion.pose(f).rotation(index);
    let mut causes = Vec::new();
    if after < frames {
        let turn = crate::rotation::euler_angle_between(rotation(before), rotation(after));
        if turn > 90.0 {
            causes.push(format!(
                "the input turns {turn:.0}° between keyframes {before} and {after} (a long arc that the curve through the keys cuts short)"
            ));
        }
    }
    let window = before.max(1)..=after.min(frames - 1);
    let jump = window
        .map(|f| {
            (
                crate::rotation::euler_angle_between(rotation(f - 1), rotation(f)),
                f,
            )
        })
        .max_by(|x, y| x.0.total_cmp(&y.0));
    if let Some((jump, at)) = jump
        && jump > 30.0
    {
        causes.push(format!(
            "the input turns {jump:.0}° in one frame at frame {at}, faster than keys {step} frames apart can follow"
        ));
    }
    (!causes.is_empty()).then(|| causes.join(", and "))
}
