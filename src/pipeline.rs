//! The `report` pipeline: named stages run on a checked [`Spec`], each
//! writing its outputs under the output folder: the graphs
//! (`out/graphs/<name>.{png,svg,csv}`) and the videos
//! (`out/videos/<name>/frame-00000.png` …, `out/videos/<name>.mp4`).
//! [`check_outputs`] checks every output of the chosen stages before any
//! stage writes (the rules are [`crate::output`]'s). Each output is made only
//! when [`crate::reuse`] finds no up-to-date one from an earlier run.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use rayon::prelude::*;

use crate::adaptive::{StudyResult, keyframe_study};
use crate::analysis::{ErrorFigures, Measurement, error_figures, measure};
use crate::candidate::Candidate;
use crate::charts::{BoneErrors, ErrorGrowth};
use crate::dofs::restrict_to_asf_dofs;
use crate::formats::{DofLayout, file_label, write_amc_file_with, write_bvh};
use crate::graphs::{GraphSeries, SchemeResult, graph_series};
use crate::interpolation::{Keyframes, Scheme, interpolate};
use crate::layout::{
    GRAPH_EXTENSIONS, REPORT_FILES, bone_error_chart_name, error_growth_chart_name, graph_path,
    graphs_folder, manifest_path, thumbnail_folder, video_amc_path, video_bvh_path, video_folder,
};
use crate::motion::Motion;
use crate::output::{check_file, write_bytes_atomically, write_bytes_if_changed};
use crate::plot::{
    GraphLabels, RateDistortion, joint_angle_figure, line_chart_png, line_chart_svg,
};
use crate::render::Renderer;
use crate::report::review::{Headline, at_headline, thumbnail_name_for, worst_moment};
use crate::reuse::{OutputKind, Reuse};
use crate::schedule::Schedule;
use crate::spec::{AnalysisCase, GraphSpec, Spec, VideoSpec};
use crate::timing::{SchemeTiming, time_scheme};
use crate::video::{
    Overlay, VideoOutput, VideoRequest, check_video_outputs, frame_file_name, make_video,
};

/// An output of a stage: made in this run, or an earlier run's reused as it
/// is (with the path that shows it: a graph's PNG, a video's frame folder).
#[derive(Clone, Debug)]
pub enum Made<T> {
    Now(T),
    Reused(PathBuf),
}

/// A case's keyframes (its schedule resolved for its scheme) and the
/// motion they interpolate to.
pub struct Interpolated {
    pub keys: Keyframes,
    pub motion: Motion,
}

/// Interpolated motions, computed once per case (motion, scheme, schedule)
/// and shared by every graph, video and figure that uses them.
#[derive(Default)]
pub struct Interpolations {
    results: HashMap<AnalysisCase, Interpolated>,
}

impl Interpolations {
    /// Resolves the keys of these cases (adaptive ones are selected here)
    /// and interpolates them, in parallel.
    pub fn for_cases(spec: &Spec, cases: &[AnalysisCase]) -> Result<Interpolations> {
        let mut wanted: Vec<&AnalysisCase> = Vec::new();
        for case in cases {
            if !wanted.contains(&case) {
                wanted.push(case);
            }
        }
        let results = wanted
            .into_par_iter()
            .map(|case| {
                let motion = &spec.motions[case.motion];
                let interpolated = interpolate_case(spec, case).with_context(|| {
                    format!(
                        "motion '{}', {} with {}",
                        motion.name,
                        case.scheme,
                        case.schedule.label()
                    )
                })?;
                Ok((case.clone(), interpolated))
            })
            .collect::<Result<_>>()?;
        Ok(Interpolations { results })
    }

    /// A case's keys and result.
    ///
    /// # Panics
    /// If the case was not among those computed.
    pub fn get(&self, case: &AnalysisCase) -> &Interpolated {
        &self.results[case]
    }
}

