//! The `report` run: [`run`] makes everything a checked [`Spec`] declares,
//! in stages, each writing its outputs under the output folder and
//! returning the files it wrote ([`crate::stage`]): the graphs
//! (`out/graphs/<name>.{png,svg,csv}`), the videos
//! (`out/videos/<name>/frame-00000.png` …, `out/videos/<name>.mp4`), and
//! the report (`out/report.html`, `out/report.md`, `out/summary.json`),
//! which is built from what the stages returned. [`check_outputs`] checks
//! every output of the chosen stages before any stage writes (the rules are
//! [`crate::output`]'s). Each output is made only when [`crate::reuse`]
//! finds no up-to-date one from an earlier run.
//!
//! ```no_run
//! # fn main() -> anyhow::Result<()> {
//! use mocap_interp::pipeline::{Quiet, RunOptions, run};
//! use mocap_interp::spec::Spec;
//!
//! let spec = Spec::load("report.toml".as_ref(), None)?;
//! let outcome = run(&spec, &RunOptions::new("out"), &mut Quiet)?;
//! println!("{} files", outcome.files().len());
//! # Ok(())
//! # }
//! ```

mod check;
pub mod graphs;
mod interpolations;
mod measure;
mod strips;
mod studies;
mod summary_charts;
mod thumbnails;
pub mod videos;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::Result;

use crate::headline::headlines;
use crate::layout::{strip_folder, thumbnail_folder};
use crate::report::{Report, RunResults};
use crate::reuse::{OutputKind, Reuse};
use crate::spec::{AnalysisCase, Spec};
use crate::stage::{
    GraphFiles, Made, Output, Stage, StageTime, StudyOutput, SummaryChart, ThumbnailFiles,
    VideoFiles, timed,
};

pub use check::check_outputs;
pub use graphs::{make_graphs, series_for, write_graph};
pub use interpolations::{Interpolated, Interpolations};
pub use measure::{TIMING_BUDGET, analyse, time_schemes};
pub use strips::make_strips;
pub use studies::{run_studies, run_studies_beside, write_studies};
pub use summary_charts::make_summary_charts;
pub use thumbnails::make_thumbnails;
pub use videos::{
    VIDEO_SIZE, VideosOutput, asf_dof_costs, make_videos, video_frames, video_progress_bar,
};

/// How to run a report.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// The output folder.
    pub out: PathBuf,
    /// The stages to run; empty: every stage.
    pub only: Vec<Stage>,
    /// Render only every K-th frame of each video (on top of the spec's own
    /// stride): a quick preview. 1: every frame.
    pub preview_stride: usize,
    /// Make every output anew, also those an earlier run left up to date.
    pub force: bool,
    /// Stages the caller ran before (reading the spec): the report lists
    /// them first.
    pub earlier_stages: Vec<StageTime>,
}

impl RunOptions {
    /// Every stage into `out`, every frame, reusing what is up to date.
    pub fn new(out: impl Into<PathBuf>) -> RunOptions {
        RunOptions {
            out: out.into(),
            only: Vec::new(),
            preview_stride: 1,
            force: false,
            earlier_stages: Vec::new(),
        }
    }

    /// Whether the run runs `stage`.
    pub fn runs(&self, stage: Stage) -> bool {
        self.only.is_empty() || self.only.contains(&stage)
    }

    /// Whether the run renders the worst-frame thumbnails: it writes the
    /// report and renders videos.
    pub fn renders_thumbnails(&self, spec: &Spec) -> bool {
        self.runs(Stage::Report) && self.runs(Stage::Videos) && !spec.videos.is_empty()
    }
}

/// Where a run says what it did: a line per output or group of outputs,
/// and a bar per video while it renders.
pub trait Progress {
    /// A line of what the run did ("  wrote out/report.md").
    fn line(&mut self, line: &str);

    /// A bar for rendering a video's frames (hidden unless a caller shows it).
    fn video_bar(&mut self, name: &str, frames: usize) -> indicatif::ProgressBar {
        let _ = (name, frames);
        indicatif::ProgressBar::hidden()
    }

