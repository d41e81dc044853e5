//! The checks of the other tables against their motions: `[[graph]]`,
//! `[[video]]` (its camera, schedule and exports), `[[analysis]]` and
//! `[[keyframe_study]]`.

#[allow(unused_imports)]
use super::*;

/// The `[[graph]]` tables, checked against their motions.
pub(super) fn check_graphs(
    locator: &Locator<'_>,
    entries: &[Spanned<GraphEntry>],
    motions: &[SpecMotion],
    files: &mut FileCandidates<'_>,
) -> Result<Vec<GraphSpec>, SpecError> {
    let mut graphs: Vec<GraphSpec> = Vec::new();
    for spanned in entries {
        let entry = spanned.get_ref();
        check_new_name(
            locator,
            &entry.name,
            "graph",
            ".png",
            graphs.iter().map(|graph| graph.name.as_str()),
        )?;
        let motion_index = find_motion(locator, motions, &entry.motion)?;
        let motion = &motions[motion_index];
        let joint = check_joint(locator, &entry.joint, &entry.axis, motion)?;
        let frames = check_frames(locator, &entry.frames, motion)?;
        let schedule = ScheduleFields {
            n: &entry.n,
            keys: &entry.keys,
            max_error: &entry.max_error,
        }
        .check(locator, motion.motion.frame_count())?
        .ok_or_else(|| locator.at(spanned, format_args!("a graph needs {SCHEDULE_FIELDS}")))?;
        let empty = format!("schemes lists no scheme ({})", Scheme::names_in_words());
        let schemes = check_candidates(
            locator,
            &entry.schemes,
            &empty,
            (motion_index, motion),
            files,
        )?;
        check_files_are_uniform(locator, entry.schemes.get_ref(), &schemes, schedule)?;
        graphs.push(GraphSpec {
            name: entry.name.get_ref().clone(),
            motion: motion_index,
            joint,
            axis: *entry.axis.get_ref(),
            frames,
            schedule,
            schemes,
            title: entry
                .title
                .as_ref()
                .map(|title| check_title(locator, title))
                .transpose()?,
        });
    }
    Ok(graphs)
}

/// A graph's joint: a bone of the motion's skeleton with a dof about `axis`.
pub(super) fn check_joint(
    locator: &Locator<'_>,
    joint: &Spanned<String>,
    axis: &Spanned<Axis>,
    motion: &SpecMotion,
) -> Result<usize, SpecError> {
    let skeleton = &motion.skeleton;
    let joint_name = joint.get_ref();
    let index = skeleton.bone_index(joint_name).ok_or_else(|| {
        let joints: Vec<&str> = skeleton.bone_names().collect();
        locator.at(
            joint,
            format_args!(
                "unknown joint '{joint_name}' in {} (joints: {})",
                motion.skeleton_path.display(),
                joints.join(", ")
            ),
        )
    })?;
    let bone = skeleton.bone(index);
    let dof = Dof::of_axis(*axis.get_ref());
    if skeleton.is_bvh() && !bone.dofs.contains(&dof) {
        let axis_name = axis.get_ref().name().to_uppercase();
        return Err(locator.at(
            axis,
            format_args!(
                "joint '{joint_name}' has no {axis_name}rotation channel in {}",
                motion.skeleton_path.display()
            ),
        ));
    }
    if index != ROOT && !bone.dofs.contains(&dof) {
        let dofs = if bone.dofs.is_empty() {
            "it has none".to_string()
        } else {
            bone.dof_names()
        };
        return Err(locator.at(
            axis,
            format_args!(
                "joint '{joint_name}' has no {} dof in {} (its dofs: {dofs})",
                dof.name(),
                motion.skeleton_path.display()
            ),
        ));
    }
    Ok(index)
}

