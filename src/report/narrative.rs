//! Findings phrased from this run's numbers. Every sentence is computed: a
//! different spec or data set gives different (still true) sentences.

use std::collections::BTreeMap;

use crate::analysis::ErrorFigures;
use crate::candidate::Candidate;
use crate::interpolation::Scheme;
use crate::report::StudySummary;
use crate::rotation::{euler_angle_between, nearest_equivalent_euler};
use crate::spec::Spec;
use crate::timing::{Machine, SchemeTiming};

fn percent_change(from: f64, to: f64) -> f64 {
    if from == 0.0 {
        0.0
    } else {
        (to - from) / from * 100.0
    }
}

/// The error figures of uniform schedules grouped by (motion, N), in
/// first-seen order. (Adaptive keys have findings of their own.)
fn by_case(errors: &[ErrorFigures]) -> Vec<((String, usize), Vec<&ErrorFigures>)> {
    let mut groups: Vec<((String, usize), Vec<&ErrorFigures>)> = Vec::new();
    for figures in errors {
        let Some(dropped) = figures.uniform_n() else {
            continue;
        };
        let key = (figures.motion.clone(), dropped);
        match groups.iter_mut().find(|(existing, _)| *existing == key) {
            Some((_, members)) => members.push(figures),
            None => groups.push((key, vec![figures])),
        }
    }
    groups
}

fn find<'a>(group: &[&'a ErrorFigures], scheme: Scheme) -> Option<&'a ErrorFigures> {
    group
        .iter()
        .copied()
        .find(|figures| figures.scheme == Candidate::Scheme(scheme))
}