    /// A bar for a stage counted in cases, such as a keyframe study; the
    /// stage sets its length (hidden unless a caller shows it). It may be
    /// drawn while video bars are.
    fn stage_bar(&mut self, stage: &str) -> indicatif::ProgressBar {
        let _ = stage;
        indicatif::ProgressBar::hidden()
    }
}

/// A [`Progress`] that says nothing.
pub struct Quiet;

impl Progress for Quiet {
    fn line(&mut self, _line: &str) {}
}

/// What a run made, and the files each stage returned. For a stage that
/// did not run, the outputs an earlier run left ([`Made::Earlier`]) are
/// listed when the report stage ran (the report shows them).
#[derive(Default)]
pub struct RunOutcome {
    pub graphs: Vec<Output<GraphFiles>>,
    pub studies: Vec<StudyOutput>,
    /// The keyframe studies' figures.
    pub study_figures: Vec<Output<GraphFiles>>,
    pub videos: Vec<Output<VideoFiles>>,
    /// The adapter the videos were rendered with, when any was rendered.
    pub renderer: Option<String>,
    pub charts: Vec<Output<SummaryChart>>,
    pub thumbnails: Vec<Output<ThumbnailFiles>>,
    /// `report.html`, `report.md`, `summary.json`, when written.
    pub report: Vec<PathBuf>,
    /// Each stage's time, those of [`RunOptions::earlier_stages`] first.
    pub stages: Vec<StageTime>,
}

impl RunOutcome {
    /// Every file the outcome names, whichever way it was made.
    pub fn files(&self) -> Vec<PathBuf> {
        let graphs = self.graphs.iter().chain(&self.study_figures);
        let graphs = graphs.map(|graph| &graph.files);
        let charts = self.charts.iter().map(|chart| &chart.files.files);
        let mut files: Vec<PathBuf> = graphs
            .chain(charts)
            .flat_map(|files| files.paths().map(Path::to_path_buf))
            .collect();
        files.extend(self.videos.iter().flat_map(|video| video.files.paths()));
        files.extend(self.thumbnails.iter().map(|thumb| thumb.files.png.clone()));
        files.extend(self.report.iter().cloned());
        files
    }
}

/// Runs the chosen stages of `spec` into `options.out`, saying what it does
/// to `progress`.
pub fn run(spec: &Spec, options: &RunOptions, progress: &mut impl Progress) -> Result<RunOutcome> {
    // One run at a time writes into a folder (src/lock.rs).
    let lock = crate::lock::OutputLock::acquire(&options.out)?;
    let result = run_locked(spec, options, progress);
    lock.release(result.is_ok());
    result
}

fn run_locked(
    spec: &Spec,
    options: &RunOptions,
    progress: &mut impl Progress,
) -> Result<RunOutcome> {
    check_outputs(spec, options)?;
    let reuse = Reuse::load(&options.out, options.force);
    for note in reuse.notes() {
        progress.line(&format!("  {note}"));
    }
    let mut times = options.earlier_stages.clone();
    let cases = cases_for(spec, options);
    let interpolations = timed("interpolate", &mut times, || {
        Interpolations::for_cases(spec, &cases, &reuse)
    })?;
    let reused_keys = reuse.reused_count(OutputKind::AdaptiveKeys);
    if reused_keys > 0 {
        let cases = if reused_keys == 1 { "case" } else { "cases" };
        progress.line(&format!(
            "  reused the adaptive keys of {reused_keys} analysis {cases}"
        ));
    }
    let mut outcome = RunOutcome::default();
    let run = Stages {
        spec,
        options,
        reuse: &reuse,
        interpolations: &interpolations,
    };
    let (studies, figures) = run.front_with_studies(&mut outcome, &mut times, progress)?;
    outcome.studies = studies;
    for study in &outcome.studies {
        progress.line(&match study.reused {
            true => format!("  reused the results of keyframe study '{}'", study.name),
            false => format!(
                "  keyframe study '{}': {} key counts and {} bounds selected",
                study.name,
                study.result.points.len(),
                study.result.bounds.len()
            ),
        });
    }
    if options.runs(Stage::Graphs) {
        run.study_figures(&mut outcome, progress)?;
    }
    if let Some(figures) = figures {
        run.earlier_outputs(&mut outcome);
        run.report(&mut outcome, &mut times, progress, figures)?;
    }
    outcome.stages = times;
    Ok(outcome)
}