/// A case's keys, and its scheme's result on them (or its file's motion).
fn interpolate_case(spec: &Spec, case: &AnalysisCase) -> Result<Interpolated> {
    let motion = &spec.motions[case.motion];
    Ok(match &case.scheme {
        Candidate::Scheme(scheme) => {
            let keys = case
                .schedule
                .keys_for(&motion.skeleton, &motion.motion, *scheme)?;
            let result = interpolate(&motion.motion, &keys, *scheme);
            Interpolated {
                keys,
                motion: result,
            }
        }
        Candidate::File(file) => {
            let dropped = case
                .schedule
                .uniform_n()
                .context("a motion file goes with uniform keys (the spec checks this)")?;
            Interpolated {
                keys: Keyframes::uniform(motion.motion.frame_count(), dropped)?,
                motion: spec.file_result(case.motion, file).clone(),
            }
        }
    })
}

/// The files one graph was written to.
#[derive(Clone, Debug)]
pub struct GraphOutput {
    pub name: String,
    pub png: PathBuf,
    pub svg: PathBuf,
    pub csv: PathBuf,
    pub series: GraphSeries,
}

/// The series a graph of the spec shows.
pub fn series_for(spec: &Spec, graph: &GraphSpec, interpolations: &Interpolations) -> GraphSeries {
    let input = &spec.motions[graph.motion].motion;
    let results: Vec<SchemeResult<'_>> = graph
        .schemes
        .iter()
        .map(|scheme| {
            let interpolated = interpolations.get(&AnalysisCase {
                motion: graph.motion,
                scheme: scheme.clone(),
                schedule: graph.schedule,
            });
            SchemeResult {
                scheme: scheme.clone(),
                motion: &interpolated.motion,
                keys: &interpolated.keys,
            }
        })
        .collect();
    graph_series(
        input,
        graph.joint,
        graph.axis,
        graph.frames.clone(),
        &results,
    )
}

/// Draws one graph's series and writes its PNG, SVG and CSV as
/// `<folder>/<name>.{png,svg,csv}`.
pub fn write_graph(
    folder: &Path,
    name: &str,
    series: GraphSeries,
    labels: &GraphLabels<'_>,
) -> Result<GraphOutput> {
    let (layout, chart) = joint_angle_figure(&series, labels);
    let [png, svg, csv] =
        GRAPH_EXTENSIONS.map(|extension| folder.join(format!("{name}.{extension}")));
    let png_bytes = line_chart_png(&layout, &chart)?;
    let svg_text = line_chart_svg(&layout, &chart)?;
    for (path, bytes) in [
        (&png, png_bytes.as_slice()),
        (&svg, svg_text.as_bytes()),
        (&csv, series.to_csv().as_bytes()),
    ] {
        write_bytes_atomically(path, bytes)?;
    }
    Ok(GraphOutput {
        name: name.to_string(),
        png,
        svg,
        csv,
        series,
    })
}

/// Writes every graph of the spec into `<out>/graphs/`, but for those
/// `reuse` finds up to date.
pub fn make_graphs(
    spec: &Spec,
    interpolations: &Interpolations,
    out: &Path,
    reuse: &Reuse,
) -> Result<Vec<Made<GraphOutput>>> {
    let made = spec
        .graphs
        .par_iter()
        .map(|graph| {
            let files = GRAPH_EXTENSIONS.map(|extension| graph_path(out, &graph.name, extension));
            let key = reuse.graph_key(spec, graph);
            if reuse.reuse(OutputKind::Graph, &graph.name, key.as_ref()) {
                return Ok(Made::Reused(files[0].clone()));
            }
            let output = make_graph(spec, graph, interpolations, out)
                .with_context(|| format!("graph '{}'", graph.name))?;
            reuse.record(OutputKind::Graph, &graph.name, key, &files, &[], None);
            Ok(Made::Now(output))
        })
        .collect::<Result<Vec<_>>>()?;
    reuse.save()?;
    Ok(made)
}

/// Draws and writes one graph of the spec into `<out>/graphs/`.
fn make_graph(
    spec: &Spec,
    graph: &GraphSpec,
    interpolations: &Interpolations,
    out: &Path,
) -> Result<GraphOutput> {
    let motion = &spec.motions[graph.motion];
    let axis = graph.axis.name();
    let motion_label = file_label(&motion.motion_path).unwrap_or_else(|| motion.name.clone());
    let labels = GraphLabels {
        motion: &motion_label,
        joint: &motion.skeleton.bone(graph.joint).name,
        axis,
        schedule: &graph.schedule,
        title: graph.title.as_deref(),
    };
    let series = series_for(spec, graph, interpolations);
    write_graph(&graphs_folder(out), &graph.name, series, &labels)
}

