//! Findings phrased from this run's numbers. Every sentence is computed: a
//! different spec or data set gives different (still true) sentences. The
//! per-scheme reviews and the summary are [`super::review`]'s; this module
//! holds the causes they name (gimbal lock, long arcs, input jumps) and the
//! keyframe studies' findings.

use crate::report::StudySummary;
use crate::rotation::{euler_angle_between, nearest_equivalent_euler};
use crate::spec::Spec;

/// Why Euler interpolation went wrong at a frame: the keys around it.
pub(crate) fn euler_failure_cause(
    spec: &Spec,
    motion: &str,
    dropped: usize,
    bone: &str,
    frame: usize,
) -> Option<String> {
    let motion = spec
        .motions
        .iter()
        .find(|candidate| candidate.name == motion)?;
    let bone = motion.skeleton.bone_index(bone)?;
    let step = dropped + 1;
    let (before, after) = (frame / step * step, (frame / step + 1) * step);
    if after >= motion.motion.frame_count() {
        return None;
    }
    let (a, b) = (
        motion.motion.pose(before).rotation(bone),
        motion.motion.pose(after).rotation(bone),
    );
    let channel_change = (b - a).abs().max_element();
    let rotation_change = euler_angle_between(a, b);
    let near_gimbal = [a.y, b.y]
        .iter()
        .map(|ry| (ry.rem_euclid(180.0) - 90.0).abs())
        .fold(f64::INFINITY, f64::min);
    // The triple nearest a, equivalent to b: how far the channels must move at least.
    let nearest = nearest_equivalent_euler(b, a);
    let necessary = (nearest - a).abs().max_element();
    let mut causes = Vec::new();
    if near_gimbal < 20.0 {
        causes.push(format!(
            "ry is within {near_gimbal:.0}° of ±90° there (near gimbal lock)"
        ));
    }
    if channel_change > 1.5 * necessary + 10.0 {
        causes.push(format!(
            "its Euler channels change by up to {channel_change:.0}° between keyframes {before} and {after} although an equivalent triple is {necessary:.0}° away"
        ));
    } else if channel_change > 2.0 * rotation_change + 10.0 {
        causes.push(format!(
            "its Euler channels change by up to {channel_change:.0}° between keyframes {before} and {after} for a rotation of only {rotation_change:.0}°"
        ));
    }
    (!causes.is_empty()).then(|| causes.join(", and "))
}

/// The largest rotation (degrees) a bone's input makes from one frame to the
/// next anywhere in the motion, and where.
pub(crate) fn largest_input_jump(spec: &Spec, motion: &str, bone: &str) -> Option<(f64, usize)> {
    let motion = spec
        .motions
        .iter()
        .find(|candidate| candidate.name == motion)?;
    let bone = motion.skeleton.bone_index(bone)?;
    (1..motion.motion.frame_count())
        .map(|frame| {
            let step = euler_angle_between(
                motion.motion.pose(frame - 1).rotation(bone),
                motion.motion.pose(frame).rotation(bone),
            );
            (step, frame)
        })
        .max_by(|x, y| x.0.total_cmp(&y.0))
}

/// The sentence with its first letter upper-case (scheme titles start lower-case).
fn capitalised(sentence: String) -> String {
    let mut chars = sentence.chars();
    match chars.next() {
        Some(first) => first.to_uppercase().chain(chars).collect(),
        None => sentence,
    }
}

/// What adaptive keys buy, from each keyframe study: their error against the
/// uniform schedule's at each key count, and the keys each bound needs.
pub fn adaptive_findings(studies: &[StudySummary]) -> Vec<String> {
    let mut findings = Vec::new();
    for study in studies {
        findings.extend(adaptive_against_uniform(study));
        let mut bounds: Vec<f64> = Vec::new();
        for row in &study.result.bounds {
            if !bounds.contains(&row.bound_cm) {
                bounds.push(row.bound_cm);
            }
        }
        findings.extend(
            bounds
                .into_iter()
                .filter_map(|bound| keys_for_bound(study, bound)),
        );
    }
    findings.into_iter().map(capitalised).collect()
}

/// "adaptive keys on dance, against the uniform schedule …: RMS 0.46–0.70× …".
fn adaptive_against_uniform(study: &StudySummary) -> Option<String> {
    let points = &study.result.points;
    let mut counts: Vec<usize> = points.iter().map(|point| point.keys).collect();
    counts.sort_unstable();
    counts.dedup();
    let parts: Vec<String> = counts
        .into_iter()
        .filter_map(|count| {
            let at: Vec<_> = points.iter().filter(|point| point.keys == count).collect();
            let first = at.first()?;
            let rms: Vec<f64> = at
                .iter()
                .map(|p| p.adaptive.rms_cm / p.uniform.rms_cm.max(1e-12))
                .collect();
            let max: Vec<f64> = at
                .iter()
                .map(|p| p.adaptive.max_cm / p.uniform.max_cm.max(1e-12))
                .collect();
            Some(format!(
                "RMS {} and largest error {} at {count} keys (uniform N = {}, {} keys)",
                ratio_range(&rms),
                ratio_range(&max),
                first.uniform_n,
                first.uniform_keys
            ))
        })
        .collect();
    (!parts.is_empty()).then(|| {
        format!(
            "Adaptive keys on {} against the uniform schedule with about as many keys, over all frames and every scheme: {}.",
            study.motion,
            parts.join("; ")
        )
    })
}

/// "keeping every joint within 2 cm takes 136 (SQUAD) to 189 (linear Euler) adaptive keys …".
fn keys_for_bound(study: &StudySummary, bound: f64) -> Option<String> {
    let rows: Vec<_> = study
        .result
        .bounds
        .iter()
        .filter(|row| row.bound_cm == bound)
        .collect();
    let fewest = rows.iter().min_by_key(|row| row.adaptive)?;
    let most = rows.iter().max_by_key(|row| row.adaptive)?;
    let share = |keys: usize| 100.0 * keys as f64 / study.frames as f64;
    let uniform: Vec<String> = rows
        .iter()
        .filter_map(|row| {
            row.uniform
                .map(|(keys, n)| format!("{} {keys} (N = {n})", row.scheme.title()))
        })
        .collect();
    let uniform_phrase = if uniform.is_empty() {
        "no uniform schedule reaches it, not even N = 1".to_string()
    } else {
        format!("the uniform schedule needs {}", uniform.join(", "))
    };
    Some(format!(
        "Keeping every joint of every frame of {} within {bound} cm takes {} adaptive keys with {} to {} with {} ({:.1}–{:.1}% of the frames); {uniform_phrase}.",
        study.motion,
        fewest.adaptive,
        fewest.scheme.title(),
        most.adaptive,
        most.scheme.title(),
        share(fewest.adaptive),
        share(most.adaptive),
    ))
}

/// "0.46–0.70×" (or "0.50×" when all agree).
fn ratio_range(values: &[f64]) -> String {
    let low = values.iter().copied().fold(f64::INFINITY, f64::min);
    let high = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if (high - low).abs() < 0.005 {
        format!("{low:.2}×")
    } else {
        format!("{low:.2}–{high:.2}×")
    }
}
