//! The report spec (`report.toml`): a typed, self-documenting description of
//! the motions and the graphs to make. Reading it checks everything against
//! the data (joints exist, axes are dofs of the joint, frame ranges fit the
//! motion, N makes sense), with errors that give the spec's line and column.
//!
//! ```toml
//! data = "data"                     # data folder, relative to this file
//!
//! [[motion]]
//! name = "dance"
//! skeleton = "131-dance.asf.gz"
//! motion = "131_04-dance.amc.gz"
//!
//! [[graph]]
//! name = "graph1"                   # out/graphs/graph1.{png,svg,csv}
//! motion = "dance"
//! joint = "lfemur"
//! axis = "x"
//! frames = [600, 800]               # inclusive, 0-based
//! n = 20                            # frames dropped between keyframes
//! schemes = ["linear-euler", "bezier-euler"]
//! ```
//!
//! Wherever `n` goes, `keys = K` or `max_error = CM` may go instead: adaptive
//! keys ([`Schedule`]), chosen for each scheme when the pipeline runs.
//!
//! The module's files, in the order a spec is read:
//! - `raw.rs`: the file as written (serde tables);
//! - `motions.rs`: the `[[motion]]` tables, their files read;
//! - `fields.rs`: the checks of single fields every table shares;
//! - `tables.rs`: the graph, video, analysis and study tables checked;
//! - `error.rs`: [`SpecError`], with the spec's line and column;
//! - this file: the checked spec ([`Spec`] and its parts) and [`Spec::load`].

mod error;
mod fields;
mod motions;
mod raw;
mod tables;

pub use error::SpecError;
pub use tables::STUDY_BOUNDS_CM;

use error::*;
use fields::*;
use motions::*;
use raw::*;
use tables::*;

use std::fmt;
use std::ops::RangeInclusive;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::Spanned;

use crate::adaptive::Budget;
use crate::candidate::{Candidate, FileCandidate};
use crate::formats::{
    DofLayout, FormatError, MotionFormat, SkeletonFile, read_amc, read_asf, read_motion_for,
    read_skeleton_file,
};
use crate::interpolation::{Keyframes, Scheme};
use crate::motion::Motion;
use crate::output::{check_output_name, register_input};
use crate::rotation::Axis;
use crate::schedule::Schedule;
use crate::skeleton::{Dof, LengthUnit, ROOT, Skeleton};

/// A motion of the spec, read and checked.
#[derive(Debug)]
pub struct SpecMotion {
    pub name: String,
    /// The ASF file, or the BVH file.
    pub skeleton_path: PathBuf,
    /// The AMC file, or the BVH file.
    pub motion_path: PathBuf,
    pub skeleton: Skeleton,
    pub motion: Motion,
    /// The BVH file's length unit (cm for ASF/AMC, which ignore it).
    pub unit: LengthUnit,
}

/// A graph of the spec, checked against its motion.
#[derive(Debug, Clone, PartialEq)]
pub struct GraphSpec {
    pub name: String,
    /// Index into [`Spec::motions`].
    pub motion: usize,
    /// Bone index in the motion's skeleton.
    pub joint: usize,
    pub axis: Axis,
    pub frames: RangeInclusive<usize>,
    /// Which frames are keys (each scheme's own, when adaptive).
    pub schedule: Schedule,
    pub schemes: Vec<Candidate>,
    pub title: Option<String>,
}

/// A scheme on a keyframe schedule: what a video overlays.
#[derive(Debug, Clone, PartialEq)]
pub struct SchemeSchedule {
    pub scheme: Candidate,
    pub schedule: Schedule,
}

/// A video of the spec, checked against its motion.
#[derive(Debug, Clone, PartialEq)]
pub struct VideoSpec {
    pub name: String,
    /// Index into [`Spec::motions`].
    pub motion: usize,
    /// The scheme drawn green, on its schedule.
    pub scheme: Option<SchemeSchedule>,
    pub frames: RangeInclusive<usize>,
    pub stride: usize,
    pub mp4: bool,
    /// The formats its motion is also written in beside its MP4 (an AMC
    /// with the channels `dofs` asks for), in the order listed.
    pub exports: Vec<crate::formats::MotionFormat>,
    /// The course camera or a follow camera.
    pub camera: crate::camera::CameraMode,
}

impl VideoSpec {
    /// The motion frames the video shows.
    pub fn frame_list(&self) -> Vec<usize> {
        self.frames.clone().step_by(self.stride).collect()
    }

    /// The case of the video's overlay.
    pub fn case(&self, overlay: &SchemeSchedule) -> AnalysisCase {
        AnalysisCase {
            motion: self.motion,
            scheme: overlay.scheme.clone(),
            schedule: overlay.schedule,
        }
    }
}

/// One motion × scheme (or file) × schedule whose error the report measures.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct AnalysisCase {
    /// Index into [`Spec::motions`].
    pub motion: usize,
    pub scheme: Candidate,
    pub schedule: Schedule,
}

/// A `{ file, label }` candidate of the spec, read on its motion's skeleton.
#[derive(Debug)]
pub struct CandidateMotion {
    /// Index into [`Spec::motions`].
    pub motion: usize,
    pub candidate: FileCandidate,
    pub path: PathBuf,
    pub result: Motion,
}

