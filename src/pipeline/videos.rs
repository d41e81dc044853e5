//! The videos stage: each overlay video of the spec rendered into
//! `<out>/videos/<name>/`, with its MP4 and exports beside it, but for
//! those an earlier run left up to date. Videos of one motion with the same
//! frames and camera are rendered together.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use super::{Interpolations, Progress};
use crate::analysis::{Measurement, measure};
use crate::dofs::restrict_to_asf_dofs;
use crate::formats::{DofLayout, MotionFormat};
use crate::interpolation::Scheme;
use crate::layout::{frame_of_file, mp4_path, video_export_path, video_folder};
use crate::motion::Motion;
use crate::render::Renderer;
use crate::reuse::{OutputKind, Reuse};
use crate::spec::{Spec, VideoSpec};
use crate::stage::{Made, Output, VideoFiles};
use crate::video::{Overlay, VideoOutput, VideoRequest, make_videos_together};

/// Size of rendered video frames: the course player's window.
pub const VIDEO_SIZE: (u32, u32) = (640, 480);

/// The frames a video shows with `extra_stride` (`--preview-stride`) on
/// top of its own stride.
pub fn video_frames(video: &VideoSpec, extra_stride: usize) -> Result<Vec<usize>> {
    let stride = video.stride.checked_mul(extra_stride.max(1)).with_context(|| {
        format!(
            "video '{}': its stride {} times --preview-stride {extra_stride} is beyond any frame count; give a smaller --preview-stride",
            video.name, video.stride
        )
    })?;
    Ok(video.frames.clone().step_by(stride).collect())
}

/// The videos of a run, and the adapter it rendered them with (if any
/// was rendered).
pub struct VideosOutput {
    pub videos: Vec<Output<VideoFiles>>,
    pub adapter: Option<String>,
}

/// A video to render now: its index in the spec, its frames and reuse key.
type PendingVideo = (usize, Vec<usize>, Option<crate::reuse::Key>);

/// Renders every video of the spec into `<out>/videos/`, one progress bar
/// each, but for those `reuse` finds up to date; `extra_stride` multiplies
/// each video's stride (a quick preview). Videos of one motion with the same
/// frames and camera are rendered together (each frame's input layer drawn
/// once). The manifest is saved after each such group, so an interrupted
/// run keeps the videos it finished.
pub fn make_videos(
    spec: &Spec,
    interpolations: &Interpolations,
    out: &Path,
    extra_stride: usize,
    progress: &mut impl Progress,
    reuse: &Reuse,
) -> Result<VideosOutput> {
    let mut renderer: Option<Renderer> = None;
    let mut outputs: Vec<Option<Output<VideoFiles>>> = spec.videos.iter().map(|_| None).collect();
    let mut groups: Vec<Vec<PendingVideo>> = Vec::new();
    for (index, video) in spec.videos.iter().enumerate() {
        let frames = video_frames(video, extra_stride)?;
        let key = reuse.video_key(spec, video, &frames, VIDEO_SIZE);
        if reuse.reuse(OutputKind::Video, &video.name, key.as_ref()) {
            let files = reuse.reused_files(OutputKind::Video, &video.name);
            outputs[index] = Some(Output {
                made: Made::Reused,
                files: video_files(out, video, &files.unwrap_or_default()),
            });
            continue;
        }
        let together = groups.iter_mut().find(|group| {
            let (first, first_frames, _) = &group[0];
            let first = &spec.videos[*first];
            first.motion == video.motion && *first_frames == frames && first.camera == video.camera
        });
        match together {
            Some(group) => group.push((index, frames, key)),
            None => groups.push(vec![(index, frames, key)]),
        }
    }
    for group in groups {
        let renderer = match &mut renderer {
            Some(renderer) => renderer,
            None => renderer.insert(Renderer::new(VIDEO_SIZE.0, VIDEO_SIZE.1)?),
        };
        let made = make_spec_videos(spec, interpolations, &group, out, renderer, progress)?;
        for ((index, frames, key), output) in group.into_iter().zip(made) {
            let video = &spec.videos[index];
            let folder = video_folder(out, &video.name);
            let files = VideoFiles {
                name: video.name.clone(),
                folder: folder.clone(),
                frames,
                mp4: output.mp4.clone(),
                exports: video
                    .exports
                    .iter()
                    .map(|&format| {
                        let path = write_video_export(spec, interpolations, video, format, out)?;
                        Ok((format.name(), path))
                    })
                    .collect::<Result<_>>()?,
                rendered: Some(output),
            };
            reuse.record(
                OutputKind::Video,
                &video.name,
                key,
                &files.paths(),
                &[&folder],
                None,
            );
            outputs[index] = Some(Output {
                made: Made::Now,
                files,
            });
        }
        reuse.save()?;
    }
    Ok(VideosOutput {
        videos: outputs.into_iter().flatten().collect(),
        adapter: renderer.map(|renderer| renderer.adapter().to_string()),
    })
}

