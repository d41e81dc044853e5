//! Each candidate's worst frame at a headline N, rendered as a thumbnail
//! (a close-up of both skeletons) into `<out>/thumbnails/<name>/`.

use std::path::Path;

use anyhow::{Context, Result};

use super::Interpolations;
use super::strips::joint_points;
use super::videos::VIDEO_SIZE;
use crate::analysis::ErrorFigures;
use crate::camera::CameraMode;
use crate::candidate::Candidate;
use crate::formats::file_label;
use crate::headline::{Headline, worst_moment};
use crate::interpolation::Scheme;
use crate::layout::{frame_path, thumbnail_folder, thumbnail_name};
use crate::render::{Renderer, close_up};
use crate::reuse::{OutputKind, Reuse};
use crate::schedule::Schedule;
use crate::spec::{AnalysisCase, Spec};
use crate::stage::{Made, Output, ThumbnailFiles};
use crate::video::view::scene_view;
use crate::video::{Overlay, VideoRequest, make_video};

/// A thumbnail to show: whose, of which case, at which frame.
struct Wanted {
    candidate: Candidate,
    case: AnalysisCase,
    frame: usize,
    files: ThumbnailFiles,
}

/// The thumbnails the report shows: each candidate's worst frame at a
/// headline N (the registry's schemes first, then the motion files), where
/// its case is one the report measures.
fn wanted(spec: &Spec, errors: &[ErrorFigures], headlines: &[Headline], out: &Path) -> Vec<Wanted> {
    let cases = spec.analysis_cases();
    let mut candidates: Vec<Candidate> = Scheme::ALL.map(Candidate::Scheme).to_vec();
    for file in &spec.files {
        let candidate = Candidate::File(file.candidate.clone());
        if !candidates.contains(&candidate) {
            candidates.push(candidate);
        }
    }
    candidates
        .into_iter()
        .filter_map(|candidate| {
            let worst = worst_moment(errors, headlines, candidate.title())?;
            let motion = spec.motions.iter().position(|m| m.name == worst.motion)?;
            let case = AnalysisCase {
                motion,
                scheme: candidate.clone(),
                schedule: Schedule::Uniform(worst.n),
            };
            let name = thumbnail_name(candidate.title(), candidate.scheme());
            let png = frame_path(&thumbnail_folder(out, &name), worst.frame);
            let files = ThumbnailFiles {
                name,
                frame: worst.frame,
                png,
            };
            cases.contains(&case).then_some(Wanted {
                candidate,
                case,
                frame: worst.frame,
                files,
            })
        })
        .collect()
}

/// Renders each scheme's worst frame at a headline N (input red, scheme
/// green) into `<out>/thumbnails/<scheme>/frame-*.png`, but for those
/// `reuse` finds up to date.
pub fn make_thumbnails(
    spec: &Spec,
    interpolations: &Interpolations,
    errors: &[ErrorFigures],
    headlines: &[Headline],
    out: &Path,
    reuse: &Reuse,
) -> Result<Vec<Output<ThumbnailFiles>>> {
    let mut renderer: Option<Renderer> = None;
    let mut written = Vec::new();
    for wanted in wanted(spec, errors, headlines, out) {
        let folder_name = &wanted.files.name;
        let key = reuse.thumbnail_key(spec, &wanted.case, wanted.frame, VIDEO_SIZE);
        if reuse.reuse(OutputKind::Thumbnail, folder_name, key.as_ref()) {
            written.push(Output {
                made: Made::Reused,
                files: wanted.files,
            });
            continue;
        }
        let renderer = match &mut renderer {
            Some(renderer) => renderer,
            None => renderer.insert(Renderer::new(VIDEO_SIZE.0, VIDEO_SIZE.1)?),
        };
        render_thumbnail(spec, interpolations, &wanted, out, renderer)
            .with_context(|| format!("the thumbnail of {}", wanted.candidate.title()))?;
        let folder = thumbnail_folder(out, folder_name);
        let png = wanted.files.png.clone();
        reuse.record(
            OutputKind::Thumbnail,
            folder_name,
            key,
            &[png],
            &[&folder],
            None,
        );
        written.push(Output {
            made: Made::Now,
            files: wanted.files,
        });
    }
    reuse.save()?;
    Ok(written)
}

/// Renders one thumbnail: the input red, the candidate green.
fn render_thumbnail(
    spec: &Spec,
    interpolations: &Interpolations,
    wanted: &Wanted,
    out: &Path,
    renderer: &mut Renderer,
) -> Result<()> {
    let motion = &spec.motions[wanted.case.motion];
    let input_label = file_label(&motion.motion_path).unwrap_or_else(|| motion.name.clone());
    let interpolated = interpolations.get(&wanted.case);
    let setting = wanted.case.schedule.label();
    let shown = [&motion.motion, &interpolated.motion];
    let points = joint_points(&motion.skeleton, shown, &[wanted.frame]);
    let camera = scene_view(&motion.skeleton, &shown, &[wanted.frame], VIDEO_SIZE).camera;
    let request = VideoRequest {
        folder: thumbnail_folder(out, &wanted.files.name),
        skeleton: &motion.skeleton,
        input: &motion.motion,
        input_label: &input_label,
        overlay: Some(Overlay::Interpolated {
            motion: &interpolated.motion,
            title: wanted.candidate.title(),
            setting: &setting,
            keys: &interpolated.keys,
        }),
        frames: vec![wanted.frame],
        motion_fps: 1.0 / motion.skeleton.frame_time,
        write_mp4: false,
        camera: CameraMode::Course,
        crop: Some(close_up(&camera, VIDEO_SIZE, points)),
    };
    make_video(renderer, &request, &indicatif::ProgressBar::hidden())?;
    Ok(())
}

/// The thumbnails an earlier run left, of the frames the report shows now
/// (this run renders none: it has no videos stage).
pub fn earlier_thumbnails(
    spec: &Spec,
    errors: &[ErrorFigures],
    headlines: &[Headline],
    out: &Path,
    reuse: &Reuse,
) -> Vec<Output<ThumbnailFiles>> {
    wanted(spec, errors, headlines, out)
        .into_iter()
        .filter(|wanted| {
            reuse
                .earlier_files(OutputKind::Thumbnail, &wanted.files.name)
                .is_some_and(|files| files.contains(&wanted.files.png))
        })
        .map(|wanted| Output {
            made: Made::Earlier,
            files: wanted.files,
        })
        .collect()
}