/// The cases to interpolate: those the chosen stages show (the report
/// measures all).
fn cases_for(spec: &Spec, options: &RunOptions) -> Vec<AnalysisCase> {
    if options.runs(Stage::Report) {
        return spec.analysis_cases();
    }
    let mut cases = Vec::new();
    if options.runs(Stage::Graphs) {
        cases.extend(spec.graph_cases());
    }
    if options.runs(Stage::Videos) {
        cases.extend(spec.video_cases());
    }
    cases
}

/// The report's figures, made in front of the keyframe studies.
struct Figures {
    errors: Vec<crate::analysis::ErrorFigures>,
}

/// What every stage of a run reads.
struct Stages<'a> {
    spec: &'a Spec,
    options: &'a RunOptions,
    reuse: &'a Reuse,
    interpolations: &'a Interpolations,
}

/// The verb of a line for an output made this way.
fn verb(made: Made) -> &'static str {
    match made {
        Made::Now => "wrote",
        Made::Reused => "reused",
        Made::Unchanged | Made::Earlier => "kept",
    }
}

impl Stages<'_> {
    /// Whether the run makes the keyframe studies: the graphs show their
    /// figures, the report their tables.
    fn runs_studies(&self) -> bool {
        let options = self.options;
        let shown = options.runs(Stage::Graphs) || options.runs(Stage::Report);
        shown && !self.spec.studies.is_empty()
    }

    /// The graphs, the videos and the report's figures in front, the
    /// keyframe studies in the background meanwhile
    /// ([`run_studies_beside`]); the studies' results and the report's
    /// figures (when the run writes the report) once all are done. A failure
    /// in front stops the studies at their next case, and it is the error
    /// returned.
    fn front_with_studies(
        &self,
        outcome: &mut RunOutcome,
        times: &mut Vec<StageTime>,
        progress: &mut impl Progress,
    ) -> Result<(Vec<StudyOutput>, Option<Figures>)> {
        let (spec, reuse) = (self.spec, self.reuse);
        let bars: Vec<_> = match self.runs_studies() {
            true => spec
                .studies
                .iter()
                .map(|study| progress.stage_bar(&format!("study {}", study.name)))
                .collect(),
            false => Vec::new(),
        };
        let stop = AtomicBool::new(false);
        let (studies, front) = std::thread::scope(|scope| {
            let background = self.runs_studies().then(|| {
                scope.spawn(|| {
                    let mut own = Vec::new();
                    let name = match self.runs_videos() {
                        true => "keyframe studies (beside the videos)",
                        false => "keyframe studies",
                    };
                    let studies = timed(name, &mut own, || {
                        run_studies_beside(spec, reuse, &bars, &stop)
                    });
                    (studies, own)
                })
            });
            let front = self.front(outcome, times, progress);
            if front.is_err() {
                stop.store(true, Ordering::Relaxed);
            }
            let studies = background.map(|handle| {
                handle
                    .join()
                    .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
            });
            (studies, front)
        });
        let figures = front?;
        let Some((studies, own)) = studies else {
            return Ok((Vec::new(), figures));
        };
        times.extend(own);
        Ok((studies?, figures))
    }

    /// The stages made in front of the studies: the graphs, the videos and
    /// the report's figures (when the run writes the report).
    fn front(
        &self,
        outcome: &mut RunOutcome,
        times: &mut Vec<StageTime>,
        progress: &mut impl Progress,
    ) -> Result<Option<Figures>> {
        if self.options.runs(Stage::Graphs) {
            self.graphs(outcome, times, progress)?;
        }
        if self.runs_videos() {
            self.videos(outcome, times, progress)?;
        }
        if !self.options.runs(Stage::Report) {
            return Ok(None);
        }
        self.report_figures(outcome, times, progress).map(Some)
    }

    /// Whether the run renders the videos.
    fn runs_videos(&self) -> bool {
        self.options.runs(Stage::Videos) && !self.spec.videos.is_empty()
    }

    /// The spec's graphs.
    fn graphs(
        &self,
        outcome: &mut RunOutcome,
        times: &mut Vec<StageTime>,
        progress: &mut impl Progress,
    ) -> Result<()> {
        let (spec, out, reuse) = (self.spec, self.options.out.as_path(), self.reuse);
        outcome.graphs = timed("graphs", times, || {
            make_graphs(spec, self.interpolations, out, reuse)
        })?;
        say_graphs(&outcome.graphs, progress);
        Ok(())
    }

    /// The keyframe studies' figures.
    fn study_figures(&self, outcome: &mut RunOutcome, progress: &mut impl Progress) -> Result<()> {
        let (spec, out, reuse) = (self.spec, self.options.out.as_path(), self.reuse);
        outcome.study_figures = write_studies(spec, &outcome.studies, out, reuse)?;
        say_graphs(&outcome.study_figures, progress);
        Ok(())
    }

    /// The videos, with a bar each while they render.
    fn videos(
        &self,
        outcome: &mut RunOutcome,
        times: &mut Vec<StageTime>,
        progress: &mut impl Progress,
    ) -> Result<()> {
        let (spec, out, reuse) = (self.spec, self.options.out.as_path(), self.reuse);
        let stride = self.options.preview_stride;
        let rendered = timed("videos", times, || {
            make_videos(spec, self.interpolations, out, stride, progress, reuse)
        })?;
        outcome.renderer = rendered.adapter;
        for video in &rendered.videos {
            progress.line(&videos::video_line(&video.files));
        }
        outcome.videos = rendered.videos;
        Ok(())
    }

    /// The outputs of the stages that did not run, as an earlier run left
    /// them: the report shows them.
    fn earlier_outputs(&self, outcome: &mut RunOutcome) {
        let (spec, out, reuse) = (self.spec, self.options.out.as_path(), self.reuse);
        if !self.options.runs(Stage::Graphs) {
            outcome.graphs = graphs::earlier_graphs(spec, out, reuse);
            outcome.study_figures = studies::earlier_figures(spec, out, reuse);
        }
        if !self.options.runs(Stage::Videos) {
            outcome.videos = videos::earlier_videos(spec, out, reuse);
        }
    }

    /// The report's figures: the error figures, the summary charts, the
    /// thumbnails and the strips (none needs the keyframe studies).
    fn report_figures(
        &self,
        outcome: &mut RunOutcome,
        times: &mut Vec<StageTime>,
        progress: &mut impl Progress,
    ) -> Result<Figures> {
        let (spec, out) = (self.spec, self.options.out.as_path());
        let errors = timed("error figures", times, || {
            Ok(analyse(spec, self.interpolations))
        })?;
        let headlines = headlines(spec, &errors);
        let force = self.options.force;
        outcome.charts = timed("summary charts", times, || {
            make_summary_charts(spec, &errors, &headlines, out, force)
        })?;
        for chart in &outcome.charts {
            let png = chart.files.files.png.display();
            match chart.made {
                Made::Unchanged => {
                    progress.line(&format!("  kept {png} (and .svg, .csv): unchanged"))
                }
                _ => progress.line(&format!("  wrote {png} (and .svg, .csv)")),
            }
        }
        outcome.thumbnails = self.thumbnails(&errors, &headlines, times, progress)?;
        Ok(Figures { errors })
    }

    /// The timings and the written report, from the report's `figures`.
    /// The timings are taken once nothing else runs (the studies are done),
    /// so that no other work disturbs them.
    fn report(
        &self,
        outcome: &mut RunOutcome,
        times: &mut Vec<StageTime>,
        progress: &mut impl Progress,
        Figures { errors }: Figures,
    ) -> Result<()> {
        let (spec, out) = (self.spec, self.options.out.as_path());
        let timings = timed("timing", times, || time_schemes(spec))?;
        // The report lists the stages before it (its own time is printed below).
        let stages = times.clone();
        let report = Report::build(
            spec,
            RunResults {
                out,
                graphs: &outcome.graphs,
                study_figures: &outcome.study_figures,
                videos: &outcome.videos,
                charts: &outcome.charts,
                thumbnails: &outcome.thumbnails,
                renderer: outcome.renderer.clone(),
                errors,
                timings,
                studies: &outcome.studies,
                stages: &stages,
                asf_dof_costs: &asf_dof_costs(spec, self.interpolations),
            },
        );
        outcome.report = timed("report", times, || report.write(out))?;
        for path in &outcome.report {
            progress.line(&format!("  wrote {}", path.display()));
        }
        Ok(())
    }

    /// Each candidate's worst frame: rendered when the run renders videos,
    /// else an earlier run's; with them, each video's strip of close-ups.
    fn thumbnails(
        &self,
        errors: &[crate::analysis::ErrorFigures],
        headlines: &[crate::headline::Headline],
        times: &mut Vec<StageTime>,
        progress: &mut impl Progress,
    ) -> Result<Vec<Output<ThumbnailFiles>>> {
        let (spec, out, reuse) = (self.spec, self.options.out.as_path(), self.reuse);
        if !self.options.renders_thumbnails(spec) {
            return Ok(thumbnails::earlier_thumbnails(
                spec, errors, headlines, out, reuse,
            ));
        }
        let thumbnails = timed("thumbnails", times, || {
            make_thumbnails(spec, self.interpolations, errors, headlines, out, reuse)
        })?;
        let made = thumbnails
            .iter()
            .filter(|thumbnail| thumbnail.made == Made::Now)
            .count();
        let extra_stride = self.options.preview_stride;
        let strips = timed("strips", times, || {
            make_strips(spec, self.interpolations, errors, out, extra_stride, reuse)
        })?;
        if strips > 0 {
            let folder = strip_folder(out, "");
            progress.line(&format!(
                "  wrote {} ({strips} strips of close-ups)",
                folder.display()
            ));
        }
        let folder = thumbnail_folder(out, "");
        if let Some(line) = thumbnails_line(&folder, made, thumbnails.len() - made) {
            progress.line(&format!("  {line}"));
        }
        Ok(thumbnails)
    }
}