/// The `[[video]]` tables, checked against their motions.
pub(super) fn check_videos(
    locator: &Locator<'_>,
    entries: &[Spanned<VideoEntry>],
    motions: &[SpecMotion],
    files: &mut FileCandidates<'_>,
) -> Result<Vec<VideoSpec>, SpecError> {
    let mut videos: Vec<VideoSpec> = Vec::new();
    for entry in entries {
        let entry = entry.get_ref();
        check_new_name(
            locator,
            &entry.name,
            "video",
            ".mp4",
            videos.iter().map(|video| video.name.as_str()),
        )?;
        check_mp4_clash(locator, &entry.name, &videos)?;
        let motion_index = find_motion(locator, motions, &entry.motion)?;
        let motion = &motions[motion_index];
        let frames = match &entry.frames {
            Some(frames) => check_frames(locator, frames, motion)?,
            None => 0..=motion.motion.frame_count() - 1,
        };
        let stride = match &entry.stride {
            Some(stride) if *stride.get_ref() == 0 => {
                return Err(locator.at(stride, "stride must be at least 1 (1 renders every frame)"));
            }
            Some(stride) => *stride.get_ref(),
            None => 1,
        };
        videos.push(VideoSpec {
            name: entry.name.get_ref().clone(),
            motion: motion_index,
            scheme: check_overlay(locator, entry, (motion_index, motion), files)?,
            frames,
            stride,
            mp4: entry.mp4.unwrap_or(true),
            exports: check_exports(locator, entry, motion)?,
            camera: check_camera(locator, entry)?,
        });
    }
    Ok(videos)
}

/// A video's camera: `camera = "course"` (the default) or `"follow"`.
pub(super) fn check_camera(
    locator: &Locator<'_>,
    entry: &VideoEntry,
) -> Result<crate::camera::CameraMode, SpecError> {
    let Some(camera) = &entry.camera else {
        return Ok(crate::camera::CameraMode::Course);
    };
    crate::camera::CameraMode::parse(camera.get_ref()).ok_or_else(|| {
        locator.at(
            camera,
            format_args!(
                "camera = \"{}\": expected \"course\" (the course player's fixed camera) or \"follow\" (its angles, following the root)",
                camera.get_ref()
            ),
        )
    })
}

/// A video's AMC output: `amc = true`, with `dofs = "3"` or `"asf"`.
/// A video's exports: `exports = [...]` (or the older `bvh = true`,
/// `amc = true`), each format once, AMC only for an ASF motion and in the
/// channels `dofs` asks for (which needs an AMC export).
pub(super) fn check_exports(
    locator: &Locator<'_>,
    entry: &VideoEntry,
    motion: &SpecMotion,
) -> Result<Vec<MotionFormat>, SpecError> {
    let layout = check_dofs(locator, entry)?;
    let names: Vec<(String, usize)> = match &entry.exports {
        Some(list) if entry.bvh.is_some() || entry.amc.is_some() => {
            return Err(locator.at(
                list,
                "exports = [...] replaces bvh = … and amc = …: list every format in exports alone",
            ));
        }
        Some(list) => list
            .get_ref()
            .iter()
            .map(|name| (name.get_ref().clone(), name.span().start))
            .collect(),
        None => {
            let at = entry.name.span().start;
            let flag =
                |on: Option<bool>, name: &str| on.unwrap_or(false).then(|| (name.to_string(), at));
            flag(entry.bvh, "bvh")
                .into_iter()
                .chain(flag(entry.amc, "amc"))
                .collect()
        }
    };
    let mut exports = Vec::new();
    for (name, at) in names {
        let format = MotionFormat::of_name(&name, layout).ok_or_else(|| {
            locator.at_offset(
                at,
                format_args!(
                    "unknown export \"{name}\": expected {}",
                    MotionFormat::all(layout)
                        .map(|f| format!("\"{}\"", f.name()))
                        .join(", ")
                ),
            )
        })?;
        if exports.contains(&format) {
            return Err(locator.at_offset(at, format_args!("\"{name}\" is listed twice")));
        }
        if matches!(format, MotionFormat::Amc(_)) && motion.skeleton.is_bvh() {
            return Err(locator.at_offset(
                at,
                format_args!(
                    "an AMC export needs an ASF/AMC motion, and motion '{}' is a BVH file (export \"bvh\", \"glb\" or \"gltf\")",
                    motion.name
                ),
            ));
        }
        exports.push(format);
    }
    if let Some(dofs) = &entry.dofs
        && !exports
            .iter()
            .any(|format| matches!(format, MotionFormat::Amc(_)))
    {
        return Err(locator.at(
            dofs,
            "dofs is only used with an AMC export (it chooses the AMC's channels)",
        ));
    }
    Ok(exports)
}

