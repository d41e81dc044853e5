//! The `report` pipeline: named stages run on a checked [`Spec`], each
//! writing its outputs under the output folder: the graphs
//! (`out/graphs/<name>.{png,svg,csv}`) and the videos
//! (`out/videos/<name>/frame-00000.png` …, `out/videos/<name>.mp4`).
//! [`check_outputs`] checks every output of the chosen stages before any
//! stage writes (the rules are [`crate::output`]'s).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use rayon::prelude::*;

use crate::adaptive::{StudyResult, keyframe_study};
use crate::analysis::{ErrorFigures, error_figures};
use crate::charts::{BoneErrors, ErrorGrowth};
use crate::formats::file_label;
use crate::graphs::{GraphSeries, graph_series};
use crate::interpolation::{Keyframes, Scheme, interpolate};
use crate::layout::{
    GRAPH_EXTENSIONS, REPORT_FILES, bone_error_chart_name, error_growth_chart_name, graph_path,
    graphs_folder, thumbnail_folder, video_folder,
};
use crate::motion::Motion;
use crate::output::{check_file, write_bytes_atomically};
use crate::plot::{
    GraphLabels, RateDistortion, joint_angle_figure, line_chart_png, line_chart_svg,
};
use crate::render::Renderer;
use crate::report::review::{Headline, at_headline, worst_moment};
use crate::spec::{AnalysisCase, GraphSpec, Spec, VideoSpec};
use crate::timing::{SchemeTiming, time_scheme};
use crate::video::{Overlay, VideoOutput, VideoRequest, check_video_outputs, make_video};

/// Interpolated motions, computed once per (motion, scheme, N) and shared by
/// every graph (and later video and figure) that uses them.
#[derive(Default)]
pub struct Interpolations {
    results: HashMap<(usize, Scheme, usize), Motion>,
}

impl Interpolations {
    /// Computes (in parallel) the interpolations of these cases.
    pub fn for_cases(spec: &Spec, cases: &[AnalysisCase]) -> Interpolations {
        let mut wanted: Vec<&AnalysisCase> = cases.iter().collect();
        wanted.sort_by_key(|case| case.id());
        wanted.dedup_by_key(|case| case.id());
        let results = wanted
            .into_par_iter()
            .map(|case| {
                let input = &spec.motions[case.motion].motion;
                (case.id(), interpolate(input, &case.keys, case.scheme))
            })
            .collect();
        Interpolations { results }
    }