/// A line per graph written or kept.
fn say_graphs(graphs: &[Output<GraphFiles>], progress: &mut impl Progress) {
    for graph in graphs {
        progress.line(&format!(
            "  {} {} (and .svg, .csv)",
            verb(graph.made),
            graph.files.png.display()
        ));
    }
}

/// What the thumbnail stage did, in words (nothing when it made nothing).
fn thumbnails_line(folder: &Path, made: usize, kept: usize) -> Option<String> {
    let frames = |count: usize| match count {
        1 => "1 worst frame".to_string(),
        _ => format!("{count} worst frames"),
    };
    match (made, kept) {
        (0, 0) => None,
        (_, 0) => Some(format!("wrote {} ({})", folder.display(), frames(made))),
        _ => Some(format!(
            "{}: {} rendered, {kept} reused",
            folder.display(),
            frames(made)
        )),
    }
}

#[cfg(test)]
mod thumbnail_line_tests {
    use super::*;

    #[test]
    fn the_thumbnail_line_counts_in_words() {
        let folder = Path::new("out/thumbnails");
        assert_eq!(
            thumbnails_line(folder, 1, 0).as_deref(),
            Some("wrote out/thumbnails (1 worst frame)")
        );
        assert_eq!(
            thumbnails_line(folder, 5, 0).as_deref(),
            Some("wrote out/thumbnails (5 worst frames)")
        );
        assert_eq!(
            thumbnails_line(folder, 1, 4).as_deref(),
            Some("out/thumbnails: 1 worst frame rendered, 4 reused")
        );
        assert_eq!(thumbnails_line(folder, 0, 0), None);
    }
}
