//! Findings phrased from this run's numbers. Every sentence is computed: a
//! different spec or data set gives different (still true) sentences.

use std::collections::BTreeMap;

use crate::analysis::ErrorFigures;
use crate::interpolation::Scheme;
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

/// The error figures grouped by (motion, N), in first-seen order.
fn by_case(errors: &[ErrorFigures]) -> Vec<((String, usize), Vec<&ErrorFigures>)> {
    let mut groups: Vec<((String, usize), Vec<&ErrorFigures>)> = Vec::new();
    for figures in errors {
        let key = (figures.motion.clone(), figures.dropped);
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
        .find(|figures| figures.scheme == scheme)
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
        .map(|graph| graph.dropped)
        .chain(
            spec.videos
                .iter()
                .filter(|video| video.motion == index)
                .filter_map(|video| video.scheme.map(|(_, n)| n)),
        )
        .next()
        .or_else(|| {
            errors
                .iter()
                .filter(|figures| figures.motion == motion)
                .map(|figures| figures.dropped)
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
    let low = values.iter().copied().fold(f64::INFINITY, f64::min);
    let high = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if (high - low).abs() < 0.5 {
        format!("{low:.0}{unit}")
    } else {
        format!("{low:.0} to {high:.0}{unit}")
    }
}

pub fn findings(
    errors: &[ErrorFigures],
    timings: &[SchemeTiming],
    spec: &Spec,
    machine: &Machine,
) -> Vec<String> {
    let mut findings = Vec::new();
    let groups = by_case(errors);
    let motions: Vec<String> = spec
        .motions
        .iter()
        .map(|motion| motion.name.clone())
        .filter(|name| errors.iter().any(|figures| figures.motion == *name))
        .collect();

    for motion in &motions {
        let Some(n) = primary_n(spec, motion, errors) else {
            continue;
        };
        let Some((_, group)) = groups
            .iter()
            .find(|((name, dropped), _)| name == motion && *dropped == n)
        else {
            continue;
        };
        // Headline: which scheme is closest, by position and by angle.
        if group.len() >= 2 {
            let by_position = |x: &&&ErrorFigures, y: &&&ErrorFigures| {
                x.joint_position_cm.rms.total_cmp(&y.joint_position_cm.rms)
            };
            let by_angle = |x: &&&ErrorFigures, y: &&&ErrorFigures| {
                x.joint_angle_degrees
                    .rms
                    .total_cmp(&y.joint_angle_degrees.rms)
            };
            let best = group.iter().min_by(by_position).expect("not empty");
            let worst = group.iter().max_by(by_position).expect("not empty");
            let best_angle = group.iter().min_by(by_angle).expect("not empty");
            let worst_angle = group.iter().max_by(by_angle).expect("not empty");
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
            // What dominates the angle error.
            if let Some(top) = best_angle.bones.first() {
                let total: f64 = best_angle
                    .bones
                    .iter()
                    .map(|bone| bone.rms_degrees * bone.rms_degrees)
                    .sum();
                let share = top.rms_degrees * top.rms_degrees / total.max(1e-12) * 100.0;
                if share > 25.0 {
                    sentence += &format!(
                        ". {share:.0}% of {}'s squared angle error is in {} alone",
                        best_angle.scheme.title(),
                        top.bone
                    );
                    if let Some((jump, frame)) = largest_input_jump(spec, motion, &top.bone)
                        && jump > 45.0
                    {
                        sentence += &format!(
                            ", whose input turns by up to {jump:.0}° from one frame to the next (frame {frame}): a jump no keyframe scheme can follow"
                        );
                    }
                }
            }
            sentence += ".";
            findings.push(sentence);
        }
        // Where Euler interpolation fails and quaternions do not: the bone
        // with the largest gap between the two schemes' worst errors.
        for (euler, quaternion) in [
            (Scheme::LinearEuler, Scheme::Slerp),
            (Scheme::BezierEuler, Scheme::BezierSlerp),
        ] {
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
            match euler_failure_cause(spec, motion, n, &bone.bone, bone.max_frame) {
                Some(cause) => sentence += &format!("; {cause}."),
                None => sentence += ".",
            }
            findings.push(sentence);
        }
    }

    // What the Bezier schemes buy across N, and what they cost.
    for motion in &motions {
        let mut parts = Vec::new();
        let mut ns: Vec<usize> = Vec::new();
        for (linear, bezier, label) in [
            (Scheme::LinearEuler, Scheme::BezierEuler, "Euler"),
            (Scheme::Slerp, Scheme::BezierSlerp, "quaternion"),
        ] {
            let mut position = Vec::new();
            let mut angle = Vec::new();
            for ((name, dropped), group) in &groups {
                if name != motion {
                    continue;
                }
                if let (Some(l), Some(b)) = (find(group, linear), find(group, bezier)) {
                    position.push(percent_change(
                        l.joint_position_cm.rms,
                        b.joint_position_cm.rms,
                    ));
                    angle.push(percent_change(
                        l.joint_angle_degrees.rms,
                        b.joint_angle_degrees.rms,
                    ));
                    if !ns.contains(dropped) {
                        ns.push(*dropped);
                    }
                }
            }
            if position.is_empty() {
                continue;
            }
            let mut part = format!(
                "{label}: joint-position error {}, joint-angle error {}",
                range_phrase(&position, "%"),
                range_phrase(&angle, "%")
            );
            let cost: Vec<f64> = timings
                .iter()
                .filter(|timing| timing.motion == *motion && timing.scheme == bezier)
                .filter_map(|timing| {
                    let base = timings.iter().find(|other| {
                        other.motion == timing.motion
                            && other.dropped == timing.dropped
                            && other.scheme == linear
                    })?;
                    Some(timing.median_ms / base.median_ms.max(1e-9))
                })
                .collect();
            if let Some(ratio) = cost.first() {
                part += &format!(", at {ratio:.1}× the computation time");
            }
            parts.push(part);
        }
        if !parts.is_empty() {
            ns.sort_unstable();
            let ns: Vec<String> = ns.iter().map(|n| n.to_string()).collect();
            findings.push(format!(
                "Bezier against linear interpolation on {motion}, change in RMS error over N = {} (negative: Bezier is closer to the input): {}.",
                ns.join(", "),
                parts.join("; ")
            ));
        }
    }

    // How error grows with N.
    let mut series: BTreeMap<(String, Scheme), Vec<(usize, f64)>> = BTreeMap::new();
    for figures in errors {
        series
            .entry((figures.motion.clone(), figures.scheme))
            .or_default()
            .push((figures.dropped, figures.joint_position_cm.rms));
    }
    for motion in &motions {
        let mut parts = Vec::new();
        for scheme in Scheme::ALL {
            let Some(points) = series.get_mut(&(motion.clone(), scheme)) else {
                continue;
            };
            if points.len() < 2 {
                continue;
            }
            points.sort_by_key(|point| point.0);
            let (first, last) = (points[0], *points.last().expect("two points"));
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
        if !parts.is_empty() {
            findings.push(format!(
                "RMS joint-position error on {motion} grows with N: {}.",
                parts.join("; ")
            ));
        }
    }

    // Computation time.
    let mut by_motion: BTreeMap<(String, usize), Vec<&SchemeTiming>> = BTreeMap::new();
    for timing in timings {
        by_motion
            .entry((timing.motion.clone(), timing.dropped))
            .or_default()
            .push(timing);
    }
    for ((motion, dropped), times) in by_motion {
        let fastest = times
            .iter()
            .min_by(|x, y| x.median_ms.total_cmp(&y.median_ms))
            .expect("not empty");
        let slowest = times
            .iter()
            .max_by(|x, y| x.median_ms.total_cmp(&y.median_ms))
            .expect("not empty");
        findings.push(format!(
            "Interpolating {motion} at N = {dropped} ({} frames, all bones) takes {:.2} ms with {} (fastest) up to {:.2} ms with {} (slowest, {:.1}× as long): the median of repeated runs on {} with {} cores.",
            fastest.frames,
            fastest.median_ms,
            fastest.scheme.title(),
            slowest.median_ms,
            slowest.scheme.title(),
            slowest.median_ms / fastest.median_ms.max(1e-9),
            machine.cpu,
            machine.cores
        ));
    }
    findings.into_iter().map(capitalised).collect()
}

/// The sentence with its first letter upper-case (scheme titles start lower-case).
fn capitalised(sentence: String) -> String {
    let mut chars = sentence.chars();
    match chars.next() {
        Some(first) => first.to_uppercase().chain(chars).collect(),
        None => sentence,
    }
}
