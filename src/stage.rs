//! The stages of a `report` run and what each returns: the [`Stage`]s
//! `--only` picks, how an output came to be in the output folder
//! ([`Made`]), the files each kind of output is ([`GraphFiles`],
//! [`VideoFiles`], [`ThumbnailFiles`]), a keyframe study's results
//! ([`StudyOutput`]) and each stage's time ([`StageTime`]).
//! [`crate::pipeline`] makes them; [`crate::report`] is built from them
//! (it never looks at the disk).

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Context, Result};

use crate::adaptive::StudyResult;
use crate::layout::{GRAPH_EXTENSIONS, graphs_folder};
use crate::video::VideoOutput;

/// A stage of the report run that `--only` can pick.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Stage {
    /// The spec's joint-angle graphs: `out/graphs/<name>.{png,svg,csv}`.
    Graphs,
    /// The spec's overlay videos: `out/videos/<name>/frame-00000.png` …, `out/videos/<name>.mp4`.
    Videos,
    /// Error figures, timings and the written report: out/report.html, out/report.md, out/summary.json.
    Report,
}

/// How an output came to be in the output folder.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Made {
    /// Written in this run.
    Now,
    /// An earlier run's, reused as it is (inputs, settings and tool
    /// unchanged; see [`crate::reuse`]).
    Reused,
    /// Made in this run with the bytes its files already held: left as
    /// they are (the summary charts).
    Unchanged,
    /// An earlier run's, left in place: its stage did not run now.
    Earlier,
}

/// An output of a stage: how it was made, and its files.
#[derive(Clone, Debug)]
pub struct Output<F> {
    pub made: Made,
    pub files: F,
}

/// A graph's files: `<out>/graphs/<name>.{png,svg,csv}` (also a keyframe
/// study's figure and a summary chart).
#[derive(Clone, Debug, PartialEq)]
pub struct GraphFiles {
    pub name: String,
    pub png: PathBuf,
    pub svg: PathBuf,
    pub csv: PathBuf,
}

impl GraphFiles {
    /// The files of the graph `name` under `out`.
    pub fn of(out: &Path, name: &str) -> GraphFiles {
        GraphFiles::in_folder(&graphs_folder(out), name)
    }

    /// The files `<folder>/<name>.{png,svg,csv}`.
    pub fn in_folder(folder: &Path, name: &str) -> GraphFiles {
        let [png, svg, csv] =
            GRAPH_EXTENSIONS.map(|extension| folder.join(format!("{name}.{extension}")));
        GraphFiles {
            name: name.to_string(),
            png,
            svg,
            csv,
        }
    }

    /// The PNG, SVG and CSV paths.
    pub fn paths(&self) -> [&Path; 3] {
        [&self.png, &self.svg, &self.csv]
    }
}

/// A video's files: its frame folder with the frames in it, and the MP4,
/// its exports beside it where the spec asks for them.
#[derive(Clone, Debug)]
pub struct VideoFiles {
    pub name: String,
    pub folder: PathBuf,
    /// The motion frames whose PNGs the folder holds, increasing.
    pub frames: Vec<usize>,
    pub mp4: Option<PathBuf>,
    /// The motion written in each format the spec's `exports` lists, in
    /// its order: the format's name (`bvh`, `amc`, `glb`, `gltf`) and file.
    pub exports: Vec<(&'static str, PathBuf)>,
    /// Measurements of the rendering, when rendered in this run.
    pub rendered: Option<VideoOutput>,
}

impl VideoFiles {
    /// Every file: the frame PNGs, then the MP4 and the exports.
    pub fn paths(&self) -> Vec<PathBuf> {
        let frames = self
            .frames
            .iter()
            .map(|&frame| crate::layout::frame_path(&self.folder, frame));
        frames
            .chain(self.mp4.clone())
            .chain(self.exports.iter().map(|(_, path)| path.clone()))
            .collect()
    }
}

/// What a summary chart shows.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ChartKind {
    /// Joint-position error against N, per scheme.
    ErrorGrowth,
    /// Joint-angle error of the worst bones, per scheme, at a headline N.
    BoneErrors,
}

/// A summary chart of the report: what it shows, of which motion (at which
/// N, for a per-bone chart), and its files.
#[derive(Clone, Debug)]
pub struct SummaryChart {
    pub kind: ChartKind,
    pub motion: String,
    pub n: Option<usize>,
    pub files: GraphFiles,
}

/// A candidate's worst-frame thumbnail: its folder's name (see
/// [`crate::layout::thumbnail_name`]) and its one PNG.
#[derive(Clone, Debug)]
pub struct ThumbnailFiles {
    pub name: String,
    pub frame: usize,
    pub png: PathBuf,
}

/// A keyframe study of the spec with its results.
pub struct StudyOutput {
    pub name: String,
    /// Index into [`crate::spec::Spec::motions`].
    pub motion: usize,
    pub result: StudyResult,
    /// Whether the results are an earlier run's, reused.
    pub reused: bool,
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