/// Why Euler interpolation went wrong at a frame: the keys around it.
fn euler_failure_cause(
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

/// The N a motion's graphs and videos use (the first), else its smallest analysed N.
fn primary_n(spec: &Spec, motion: &str, errors: &[ErrorFigures]) -> Option<usize> {
    let index = spec
        .motions
        .iter()
        .position(|candidate| candidate.name == motion)?;
    spec.graphs
        .iter()
        .filter(|graph| graph.motion == index)
        .filter_map(|graph| graph.schedule.uniform_n())
        .chain(
            spec.videos
                .iter()
                .filter(|video| video.motion == index)
                .filter_map(|video| video.scheme.as_ref()?.schedule.uniform_n()),
        )
        .next()
        .or_else(|| {
            errors
                .iter()
                .filter(|figures| figures.motion == motion)
                .filter_map(|figures| figures.uniform_n())
                .min()
        })
}

/// The largest rotation (degrees) a bone's input makes from one frame to the
/// next anywhere in the motion, and where.
fn largest_input_jump(spec: &Spec, motion: &str, bone: &str) -> Option<(f64, usize)> {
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

fn range_phrase(values: &[f64], unit: &str) -> String {
    let (low, high) = rounded_range(values);
    if low == high {
        format!("{low:.0}{unit}")
    } else {
        format!("{low:.0} to {high:.0}{unit}")
    }
}

/// The smallest and largest value, rounded to whole numbers (−0 made 0).
fn rounded_range(values: &[f64]) -> (f64, f64) {
    let low = values.iter().copied().fold(f64::INFINITY, f64::min);
    let high = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (low.round() + 0.0, high.round() + 0.0)
}

/// What every finding reads from: this run's figures, grouped.
struct Run<'a> {
    errors: &'a [ErrorFigures],
    timings: &'a [SchemeTiming],
    spec: &'a Spec,
    groups: Vec<((String, usize), Vec<&'a ErrorFigures>)>,
}

impl<'a> Run<'a> {
    /// The error figures of `motion` at N = `n`, one per scheme measured.
    fn group(&self, motion: &str, n: usize) -> Option<&[&'a ErrorFigures]> {
        self.groups
            .iter()
            .find(|((name, dropped), _)| name == motion && *dropped == n)
            .map(|(_, group)| group.as_slice())
    }

    /// For each N of `motion` where both schemes were measured, their figures.
    fn pairs(
        &self,
        motion: &str,
        first: Scheme,
        second: Scheme,
    ) -> Vec<(usize, &'a ErrorFigures, &'a ErrorFigures)> {
        let mut pairs: Vec<_> = self
            .groups
            .iter()
            .filter(|((name, _), _)| name == motion)
            .filter_map(|((_, n), group)| Some((*n, find(group, first)?, find(group, second)?)))
            .collect();
        pairs.sort_by_key(|(n, _, _)| *n);
        pairs
    }

    /// How many times as long `scheme` takes as `base` on `motion` (the first
    /// N both were timed at).
    fn time_ratio(&self, motion: &str, scheme: Scheme, base: Scheme) -> Option<f64> {
        self.timings
            .iter()
            .filter(|timing| timing.motion == motion && timing.scheme == scheme)
            .find_map(|timing| {
                let other = self.timings.iter().find(|other| {
                    other.motion == timing.motion
                        && other.dropped == timing.dropped
                        && other.scheme == base
                })?;
                Some(timing.median_ms / other.median_ms.max(1e-9))
            })
    }
}

/// Findings phrased from this run's numbers, one kind of finding per function.
pub fn findings(
    errors: &[ErrorFigures],
    timings: &[SchemeTiming],
    spec: &Spec,
    machine: &Machine,
) -> Vec<String> {
    let run = Run {
        errors,
        timings,
        spec,
        groups: by_case(errors),
    };
    let motions: Vec<&str> = spec
        .motions
        .iter()
        .map(|motion| motion.name.as_str())
        .filter(|name| errors.iter().any(|figures| figures.motion == *name))
        .collect();
    let mut findings = Vec::new();
    for &motion in &motions {
        if let Some(n) = primary_n(spec, motion, errors)
            && let Some(group) = run.group(motion, n)
        {
            findings.extend(closest_and_furthest(&run, motion, n, group));
            findings.extend(euler_failures(&run, motion, n, group));
        }
    }
    for &motion in &motions {
        findings.extend(smooth_against_linear(&run, motion));
    }
    for &motion in &motions {
        findings.extend(alternative_rotation_curves(&run, motion));
    }
    for &motion in &motions {
        findings.extend(growth_with_n(&run, motion));
    }
    findings.extend(motion_files(&run));
    findings.extend(computation_times(timings, machine));
    findings.into_iter().map(capitalised).collect()
}

/// How each motion file (a `{ file, label }` candidate) did against the
/// built-in schemes at the same motion and N.
fn motion_files(run: &Run<'_>) -> Vec<String> {
    let mut findings = Vec::new();
    for ((motion, n), group) in &run.groups {
        for figures in group {
            let Candidate::File(file) = &figures.scheme else {
                continue;
            };
            let position = &figures.joint_position_cm;
            let mut sentence = format!(
                "{} ({}) on {motion} at N = {n} is {:.2} cm RMS from the input's joints, {:.1} cm at worst (frame {}, {})",
                file.label,
                file.file,
                position.rms,
                position.max,
                position.max_frame,
                position.max_bone.as_deref().unwrap_or("a joint")
            );
            let best = group
                .iter()
                .filter(|other| other.scheme.scheme().is_some())
                .min_by(|x, y| x.joint_position_cm.rms.total_cmp(&y.joint_position_cm.rms));
            if let Some(best) = best {
                let ratio = position.rms / best.joint_position_cm.rms.max(1e-12);
                sentence += &format!(
                    ": {ratio:.2}× the RMS of {}, the closest built-in scheme there ({:.2} cm)",
                    best.scheme.title(),
                    best.joint_position_cm.rms
                );
            }
            findings.push(sentence + ".");
        }
    }
    findings
}

/// Which scheme keeps the joints closest, by position and by angle, and what
/// dominates the angle error.
fn closest_and_furthest(
    run: &Run<'_>,
    motion: &str,
    n: usize,
    group: &[&ErrorFigures],
) -> Option<String> {
    if group.len() < 2 {
        return None;
    }
    let by_position = |x: &&&ErrorFigures, y: &&&ErrorFigures| {
        x.joint_position_cm.rms.total_cmp(&y.joint_position_cm.rms)
    };
    let by_angle = |x: &&&ErrorFigures, y: &&&ErrorFigures| {
        x.joint_angle_degrees
            .rms
            .total_cmp(&y.joint_angle_degrees.rms)
    };
    let best = group.iter().min_by(by_position)?;
    let worst = group.iter().max_by(by_position)?;
    let best_angle = group.iter().min_by(by_angle)?;
    let worst_angle = group.iter().max_by(by_angle)?;
    let mut sentence = format!(
        "On {motion} at N = {n}, {} keeps the joints closest to the input ({:.2} cm RMS, {:.1} cm at worst) and {} furthest ({:.2} cm RMS, {:.1}× as far)",
        best.scheme.title(),
        best.joint_position_cm.rms,
        best.joint_position_cm.max,
        worst.scheme.title(),
        worst.joint_position_cm.rms,
        worst.joint_position_cm.rms / best.joint_position_cm.rms.max(1e-12)
    );
    let spread = percent_change(
        best_angle.joint_angle_degrees.rms,
        worst_angle.joint_angle_degrees.rms,
    );
    sentence += &format!(
        "; by RMS joint angle {} is best ({:.2}°) and {} worst ({:.2}°, {spread:.0}% more)",
        best_angle.scheme.title(),
        best_angle.joint_angle_degrees.rms,
        worst_angle.scheme.title(),
        worst_angle.joint_angle_degrees.rms
    );
    sentence += &dominant_bone(run, motion, best_angle);
    sentence += ".";
    Some(sentence)
}

/// ". 45% of X's squared angle error is in rthumb alone, whose input …", or
/// nothing when no bone stands out.
fn dominant_bone(run: &Run<'_>, motion: &str, figures: &ErrorFigures) -> String {
    let Some(top) = figures.bones.first() else {
        return String::new();
    };
    let total: f64 = figures
        .bones
        .iter()
        .map(|bone| bone.rms_degrees * bone.rms_degrees)
        .sum();
    let share = top.rms_degrees * top.rms_degrees / total.max(1e-12) * 100.0;
    if share <= 25.0 {
        return String::new();
    }
    let mut phrase = format!(
        ". {share:.0}% of {}'s squared angle error is in {} alone",
        figures.scheme.title(),
        top.bone
    );
    if let Some((jump, frame)) = largest_input_jump(run.spec, motion, &top.bone)
        && jump > 45.0
    {
        phrase += &format!(
            ", whose input turns by up to {jump:.0}° from one frame to the next (frame {frame}): a jump no keyframe scheme can follow"
        );
    }
    phrase
}

/// Where an Euler scheme fails and its quaternion counterpart (the same
/// root-translation rule) does not: the bone with the largest gap between the
/// two schemes' worst errors, and why.
fn euler_failures(run: &Run<'_>, motion: &str, n: usize, group: &[&ErrorFigures]) -> Vec<String> {
    let mut findings = Vec::new();
    for euler in Scheme::ALL.into_iter().filter(|s| !s.uses_quaternions()) {
        let Some(quaternion) = euler.quaternion_counterpart() else {
            continue;
        };
        let (Some(e), Some(q)) = (find(group, euler), find(group, quaternion)) else {
            continue;
        };
        let gap = e
            .bones
            .iter()
            .filter_map(|bone| {
                let other = q
                    .bones
                    .iter()
                    .find(|candidate| candidate.bone == bone.bone)?;
                Some((bone.max_degrees - other.max_degrees, bone, other))
            })
            .max_by(|x, y| x.0.total_cmp(&y.0));
        let Some((gap, bone, other)) = gap else {
            continue;
        };
        if gap < 20.0 {
            continue;
        }
        let mut sentence = format!(
            "{} fails visibly on {motion} at N = {n}: at frame {} it turns {} {:.0}° away from the input, while {}'s worst for that bone is {:.0}°",
            euler.title(),
            bone.max_frame,
            bone.bone,
            bone.max_degrees,
            quaternion.title(),
            other.max_degrees
        );
        match euler_failure_cause(run.spec, motion, n, &bone.bone, bone.max_frame) {
            Some(cause) => sentence += &format!("; {cause}."),
            None => sentence += ".",
        }
        findings.push(sentence);
    }
    findings
}

/// What the smooth (cubic) schemes buy against the linear one of the same
/// rotation representation, across N, and what they cost.
fn smooth_against_linear(run: &Run<'_>, motion: &str) -> Option<String> {
    let mut parts = Vec::new();
    let mut ns: Vec<usize> = Vec::new();
    for smooth in Scheme::ALL {
        let Some(linear) = smooth.linear_counterpart() else {
            continue;
        };
        let pairs = run.pairs(motion, linear, smooth);
        if pairs.is_empty() {
            continue;
        }
        let position: Vec<f64> = pairs
            .iter()
            .map(|(_, l, b)| percent_change(l.joint_position_cm.rms, b.joint_position_cm.rms))
            .collect();
        let angle: Vec<f64> = pairs
            .iter()
            .map(|(_, l, b)| percent_change(l.joint_angle_degrees.rms, b.joint_angle_degrees.rms))
            .collect();
        ns.extend(pairs.iter().map(|(n, _, _)| *n));
        let mut part = format!(
            "{} against {}: joint-position error {}, joint-angle error {}",
            smooth.title(),
            linear.title(),
            range_phrase(&position, "%"),
            range_phrase(&angle, "%")
        );
        if let Some(ratio) = run.time_ratio(motion, smooth, linear) {
            part += &format!(", at {ratio:.1}× the computation time");
        }
        parts.push(part);
    }
    if parts.is_empty() {
        return None;
    }
    ns.sort_unstable();
    ns.dedup();
    Some(format!(
        "Smooth against linear interpolation on {motion}, change in RMS error over N = {} (negative: the smooth scheme is closer to the input): {}.",
        join_numbers(&ns),
        parts.join("; ")
    ))
}

/// Schemes that differ only in their rotation curve (say SQUAD and Bezier
/// SLERP): how close their errors are, and their computation times.
fn alternative_rotation_curves(run: &Run<'_>, motion: &str) -> Vec<String> {
    let mut findings = Vec::new();
    for scheme in Scheme::ALL {
        let Some(base) = scheme.rotation_alternative_of() else {
            continue;
        };
        let pairs = run.pairs(motion, base, scheme);
        if pairs.is_empty() {
            continue;
        }
        let position: Vec<f64> = pairs
            .iter()
            .map(|(_, b, s)| percent_change(b.joint_position_cm.rms, s.joint_position_cm.rms))
            .collect();
        let (n, at_base, at_scheme) = pairs[0];
        let mut sentence = format!(
            "{} against {} on {motion}: RMS joint-position error {} over N = {} ({:.2} cm against {:.2} cm at N = {n}; worst {:.1} cm against {:.1} cm)",
            scheme.title(),
            base.title(),
            signed_range_phrase(&position, "%"),
            join_numbers(&pairs.iter().map(|(n, _, _)| *n).collect::<Vec<_>>()),
            at_scheme.joint_position_cm.rms,
            at_base.joint_position_cm.rms,
            at_scheme.joint_position_cm.max,
            at_base.joint_position_cm.max,
        );
        if let Some(ratio) = run.time_ratio(motion, scheme, base) {
            sentence += &format!(", at {ratio:.2}× {}'s computation time", base.title());
        }
        sentence += ".";
        findings.push(sentence);
    }
    findings
}

/// How the RMS joint-position error grows with N, per scheme.
fn growth_with_n(run: &Run<'_>, motion: &str) -> Option<String> {
    let mut series: BTreeMap<Scheme, Vec<(usize, f64)>> = BTreeMap::new();
    for figures in run.errors.iter().filter(|figures| figures.motion == motion) {
        if let (Some(dropped), Some(scheme)) = (figures.uniform_n(), figures.scheme.scheme()) {
            series
                .entry(scheme)
                .or_default()
                .push((dropped, figures.joint_position_cm.rms));
        }
    }
    let mut parts = Vec::new();
    for (scheme, points) in &mut series {
        if points.len() < 2 {
            continue;
        }
        points.sort_by_key(|point| point.0);
        let (first, last) = (points[0], points[points.len() - 1]);
        let factor = if first.1 > 0.0 {
            format!(" (×{:.0})", last.1 / first.1)
        } else {
            String::new()
        };
        parts.push(format!(
            "{} from {:.2} cm at N = {} to {:.2} cm at N = {}{factor}",
            scheme.title(),
            first.1,
            first.0,
            last.1,
            last.0
        ));
    }
    (!parts.is_empty()).then(|| {
        format!(
            "RMS joint-position error on {motion} grows with N: {}.",
            parts.join("; ")
        )
    })
}

/// The fastest and slowest scheme for each timed motion and N.
fn computation_times(timings: &[SchemeTiming], machine: &Machine) -> Vec<String> {
    let mut by_case: BTreeMap<(String, usize), Vec<&SchemeTiming>> = BTreeMap::new();
    for timing in timings {
        by_case
            .entry((timing.motion.clone(), timing.dropped))
            .or_default()
            .push(timing);
    }
    by_case
        .into_iter()
        .filter_map(|((motion, dropped), times)| {
            let by_median = |x: &&&SchemeTiming, y: &&&SchemeTiming| x.median_ms.total_cmp(&y.median_ms);
            let fastest = times.iter().min_by(by_median)?;
            let slowest = times.iter().max_by(by_median)?;
            Some(format!(
                "Interpolating {motion} at N = {dropped} ({} frames, all bones) takes {:.2} ms with {} (fastest) up to {:.2} ms with {} (slowest, {:.1}× as long): the median of repeated runs on {} with {} cores.",
                fastest.frames,
                fastest.median_ms,
                fastest.scheme.title(),
                slowest.median_ms,
                slowest.scheme.title(),
                slowest.median_ms / fastest.median_ms.max(1e-9),
                machine.cpu,
                machine.cores
            ))
        })
        .collect()
}

fn join_numbers(numbers: &[usize]) -> String {
    let texts: Vec<String> = numbers.iter().map(|n| n.to_string()).collect();
    texts.join(", ")
}

/// Like [`range_phrase`], with an explicit sign: "+3%", "-2 to +4%".
fn signed_range_phrase(values: &[f64], unit: &str) -> String {
    let (low, high) = rounded_range(values);
    if low == high {
        format!("{low:+.0}{unit}")
    } else {
        format!("{low:+.0} to {high:+.0}{unit}")
    }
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
