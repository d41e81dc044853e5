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

/// The file as written, before it is checked against the data.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct SpecFile {
    /// The data folder, relative to the spec file's folder (default `data`);
    /// `--data` overrides it.
    #[serde(default = "default_data")]
    data: String,
    /// The motions graphs refer to, by name.
    #[serde(default, rename = "motion")]
    motions: Vec<Spanned<MotionEntry>>,
    /// The graphs to draw, in order.
    #[serde(default, rename = "graph")]
    graphs: Vec<Spanned<GraphEntry>>,
    /// The overlay videos to render, in order.
    #[serde(default, rename = "video")]
    videos: Vec<Spanned<VideoEntry>>,
    /// Extra error analyses for the report (beyond what graphs and videos use).
    #[serde(default, rename = "analysis")]
    analyses: Vec<Spanned<AnalysisEntry>>,
    /// Keyframe studies: error against key count, uniform and adaptive.
    #[serde(default, rename = "keyframe_study")]
    studies: Vec<Spanned<StudyEntry>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct StudyEntry {
    /// Output file stem: `out/graphs/<name>.{png,svg,csv}`.
    name: Spanned<String>,
    /// A `[[motion]]` name.
    motion: Spanned<String>,
    /// The schemes (default: every scheme).
    #[serde(default)]
    schemes: Option<Spanned<Vec<Spanned<String>>>>,
    /// Key counts to compare uniform and adaptive keys at.
    keys: Spanned<Vec<Spanned<usize>>>,
    /// Error bounds (cm) for the table of keys needed (default 1, 2, 5).
    #[serde(default)]
    bounds: Option<Spanned<Vec<Spanned<Number>>>>,
}

/// A number written as an integer or a float (`2` or `2.5`).
#[derive(Debug, Clone, Copy)]
struct Number(f64);

impl<'de> Deserialize<'de> for Number {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = Number;
            fn expecting(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
                formatter.write_str("a number")
            }
            fn visit_i64<E>(self, value: i64) -> Result<Number, E> {
                Ok(Number(value as f64))
            }
            fn visit_u64<E>(self, value: u64) -> Result<Number, E> {
                Ok(Number(value as f64))
            }
            fn visit_f64<E>(self, value: f64) -> Result<Number, E> {
                Ok(Number(value))
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct AnalysisEntry {
    /// A `[[motion]]` name.
    motion: Spanned<String>,
    /// The values of N to analyse (uniform keys).
    #[serde(default)]
    n: Option<Spanned<Vec<Spanned<usize>>>>,
    /// Key counts to analyse (adaptive keys).
    #[serde(default)]
    keys: Option<Spanned<Vec<Spanned<usize>>>>,
    /// Error bounds in cm to analyse (the fewest adaptive keys within each).
    #[serde(default, rename = "max_error")]
    max_error: Option<Spanned<Vec<Spanned<Number>>>>,
    /// The schemes (default: every scheme).
    #[serde(default)]
    schemes: Option<Spanned<Vec<Spanned<toml::Value>>>>,
}

fn default_data() -> String {
    "data".to_string()
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct MotionEntry {
    /// How graphs (and later videos) refer to this motion.
    name: Spanned<String>,
    /// The ASF file, relative to the data folder.
    skeleton: Option<Spanned<String>>,
    /// The AMC file, relative to the data folder.
    motion: Option<Spanned<String>>,
    /// A BVH file (skeleton and motion in one), instead of the two.
    file: Option<Spanned<String>>,
    /// The BVH file's length unit: "m", "cm" (the default), "mm" or "in".
    unit: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct GraphEntry {
    /// Output file stem: `out/graphs/<name>.{png,svg,csv}`.
    name: Spanned<String>,
    /// A `[[motion]]` name.
    motion: Spanned<String>,
    /// A bone of the motion's skeleton (`root` included).
    joint: Spanned<String>,
    /// `x`, `y` or `z`: the rotation axis, which must be a dof of the joint.
    axis: Spanned<Axis>,
    /// Inclusive 0-based frame range `[first, last]`.
    frames: Spanned<Vec<usize>>,
    /// N, the frames dropped between keyframes (or `keys`, or `max_error`).
    #[serde(default)]
    n: Option<Spanned<usize>>,
    /// Adaptive keys: this many, chosen for each scheme from the error.
    #[serde(default)]
    keys: Option<Spanned<usize>>,
    /// Adaptive keys: the fewest that keep every joint within this many cm.
    #[serde(default, rename = "max_error")]
    max_error: Option<Spanned<Number>>,
    /// The schemes to compare with the input (the input is always drawn);
    /// `{ file = "…", label = "…" }` for a motion file instead of a scheme.
    schemes: Spanned<Vec<Spanned<toml::Value>>>,
    /// A title to use instead of the generated one.
    #[serde(default)]
    title: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct VideoEntry {
    /// Output names: `out/videos/<name>/frame-00000.png` … and `out/videos/<name>.mp4`.
    name: Spanned<String>,
    /// A `[[motion]]` name: the input, drawn red.
    motion: Spanned<String>,
    /// The scheme whose result is drawn green over the input; without it
    /// the input is rendered alone.
    #[serde(default)]
    scheme: Option<Spanned<toml::Value>>,
    /// N for the scheme (with `scheme`: one of `n`, `keys`, `max_error`).
    #[serde(default)]
    n: Option<Spanned<usize>>,
    /// Adaptive keys for the scheme: this many.
    #[serde(default)]
    keys: Option<Spanned<usize>>,
    /// Adaptive keys for the scheme: the fewest within this many cm.
    #[serde(default, rename = "max_error")]
    max_error: Option<Spanned<Number>>,
    /// Inclusive 0-based frame range (default: the whole motion).
    #[serde(default)]
    frames: Option<Spanned<Vec<usize>>>,
    /// Render every `stride`-th frame of the range (default 1: all).
    #[serde(default)]
    stride: Option<Spanned<usize>>,
    /// Whether to write `out/videos/<name>.mp4` (default true).
    #[serde(default)]
    mp4: Option<bool>,
    /// The formats the video's motion (the green one, or the input without
    /// a scheme) is written in beside its MP4, every frame:
    /// `out/videos/<name>.<format>` for each of `"bvh"`, `"amc"`, `"glb"`,
    /// `"gltf"` listed (default none).
    #[serde(default)]
    exports: Option<Spanned<Vec<Spanned<String>>>>,
    /// The older spelling of `exports = ["bvh"]`.
    #[serde(default)]
    bvh: Option<bool>,
    /// The older spelling of `exports = ["amc"]`.
    #[serde(default)]
    amc: Option<bool>,
    /// The AMC's channels: `"3"` (the course's 3-dof files, the default) or
    /// `"asf"` (each bone's own ASF dofs, standard AMC).
    #[serde(default)]
    dofs: Option<Spanned<String>>,
    /// `"course"` (the course player's fixed camera, the default) or
    /// `"follow"` (its angles, tracking the root).
    #[serde(default)]
    camera: Option<Spanned<String>>,
}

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

/// A spec that cannot be used, with where in it (or in its data) the problem is.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A problem at a place in the spec.
    #[error("{}:{line}:{column}: {message}", path.display())]
    At {
        path: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },
    /// A data file the spec names is wrong.
    #[error("{}:{line}:{column}: in the file this names: {source}", path.display())]
    Data {
        path: PathBuf,
        line: usize,
        column: usize,
        #[source]
        source: FormatError,
    },
}

/// Line and column (1-based) of a byte offset in a text.
fn line_and_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before
        .rsplit('\n')
        .next()
        .map_or(0, |last| last.chars().count())
        + 1;
    (line, column)
}

struct Locator<'a> {
    path: &'a Path,
    text: &'a str,
}

impl Locator<'_> {
    fn at<T>(&self, spanned: &Spanned<T>, message: impl fmt::Display) -> SpecError {
        self.at_offset(spanned.span().start, message)
    }

    fn at_offset(&self, offset: usize, message: impl fmt::Display) -> SpecError {
        let (line, column) = line_and_column(self.text, offset);
        SpecError::At {
            path: self.path.to_path_buf(),
            line,
            column,
            message: message.to_string(),
        }
    }
}

/// A new `what` name: valid for the files `<name><suffix>` it names (see
/// [`check_output_name`]) and not among `taken`, whose files it would
/// overwrite (names that differ only in case are the same file on a
/// case-insensitive file system).
fn check_new_name<'n>(
    locator: &Locator<'_>,
    name: &Spanned<String>,
    what: &str,
    suffix: &str,
    mut taken: impl Iterator<Item = &'n str>,
) -> Result<(), SpecError> {
    let text = name.get_ref();
    check_output_name(text, suffix)
        .map_err(|problem| locator.at(name, format_args!("{what} name {problem}")))?;
    match taken.find(|existing| existing.eq_ignore_ascii_case(text)) {
        Some(existing) if existing == text => {
            Err(locator.at(name, format_args!("{what} '{text}' is declared twice")))
        }
        Some(existing) => Err(locator.at(
            name,
            format_args!(
                "{what} '{text}' differs from {what} '{existing}' only in case: on a case-insensitive file system their files are the same"
            ),
        )),
        None => Ok(()),
    }
}

