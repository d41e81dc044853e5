//! The three to five lines at the top of the report, each phrased from
//! this run's numbers (the smoothest scheme, how error grows with N, the
//! closest pair, Euler against quaternions, the cost, adaptive keys).

use super::phrasing::*;
use super::review::{ReviewInput, largest_bone_gap};
use crate::analysis::ErrorFigures;
use crate::headline::{Headline, at_headline, figures_label, n_of, scheme_in, timing_n};
use crate::interpolation::Scheme;
use crate::timing::SchemeTiming;

/// The three-to-five lines at the top: closest and furthest scheme per
/// headline case (two at most), the worst Euler failure, the cost, and what
/// adaptive keys buy.
pub fn summary_lines(input: &ReviewInput<'_>, studies: &[super::StudySummary]) -> Vec<String> {
    let mut lines: Vec<String> = input
        .headlines
        .iter()
        .take(2)
        .filter_map(|headline| closest_line(input, headline))
        .collect();
    let more = [
        euler_line(input),
        adaptive_line(studies),
        smooth_line(input),
        growth_line(input),
        cost_line(input),
    ];
    lines.extend(more.into_iter().flatten());
    lines.truncate(5);
    lines
}

/// What the smooth schemes change against their linear counterparts at the
/// headline N.
fn smooth_line(input: &ReviewInput<'_>) -> Option<String> {
    let mut changes = Vec::new();
    for headline in input.headlines {
        let group = at_headline(input.errors, headline);
        for smooth in &group {
            let Some(linear) = smooth.scheme.scheme().and_then(Scheme::linear_counterpart) else {
                continue;
            };
            if let Some(base) = scheme_in(&group, linear) {
                let ratio = smooth.joint_position_cm.rms / base.joint_position_cm.rms.max(1e-12);
                changes.push(100.0 * (ratio - 1.0));
            }
        }
    }
    let low = changes.iter().copied().fold(f64::INFINITY, f64::min);
    let high = changes.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (!changes.is_empty()).then(|| {
        format!(
            "Smooth curves through the keys change the RMS joint-position error by {} to {} against the linear scheme of the same rotation representation (negative: closer to the input).",
            signed_percent(low),
            signed_percent(high)
        )
    })
}

/// How fast the error grows from the smallest to the largest analysed N.
fn growth_line(input: &ReviewInput<'_>) -> Option<String> {
    let mut factors = Vec::new();
    let (mut smallest, mut largest) = (usize::MAX, 0);
    for headline in input.headlines {
        for scheme in Scheme::ALL {
            let series = input.series(&headline.motion, scheme.title());
            if let (Some(first), Some(last)) = (series.first(), series.last())
                && series.len() > 1
            {
                smallest = smallest.min(n_of(first));
                largest = largest.max(n_of(last));
                factors.push(last.joint_position_cm.rms / first.joint_position_cm.rms.max(1e-12));
            }
        }
    }
    let low = factors.iter().copied().fold(f64::INFINITY, f64::min);
    let high = factors.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    // Keys `largest + 1` frames apart instead of `smallest + 1`.
    let spacing = (largest + 1) as f64 / (smallest + 1) as f64;
    let verdict = if low > spacing {
        "faster than the gap between keys"
    } else if high < spacing {
        "slower than the gap between keys"
    } else {
        "about as fast as the gap between keys"
    };
    (!factors.is_empty()).then(|| {
        format!(
            "The error grows {verdict}: from N = {smallest} to N = {largest} (keys {spacing:.1}× as far apart) the RMS joint-position error grows ×{low:.1} to ×{high:.1}, scheme by scheme."
        )
    })
}

fn closest_line(input: &ReviewInput<'_>, headline: &Headline) -> Option<String> {
    let group = at_headline(input.errors, headline);
    let by_rms = |x: &&&ErrorFigures, y: &&&ErrorFigures| {
        x.joint_position_cm.rms.total_cmp(&y.joint_position_cm.rms)
    };
    let best = group.iter().min_by(by_rms)?;
    let worst = group.iter().max_by(by_rms)?;
    (group.len() > 1).then(|| {
        format!(
            "On {} at N = {} ({}), {} keeps the joints closest to the input ({:.2} cm RMS, {:.1} cm at worst) and {} furthest ({:.2} cm RMS, {:.1}× as far).",
            headline.motion,
            headline.n,
            headline.source,
            figures_label(best),
            best.joint_position_cm.rms,
            best.joint_position_cm.max,
            figures_label(worst),
            worst.joint_position_cm.rms,
            worst.joint_position_cm.rms / best.joint_position_cm.rms.max(1e-12)
        )
    })
}

/// The largest gap between an Euler scheme and its quaternion counterpart.
fn euler_line(input: &ReviewInput<'_>) -> Option<String> {
    let mut worst: Option<(f64, String)> = None;
    for headline in input.headlines {
        let group = at_headline(input.errors, headline);
        for e in &group {
            let Some(counterpart) = e.scheme.scheme().and_then(Scheme::quaternion_counterpart)
            else {
                continue;
            };
            let Some(q) = scheme_in(&group, counterpart) else {
                continue;
            };
            let Some((gap, bone, other)) = largest_bone_gap(e, q) else {
                continue;
            };
            if gap >= 20.0 && worst.as_ref().is_none_or(|(known, _)| gap > *known) {
                let line = format!(
                    "Euler angles fail where quaternions do not: {} turns {} {:.0}° away from the input at frame {} of {} (N = {}), where {} stays within {:.0}°.",
                    e.scheme.title(),
                    bone.bone,
                    bone.max_degrees,
                    bone.max_frame,
                    headline.motion,
                    headline.n,
                    counterpart.title(),
                    other.max_degrees
                );
                worst = Some((gap, line));
            }
        }
    }
    worst.map(|(_, line)| line)
}

/// Fastest and slowest scheme on the first timed headline case.
fn cost_line(input: &ReviewInput<'_>) -> Option<String> {
    input.headlines.iter().find_map(|headline| {
        let times: Vec<&SchemeTiming> = input
            .timings
            .iter()
            .filter(|t| t.motion == headline.motion && timing_n(t) == headline.n)
            .collect();
        let by_median = |x: &&&SchemeTiming, y: &&&SchemeTiming| x.median_ms.total_cmp(&y.median_ms);
        let fastest = times.iter().min_by(by_median)?;
        let slowest = times.iter().max_by(by_median)?;
        (times.len() > 1).then(|| {
            format!(
                "Every scheme is fast: interpolating {}'s {} frames at N = {} takes {:.2} ms with {} up to {:.2} ms with {} ({:.1}× as long).",
                headline.motion,
                fastest.frames,
                headline.n,
                fastest.median_ms,
                fastest.scheme.title(),
                slowest.median_ms,
                slowest.scheme.title(),
                slowest.median_ms / fastest.median_ms.max(1e-9)
            )
        })
    })
}

/// What adaptive keys buy across every study, scheme and key count.
fn adaptive_line(studies: &[super::StudySummary]) -> Option<String> {
    let ratios: Vec<f64> = studies
        .iter()
        .flat_map(|study| &study.result.points)
        .map(|p| p.adaptive.rms_cm / p.uniform.rms_cm.max(1e-12))
        .collect();
    if ratios.is_empty() {
        return None;
    }
    let low = ratios.iter().copied().fold(f64::INFINITY, f64::min);
    let high = ratios.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Some(format!(
        "Keys chosen from the error beat evenly spaced ones: with about as many keys, adaptive keys leave {low:.2}–{high:.2}× the uniform schedule's RMS joint-position error."
    ))
}