/// A video's files among `files` (as the manifest records them): the frame
/// PNGs in its folder, and its MP4, BVH and AMC where there.
fn video_files(out: &Path, video: &VideoSpec, files: &[PathBuf]) -> VideoFiles {
    let folder = video_folder(out, &video.name);
    let mut frames: Vec<usize> = files
        .iter()
        .filter(|path| path.parent() == Some(folder.as_path()))
        .filter_map(|path| frame_of_file(path.file_name()?.to_str()?))
        .collect();
    frames.sort_unstable();
    let listed = |path: PathBuf| files.contains(&path).then_some(path);
    VideoFiles {
        name: video.name.clone(),
        mp4: listed(mp4_path(&folder)),
        exports: video
            .exports
            .iter()
            .filter_map(|format| {
                let path = listed(video_export_path(out, &video.name, format.name()))?;
                Some((format.name(), path))
            })
            .collect(),
        folder,
        frames,
        rendered: None,
    }
}

/// The videos an earlier run left (the videos stage not running now).
pub fn earlier_videos(spec: &Spec, out: &Path, reuse: &Reuse) -> Vec<Output<VideoFiles>> {
    spec.videos
        .iter()
        .filter_map(|video| {
            let files = reuse.earlier_files(OutputKind::Video, &video.name)?;
            Some(Output {
                made: Made::Earlier,
                files: video_files(out, video, &files),
            })
        })
        .collect()
}

/// The motion a video shows green (the input, for a video without a scheme).
fn video_motion<'a>(
    spec: &'a Spec,
    interpolations: &'a Interpolations,
    video: &VideoSpec,
) -> &'a Motion {
    match &video.scheme {
        Some(overlay) => &interpolations.get(&video.case(overlay)).motion,
        None => &spec.motions[video.motion].motion,
    }
}

/// Writes a video's motion (the green one, else the input), every frame,
/// in an export format beside its MP4: an AMC in the course's 3-dof layout
/// or each bone's own ASF dofs (the nearest rotation they express); a SLERP
/// result's glTF as its keyframes alone (glTF's LINEAR rotation is slerp).
fn write_video_export(
    spec: &Spec,
    interpolations: &Interpolations,
    video: &VideoSpec,
    format: MotionFormat,
    out: &Path,
) -> Result<PathBuf> {
    let skeleton = &spec.motions[video.motion].skeleton;
    let shown = video_motion(spec, interpolations, video);
    let restricted;
    let written = match format {
        MotionFormat::Amc(DofLayout::Asf) => {
            restricted = restrict_to_asf_dofs(skeleton, shown);
            &restricted
        }
        _ => shown,
    };
    let slerp_keys = video.scheme.as_ref().and_then(|overlay| {
        (overlay.scheme.scheme() == Some(Scheme::Slerp))
            .then(|| interpolations.get(&video.case(overlay)).keys.frames())
    });
    let path = video_export_path(out, &video.name, format.name());
    format
        .write(&path, skeleton, written, slerp_keys)
        .with_context(|| {
            format!(
                "video '{}': its {}",
                video.name,
                format.name().to_uppercase()
            )
        })?;
    Ok(path)
}

/// What keeping each bone to its ASF dofs costs a video's motion: its
/// joint positions against the 3-dof motion, over every frame (for the
/// videos whose AMC the spec asks for with `dofs = "asf"`).
pub fn asf_dof_costs(spec: &Spec, interpolations: &Interpolations) -> Vec<(String, Measurement)> {
    spec.videos
        .iter()
        .filter(|video| video.exports.contains(&MotionFormat::Amc(DofLayout::Asf)))
        .filter_map(|video| {
            let skeleton = &spec.motions[video.motion].skeleton;
            let shown = video_motion(spec, interpolations, video);
            let restricted = restrict_to_asf_dofs(skeleton, shown);
            let cost = measure(skeleton, shown, &restricted, 0..shown.frame_count()).ok()?;
            Some((video.name.clone(), cost))
        })
        .collect()
}