/// A video whose folder name is another video's MP4 name (`v` and `v.mp4`).
fn check_mp4_clash(
    locator: &Locator<'_>,
    name: &Spanned<String>,
    videos: &[VideoSpec],
) -> Result<(), SpecError> {
    let text = name.get_ref();
    let same = |a: &str, b: &str| a.eq_ignore_ascii_case(b);
    for video in videos {
        let (theirs, ours) = (format!("{}.mp4", video.name), format!("{text}.mp4"));
        if same(&theirs, text) || same(&ours, &video.name) {
            return Err(locator.at(
                name,
                format_args!(
                    "video '{text}' and video '{}' collide: videos/{} is both a frame folder and an MP4",
                    video.name,
                    if same(&theirs, text) { theirs.as_str() } else { ours.as_str() }
                ),
            ));
        }
    }
    Ok(())
}

/// A title is drawn into PNG and SVG: no control characters (XML forbids them).
fn check_title(locator: &Locator<'_>, title: &Spanned<String>) -> Result<String, SpecError> {
    match title.get_ref().chars().find(|c| c.is_control()) {
        Some(c) => Err(locator.at(
            title,
            format_args!(
                "the title holds the control character {}; a title is plain text",
                c.escape_default()
            ),
        )),
        None => Ok(title.get_ref().clone()),
    }
}

fn names_of<T>(items: &[T], name: impl Fn(&T) -> &str) -> String {
    items.iter().map(name).collect::<Vec<_>>().join(", ")
}

fn find_motion(
    locator: &Locator<'_>,
    motions: &[SpecMotion],
    name: &Spanned<String>,
) -> Result<usize, SpecError> {
    motions
        .iter()
        .position(|motion| motion.name == *name.get_ref())
        .ok_or_else(|| {
            let known = if motions.is_empty() {
                "none is declared: add a [[motion]] table".to_string()
            } else {
                format!("declared: {}", names_of(motions, |motion| &motion.name))
            };
            locator.at(
                name,
                format_args!("unknown motion '{}' ({known})", name.get_ref()),
            )
        })
}

