//! The written report: one data model ([`Report`]) built from this run's
//! measurements, presented three ways — `report.html` (one page that opens
//! from disk) and `report.md` (renders on a code-hosting site), both from one
//! [`document::Document`], and `summary.json` (every figure,
//! machine-readable). The writers only present;
//! every number comes from [`crate::analysis`], [`crate::timing`] or the
//! pipeline's own measurements, and the findings are phrased from them.

pub mod document;
pub mod glance;
pub mod html;
pub mod markdown;
pub mod narrative;
mod phrasing;
pub mod review;
pub mod summary_lines;

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::adaptive::StudyResult;
use crate::analysis::{ErrorFigures, Measurement, Spread};
use crate::candidate::Candidate;
use crate::formats::{DofLayout, MotionFormat};

use crate::headline::Headline;
use crate::layout::{REPORT_FILES, frame_path, strip_folder, video_folder};
use crate::schedule::Schedule;
use crate::spec::{Spec, VideoSpec};
use crate::stage::{
    ChartKind, GraphFiles, Made, Output, StageTime, StudyOutput, SummaryChart, ThumbnailFiles,
    VideoFiles,
};
use crate::timing::{Machine, SchemeTiming};
use review::{ReviewInput, SchemeReview};

/// Candidates in `summary.json`: by name (a scheme's, a file's label).
fn candidate_names<S: serde::Serializer>(
    candidates: &[Candidate],
    serializer: S,
) -> Result<S::Ok, S::Error> {
    serializer.collect_seq(candidates.iter().map(Candidate::name))
}