/// A keyframe study of the spec with its results.
pub struct StudyOutput {
    pub name: String,
    /// Index into [`Spec::motions`].
    pub motion: usize,
    pub result: StudyResult,
    /// Whether the results are an earlier run's, reused.
    pub reused: bool,
}

/// Runs every keyframe study of the spec (each in parallel inside), but
/// for those whose results `reuse` holds up to date.
pub fn run_studies(spec: &Spec, reuse: &Reuse) -> Result<Vec<StudyOutput>> {
    let mut outputs = Vec::new();
    for study in &spec.studies {
        let kind = OutputKind::StudyResults;
        let key = reuse.study_key(spec, study, kind);
        let reused = reuse.reuse_results::<StudyResult>(kind, &study.name, key.as_ref());
        let output = |result, reused| StudyOutput {
            name: study.name.clone(),
            motion: study.motion,
            result,
            reused,
        };
        if let Some(result) = reused {
            outputs.push(output(result, true));
            continue;
        }
        let motion = &spec.motions[study.motion];
        let result = keyframe_study(
            &motion.skeleton,
            &motion.motion,
            &study.schemes,
            &study.key_counts,
            &study.bounds_cm,
        )
        .with_context(|| format!("keyframe study '{}'", study.name))?;
        let kept = serde_json::to_value(&result).ok();
        reuse.record(kind, &study.name, key, &[], &[], kept);
        outputs.push(output(result, false));
    }
    reuse.save()?;
    Ok(outputs)
}

/// Writes each study's rate–distortion figure into `<out>/graphs/`, but
/// for those `reuse` finds up to date.
pub fn write_studies(
    spec: &Spec,
    studies: &[StudyOutput],
    out: &Path,
    reuse: &Reuse,
) -> Result<Vec<Made<PathBuf>>> {
    let mut made = Vec::new();
    for (study, output) in spec.studies.iter().zip(studies) {
        let files = GRAPH_EXTENSIONS.map(|extension| graph_path(out, &study.name, extension));
        let key = reuse.study_key(spec, study, OutputKind::StudyFigure);
        if reuse.reuse(OutputKind::StudyFigure, &study.name, key.as_ref()) {
            made.push(Made::Reused(files[0].clone()));
            continue;
        }
        write_study(spec, output, &files)
            .with_context(|| format!("keyframe study '{}'", study.name))?;
        reuse.record(OutputKind::StudyFigure, &study.name, key, &files, &[], None);
        made.push(Made::Now(files[0].clone()));
    }
    reuse.save()?;
    Ok(made)
}

/// Writes one study's figure as its PNG, SVG and CSV.
fn write_study(spec: &Spec, study: &StudyOutput, [png, svg, csv]: &[PathBuf; 3]) -> Result<()> {
    let motion = &spec.motions[study.motion];
    let title = format!("Keys against error, {}", motion.name);
    let figure = RateDistortion {
        title: &title,
        study: &study.result,
    };
    let outputs = [
        (png, figure.png()?),
        (svg, figure.svg()?.into_bytes()),
        (csv, figure.csv().into_bytes()),
    ];
    for (path, bytes) in outputs {
        write_bytes_atomically(path, &bytes)?;
    }
    Ok(())
}