fn check_frames(
    locator: &Locator<'_>,
    frames: &Spanned<Vec<usize>>,
    motion: &SpecMotion,
) -> Result<RangeInclusive<usize>, SpecError> {
    let &[first, last] = frames.get_ref().as_slice() else {
        return Err(locator.at(
            frames,
            format_args!(
                "frames must be two numbers [first, last], found {} number(s)",
                frames.get_ref().len()
            ),
        ));
    };
    let frame_count = motion.motion.frame_count();
    if first > last {
        return Err(locator.at(
            frames,
            format_args!("frame range [{first}, {last}] runs backwards"),
        ));
    }
    if last >= frame_count {
        return Err(locator.at(
            frames,
            format_args!(
                "frame range [{first}, {last}] is outside motion '{}' (frames 0 to {}, 0-based)",
                motion.name,
                frame_count - 1
            ),
        ));
    }
    Ok(first..=last)
}

/// N, checked to leave something to interpolate.
fn check_dropped(
    locator: &Locator<'_>,
    n: &Spanned<usize>,
    frame_count: usize,
) -> Result<Schedule, SpecError> {
    let dropped = *n.get_ref();
    let too_large = || {
        locator.at(
            n,
            format_args!(
                "n = {dropped} leaves only keyframe 0 in {frame_count} frames, so nothing is interpolated (n must be below {})",
                frame_count.saturating_sub(1)
            ),
        )
    };
    if dropped >= frame_count.saturating_sub(1) {
        return Err(too_large());
    }
    Keyframes::uniform(frame_count, dropped).map_err(|_| too_large())?;
    Ok(Schedule::Uniform(dropped))
}

/// An adaptive key count: both ends, and a frame left to interpolate.
fn check_key_count(
    locator: &Locator<'_>,
    keys: &Spanned<usize>,
    frame_count: usize,
) -> Result<Schedule, SpecError> {
    let count = *keys.get_ref();
    if count < 2 || count >= frame_count {
        return Err(locator.at(
            keys,
            format_args!(
                "keys = {count}: adaptive keys need at least 2 (the first and the last frame) and fewer than the motion's {frame_count} frames, so that something is interpolated"
            ),
        ));
    }
    Ok(Schedule::Adaptive(Budget::Keys(count)))
}

/// An error bound for adaptive keys: a positive number of centimetres.
fn check_max_error(locator: &Locator<'_>, bound: &Spanned<Number>) -> Result<Schedule, SpecError> {
    let Number(cm) = *bound.get_ref();
    if !(cm.is_finite() && cm > 0.0) {
        return Err(locator.at(
            bound,
            format_args!("max_error must be a positive number of centimetres, found {cm}"),
        ));
    }
    Ok(Schedule::Adaptive(Budget::MaxErrorCm(cm)))
}

/// The three ways a graph or a video gives its keys.
struct ScheduleFields<'e> {
    n: &'e Option<Spanned<usize>>,
    keys: &'e Option<Spanned<usize>>,
    max_error: &'e Option<Spanned<Number>>,
}

/// What [`ScheduleFields`] asks for, in words, for messages.
const SCHEDULE_FIELDS: &str = "n (frames dropped between keyframes), keys (adaptive keys) or max_error (adaptive keys within that many cm)";

impl ScheduleFields<'_> {
    /// Where the first field given is, if any.
    fn first_span(&self) -> Option<std::ops::Range<usize>> {
        let spans = [
            self.n.as_ref().map(Spanned::span),
            self.keys.as_ref().map(Spanned::span),
            self.max_error.as_ref().map(Spanned::span),
        ];
        spans.into_iter().flatten().min_by_key(|span| span.start)
    }

    /// The schedule given, checked (`None` when no field is given); two
    /// fields given is an error at the second.
    fn check(
        &self,
        locator: &Locator<'_>,
        frame_count: usize,
    ) -> Result<Option<Schedule>, SpecError> {
        let mut given = Vec::new();
        if let Some(n) = self.n {
            given.push((n.span(), check_dropped(locator, n, frame_count)?));
        }
        if let Some(keys) = self.keys {
            given.push((keys.span(), check_key_count(locator, keys, frame_count)?));
        }
        if let Some(bound) = self.max_error {
            given.push((bound.span(), check_max_error(locator, bound)?));
        }
        given.sort_by_key(|(span, _)| span.start);
        match given.as_slice() {
            [] => Ok(None),
            [(_, schedule)] => Ok(Some(*schedule)),
            [_, (second, _), ..] => Err(locator.at_offset(
                second.start,
                "give one of n, keys and max_error, not several",
            )),
        }
    }
}

/// A scheme name, parsed by the registry. (Scheme names stay strings until
/// here, rather than being deserialized by serde, so that an unknown name in
/// a list is reported at its own column: toml places errors inside arrays at
/// the array.)
fn check_scheme(locator: &Locator<'_>, name: &Spanned<String>) -> Result<Scheme, SpecError> {
    name.get_ref()
        .parse()
        .map_err(|error| locator.at(name, error))
}

/// How a file candidate is written, for messages.
const FILE_CANDIDATE_EXAMPLE: &str = "{ file = \"mine.amc\", label = \"mine\" }";

