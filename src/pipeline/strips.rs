//! The report's strip of each video: close-ups of the frames around its
//! worst moment, rendered into `<out>/strips/<video>/`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use glam::DVec3;

use super::Interpolations;
use super::videos::{VIDEO_SIZE, VideoNames, spec_video_request, video_frames};
use crate::analysis::ErrorFigures;
use crate::camera::CameraMode;
use crate::layout::{frame_path, strip_folder};
use crate::motion::Motion;
use crate::render::{Renderer, close_up};
use crate::report::strip_frames;
use crate::reuse::{OutputKind, Reuse};
use crate::skeleton::Skeleton;
use crate::spec::Spec;
use crate::video::make_video;
use crate::video::view::{Poser, scene_view};

/// The joint centres (player units) of a skeleton in these motions at
/// these frames: what a close-up of them must hold.
pub(super) fn joint_points(
    skeleton: &Skeleton,
    motions: [&Motion; 2],
    frames: &[usize],
) -> Vec<DVec3> {
    Poser::new(skeleton).joint_points(&motions, frames)
}

/// Renders the report's strip of each video with a scheme and the course
/// camera: the frames around its worst moment ([`strip_frames`]), cropped
/// to one close-up that holds both skeletons in all of them, into
/// `<out>/strips/<video>/frame-*.png`, but for those `reuse` finds up to
/// date. A follow-camera video's strip is its own frames. Returns how many
/// strips were rendered now.
pub fn make_strips(
    spec: &Spec,
    interpolations: &Interpolations,
    errors: &[ErrorFigures],
    out: &Path,
    extra_stride: usize,
    reuse: &Reuse,
) -> Result<usize> {
    let mut renderer: Option<Renderer> = None;
    let mut made = 0;
    for video in &spec.videos {
        let Some(overlay) = &video.scheme else {
            continue;
        };
        if video.camera != CameraMode::Course {
            continue;
        }
        let motion = &spec.motions[video.motion];
        let Some(worst) = errors.iter().find(|figures| {
            figures.motion == motion.name
                && figures.scheme == overlay.scheme
                && figures.schedule == Some(overlay.schedule)
        }) else {
            continue;
        };
        let frames = strip_frames(&video_frames(video, extra_stride)?, worst.worst_frame);
        let folder = strip_folder(out, &video.name);
        let key = reuse.strip_key(spec, video, &frames, VIDEO_SIZE);
        if reuse.reuse(OutputKind::Strip, &video.name, key.as_ref()) {
            continue;
        }
        let renderer = match &mut renderer {
            Some(renderer) => renderer,
            None => renderer.insert(Renderer::new(VIDEO_SIZE.0, VIDEO_SIZE.1)?),
        };
        let names = VideoNames::of(spec, video);
        let mut request =
            spec_video_request(spec, interpolations, video, &names, frames.clone(), out);
        let shown = [request.input, request.overlay.expect("a scheme").motion()];
        let points = joint_points(&motion.skeleton, shown, &frames);
        let camera = scene_view(&motion.skeleton, &shown, &frames, VIDEO_SIZE).camera;
        request.folder = folder.clone();
        request.write_mp4 = false;
        request.crop = Some(close_up(&camera, VIDEO_SIZE, points));
        make_video(renderer, &request, &indicatif::ProgressBar::hidden())
            .with_context(|| format!("the strip of video '{}'", video.name))?;
        let pngs: Vec<PathBuf> = frames.iter().map(|&f| frame_path(&folder, f)).collect();
        reuse.record(OutputKind::Strip, &video.name, key, &pngs, &[&folder], None);
        made += 1;
    }
    reuse.save()?;
    Ok(made)
}