fn candidate_name<S: serde::Serializer>(
    candidate: &Option<Candidate>,
    serializer: S,
) -> Result<S::Ok, S::Error> {
    match candidate {
        Some(candidate) => serializer.serialize_some(candidate.name()),
        None => serializer.serialize_none(),
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct MotionSummary {
    pub name: String,
    pub skeleton: String,
    pub motion: String,
    pub frames: usize,
    pub seconds: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct GraphSummary {
    pub name: String,
    pub motion: String,
    pub joint: String,
    pub axis: String,
    pub frames: [usize; 2],
    pub schedule: Schedule,
    /// Scheme names and motion files' labels, in JSON.
    #[serde(serialize_with = "candidate_names")]
    pub schemes: Vec<Candidate>,
    /// Paths relative to the output folder.
    pub png: String,
    pub svg: String,
    pub csv: String,
    /// Whether this run reused the files an earlier run made (inputs,
    /// settings and tool unchanged) instead of drawing them.
    pub reused: bool,
}

/// A frame of a video, by motion frame and PNG path (relative).
#[derive(Clone, Debug, Serialize)]
pub struct StripFrame {
    pub frame: usize,
    pub png: String,
}

#[derive(Clone, Debug, Serialize)]
pub struct VideoSummary {
    pub name: String,
    pub motion: String,
    /// The scheme's name or the motion file's label, in JSON.
    #[serde(serialize_with = "candidate_name")]
    pub scheme: Option<Candidate>,
    pub schedule: Option<Schedule>,
    /// Relative paths; `None` where the file is not there.
    pub mp4: Option<String>,
    /// The video's motion in each format the spec's `exports` lists, where
    /// it is there.
    pub exports: Vec<ExportSummary>,
    /// The AMC export's channels and what they cost, when there is one.
    pub amc: Option<AmcSummary>,
    pub frames_folder: String,
    /// The frame shown before the video plays: its worst moment.
    pub poster: Option<StripFrame>,
    /// Frames around the worst moment.
    pub strip: Vec<StripFrame>,
    /// The frame where the interpolated pose is furthest off (largest joint
    /// position error), if the video has a scheme.
    pub worst_frame: Option<usize>,
    /// Measurements of this run's rendering (absent if not rendered now).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rendered: Option<RenderStats>,
    /// Whether this run reused the frames and MP4 an earlier run made.
    pub reused: bool,
    /// The per-frame error beside the video (left out of `summary.json`).
    #[serde(skip)]
    pub curve: Option<ErrorCurve>,
}

/// A video's per-frame joint-position error, and how its MP4 maps time to
/// motion frames.
#[derive(Clone, Debug)]
pub struct ErrorCurve {
    /// The motion frames the curve spans (the video's range).
    pub frames: [usize; 2],
    /// The largest joint-position error of each frame of the range, cm.
    pub values: Vec<f32>,
    /// Keyframes within the range.
    pub keys: Vec<usize>,
    /// The MP4's first motion frame, motion frames per MP4 frame, and MP4
    /// frames per second.
    pub first: usize,
    pub step: usize,
    pub fps: f64,
    /// The top of the value axis, cm: the largest value of any video's curve
    /// on the same motion, so that the curves compare.
    pub top_cm: f32,
}

impl VideoSummary {
    /// "martial-slerp: martial-arts with SLERP, N = 40".
    pub fn title(&self) -> String {
        match (&self.scheme, self.schedule) {
            (Some(scheme), Some(schedule)) => format!(
                "{}: {} with {}, {}",
                self.name,
                self.motion,
                scheme.title(),
                schedule.label()
            ),
            _ => format!("{}: {}", self.name, self.motion),
        }
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct RenderStats {
    pub frames: usize,
    pub seconds: f64,
    pub frames_per_second: f64,
    pub average_png_kib: f64,
    pub mp4_mib: Option<f64>,
}

impl RenderStats {
    /// "3261 frames in 17.6 s (185 frames/s), 16.0 KiB per PNG, MP4 3.57 MiB".
    pub fn describe(&self) -> String {
        let mut text = format!(
            "{} frames in {:.1} s ({:.0} frames/s), {:.1} KiB per PNG",
            self.frames, self.seconds, self.frames_per_second, self.average_png_kib
        );
        if let Some(mp4) = self.mp4_mib {
            text += &format!(", MP4 {mp4:.2} MiB");
        }
        text
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct StageSummary {
    pub stage: String,
    pub seconds: f64,
}

/// Everything the report shows.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub generated_by: String,
    pub spec: String,
    pub machine: Machine,
    pub renderer: Option<String>,
    pub motions: Vec<MotionSummary>,
    pub graphs: Vec<GraphSummary>,
    pub videos: Vec<VideoSummary>,
    pub errors: Vec<ErrorFigures>,
    pub timings: Vec<SchemeTiming>,
    pub studies: Vec<StudySummary>,
    pub stages: Vec<StageSummary>,
    /// The N each motion's headline figures are at.
    pub headlines: Vec<Headline>,
    /// The lines at the top of the report.
    pub summary: Vec<String>,
    /// A review per scheme.
    pub reviews: Vec<SchemeReview>,
    /// The summary charts in the output folder.
    pub charts: Vec<ChartSummary>,
    /// Every sentence the report states: the summary, the reviews', and the
    /// keyframe studies' findings.
    pub findings: Vec<String>,
}

/// A summary chart and its files (relative paths).
#[derive(Clone, Debug, Serialize)]
pub struct ChartSummary {
    pub name: String,
    pub kind: ChartKind,
    pub motion: String,
    /// The N of a per-bone chart.
    pub n: Option<usize>,
    pub png: String,
    pub svg: String,
    pub csv: String,
}

/// A keyframe study: its figure (when in the output folder) and results.
#[derive(Clone, Debug, Serialize)]
pub struct StudySummary {
    pub name: String,
    pub motion: String,
    pub frames: usize,
    /// Relative paths; `None` where the figure is not there.
    pub png: Option<String>,
    pub svg: Option<String>,
    pub csv: Option<String>,
    /// Whether the results are an earlier run's, reused (inputs, settings
    /// and tool unchanged).
    pub reused: bool,
    #[serde(flatten)]
    pub result: StudyResult,
}

/// What the pipeline measured and wrote in this run (and the outputs an
/// earlier run left, of the stages that did not run), for the report.
pub struct RunResults<'a> {
    pub out: &'a Path,
    pub graphs: &'a [Output<GraphFiles>],
    pub study_figures: &'a [Output<GraphFiles>],
    pub videos: &'a [Output<VideoFiles>],
    pub charts: &'a [Output<SummaryChart>],
    pub thumbnails: &'a [Output<ThumbnailFiles>],
    pub renderer: Option<String>,
    pub errors: Vec<ErrorFigures>,
    pub timings: Vec<SchemeTiming>,
    pub studies: &'a [StudyOutput],
    pub stages: &'a [StageTime],
    /// What ASF dofs cost each video whose AMC keeps to them (by name).
    pub asf_dof_costs: &'a [(String, Measurement)],
}

fn relative(out: &Path, path: &Path) -> String {
    path.strip_prefix(out)
        .unwrap_or(path)
        .to_string_lossy()
        .replace('\\', "/")
}

fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|name| name.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Frames around `centre` from those available: the nearest, and two
/// either side at about a tenth of a second apart (a video's strip).
pub fn strip_frames(available: &[usize], centre: usize) -> Vec<usize> {
    const OFFSETS: [i64; 5] = [-24, -12, 0, 12, 24];
    let mut picked: Vec<usize> = Vec::new();
    for offset in OFFSETS {
        let wanted = centre as i64 + offset;
        if let Some(&nearest) = available
            .iter()
            .min_by_key(|&&frame| (frame as i64 - wanted).abs())
            && !picked.contains(&nearest)
        {
            picked.push(nearest);
        }
    }
    picked.sort_unstable();
    picked
}

/// The spec's motions, as the report names them.
fn motion_summaries(spec: &Spec) -> Vec<MotionSummary> {
    spec.motions
        .iter()
        .map(|motion| MotionSummary {
            name: motion.name.clone(),
            skeleton: file_name(&motion.skeleton_path),
            motion: file_name(&motion.motion_path),
            frames: motion.motion.frame_count(),
            seconds: motion.motion.duration_seconds(crate::FRAMES_PER_SECOND),
        })
        .collect()
}

/// The graphs whose files the run returned (made now or earlier).
fn graph_summaries(spec: &Spec, run: &RunResults<'_>) -> Vec<GraphSummary> {
    spec.graphs
        .iter()
        .filter_map(|graph| {
            let output = run
                .graphs
                .iter()
                .find(|output| output.files.name == graph.name)?;
            let motion = &spec.motions[graph.motion];
            let [png, svg, csv] = output.files.paths().map(|path| relative(run.out, path));
            Some(GraphSummary {
                name: graph.name.clone(),
                motion: motion.name.clone(),
                joint: motion.skeleton.bone(graph.joint).name.clone(),
                axis: graph.axis.name().to_string(),
                frames: [*graph.frames.start(), *graph.frames.end()],
                schedule: graph.schedule,
                schemes: graph.schemes.clone(),
                png,
                svg,
                csv,
                reused: output.made == Made::Reused,
            })
        })
        .collect()
}

/// The keyframe studies of this run, with their figures where the run
/// returned them.
fn study_summaries(spec: &Spec, run: &RunResults<'_>) -> Vec<StudySummary> {
    run.studies
        .iter()
        .map(|study| {
            let motion = &spec.motions[study.motion];
            let figure = run
                .study_figures
                .iter()
                .find(|figure| figure.files.name == study.name);
            let [png, svg, csv] = match figure {
                Some(figure) => figure
                    .files
                    .paths()
                    .map(|path| Some(relative(run.out, path))),
                None => [None, None, None],
            };
            StudySummary {
                name: study.name.clone(),
                motion: motion.name.clone(),
                frames: motion.motion.frame_count(),
                png,
                svg,
                csv,
                reused: study.reused,
                result: study.result.clone(),
            }
        })
        .collect()
}

/// A video's AMC beside its MP4.
/// A file a video's motion was exported to.
#[derive(Clone, Debug, Serialize)]
pub struct ExportSummary {
    /// `bvh`, `amc`, `glb` or `gltf`.
    pub format: &'static str,
    /// Relative path.
    pub path: String,
}

#[derive(Clone, Debug, Serialize)]
pub struct AmcSummary {
    /// Relative path.
    pub path: String,
    /// `"3"` (the course's 3-dof AMC) or `"asf"` (each bone's own dofs).
    pub dofs: &'static str,
    /// For `"asf"`: how far keeping to the ASF dofs moves the joints from
    /// the 3-dof motion, cm, over every frame.
    pub asf_dof_cost_cm: Option<Spread>,
}

fn amc_summary(run: &RunResults<'_>, video: &VideoSpec, files: &VideoFiles) -> Option<AmcSummary> {
    let layout = video.exports.iter().find_map(|format| match format {
        MotionFormat::Amc(layout) => Some(*layout),
        _ => None,
    })?;
    let (_, path) = files.exports.iter().find(|(name, _)| *name == "amc")?;
    Some(AmcSummary {
        path: relative(run.out, path),
        dofs: match layout {
            DofLayout::ThreeDof => "3",
            DofLayout::Asf => "asf",
        },
        asf_dof_cost_cm: run
            .asf_dof_costs
            .iter()
            .find(|(name, _)| *name == video.name)
            .map(|(_, cost)| cost.joint_position_cm.clone()),
    })
}

/// A video of the spec: its files, poster, strip and render measurements.
fn video_summary(spec: &Spec, run: &RunResults<'_>, video: &VideoSpec) -> VideoSummary {
    let out = run.out;
    let motion = &spec.motions[video.motion];
    let output = run
        .videos
        .iter()
        .find(|output| output.files.name == video.name);
    let files = match output {
        Some(output) => output.files.clone(),
        None => VideoFiles {
            name: video.name.clone(),
            folder: video_folder(out, &video.name),
            frames: Vec::new(),
            mp4: None,
            exports: Vec::new(),
            rendered: None,
        },
    };
    let folder = &files.folder;
    let in_range: Vec<usize> = files
        .frames
        .iter()
        .copied()
        .filter(|frame| video.frames.contains(frame))
        .collect();
    let figures = video.scheme.as_ref().and_then(|overlay| {
        run.errors.iter().find(|figures| {
            figures.motion == motion.name
                && figures.scheme == overlay.scheme
                && figures.schedule == Some(overlay.schedule)
        })
    });
    let worst_frame = figures.map(|figures| figures.worst_frame);
    let curve = figures
        .map(|figures| error_curve(video, &figures.frame_max_cm, &figures.keyframes, &in_range));
    let centre = worst_frame.unwrap_or(*video.frames.start());
    let strip_frame = |frame: usize| StripFrame {
        frame,
        png: relative(out, &frame_path(folder, frame)),
    };
    // The close-ups made for the strip where they are on disk, else the frames.
    let close_ups = strip_folder(out, &video.name);
    let strip: Vec<StripFrame> = strip_frames(&in_range, centre)
        .into_iter()
        .map(|frame| {
            let close_up = frame_path(&close_ups, frame);
            match close_up.is_file() {
                true => StripFrame {
                    frame,
                    png: relative(out, &close_up),
                },
                false => strip_frame(frame),
            }
        })
        .collect();
    let poster = in_range
        .iter()
        .min_by_key(|&&frame| (frame as i64 - centre as i64).abs())
        .map(|&frame| strip_frame(frame));
    let rendered = files.rendered.as_ref().map(|output| RenderStats {
        frames: output.frames,
        seconds: output.took.as_secs_f64(),
        frames_per_second: output.frames_per_second(),
        average_png_kib: output.png_bytes as f64 / output.frames.max(1) as f64 / 1024.0,
        mp4_mib: output
            .mp4
            .as_ref()
            .map(|_| output.mp4_bytes as f64 / (1024.0 * 1024.0)),
    });
    VideoSummary {
        name: video.name.clone(),
        motion: motion.name.clone(),
        scheme: video.scheme.as_ref().map(|overlay| overlay.scheme.clone()),
        schedule: video.scheme.as_ref().map(|overlay| overlay.schedule),
        mp4: files.mp4.as_ref().map(|path| relative(out, path)),
        amc: amc_summary(run, video, &files),
        exports: files
            .exports
            .iter()
            .map(|(format, path)| ExportSummary {
                format,
                path: relative(out, path),
            })
            .collect(),
        frames_folder: relative(out, folder),
        poster,
        strip,
        worst_frame,
        rendered,
        reused: output.is_some_and(|output| output.made == Made::Reused),
        curve,
    }
}

/// The error curve of a video's frame range, with the MP4's timing as the
/// frames on disk give it (the MP4 plays every rendered frame, at 120 fps
/// divided by the step).
fn error_curve(
    video: &VideoSpec,
    frame_max_cm: &[f32],
    keys: &[usize],
    rendered: &[usize],
) -> ErrorCurve {
    let (first, last) = (*video.frames.start(), *video.frames.end());
    let last = last.min(frame_max_cm.len().saturating_sub(1));
    let step = match rendered {
        [a, b, ..] => b - a,
        _ => 1,
    };
    ErrorCurve {
        frames: [first, last],
        values: frame_max_cm.get(first..=last).unwrap_or_default().to_vec(),
        keys: keys
            .iter()
            .copied()
            .filter(|key| (first..=last).contains(key))
            .collect(),
        first: rendered.first().copied().unwrap_or(first),
        step,
        fps: (crate::FRAMES_PER_SECOND / step as f64).round().max(1.0),
        top_cm: 0.0,
    }
}

/// One value axis for the error curves of the videos of each motion.
fn share_curve_scales(videos: &mut [VideoSummary]) {
    let tops: Vec<(String, f32)> = videos
        .iter()
        .filter_map(|video| {
            let curve = video.curve.as_ref()?;
            let top = curve.values.iter().copied().fold(0.0f32, f32::max);
            Some((video.motion.clone(), top))
        })
        .collect();
    for video in videos {
        let motion = video.motion.clone();
        if let Some(curve) = &mut video.curve {
            curve.top_cm = tops
                .iter()
                .filter(|(name, _)| *name == motion)
                .map(|(_, top)| *top)
                .fold(1e-3f32, f32::max);
        }
    }
}

/// The summary charts the run returned.
fn chart_summaries(out: &Path, charts: &[Output<SummaryChart>]) -> Vec<ChartSummary> {
    charts
        .iter()
        .map(|chart| {
            let chart = &chart.files;
            let [png, svg, csv] = chart.files.paths().map(|path| relative(out, path));
            ChartSummary {
                name: chart.files.name.clone(),
                kind: chart.kind,
                motion: chart.motion.clone(),
                n: chart.n,
                png,
                svg,
                csv,
            }
        })
        .collect()
}

/// Each review's worst-frame thumbnail, where the run returned it.
fn add_thumbnails(reviews: &mut [SchemeReview], out: &Path, thumbnails: &[Output<ThumbnailFiles>]) {
    for review in reviews {
        let Some(worst) = &review.worst else { continue };
        let name = review::thumbnail_folder_name(review);
        let thumbnail = thumbnails
            .iter()
            .find(|thumbnail| thumbnail.files.name == name && thumbnail.files.frame == worst.frame);
        review.thumbnail = thumbnail.map(|thumbnail| relative(out, &thumbnail.files.png));
    }
}

impl Report {
    pub fn build(spec: &Spec, run: RunResults<'_>) -> Report {
        let motions = motion_summaries(spec);
        let graphs = graph_summaries(spec, &run);
        let mut videos: Vec<VideoSummary> = spec
            .videos
            .iter()
            .map(|video| video_summary(spec, &run, video))
            .collect();
        share_curve_scales(&mut videos);
        let stages = run
            .stages
            .iter()
            .map(|time| StageSummary {
                stage: time.stage.to_string(),
                seconds: time.took.as_secs_f64(),
            })
            .collect();
        let studies = study_summaries(spec, &run);
        let mut errors = run.errors;
        let motion_order = |name: &str| spec.motions.iter().position(|motion| motion.name == name);
        errors.sort_by(|a, b| {
            let key = |figures: &ErrorFigures| {
                (
                    motion_order(&figures.motion),
                    figures.schedule.map(|schedule| schedule.order()),
                )
            };
            key(a)
                .partial_cmp(&key(b))
                .unwrap_or(std::cmp::Ordering::Equal)
                .then(a.scheme.cmp(&b.scheme))
        });
        let machine = Machine::this();
        let headlines = crate::headline::headlines(spec, &errors);
        let input = ReviewInput {
            spec,
            errors: &errors,
            timings: &run.timings,
            headlines: &headlines,
        };
        let summary = summary_lines::summary_lines(&input, &studies);
        let mut reviews = review::scheme_reviews(&input);
        add_thumbnails(&mut reviews, run.out, run.thumbnails);
        let mut findings = summary.clone();
        findings.extend(reviews.iter().flat_map(|r| r.sentences().cloned()));
        findings.extend(narrative::adaptive_findings(&studies));
        let charts = chart_summaries(run.out, run.charts);
        Report {
            generated_by: format!("mocap-interp {}", env!("CARGO_PKG_VERSION")),
            spec: spec.path.display().to_string(),
            machine,
            renderer: run.renderer,
            motions,
            graphs,
            videos,
            errors,
            timings: run.timings,
            studies,
            stages,
            headlines,
            summary,
            reviews,
            charts,
            findings,
        }
    }

    /// Every file (relative to the output folder) the report refers to.
    pub fn referenced_files(&self) -> Vec<String> {
        let mut files = Vec::new();
        for graph in &self.graphs {
            files.extend([graph.png.clone(), graph.svg.clone(), graph.csv.clone()]);
        }
        for study in &self.studies {
            files.extend(
                study
                    .png
                    .iter()
                    .chain(&study.svg)
                    .chain(&study.csv)
                    .cloned(),
            );
        }
        for chart in &self.charts {
            files.extend([chart.png.clone(), chart.svg.clone(), chart.csv.clone()]);
        }
        files.extend(self.reviews.iter().filter_map(|r| r.thumbnail.clone()));
        for video in &self.videos {
            files.extend(video.mp4.clone());
            files.extend(video.poster.iter().map(|frame| frame.png.clone()));
            files.extend(video.strip.iter().map(|frame| frame.png.clone()));
        }
        files
    }

    /// Writes `report.html`, `report.md` and `summary.json` into `out`.
    pub fn write(&self, out: &Path) -> anyhow::Result<Vec<PathBuf>> {
        use anyhow::Context;
        let [html_name, markdown_name, summary_name] = REPORT_FILES;
        let document = document::Document::of(self);
        let outputs = [
            (out.join(html_name), html::render(&document)),
            (out.join(markdown_name), markdown::render(&document)),
            (
                out.join(summary_name),
                serde_json::to_string_pretty(self).context("serialising the summary")? + "\n",
            ),
        ];
        let mut written = Vec::new();
        for (path, text) in outputs {
            crate::output::write_bytes_atomically(&path, text.as_bytes())?;
            written.push(path);
        }
        Ok(written)
    }
}

/// Formats a number with `digits` decimals, for tables and prose alike.
pub fn fixed(value: f64, digits: usize) -> String {
    format!("{value:.digits$}")
}