/// A scheme name, or a `{ file, label }` table: a motion file read as that
/// scheme's output.
fn check_candidate(
    locator: &Locator<'_>,
    value: &Spanned<toml::Value>,
    motion: (usize, &SpecMotion),
    files: &mut FileCandidates<'_>,
) -> Result<Candidate, SpecError> {
    match value.get_ref() {
        toml::Value::String(name) => name
            .parse::<Scheme>()
            .map(Candidate::Scheme)
            .map_err(|error| locator.at(value, error)),
        toml::Value::Table(table) => files.check(locator, value, table, motion),
        other => Err(locator.at(
            value,
            format_args!(
                "expected a scheme name ({}) or a motion file {FILE_CANDIDATE_EXAMPLE}, found {}",
                Scheme::names_in_words(),
                other.type_str()
            ),
        )),
    }
}

/// The spec's `{ file, label }` candidates, read as they are met.
struct FileCandidates<'d> {
    data_dir: &'d Path,
    read: Vec<CandidateMotion>,
}

impl FileCandidates<'_> {
    /// A `{ file, label }` table, checked, its file read on `motion`'s
    /// skeleton (once per motion) and matched frame for frame.
    fn check(
        &mut self,
        locator: &Locator<'_>,
        value: &Spanned<toml::Value>,
        table: &toml::Table,
        (motion_index, motion): (usize, &SpecMotion),
    ) -> Result<Candidate, SpecError> {
        if let Some(key) = table
            .keys()
            .find(|key| !matches!(key.as_str(), "file" | "label"))
        {
            return Err(locator.at(
                value,
                format_args!(
                    "unknown key `{key}` in a motion file: expected file and label, as in {FILE_CANDIDATE_EXAMPLE}"
                ),
            ));
        }
        let text = |key: &str| match table.get(key) {
            Some(toml::Value::String(text)) => Ok(text.clone()),
            Some(other) => Err(locator.at(
                value,
                format_args!("{key} must be a string, found {}", other.type_str()),
            )),
            None => Err(locator.at(
                value,
                format_args!("a motion file needs {key}, as in {FILE_CANDIDATE_EXAMPLE}"),
            )),
        };
        let (file, label) = (text("file")?, text("label")?);
        check_label(locator, value, &label)?;
        let slot = match self
            .read
            .iter()
            .find(|known| known.candidate.label == label)
        {
            Some(known) if known.candidate.file != file => {
                return Err(locator.at(
                    value,
                    format_args!(
                        "label '{label}' already names {}: give each file its own label",
                        known.candidate.file
                    ),
                ));
            }
            Some(known) => known.candidate.slot,
            None => self.label_count(),
        };
        let candidate = FileCandidate { label, file, slot };
        let known = self
            .read
            .iter()
            .any(|read| read.motion == motion_index && read.candidate == candidate);
        if !known {
            let read = self.read_file(locator, value, &candidate, (motion_index, motion))?;
            self.read.push(read);
        }
        Ok(Candidate::File(candidate))
    }

    /// How many different labels have been met.
    fn label_count(&self) -> usize {
        let mut labels: Vec<&str> = self
            .read
            .iter()
            .map(|read| read.candidate.label.as_str())
            .collect();
        labels.sort_unstable();
        labels.dedup();
        labels.len()
    }

    fn read_file(
        &self,
        locator: &Locator<'_>,
        value: &Spanned<toml::Value>,
        candidate: &FileCandidate,
        (motion_index, motion): (usize, &SpecMotion),
    ) -> Result<CandidateMotion, SpecError> {
        let path = self.data_dir.join(&candidate.file);
        let result = read_motion_for(&path, &motion.skeleton, motion.unit)
            .map_err(|error| data_file_error(locator, value, error, self.data_dir))?;
        let (found, expected) = (result.frame_count(), motion.motion.frame_count());
        if found != expected {
            return Err(locator.at(
                value,
                format_args!(
                    "{} has {found} frames, but motion '{}' ({}) has {expected}: a motion file must be the same motion, frame for frame",
                    path.display(),
                    motion.name,
                    motion.motion_path.display()
                ),
            ));
        }
        Ok(CandidateMotion {
            motion: motion_index,
            candidate: candidate.clone(),
            path,
            result,
        })
    }
}

/// A file candidate's label: printable text (a CSV column's name, quoted as
/// CSV quotes it, and table rows'), and no scheme's name.
fn check_label(
    locator: &Locator<'_>,
    value: &Spanned<toml::Value>,
    label: &str,
) -> Result<(), SpecError> {
    let problem = if label.trim().is_empty() {
        Some("is empty".to_string())
    } else if label.chars().count() > 40 {
        Some("is longer than 40 characters".to_string())
    } else if let Some(c) = label.chars().find(|c| c.is_control()) {
        Some(format!("holds {}, a control character", c.escape_default()))
    } else if label.parse::<Scheme>().is_ok()
        || Scheme::ALL
            .iter()
            .any(|scheme| scheme.title().eq_ignore_ascii_case(label))
        || matches!(label, "input" | "frame")
    {
        Some("is taken by a built-in column or scheme".to_string())
    } else {
        None
    };
    match problem {
        Some(problem) => Err(locator.at(value, format_args!("label '{label}' {problem}"))),
        None => Ok(()),
    }
}

/// An optional list of schemes: every scheme when left out.
fn schemes_or_all(
    locator: &Locator<'_>,
    list: &Option<Spanned<Vec<Spanned<String>>>>,
) -> Result<Vec<Scheme>, SpecError> {
    match list {
        None => Ok(Scheme::ALL.to_vec()),
        Some(list) => check_schemes(
            locator,
            list,
            "schemes lists no scheme (leave it out for every scheme)",
        ),
    }
}