/// A keyframe study of the spec, checked against its motion.
#[derive(Debug, Clone, PartialEq)]
pub struct StudySpec {
    pub name: String,
    /// Index into [`Spec::motions`].
    pub motion: usize,
    pub schemes: Vec<Scheme>,
    /// Key counts, increasing, each from 2 to the motion's frame count.
    pub key_counts: Vec<usize>,
    /// Error bounds in cm, each positive.
    pub bounds_cm: Vec<f64>,
}

/// A checked spec with its motions loaded.
#[derive(Debug)]
pub struct Spec {
    pub path: PathBuf,
    pub data_dir: PathBuf,
    pub motions: Vec<SpecMotion>,
    pub graphs: Vec<GraphSpec>,
    pub videos: Vec<VideoSpec>,
    /// The `[[analysis]]` tables' cases, in order, without repeats.
    pub analyses: Vec<AnalysisCase>,
    /// The `[[keyframe_study]]` tables.
    pub studies: Vec<StudySpec>,
    /// The `{ file, label }` candidates, each read once per motion.
    pub files: Vec<CandidateMotion>,
}

impl Spec {
    /// A file candidate's motion.
    ///
    /// # Panics
    /// If the candidate is not one of this spec's, on this motion.
    pub fn file_result(&self, motion: usize, candidate: &FileCandidate) -> &Motion {
        &self
            .files
            .iter()
            .find(|file| file.motion == motion && file.candidate == *candidate)
            .expect("a file candidate of this spec")
            .result
    }

    /// The motion × scheme × schedule of every graph curve.
    pub fn graph_cases(&self) -> Vec<AnalysisCase> {
        let cases = self.graphs.iter().flat_map(|graph| {
            graph.schemes.iter().map(move |scheme| AnalysisCase {
                motion: graph.motion,
                scheme: scheme.clone(),
                schedule: graph.schedule,
            })
        });
        without_repeats(cases)
    }

    /// The motion × scheme × schedule of every video with a scheme.
    pub fn video_cases(&self) -> Vec<AnalysisCase> {
        let cases = self
            .videos
            .iter()
            .filter_map(|video| video.scheme.as_ref().map(|overlay| video.case(overlay)));
        without_repeats(cases)
    }

    /// Every motion × scheme × schedule the report measures: the graphs' and the
    /// videos' first, then the analysis tables', without repeats.
    pub fn analysis_cases(&self) -> Vec<AnalysisCase> {
        let cases = self
            .graph_cases()
            .into_iter()
            .chain(self.video_cases())
            .chain(self.analyses.iter().cloned());
        without_repeats(cases)
    }
}

fn without_repeats(cases: impl IntoIterator<Item = AnalysisCase>) -> Vec<AnalysisCase> {
    let mut unique: Vec<AnalysisCase> = Vec::new();
    for case in cases {
        if !unique.contains(&case) {
            unique.push(case);
        }
    }
    unique
}

impl Spec {
    /// Reads and checks a spec; `data_override` replaces its `data` folder.
    pub fn load(path: &Path, data_override: Option<&Path>) -> Result<Spec, SpecError> {
        let bytes = std::fs::read(path).map_err(|source| SpecError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        register_input(path);
        let text = String::from_utf8(bytes).map_err(|error| {
            let valid = &error.as_bytes()[..error.utf8_error().valid_up_to()];
            let text = std::str::from_utf8(valid).expect("valid up to here");
            let (line, column) = line_and_column(text, text.len());
            SpecError::At {
                path: path.to_path_buf(),
                line,
                column,
                message: "the spec is not text (invalid UTF-8 byte)".to_string(),
            }
        })?;
        Spec::parse(path, &text, data_override)
    }

    /// Checks spec text; `path` locates the data folder and names errors.
    pub fn parse(path: &Path, text: &str, data_override: Option<&Path>) -> Result<Spec, SpecError> {
        let locator = Locator { path, text };
        let file: SpecFile = toml::from_str(text).map_err(|error| {
            let offset = error.span().map_or(0, |span| span.start);
            locator.at_offset(offset, error.message().trim_end())
        })?;
        let spec_dir = path.parent().unwrap_or(Path::new(""));
        let data_dir = match data_override {
            Some(dir) => dir.to_path_buf(),
            None => spec_dir.join(&file.data),
        };
        let motions = read_motions(&locator, &file.motions, &data_dir)?;
        let mut files = FileCandidates {
            data_dir: &data_dir,
            read: Vec::new(),
        };
        let graphs = check_graphs(&locator, &file.graphs, &motions, &mut files)?;
        let videos = check_videos(&locator, &file.videos, &motions, &mut files)?;
        let analyses = check_analyses(&locator, &file.analyses, &motions, &mut files)?;
        let files = files.read;
        let studies = check_studies(&locator, &file.studies, &motions, &graphs)?;
        Ok(Spec {
            path: path.to_path_buf(),
            data_dir,
            motions,
            graphs,
            videos,
            analyses,
            studies,
            files,
        })
    }
}