/// The videos of a run, and the adapter it rendered them with (if any
/// was rendered).
pub struct VideosOutput {
    pub videos: Vec<Made<VideoOutput>>,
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
    progress: &indicatif::MultiProgress,
    reuse: &Reuse,
) -> Result<VideosOutput> {
    let mut renderer: Option<Renderer> = None;
    let mut outputs = Vec::new();
    for video in &spec.videos {
        let frames = video_frames(video, extra_stride)?;
        let folder = video_folder(out, &video.name);
        let key = reuse.video_key(spec, video, &frames, VIDEO_SIZE);
        if reuse.reuse(OutputKind::Video, &video.name, key.as_ref()) {
            outputs.push(Made::Reused(folder));
            continue;
        }
        let renderer = match &mut renderer {
            Some(renderer) => renderer,
            None => renderer.insert(Renderer::new(VIDEO_SIZE.0, VIDEO_SIZE.1)?),
        };
        let mut files: Vec<PathBuf> = frames
            .iter()
            .map(|&frame| folder.join(frame_file_name(frame)))
            .collect();
        let output = make_spec_video(spec, interpolations, video, frames, out, renderer, progress)
            .with_context(|| format!("video '{}'", video.name))?;
        files.extend(output.mp4.clone());
        if video.bvh {
            files.push(write_video_bvh(spec, interpolations, video, out)?);
        }
        if let Some(layout) = video.amc {
            files.push(write_video_amc(spec, interpolations, video, layout, out)?);
        }
        reuse.record(
            OutputKind::Video,
            &video.name,
            key,
            &files,
            &[&folder],
            None,
        );
        reuse.save()?;
        outputs.push(Made::Now(output));
    }
    Ok(VideosOutput {
        videos: outputs,
        adapter: renderer.map(|renderer| renderer.adapter().to_string()),
    })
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
    frames: Vec<usize>,
    out: &Path,
    renderer: &mut Renderer,
    progress: &indicatif::MultiProgress,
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
    let bar = progress.add(video_progress_bar(&video.name, frames.len()));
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
        frames,
        motion_fps: crate::FRAMES_PER_SECOND,
        write_mp4: video.mp4,
    };
    let output = make_video(renderer, &request, &bar)?;
    bar.finish_with_message(format!("{:.0} frames/s", output.frames_per_second()));
    Ok(output)
}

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

/// The stages of a run that write files.
#[derive(Clone, Copy, Debug)]
pub struct Writing {
    pub graphs: bool,
    pub videos: bool,
    pub report: bool,
}

/// Checks every output the chosen stages will write, before any is
/// written: none is (or would replace) an input, no frame folder holds
/// anything but frame PNGs, and every video's strides fit. The manifest of
/// reusable outputs is written by every run.
pub fn check_outputs(spec: &Spec, out: &Path, writing: Writing, extra_stride: usize) -> Result<()> {
    check_file(&manifest_path(out)).context("the manifest of reusable outputs")?;
    if writing.graphs {
        let names = spec.graphs.iter().map(|graph| &graph.name);
        for name in names.chain(spec.studies.iter().map(|study| &study.name)) {
            for extension in GRAPH_EXTENSIONS {
                check_file(&graph_path(out, name, extension))
                    .with_context(|| format!("graph '{name}'"))?;
            }
        }
    }
    if writing.videos {
        for video in &spec.videos {
            video_frames(video, extra_stride)?;
            check_video_outputs(&video_folder(out, &video.name), video.mp4)
                .with_context(|| format!("video '{}'", video.name))?;
            if video.bvh {
                check_file(&video_bvh_path(out, &video.name))
                    .with_context(|| format!("video '{}'", video.name))?;
            }
            if video.amc.is_some() {
                check_file(&video_amc_path(out, &video.name))
                    .with_context(|| format!("video '{}'", video.name))?;
            }
        }
    }
    if writing.report {
        for name in REPORT_FILES {
            check_file(&out.join(name))?;
        }
        check_summary_charts(spec, out)?;
    }
    if writing.report && writing.videos && !spec.videos.is_empty() {
        for scheme in Scheme::ALL {
            check_video_outputs(&thumbnail_folder(out, scheme.name()), false)
                .with_context(|| format!("the thumbnail of {}", scheme.title()))?;
        }
        for file in &spec.files {
            let label = &file.candidate.label;
            check_video_outputs(
                &thumbnail_folder(out, &thumbnail_name_for(label, None)),
                false,
            )
            .with_context(|| format!("the thumbnail of {label}"))?;
        }
    }
    Ok(())
}

/// The summary charts' names, per motion of the spec.
fn summary_chart_names(spec: &Spec) -> Vec<String> {
    spec.motions
        .iter()
        .flat_map(|motion| {
            [
                error_growth_chart_name(&motion.name),
                bone_error_chart_name(&motion.name),
            ]
        })
        .collect()
}

