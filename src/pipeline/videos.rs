//! The videos stage: each overlay video of the spec rendered into
//! `<out>/videos/<name>/`, with its MP4, BVH and AMC beside it, but for
//! those an earlier run left up to date.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use super::{Interpolations, Progress};
use crate::analysis::{Measurement, measure};
use crate::dofs::restrict_to_asf_dofs;
use crate::formats::{DofLayout, write_amc_file_with, write_bvh};
use crate::layout::{frame_of_file, mp4_path, video_amc_path, video_bvh_path, video_folder};
use crate::motion::Motion;
use crate::render::Renderer;
use crate::reuse::{OutputKind, Reuse};
use crate::spec::{Spec, VideoSpec};
use crate::stage::{Made, Output, VideoFiles};
use crate::video::{Overlay, VideoOutput, VideoRequest, make_video};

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

/// Renders every video of the spec into `<out>/videos/`, one progress bar
/// each, but for those `reuse` finds up to date; `extra_stride` multiplies
/// each video's stride (a quick preview). The manifest is saved after each
/// video, so an interrupted run keeps the videos it finished.
pub fn make_videos(
    spec: &Spec,
    interpolations: &Interpolations,
    out: &Path,
    extra_stride: usize,
    progress: &mut impl Progress,
    reuse: &Reuse,
) -> Result<VideosOutput> {
    let mut renderer: Option<Renderer> = None;
    let mut outputs = Vec::new();
    for video in &spec.videos {
        let frames = video_frames(video, extra_stride)?;
        let folder = video_folder(out, &video.name);
        let key = reuse.video_key(spec, video, &frames, VIDEO_SIZE);
        if reuse.reuse(OutputKind::Video, &video.name, key.as_ref()) {
            let files = reuse.reused_files(OutputKind::Video, &video.name);
            outputs.push(Output {
                made: Made::Reused,
                files: video_files(out, video, &files.unwrap_or_default()),
            });
            continue;
        }
        let renderer = match &mut renderer {
            Some(renderer) => renderer,
            None => renderer.insert(Renderer::new(VIDEO_SIZE.0, VIDEO_SIZE.1)?),
        };
        let bar = progress.video_bar(&video.name, frames.len());
        let output = make_spec_video(spec, interpolations, video, &frames, out, renderer, bar)
            .with_context(|| format!("video '{}'", video.name))?;
        let files = VideoFiles {
            name: video.name.clone(),
            folder: folder.clone(),
            frames,
            mp4: output.mp4.clone(),
            bvh: match video.bvh {
                true => Some(write_video_bvh(spec, interpolations, video, out)?),
                false => None,
            },
            amc: match video.amc {
                Some(layout) => Some(write_video_amc(spec, interpolations, video, layout, out)?),
                None => None,
            },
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
        reuse.save()?;
        outputs.push(Output {
            made: Made::Now,
            files,
        });
    }
    Ok(VideosOutput {
        videos: outputs,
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
        bvh: listed(video_bvh_path(out, &video.name)),
        amc: listed(video_amc_path(out, &video.name)),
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

/// Writes a video's motion as AMC beside its MP4: the course's 3-dof file,
/// or each bone's own ASF dofs (the nearest rotation they express).
fn write_video_amc(
    spec: &Spec,
    interpolations: &Interpolations,
    video: &VideoSpec,
    layout: DofLayout,
    out: &Path,
) -> Result<PathBuf> {
    let skeleton = &spec.motions[video.motion].skeleton;
    let shown = video_motion(spec, interpolations, video);
    let written = match layout {
        DofLayout::ThreeDof => shown.clone(),
        DofLayout::Asf => restrict_to_asf_dofs(skeleton, shown),
    };
    let path = video_amc_path(out, &video.name);
    write_amc_file_with(&path, skeleton, &written, layout)
        .with_context(|| format!("video '{}': its AMC", video.name))?;
    Ok(path)
}

/// What keeping each bone to its ASF dofs costs a video's motion: its
/// joint positions against the 3-dof motion, over every frame (for the
/// videos whose AMC the spec asks for with `dofs = "asf"`).
pub fn asf_dof_costs(spec: &Spec, interpolations: &Interpolations) -> Vec<(String, Measurement)> {
    spec.videos
        .iter()
        .filter(|video| video.amc == Some(DofLayout::Asf))
        .filter_map(|video| {
            let skeleton = &spec.motions[video.motion].skeleton;
            let shown = video_motion(spec, interpolations, video);
            let restricted = restrict_to_asf_dofs(skeleton, shown);
            let cost = measure(skeleton, shown, &restricted, 0..shown.frame_count()).ok()?;
            Some((video.name.clone(), cost))
        })
        .collect()
}

/// Writes a video's motion (the green one, else the input), every frame, as
/// BVH beside its MP4.
fn write_video_bvh(
    spec: &Spec,
    interpolations: &Interpolations,
    video: &VideoSpec,
    out: &Path,
) -> Result<PathBuf> {
    let motion = &spec.motions[video.motion];
    let shown = video_motion(spec, interpolations, video);
    let path = video_bvh_path(out, &video.name);
    write_bvh(&path, &motion.skeleton, shown)
        .with_context(|| format!("video '{}': its BVH", video.name))?;
    Ok(path)
}

/// Renders one video of the spec (these frames of it), with a progress bar.
fn make_spec_video(
    spec: &Spec,
    interpolations: &Interpolations,
    video: &VideoSpec,
    frames: &[usize],
    out: &Path,
    renderer: &mut Renderer,
    bar: indicatif::ProgressBar,
) -> Result<VideoOutput> {
    let motion = &spec.motions[video.motion];
    let setting = video
        .scheme
        .as_ref()
        .map(|overlay| overlay.schedule.label());
    let overlay = video.scheme.as_ref().map(|overlay| {
        let interpolated = interpolations.get(&video.case(overlay));
        Overlay::Interpolated {
            motion: &interpolated.motion,
            title: overlay.scheme.title(),
            setting: setting.as_deref().unwrap_or_default(),
            keys: &interpolated.keys,
        }
    });
    let input_label = motion
        .motion_path
        .file_name()
        .map(|name| name.to_string_lossy().into_owned())
        .unwrap_or_else(|| motion.name.clone());
    let request = VideoRequest {
        folder: video_folder(out, &video.name),
        skeleton: &motion.skeleton,
        input: &motion.motion,
        input_label: &input_label,
        overlay,
        frames: frames.to_vec(),
        motion_fps: crate::FRAMES_PER_SECOND,
        write_mp4: video.mp4,
    };
    let output = make_video(renderer, &request, &bar)?;
    bar.finish_with_message(format!("{:.0} frames/s", output.frames_per_second()));
    Ok(output)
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