/// A list of schemes and motion files: not empty, none twice.
fn check_candidates(
    locator: &Locator<'_>,
    list: &Spanned<Vec<Spanned<toml::Value>>>,
    empty: &str,
    motion: (usize, &SpecMotion),
    files: &mut FileCandidates<'_>,
) -> Result<Vec<Candidate>, SpecError> {
    if list.get_ref().is_empty() {
        return Err(locator.at(list, empty));
    }
    let mut candidates = Vec::new();
    for value in list.get_ref() {
        let candidate = check_candidate(locator, value, motion, files)?;
        if candidates.contains(&candidate) {
            return Err(locator.at(value, format_args!("scheme '{candidate}' is listed twice")));
        }
        candidates.push(candidate);
    }
    Ok(candidates)
}

/// An optional list of schemes and motion files: every scheme when left out.
fn candidates_or_all(
    locator: &Locator<'_>,
    list: &Option<Spanned<Vec<Spanned<toml::Value>>>>,
    motion: (usize, &SpecMotion),
    files: &mut FileCandidates<'_>,
) -> Result<Vec<Candidate>, SpecError> {
    match list {
        None => Ok(Scheme::ALL.map(Candidate::Scheme).to_vec()),
        Some(list) => check_candidates(
            locator,
            list,
            "schemes lists no scheme (leave it out for every scheme)",
            motion,
            files,
        ),
    }
}

/// Motion files go with uniform keys only: adaptive keys are chosen for a
/// scheme, and a file's maker is unknown.
fn check_files_are_uniform(
    locator: &Locator<'_>,
    values: &[Spanned<toml::Value>],
    candidates: &[Candidate],
    schedule: Schedule,
) -> Result<(), SpecError> {
    if !schedule.is_adaptive() {
        return Ok(());
    }
    match candidates
        .iter()
        .zip(values)
        .find(|(candidate, _)| candidate.scheme().is_none())
    {
        Some((candidate, value)) => Err(locator.at(
            value,
            format_args!(
                "motion file '{candidate}' needs n (its keys, every N+1 frames): adaptive keys ({}) are chosen for a scheme",
                schedule.label()
            ),
        )),
        None => Ok(()),
    }
}