/// The summary charts may be written, and no graph or study of the spec
/// has one's name (it would be overwritten).
fn check_summary_charts(spec: &Spec, out: &Path) -> Result<()> {
    let taken = spec.graphs.iter().map(|graph| (&graph.name, "graph"));
    let taken = taken.chain(
        spec.studies
            .iter()
            .map(|study| (&study.name, "keyframe study")),
    );
    let charts = summary_chart_names(spec);
    for (name, what) in taken {
        anyhow::ensure!(
            !charts.contains(name),
            "{what} '{name}' in {}: the name is the report's own summary chart's; give it another name",
            spec.path.display()
        );
    }
    for name in &charts {
        for extension in GRAPH_EXTENSIONS {
            check_file(&graph_path(out, name, extension))
                .with_context(|| format!("summary chart '{name}'"))?;
        }
    }
    Ok(())
}

/// Writes the summary charts into `<out>/graphs/`: each motion's error
/// against N, and its per-bone error at its headline N.
/// A chart whose bytes did not change is left as it is, unless `force`; each
/// PNG comes with whether it was written.
pub fn make_summary_charts(
    spec: &Spec,
    errors: &[ErrorFigures],
    headlines: &[Headline],
    out: &Path,
    force: bool,
) -> Result<Vec<(PathBuf, bool)>> {
    let mut written = Vec::new();
    for motion in &spec.motions {
        let mut files: Vec<(String, [Vec<u8>; 3])> = Vec::new();
        if let Some(chart) = ErrorGrowth::of(&motion.name, errors) {
            let files_of = [
                chart.png()?,
                chart.svg()?.into_bytes(),
                chart.csv().into_bytes(),
            ];
            files.push((error_growth_chart_name(&motion.name), files_of));
        }
        let headline = headlines.iter().find(|h| h.motion == motion.name);
        if let Some(headline) = headline {
            let title = format!(
                "{}: RMS joint-angle error of the worst bones at N = {}",
                motion.name, headline.n
            );
            if let Some(chart) = BoneErrors::of(title, at_headline(errors, headline)) {
                let files_of = [
                    chart.png()?,
                    chart.svg()?.into_bytes(),
                    chart.csv().into_bytes(),
                ];
                files.push((bone_error_chart_name(&motion.name), files_of));
            }
        }
        for (name, contents) in files {
            let mut changed = false;
            for (extension, bytes) in GRAPH_EXTENSIONS.iter().zip(&contents) {
                // Derived from the error figures alone: a chart whose
                // figures did not change keeps its files as they are.
                let path = graph_path(out, &name, extension);
                let wrote = match force {
                    true => write_bytes_atomically(&path, bytes).map(|()| true),
                    false => write_bytes_if_changed(&path, bytes),
                };
                changed |= wrote.with_context(|| format!("summary chart '{name}'"))?;
            }
            written.push((graph_path(out, &name, "png"), changed));
        }
    }
    Ok(written)
}

/// Renders each scheme's worst frame at a headline N (input red, scheme
/// green) into `<out>/thumbnails/<scheme>/frame-*.png`.
pub fn make_thumbnails(
    spec: &Spec,
    interpolations: &Interpolations,
    errors: &[ErrorFigures],
    headlines: &[Headline],
    out: &Path,
    reuse: &Reuse,
) -> Result<Vec<Made<PathBuf>>> {
    let cases = spec.analysis_cases();
    let mut renderer: Option<Renderer> = None;
    let mut written = Vec::new();
    let mut candidates: Vec<Candidate> = Scheme::ALL.map(Candidate::Scheme).to_vec();
    for file in &spec.files {
        let candidate = Candidate::File(file.candidate.clone());
        if !candidates.contains(&candidate) {
            candidates.push(candidate);
        }
    }
    for candidate in candidates {
        let Some(worst) = worst_moment(errors, headlines, candidate.title()) else {
            continue;
        };
        let Some(motion_index) = spec.motions.iter().position(|m| m.name == worst.motion) else {
            continue;
        };
        let case = AnalysisCase {
            motion: motion_index,
            scheme: candidate.clone(),
            schedule: Schedule::Uniform(worst.n),
        };
        if !cases.contains(&case) {
            continue;
        }
        let folder_name = thumbnail_name_for(candidate.title(), candidate.scheme());
        let folder = thumbnail_folder(out, &folder_name);
        let key = reuse.thumbnail_key(spec, &case, worst.frame, VIDEO_SIZE);
        if reuse.reuse(OutputKind::Thumbnail, &folder_name, key.as_ref()) {
            written.push(Made::Reused(folder));
            continue;
        }
        let renderer = match &mut renderer {
            Some(renderer) => renderer,
            None => renderer.insert(Renderer::new(VIDEO_SIZE.0, VIDEO_SIZE.1)?),
        };
        let motion = &spec.motions[motion_index];
        let input_label = file_label(&motion.motion_path).unwrap_or_else(|| motion.name.clone());
        let interpolated = interpolations.get(&case);
        let setting = case.schedule.label();
        let request = VideoRequest {
            folder: folder.clone(),
            skeleton: &motion.skeleton,
            input: &motion.motion,
            input_label: &input_label,
            overlay: Some(Overlay::Interpolated {
                motion: &interpolated.motion,
                title: candidate.title(),
                setting: &setting,
                keys: &interpolated.keys,
            }),
            frames: vec![worst.frame],
            motion_fps: crate::FRAMES_PER_SECOND,
            write_mp4: false,
        };
        let output = make_video(renderer, &request, &indicatif::ProgressBar::hidden())
            .with_context(|| format!("the thumbnail of {}", candidate.title()))?;
        let png = folder.join(frame_file_name(worst.frame));
        reuse.record(
            OutputKind::Thumbnail,
            &folder_name,
            key,
            &[png],
            &[&folder],
            None,
        );
        written.push(Made::Now(output.folder));
    }
    reuse.save()?;
    Ok(written)
}