/// What the caption of a video of the spec names: its input file and its
/// key schedule.
pub(super) struct VideoNames {
    pub input_label: String,
    pub setting: Option<String>,
}

impl VideoNames {
    pub fn of(spec: &Spec, video: &VideoSpec) -> VideoNames {
        let motion = &spec.motions[video.motion];
        VideoNames {
            input_label: motion
                .motion_path
                .file_name()
                .map(|name| name.to_string_lossy().into_owned())
                .unwrap_or_else(|| motion.name.clone()),
            setting: video
                .scheme
                .as_ref()
                .map(|overlay| overlay.schedule.label()),
        }
    }
}

/// Renders videos of the spec that share their motion, frames and camera
/// (`(video index, frames, _)`), together, with a progress bar each.
fn make_spec_videos(
    spec: &Spec,
    interpolations: &Interpolations,
    group: &[PendingVideo],
    out: &Path,
    renderer: &mut Renderer,
    progress: &mut impl Progress,
) -> Result<Vec<VideoOutput>> {
    let videos: Vec<&VideoSpec> = group
        .iter()
        .map(|(index, ..)| &spec.videos[*index])
        .collect();
    let names: Vec<VideoNames> = videos
        .iter()
        .map(|video| VideoNames::of(spec, video))
        .collect();
    let requests: Vec<VideoRequest<'_>> = videos
        .iter()
        .zip(&names)
        .zip(group)
        .map(|((video, names), (_, frames, _))| {
            spec_video_request(spec, interpolations, video, names, frames.clone(), out)
        })
        .collect();
    let bars: Vec<indicatif::ProgressBar> = videos
        .iter()
        .zip(&requests)
        .map(|(video, request)| progress.video_bar(&video.name, request.frames.len()))
        .collect();
    let outputs = make_videos_together(renderer, &requests, &bars).with_context(|| {
        let names: Vec<String> = videos
            .iter()
            .map(|video| format!("'{}'", video.name))
            .collect();
        format!("video {}", names.join(", "))
    })?;
    for (bar, output) in bars.iter().zip(&outputs) {
        bar.finish_with_message(format!("{:.0} frames/s", output.frames_per_second()));
    }
    Ok(outputs)
}

/// The request for one video of the spec (these frames of it).
pub(super) fn spec_video_request<'a>(
    spec: &'a Spec,
    interpolations: &'a Interpolations,
    video: &'a VideoSpec,
    names: &'a VideoNames,
    frames: Vec<usize>,
    out: &Path,
) -> VideoRequest<'a> {
    let motion = &spec.motions[video.motion];
    let overlay = video.scheme.as_ref().map(|overlay| {
        let interpolated = interpolations.get(&video.case(overlay));
        Overlay::Interpolated {
            motion: &interpolated.motion,
            title: overlay.scheme.title(),
            setting: names.setting.as_deref().unwrap_or_default(),
            keys: &interpolated.keys,
        }
    });
    VideoRequest {
        folder: video_folder(out, &video.name),
        skeleton: &motion.skeleton,
        input: &motion.motion,
        input_label: &names.input_label,
        overlay,
        frames,
        motion_fps: 1.0 / motion.skeleton.frame_time,
        write_mp4: video.mp4,
        camera: video.camera,
        crop: None,
    }
}

/// A progress bar for rendering a video's frames.
pub fn video_progress_bar(name: &str, frames: usize) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(frames as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{prefix:>24} [{bar:40}] {pos}/{len} frames {per_sec} {eta} {msg}",
        )
        .expect("the template is valid")
        .progress_chars("=> "),
    );
    bar.set_prefix(name.to_string());
    bar
}

/// The line for a video: rendered now (with its measurements) or reused.
pub fn video_line(video: &VideoFiles) -> String {
    let Some(rendered) = &video.rendered else {
        let mp4 = video
            .mp4
            .as_ref()
            .map(|mp4| format!(" and {}", mp4.display()));
        return format!(
            "  reused {}/{}",
            video.folder.display(),
            mp4.unwrap_or_default()
        );
    };
    format!(
        "  wrote {}/ ({} frames, {:.1} KB per PNG{}) at {:.0} frames/s",
        rendered.folder.display(),
        rendered.frames,
        rendered.png_bytes as f64 / rendered.frames as f64 / 1024.0,
        rendered
            .mp4
            .as_ref()
            .map(|path| format!(
                ", {} {:.2} MB",
                path.display(),
                rendered.mp4_bytes as f64 / 1e6
            ))
            .unwrap_or_default(),
        rendered.frames_per_second()
    )
}