    pub fn get(&self, motion: usize, scheme: Scheme, dropped: usize) -> &Motion {
        &self.results[&(motion, scheme, dropped)]
    }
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
    let keys = &graph.keys;
    let results: Vec<(Scheme, &Motion)> = graph
        .schemes
        .iter()
        .map(|&scheme| {
            (
                scheme,
                interpolations.get(graph.motion, scheme, graph.dropped),
            )
        })
        .collect();
    graph_series(
        input,
        graph.joint,
        graph.axis,
        graph.frames.clone(),
        keys,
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

/// Writes every graph of the spec into `<out>/graphs/`.
pub fn make_graphs(
    spec: &Spec,
    interpolations: &Interpolations,
    out: &Path,
) -> Result<Vec<GraphOutput>> {
    let folder = graphs_folder(out);
    spec.graphs
        .par_iter()
        .map(|graph| {
            let motion = &spec.motions[graph.motion];
            let axis = graph.axis.name();
            let motion_label =
                file_label(&motion.motion_path).unwrap_or_else(|| motion.name.clone());
            let labels = GraphLabels {
                motion: &motion_label,
                joint: &motion.skeleton.bone(graph.joint).name,
                axis,
                dropped: graph.dropped,
                title: graph.title.as_deref(),
            };
            let series = series_for(spec, graph, interpolations);
            write_graph(&folder, &graph.name, series, &labels)
                .with_context(|| format!("graph '{}'", graph.name))
        })
        .collect()
}

/// A keyframe study of the spec with its results.
pub struct StudyOutput {
    pub name: String,
    /// Index into [`Spec::motions`].
    pub motion: usize,
    pub result: StudyResult,
}

/// Runs every keyframe study of the spec (each in parallel inside).
pub fn run_studies(spec: &Spec) -> Result<Vec<StudyOutput>> {
    spec.studies
        .iter()
        .map(|study| {
            let motion = &spec.motions[study.motion];
            let result = keyframe_study(
                &motion.skeleton,
                &motion.motion,
                &study.schemes,
                &study.key_counts,
                &study.bounds_cm,
            )
            .with_context(|| format!("keyframe study '{}'", study.name))?;
            Ok(StudyOutput {
                name: study.name.clone(),
                motion: study.motion,
                result,
            })
        })
        .collect()
}

/// Writes each study's rate–distortion figure into `<out>/graphs/`.
pub fn write_studies(spec: &Spec, studies: &[StudyOutput], out: &Path) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    for study in studies {
        let motion = &spec.motions[study.motion];
        let title = format!("Keys against error, {}", motion.name);
        let figure = RateDistortion {
            title: &title,
            study: &study.result,
        };
        let [png, svg, csv] =
            GRAPH_EXTENSIONS.map(|extension| graph_path(out, &study.name, extension));
        let outputs = [
            (&png, figure.png()?),
            (&svg, figure.svg()?.into_bytes()),
            (&csv, figure.csv().into_bytes()),
        ];
        for (path, bytes) in outputs {
            write_bytes_atomically(path, &bytes)
                .with_context(|| format!("keyframe study '{}'", study.name))?;
        }
        written.push(png);
    }
    Ok(written)
}

/// The videos a run rendered, and the adapter it rendered them with.
pub struct VideosOutput {
    pub videos: Vec<VideoOutput>,
    pub adapter: Option<String>,
}

/// Renders every video of the spec into `<out>/videos/`, one progress bar
/// each; `extra_stride` multiplies each video's stride (a quick preview).
pub fn make_videos(
    spec: &Spec,
    interpolations: &Interpolations,
    out: &Path,
    extra_stride: usize,
    progress: &indicatif::MultiProgress,
) -> Result<VideosOutput> {
    if spec.videos.is_empty() {
        return Ok(VideosOutput {
            videos: Vec::new(),
            adapter: None,
        });
    }
    let mut renderer = Renderer::new(VIDEO_SIZE.0, VIDEO_SIZE.1)?;
    let mut outputs = Vec::new();
    for video in &spec.videos {
        let motion = &spec.motions[video.motion];
        let overlay = video.scheme.as_ref().map(|overlay| Overlay::Interpolated {
            motion: interpolations.get(video.motion, overlay.scheme, overlay.dropped),
            scheme: overlay.scheme,
            dropped: overlay.dropped,
            keys: &overlay.keys,
        });
        let frames = video_frames(video, extra_stride)?;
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
        let output = make_video(&mut renderer, &request, &bar)
            .with_context(|| format!("video '{}'", video.name))?;
        bar.finish_with_message(format!("{:.0} frames/s", output.frames_per_second()));
        outputs.push(output);
    }
    Ok(VideosOutput {
        videos: outputs,
        adapter: Some(renderer.adapter().to_string()),
    })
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
/// anything but frame PNGs, and every video's strides fit.
pub fn check_outputs(spec: &Spec, out: &Path, writing: Writing, extra_stride: usize) -> Result<()> {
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
pub fn make_summary_charts(
    spec: &Spec,
    errors: &[ErrorFigures],
    headlines: &[Headline],
    out: &Path,
) -> Result<Vec<PathBuf>> {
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
            for (extension, bytes) in GRAPH_EXTENSIONS.iter().zip(&contents) {
                write_bytes_atomically(&graph_path(out, &name, extension), bytes)
                    .with_context(|| format!("summary chart '{name}'"))?;
            }
            written.push(graph_path(out, &name, "png"));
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
) -> Result<Vec<PathBuf>> {
    let cases = spec.analysis_cases();
    let mut renderer: Option<Renderer> = None;
    let mut written = Vec::new();
    for scheme in Scheme::ALL {
        let Some(worst) = worst_moment(errors, headlines, scheme.title()) else {
            continue;
        };
        let Some(motion_index) = spec.motions.iter().position(|m| m.name == worst.motion) else {
            continue;
        };
        let Some(case) = cases
            .iter()
            .find(|case| case.id() == (motion_index, scheme, worst.n))
        else {
            continue;
        };
        let renderer = match &mut renderer {
            Some(renderer) => renderer,
            None => renderer.insert(Renderer::new(VIDEO_SIZE.0, VIDEO_SIZE.1)?),
        };
        let motion = &spec.motions[motion_index];
        let input_label = file_label(&motion.motion_path).unwrap_or_else(|| motion.name.clone());
        let request = VideoRequest {
            folder: thumbnail_folder(out, scheme.name()),
            skeleton: &motion.skeleton,
            input: &motion.motion,
            input_label: &input_label,
            overlay: Some(Overlay::Interpolated {
                motion: interpolations.get(motion_index, scheme, worst.n),
                scheme,
                dropped: worst.n,
                keys: &case.keys,
            }),
            frames: vec![worst.frame],
            motion_fps: crate::FRAMES_PER_SECOND,
            write_mp4: false,
        };
        let output = make_video(renderer, &request, &indicatif::ProgressBar::hidden())
            .with_context(|| format!("the thumbnail of {}", scheme.title()))?;
        written.push(output.folder);
    }
    Ok(written)
}

/// Error figures for every analysis case of the spec (in parallel).
pub fn analyse(spec: &Spec, interpolations: &Interpolations) -> Vec<ErrorFigures> {
    spec.analysis_cases()
        .into_par_iter()
        .map(|case| {
            let motion = &spec.motions[case.motion];
            error_figures(
                &motion.skeleton,
                &motion.name,
                &motion.motion,
                interpolations.get(case.motion, case.scheme, case.dropped),
                &case.keys,
                case.scheme,
                case.dropped,
            )
        })
        .collect()
}

/// Time to spend timing each scheme (after a warm-up run).
pub const TIMING_BUDGET: Duration = Duration::from_millis(150);

/// Times every scheme on each motion at each N that the spec's graphs
/// and videos use (one after another, so runs do not disturb each other).
pub fn time_schemes(spec: &Spec) -> Vec<SchemeTiming> {
    let mut settings: Vec<(usize, usize, &Keyframes)> = Vec::new();
    let graphs = spec
        .graphs
        .iter()
        .map(|graph| (graph.motion, graph.dropped, &graph.keys));
    let videos = spec.videos.iter().filter_map(|video| {
        let overlay = video.scheme.as_ref()?;
        Some((video.motion, overlay.dropped, &overlay.keys))
    });
    for setting in graphs.chain(videos) {
        if !settings
            .iter()
            .any(|known| (known.0, known.1) == (setting.0, setting.1))
        {
            settings.push(setting);
        }
    }
    let mut timings = Vec::new();
    for (motion_index, dropped, keys) in settings {
        let motion = &spec.motions[motion_index];
        for scheme in Scheme::ALL {
            timings.push(time_scheme(
                &motion.name,
                &motion.motion,
                keys,
                scheme,
                dropped,
                TIMING_BUDGET,
            ));
        }
    }
    timings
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