/// The AMC channels `dofs` asks for: `"3"` (the default) or `"asf"`.
pub(super) fn check_dofs(
    locator: &Locator<'_>,
    entry: &VideoEntry,
) -> Result<DofLayout, SpecError> {
    let Some(dofs) = &entry.dofs else {
        return Ok(DofLayout::ThreeDof);
    };
    match dofs.get_ref().as_str() {
        "3" => Ok(DofLayout::ThreeDof),
        "asf" => Ok(DofLayout::Asf),
        other => Err(locator.at(
            dofs,
            format_args!(
                "dofs = \"{other}\": expected \"3\" (the course's 3-dof AMC) or \"asf\" (each bone's own ASF dofs)"
            ),
        )),
    }
}

/// A video's scheme and its schedule: both or neither.
pub(super) fn check_overlay(
    locator: &Locator<'_>,
    entry: &VideoEntry,
    (motion_index, motion): (usize, &SpecMotion),
    files: &mut FileCandidates<'_>,
) -> Result<Option<SchemeSchedule>, SpecError> {
    let fields = ScheduleFields {
        n: &entry.n,
        keys: &entry.keys,
        max_error: &entry.max_error,
    };
    let schedule = fields.check(locator, motion.motion.frame_count())?;
    match (&entry.scheme, schedule) {
        (Some(scheme), Some(schedule)) => {
            let candidate = check_candidate(locator, scheme, (motion_index, motion), files)?;
            let candidates = [candidate];
            let values = std::slice::from_ref(scheme);
            check_files_are_uniform(locator, values, &candidates, schedule)?;
            let [scheme] = candidates;
            Ok(Some(SchemeSchedule { scheme, schedule }))
        }
        (Some(scheme), None) => Err(locator.at(
            scheme,
            format_args!("a video with a scheme needs {SCHEDULE_FIELDS}"),
        )),
        (None, Some(_)) => Err(locator.at_offset(
            fields.first_span().map_or(0, |span| span.start),
            "n, keys and max_error are only used with a scheme: add scheme = \"...\" or remove them",
        )),
        (None, None) => Ok(None),
    }
}

/// The `[[analysis]]` tables' cases, in order, without repeats.
pub(super) fn check_analyses(
    locator: &Locator<'_>,
    entries: &[Spanned<AnalysisEntry>],
    motions: &[SpecMotion],
    files: &mut FileCandidates<'_>,
) -> Result<Vec<AnalysisCase>, SpecError> {
    let mut analyses: Vec<AnalysisCase> = Vec::new();
    for spanned in entries {
        let entry = spanned.get_ref();
        let motion = find_motion(locator, motions, &entry.motion)?;
        let schedules = analysis_schedules(locator, spanned, motions[motion].motion.frame_count())?;
        let schemes =
            candidates_or_all(locator, &entry.schemes, (motion, &motions[motion]), files)?;
        for schedule in schedules {
            if let Some(list) = &entry.schemes {
                check_files_are_uniform(locator, list.get_ref(), &schemes, schedule)?;
            }
            for scheme in &schemes {
                let case = AnalysisCase {
                    motion,
                    scheme: scheme.clone(),
                    schedule,
                };
                if !analyses.contains(&case) {
                    analyses.push(case);
                }
            }
        }
    }
    Ok(analyses)
}