/// A list of schemes: not empty, none twice.
fn check_schemes(
    locator: &Locator<'_>,
    list: &Spanned<Vec<Spanned<String>>>,
    empty: &str,
) -> Result<Vec<Scheme>, SpecError> {
    if list.get_ref().is_empty() {
        return Err(locator.at(list, empty));
    }
    let mut schemes = Vec::new();
    for scheme in list.get_ref() {
        let value = check_scheme(locator, scheme)?;
        if schemes.contains(&value) {
            return Err(locator.at(scheme, format_args!("scheme '{value}' is listed twice")));
        }
        schemes.push(value);
    }
    Ok(schemes)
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

/// The `[[motion]]` tables, their files read.
fn read_motions(
    locator: &Locator<'_>,
    entries: &[Spanned<MotionEntry>],
    data_dir: &Path,
) -> Result<Vec<SpecMotion>, SpecError> {
    let mut motions: Vec<SpecMotion> = Vec::new();
    for entry in entries {
        let entry = entry.get_ref();
        check_new_name(
            locator,
            &entry.name,
            "motion",
            "",
            motions.iter().map(|motion| motion.name.as_str()),
        )?;
        motions.push(read_motion(locator, entry, data_dir)?);
    }
    Ok(motions)
}

/// One `[[motion]]` table's files: `file` (BVH, in `unit`), or `skeleton`
/// (ASF) and `motion` (AMC).
fn read_motion(
    locator: &Locator<'_>,
    entry: &MotionEntry,
    data_dir: &Path,
) -> Result<SpecMotion, SpecError> {
    let data_error = |spanned: &Spanned<String>, source: FormatError| {
        data_file_error(locator, spanned, source, data_dir)
    };
    let name = entry.name.get_ref().clone();
    let unit = match &entry.unit {
        None => LengthUnit::Cm,
        Some(unit) => LengthUnit::ALL
            .into_iter()
            .find(|known| known.name() == unit.get_ref())
            .ok_or_else(|| {
                locator.at(
                    unit,
                    format_args!(
                        "unit = \"{}\": expected \"m\", \"cm\", \"mm\" or \"in\" (the BVH file's length unit)",
                        unit.get_ref()
                    ),
                )
            })?,
    };
    match (&entry.file, &entry.skeleton, &entry.motion) {
        (Some(file), None, None) => {
            let path = data_dir.join(file.get_ref());
            match read_skeleton_file(&path, unit).map_err(|error| data_error(file, error))? {
                SkeletonFile::Bvh(skeleton, motion) => Ok(SpecMotion {
                    name,
                    skeleton_path: path.clone(),
                    motion_path: path,
                    skeleton,
                    motion,
                    unit,
                }),
                SkeletonFile::Asf(_) => Err(locator.at(
                    file,
                    format_args!(
                        "{} is an ASF skeleton, not a BVH file: give it as skeleton = \"…\" with its motion = \"….amc\"",
                        path.display()
                    ),
                )),
            }
        }
        (Some(file), _, _) => Err(locator.at(
            file,
            "give either file (a BVH file, skeleton and motion in one) or skeleton and motion (ASF and AMC), not both",
        )),
        (None, Some(skeleton), Some(motion)) => {
            if let Some(unit) = &entry.unit {
                return Err(locator.at(
                    unit,
                    "unit is for a BVH file (file = \"….bvh\"); an ASF skeleton's lengths come from its :units",
                ));
            }
            let skeleton_path = data_dir.join(skeleton.get_ref());
            let motion_path = data_dir.join(motion.get_ref());
            let asf = read_asf(&skeleton_path).map_err(|error| data_error(skeleton, error))?;
            let amc = read_amc(&motion_path, &asf).map_err(|error| data_error(motion, error))?;
            Ok(SpecMotion {
                name,
                skeleton_path,
                motion_path,
                skeleton: asf,
                motion: amc,
                unit,
            })
        }
        (None, _, _) => Err(locator.at(
            &entry.name,
            format_args!(
                "motion '{name}' needs file = \"….bvh\", or skeleton = \"….asf\" and motion = \"….amc\""
            ),
        )),
    }
}

/// A data file named at `spanned` could not be read.
fn data_file_error<T>(
    locator: &Locator<'_>,
    spanned: &Spanned<T>,
    source: FormatError,
    data_dir: &Path,
) -> SpecError {
    let (line, column) = line_and_column(locator.text, spanned.span().start);
    match source {
        FormatError::Io { source, path } if source.kind() == std::io::ErrorKind::NotFound => {
            locator.at(
                spanned,
                format_args!(
                    "no such file: {} (data folder {})",
                    path.display(),
                    data_dir.display()
                ),
            )
        }
        source => SpecError::Data {
            path: locator.path.to_path_buf(),
            line,
            column,
            source,
        },
    }
}

/// The `[[graph]]` tables, checked against their motions.
fn check_graphs(
    locator: &Locator<'_>,
    entries: &[Spanned<GraphEntry>],
    motions: &[SpecMotion],
    files: &mut FileCandidates<'_>,
) -> Result<Vec<GraphSpec>, SpecError> {
    let mut graphs: Vec<GraphSpec> = Vec::new();
    for spanned in entries {
        let entry = spanned.get_ref();
        check_new_name(
            locator,
            &entry.name,
            "graph",
            ".png",
            graphs.iter().map(|graph| graph.name.as_str()),
        )?;
        let motion_index = find_motion(locator, motions, &entry.motion)?;
        let motion = &motions[motion_index];
        let joint = check_joint(locator, &entry.joint, &entry.axis, motion)?;
        let frames = check_frames(locator, &entry.frames, motion)?;
        let schedule = ScheduleFields {
            n: &entry.n,
            keys: &entry.keys,
            max_error: &entry.max_error,
        }
        .check(locator, motion.motion.frame_count())?
        .ok_or_else(|| locator.at(spanned, format_args!("a graph needs {SCHEDULE_FIELDS}")))?;
        let empty = format!("schemes lists no scheme ({})", Scheme::names_in_words());
        let schemes = check_candidates(
            locator,
            &entry.schemes,
            &empty,
            (motion_index, motion),
            files,
        )?;
        check_files_are_uniform(locator, entry.schemes.get_ref(), &schemes, schedule)?;
        graphs.push(GraphSpec {
            name: entry.name.get_ref().clone(),
            motion: motion_index,
            joint,
            axis: *entry.axis.get_ref(),
            frames,
            schedule,
            schemes,
            title: entry
                .title
                .as_ref()
                .map(|title| check_title(locator, title))
                .transpose()?,
        });
    }
    Ok(graphs)
}

/// A graph's joint: a bone of the motion's skeleton with a dof about `axis`.
fn check_joint(
    locator: &Locator<'_>,
    joint: &Spanned<String>,
    axis: &Spanned<Axis>,
    motion: &SpecMotion,
) -> Result<usize, SpecError> {
    let skeleton = &motion.skeleton;
    let joint_name = joint.get_ref();
    let index = skeleton.bone_index(joint_name).ok_or_else(|| {
        let joints: Vec<&str> = skeleton.bone_names().collect();
        locator.at(
            joint,
            format_args!(
                "unknown joint '{joint_name}' in {} (joints: {})",
                motion.skeleton_path.display(),
                joints.join(", ")
            ),
        )
    })?;
    let bone = skeleton.bone(index);
    let dof = Dof::of_axis(*axis.get_ref());
    if skeleton.is_bvh() && !bone.dofs.contains(&dof) {
        let axis_name = axis.get_ref().name().to_uppercase();
        return Err(locator.at(
            axis,
            format_args!(
                "joint '{joint_name}' has no {axis_name}rotation channel in {}",
                motion.skeleton_path.display()
            ),
        ));
    }
    if index != ROOT && !bone.dofs.contains(&dof) {
        let dofs = if bone.dofs.is_empty() {
            "it has none".to_string()
        } else {
            bone.dof_names()
        };
        return Err(locator.at(
            axis,
            format_args!(
                "joint '{joint_name}' has no {} dof in {} (its dofs: {dofs})",
                dof.name(),
                motion.skeleton_path.display()
            ),
        ));
    }
    Ok(index)
}

/// The `[[video]]` tables, checked against their motions.
fn check_videos(
    locator: &Locator<'_>,
    entries: &[Spanned<VideoEntry>],
    motions: &[SpecMotion],
    files: &mut FileCandidates<'_>,
) -> Result<Vec<VideoSpec>, SpecError> {
    let mut videos: Vec<VideoSpec> = Vec::new();
    for entry in entries {
        let entry = entry.get_ref();
        check_new_name(
            locator,
            &entry.name,
            "video",
            ".mp4",
            videos.iter().map(|video| video.name.as_str()),
        )?;
        check_mp4_clash(locator, &entry.name, &videos)?;
        let motion_index = find_motion(locator, motions, &entry.motion)?;
        let motion = &motions[motion_index];
        let frames = match &entry.frames {
            Some(frames) => check_frames(locator, frames, motion)?,
            None => 0..=motion.motion.frame_count() - 1,
        };
        let stride = match &entry.stride {
            Some(stride) if *stride.get_ref() == 0 => {
                return Err(locator.at(stride, "stride must be at least 1 (1 renders every frame)"));
            }
            Some(stride) => *stride.get_ref(),
            None => 1,
        };
        videos.push(VideoSpec {
            name: entry.name.get_ref().clone(),
            motion: motion_index,
            scheme: check_overlay(locator, entry, (motion_index, motion), files)?,
            frames,
            stride,
            mp4: entry.mp4.unwrap_or(true),
            exports: check_exports(locator, entry, motion)?,
            camera: check_camera(locator, entry)?,
        });
    }
    Ok(videos)
}

/// A video's camera: `camera = "course"` (the default) or `"follow"`.
fn check_camera(
    locator: &Locator<'_>,
    entry: &VideoEntry,
) -> Result<crate::camera::CameraMode, SpecError> {
    let Some(camera) = &entry.camera else {
        return Ok(crate::camera::CameraMode::Course);
    };
    crate::camera::CameraMode::parse(camera.get_ref()).ok_or_else(|| {
        locator.at(
            camera,
            format_args!(
                "camera = \"{}\": expected \"course\" (the course player's fixed camera) or \"follow\" (its angles, following the root)",
                camera.get_ref()
            ),
        )
    })
}

/// A video's AMC output: `amc = true`, with `dofs = "3"` or `"asf"`.
/// A video's exports: `exports = [...]` (or the older `bvh = true`,
/// `amc = true`), each format once, AMC only for an ASF motion and in the
/// channels `dofs` asks for (which needs an AMC export).
fn check_exports(
    locator: &Locator<'_>,
    entry: &VideoEntry,
    motion: &SpecMotion,
) -> Result<Vec<MotionFormat>, SpecError> {
    let layout = check_dofs(locator, entry)?;
    let names: Vec<(String, usize)> = match &entry.exports {
        Some(list) if entry.bvh.is_some() || entry.amc.is_some() => {
            return Err(locator.at(
                list,
                "exports = [...] replaces bvh = … and amc = …: list every format in exports alone",
            ));
        }
        Some(list) => list
            .get_ref()
            .iter()
            .map(|name| (name.get_ref().clone(), name.span().start))
            .collect(),
        None => {
            let at = entry.name.span().start;
            let flag = |on: Option<bool>, name: &str| on.unwrap_or(false).then(|| (name.to_string(), at));
            flag(entry.bvh, "bvh").into_iter().chain(flag(entry.amc, "amc")).collect()
        }
    };
    let mut exports = Vec::new();
    for (name, at) in names {
        let format = MotionFormat::of_name(&name, layout).ok_or_else(|| {
            locator.at_offset(
                at,
                format_args!(
                    "unknown export \"{name}\": expected {}",
                    MotionFormat::NAMES.map(|n| format!("\"{n}\"")).join(", ")
                ),
            )
        })?;
        if exports.contains(&format) {
            return Err(locator.at_offset(at, format_args!("\"{name}\" is listed twice")));
        }
        if matches!(format, MotionFormat::Amc(_)) && motion.skeleton.is_bvh() {
            return Err(locator.at_offset(
                at,
                format_args!(
                    "an AMC export needs an ASF/AMC motion, and motion '{}' is a BVH file (export \"bvh\", \"glb\" or \"gltf\")",
                    motion.name
                ),
            ));
        }
        exports.push(format);
    }
    if let Some(dofs) = &entry.dofs
        && !exports.iter().any(|format| matches!(format, MotionFormat::Amc(_)))
    {
        return Err(locator.at(
            dofs,
            "dofs is only used with an AMC export (it chooses the AMC's channels)",
        ));
    }
    Ok(exports)
}

/// The AMC channels `dofs` asks for: `"3"` (the default) or `"asf"`.
fn check_dofs(locator: &Locator<'_>, entry: &VideoEntry) -> Result<DofLayout, SpecError> {
    let Some(dofs) = &entry.dofs else {
        return Ok(DofLayout::ThreeDof);
    };
    match dofs.get_ref().as_str() {
        "3" => Ok(DofLayout::ThreeDof),
        "asf" => Ok(DofLayout::Asf),
        other => Err(locator.at(
            dofs,
            format_args!(
                "dofs = \"{other}\": expected \"3\" (the course's 3-dof AMC) or \"asf\" (each bone's own ASF dofs)"
            ),
        )),
    }
}

/// A video's scheme and its schedule: both or neither.
fn check_overlay(
    locator: &Locator<'_>,
    entry: &VideoEntry,
    (motion_index, motion): (usize, &SpecMotion),
    files: &mut FileCandidates<'_>,
) -> Result<Option<SchemeSchedule>, SpecError> {
    let fields = ScheduleFields {
        n: &entry.n,
        keys: &entry.keys,
        max_error: &entry.max_error,
    };
    let schedule = fields.check(locator, motion.motion.frame_count())?;
    match (&entry.scheme, schedule) {
        (Some(scheme), Some(schedule)) => {
            let candidate = check_candidate(locator, scheme, (motion_index, motion), files)?;
            let candidates = [candidate];
            let values = std::slice::from_ref(scheme);
            check_files_are_uniform(locator, values, &candidates, schedule)?;
            let [scheme] = candidates;
            Ok(Some(SchemeSchedule { scheme, schedule }))
        }
        (Some(scheme), None) => Err(locator.at(
            scheme,
            format_args!("a video with a scheme needs {SCHEDULE_FIELDS}"),
        )),
        (None, Some(_)) => Err(locator.at_offset(
            fields.first_span().map_or(0, |span| span.start),
            "n, keys and max_error are only used with a scheme: add scheme = \"...\" or remove them",
        )),
        (None, None) => Ok(None),
    }
}

/// The `[[analysis]]` tables' cases, in order, without repeats.
fn check_analyses(
    locator: &Locator<'_>,
    entries: &[Spanned<AnalysisEntry>],
    motions: &[SpecMotion],
    files: &mut FileCandidates<'_>,
) -> Result<Vec<AnalysisCase>, SpecError> {
    let mut analyses: Vec<AnalysisCase> = Vec::new();
    for spanned in entries {
        let entry = spanned.get_ref();
        let motion = find_motion(locator, motions, &entry.motion)?;
        let schedules = analysis_schedules(locator, spanned, motions[motion].motion.frame_count())?;
        let schemes =
            candidates_or_all(locator, &entry.schemes, (motion, &motions[motion]), files)?;
        for schedule in schedules {
            if let Some(list) = &entry.schemes {
                check_files_are_uniform(locator, list.get_ref(), &schemes, schedule)?;
            }
            for scheme in &schemes {
                let case = AnalysisCase {
                    motion,
                    scheme: scheme.clone(),
                    schedule,
                };
                if !analyses.contains(&case) {
                    analyses.push(case);
                }
            }
        }
    }
    Ok(analyses)
}

/// An analysis table's schedules: its `n`, `keys` and `max_error` lists,
/// at least one value in all.
fn analysis_schedules(
    locator: &Locator<'_>,
    spanned: &Spanned<AnalysisEntry>,
    frame_count: usize,
) -> Result<Vec<Schedule>, SpecError> {
    let entry = spanned.get_ref();
    let mut schedules = Vec::new();
    for n in listed(&entry.n) {
        schedules.push(check_dropped(locator, n, frame_count)?);
    }
    for keys in listed(&entry.keys) {
        schedules.push(check_key_count(locator, keys, frame_count)?);
    }
    for bound in listed(&entry.max_error) {
        schedules.push(check_max_error(locator, bound)?);
    }
    if schedules.is_empty() {
        let at = [
            entry.n.as_ref().map(Spanned::span),
            entry.keys.as_ref().map(Spanned::span),
            entry.max_error.as_ref().map(Spanned::span),
        ]
        .into_iter()
        .flatten()
        .next()
        .unwrap_or_else(|| spanned.span());
        return Err(locator.at_offset(
            at.start,
            "an analysis lists no schedule: give n = [N, …] (e.g. n = [5, 10, 20, 40]), keys = [K, …] or max_error = [CM, …]",
        ));
    }
    Ok(schedules)
}

/// The values of an optional list (none when it is left out).
fn listed<T>(list: &Option<Spanned<Vec<Spanned<T>>>>) -> &[Spanned<T>] {
    list.as_ref().map_or(&[], |list| list.get_ref().as_slice())
}

/// The default bounds of a keyframe study's table, cm.
pub const STUDY_BOUNDS_CM: [f64; 3] = [1.0, 2.0, 5.0];

/// The `[[keyframe_study]]` tables; their names share the graphs' folder.
fn check_studies(
    locator: &Locator<'_>,
    entries: &[Spanned<StudyEntry>],
    motions: &[SpecMotion],
    graphs: &[GraphSpec],
) -> Result<Vec<StudySpec>, SpecError> {
    let mut studies: Vec<StudySpec> = Vec::new();
    for entry in entries {
        let entry = entry.get_ref();
        let taken = graphs
            .iter()
            .map(|graph| graph.name.as_str())
            .chain(studies.iter().map(|study| study.name.as_str()));
        check_new_name(
            locator,
            &entry.name,
            "graph or keyframe study",
            ".png",
            taken,
        )?;
        let motion = find_motion(locator, motions, &entry.motion)?;
        let frame_count = motions[motion].motion.frame_count();
        let schemes = schemes_or_all(locator, &entry.schemes)?;
        if entry.keys.get_ref().is_empty() {
            return Err(locator.at(
                &entry.keys,
                "keys lists no key count (e.g. keys = [26, 52, 104])",
            ));
        }
        let mut key_counts = Vec::new();
        for count in entry.keys.get_ref() {
            let value = *count.get_ref();
            if value < 2 || value > frame_count {
                return Err(locator.at(
                    count,
                    format_args!(
                        "a key count must be from 2 (the first and last frame) to the motion's {frame_count} frames, found {value}"
                    ),
                ));
            }
            if key_counts.last().is_some_and(|&last| value <= last) {
                return Err(locator.at(count, "key counts must be increasing"));
            }
            key_counts.push(value);
        }
        let bounds_cm = match &entry.bounds {
            None => STUDY_BOUNDS_CM.to_vec(),
            Some(list) => check_bounds(locator, list)?,
        };
        studies.push(StudySpec {
            name: entry.name.get_ref().clone(),
            motion,
            schemes,
            key_counts,
            bounds_cm,
        });
    }
    Ok(studies)
}

/// Error bounds: at least one, each a positive finite number of cm.
fn check_bounds(
    locator: &Locator<'_>,
    list: &Spanned<Vec<Spanned<Number>>>,
) -> Result<Vec<f64>, SpecError> {
    if list.get_ref().is_empty() {
        return Err(locator.at(list, "bounds lists no bound (e.g. bounds = [1, 2, 5])"));
    }
    list.get_ref()
        .iter()
        .map(|bound| {
            let Number(value) = *bound.get_ref();
            if value.is_finite() && value > 0.0 {
                Ok(value)
            } else {
                Err(locator.at(
                    bound,
                    format_args!("a bound must be a positive number of centimetres, found {value}"),
                ))
            }
        })
        .collect()
}