/// Error figures for every analysis case of the spec (in parallel).
pub fn analyse(spec: &Spec, interpolations: &Interpolations) -> Vec<ErrorFigures> {
    spec.analysis_cases()
        .into_par_iter()
        .map(|case| {
            let motion = &spec.motions[case.motion];
            let interpolated = interpolations.get(&case);
            error_figures(
                &motion.skeleton,
                &motion.name,
                &motion.motion,
                &interpolated.motion,
                &interpolated.keys,
                case.scheme,
                case.schedule,
            )
        })
        .collect()
}

/// Time to spend timing each scheme (after a warm-up run).
pub const TIMING_BUDGET: Duration = Duration::from_millis(150);

/// Times every scheme on each motion at each N that the spec's graphs
/// and videos use (one after another, so runs do not disturb each other).
/// Adaptive schedules are not timed: interpolating costs the same per
/// frame whichever frames are keys; selecting them is timed by the bench.
pub fn time_schemes(spec: &Spec) -> Result<Vec<SchemeTiming>> {
    let mut settings: Vec<(usize, usize)> = Vec::new();
    let graphs = spec
        .graphs
        .iter()
        .map(|graph| (graph.motion, graph.schedule));
    let videos = spec.videos.iter().filter_map(|video| {
        let overlay = video.scheme.as_ref()?;
        Some((video.motion, overlay.schedule))
    });
    for (motion, schedule) in graphs.chain(videos) {
        if let Some(dropped) = schedule.uniform_n()
            && !settings.contains(&(motion, dropped))
        {
            settings.push((motion, dropped));
        }
    }
    let mut timings = Vec::new();
    for (motion_index, dropped) in settings {
        let motion = &spec.motions[motion_index];
        let keys = Keyframes::uniform(motion.motion.frame_count(), dropped)?;
        for scheme in Scheme::ALL {
            timings.push(time_scheme(
                &motion.name,
                &motion.motion,
                &keys,
                scheme,
                dropped,
                TIMING_BUDGET,
            ));
        }
    }
    Ok(timings)
}

/// Size of rendered video frames: the course player's window.
pub const VIDEO_SIZE: (u32, u32) = (640, 480);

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

/// How long a stage took.
#[derive(Clone, Debug)]
pub struct StageTime {
    pub stage: &'static str,
    pub took: Duration,
}

/// Times a closure as a named stage.
pub fn timed<T>(
    stage: &'static str,
    times: &mut Vec<StageTime>,
    run: impl FnOnce() -> Result<T>,
) -> Result<T> {
    let started = Instant::now();
    let result = run().with_context(|| format!("stage '{stage}' failed"));
    times.push(StageTime {
        stage,
        took: started.elapsed(),
    });
    result
}