/// An analysis table's schedules: its `n`, `keys` and `max_error` lists,
/// at least one value in all.
pub(super) fn analysis_schedules(
    locator: &Locator<'_>,
    spanned: &Spanned<AnalysisEntry>,
    frame_count: usize,
) -> Result<Vec<Schedule>, SpecError> {
    let entry = spanned.get_ref();
    let mut schedules = Vec::new();
    for n in listed(&entry.n) {
        schedules.push(check_dropped(locator, n, frame_count)?);
    }
    for keys in listed(&entry.keys) {
        schedules.push(check_key_count(locator, keys, frame_count)?);
    }
    for bound in listed(&entry.max_error) {
        schedules.push(check_max_error(locator, bound)?);
    }
    if schedules.is_empty() {
        let at = [
            entry.n.as_ref().map(Spanned::span),
            entry.keys.as_ref().map(Spanned::span),
            entry.max_error.as_ref().map(Spanned::span),
        ]
        .into_iter()
        .flatten()
        .next()
        .unwrap_or_else(|| spanned.span());
        return Err(locator.at_offset(
            at.start,
            "an analysis lists no schedule: give n = [N, …] (e.g. n = [5, 10, 20, 40]), keys = [K, …] or max_error = [CM, …]",
        ));
    }
    Ok(schedules)
}

/// The values of an optional list (none when it is left out).
pub(super) fn listed<T>(list: &Option<Spanned<Vec<Spanned<T>>>>) -> &[Spanned<T>] {
    list.as_ref().map_or(&[], |list| list.get_ref().as_slice())
}

/// The default bounds of a keyframe study's table, cm.
pub const STUDY_BOUNDS_CM: [f64; 3] = [1.0, 2.0, 5.0];

/// The `[[keyframe_study]]` tables; their names share the graphs' folder.
pub(super) fn check_studies(
    locator: &Locator<'_>,
    entries: &[Spanned<StudyEntry>],
    motions: &[SpecMotion],
    graphs: &[GraphSpec],
) -> Result<Vec<StudySpec>, SpecError> {
    let mut studies: Vec<StudySpec> = Vec::new();
    for entry in entries {
        let entry = entry.get_ref();
        let taken = graphs
            .iter()
            .map(|graph| graph.name.as_str())
            .chain(studies.iter().map(|study| study.name.as_str()));
        check_new_name(
            locator,
            &entry.name,
            "graph or keyframe study",
            ".png",
            taken,
        )?;
        let motion = find_motion(locator, motions, &entry.motion)?;
        let frame_count = motions[motion].motion.frame_count();
        let schemes = schemes_or_all(locator, &entry.schemes)?;
        if entry.keys.get_ref().is_empty() {
            return Err(locator.at(
                &entry.keys,
                "keys lists no key count (e.g. keys = [26, 52, 104])",
            ));
        }
        let mut key_counts = Vec::new();
        for count in entry.keys.get_ref() {
            let value = *count.get_ref();
            if value < 2 || value > frame_count {
                return Err(locator.at(
                    count,
                    format_args!(
                        "a key count must be from 2 (the first and last frame) to the motion's {frame_count} frames, found {value}"
                    ),
                ));
            }
            if key_counts.last().is_some_and(|&last| value <= last) {
                return Err(locator.at(count, "key counts must be increasing"));
            }
            key_counts.push(value);
        }
        let bounds_cm = match &entry.bounds {
            None => STUDY_BOUNDS_CM.to_vec(),
            Some(list) => check_bounds(locator, list)?,
        };
        studies.push(StudySpec {
            name: entry.name.get_ref().clone(),
            motion,
            schemes,
            key_counts,
            bounds_cm,
        });
    }
    Ok(studies)
}

/// Error bounds: at least one, each a positive finite number of cm.
pub(super) fn check_bounds(
    locator: &Locator<'_>,
    list: &Spanned<Vec<Spanned<Number>>>,
) -> Result<Vec<f64>, SpecError> {
    if list.get_ref().is_empty() {
        return Err(locator.at(list, "bounds lists no bound (e.g. bounds = [1, 2, 5])"));
    }
    list.get_ref()
        .iter()
        .map(|bound| {
            let Number(value) = *bound.get_ref();
            if value.is_finite() && value > 0.0 {
                Ok(value)
            } else {
                Err(locator.at(
                    bound,
                    format_args!("a bound must be a positive number of centimetres, found {value}"),
                ))
            }
        })
        .collect()
}
