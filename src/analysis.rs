//! Error figures: how far a candidate motion is from its input over a set of
//! frames — the joint-angle error as the geodesic angle between rotations,
//! the joint-position error through forward kinematics, and the
//! root-position error, in degrees and centimetres. A scheme's figures are
//! over the frames its schedule interpolates (non-key, not copied); a file
//! from elsewhere (`compare`) is measured the same way, over all frames or a
//! schedule's. Computing only: the report and `compare` present these numbers.

use std::ops::Deref;

use serde::Serialize;

use crate::candidate::Candidate;
use crate::interpolation::Keyframes;
use crate::kinematics::Kinematics;
use crate::motion::Motion;
use crate::rotation::rotation_angle_between;
use crate::schedule::Schedule;
use crate::skeleton::Skeleton;

/// A root-mean-square and a maximum, with where the maximum is.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Spread {
    pub rms: f64,
    pub max: f64,
    /// 0-based frame of the maximum.
    pub max_frame: usize,
    /// Bone of the maximum (for figures over several bones).
    pub max_bone: Option<String>,
}

/// One bone's joint-angle error.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BoneError {
    pub bone: String,
    pub rms_degrees: f64,
    pub max_degrees: f64,
    pub max_frame: usize,
}

/// How far a candidate motion is from its input over a set of frames.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Measurement {
    /// Frames the figures are over.
    pub frames: usize,
    /// Geodesic angle between candidate and input rotation, degrees, over
    /// every bone with dofs (root included) and every measured frame.
    pub joint_angle_degrees: Spread,
    /// Per bone with dofs, worst RMS first.
    pub bones: Vec<BoneError>,
    /// Distance between candidate and input joint positions, cm, over
    /// every joint and every measured frame.
    pub joint_position_cm: Spread,
    /// Distance between candidate and input root positions, cm.
    pub root_position_cm: Spread,
    /// The frame whose largest joint-position error is the largest: the
    /// moment where the candidate pose is visibly furthest off (frame 0 when
    /// no frame is measured).
    pub worst_frame: usize,
    /// For every frame of the motion, its largest joint-position error, cm
    /// (0 where not measured: keyframes, copied frames): the curve the
    /// report draws beside a video. Left out of `summary.json` (it is as
    /// long as the motion).
    #[serde(skip)]
    pub frame_max_cm: Vec<f32>,
}

/// How far one scheme's result (or a motion file) is from the input, over
/// the frames its schedule interpolates: a `summary.json` `errors[]` entry,
/// and what `compare --json` prints.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ErrorFigures {
    pub motion: String,
    /// The scheme or motion file measured (`scheme`, `label` and `file` in JSON).
    #[serde(flatten)]
    pub scheme: Candidate,
    /// How the keys were chosen; `None` (null) when `compare` measured all
    /// frames or explicit keyframes.
    pub schedule: Option<Schedule>,
    /// The keys, 0-based (none when all frames were measured); in
    /// `summary.json` only their count, as `keys`. The report marks them on
    /// a video's error curve.
    #[serde(rename = "keys", serialize_with = "count_of")]
    pub keyframes: Vec<usize>,
    /// The figures (their fields sit beside `motion` and `scheme` in JSON).
    #[serde(flatten)]
    pub measured: Measurement,
}

impl ErrorFigures {
    /// N, for figures over a uniform schedule's interpolated frames.
    pub fn uniform_n(&self) -> Option<usize> {
        self.schedule?.uniform_n()
    }

    /// How the measured frames were chosen: "N = 40", "80 adaptive keys",
    /// "all frames".
    pub fn schedule_label(&self) -> String {
        match self.schedule {
            Some(schedule) => schedule.label(),
            None if self.keyframes.is_empty() => "all frames".to_string(),
            None => format!("{} explicit keys", self.keyframes.len()),
        }
    }
}

/// A list in `summary.json` by its length.
fn count_of<S: serde::Serializer>(list: &[usize], serializer: S) -> Result<S::Ok, S::Error> {
    serializer.serialize_u64(list.len() as u64)
}

/// The figures are read as fields of the case (`figures.joint_position_cm`).
impl Deref for ErrorFigures {
    type Target = Measurement;

    fn deref(&self) -> &Measurement {
        &self.measured
    }
}

/// A candidate that cannot be measured against the input.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MeasureError {
    #[error(
        "the candidate has {candidate} frames but the input has {input}: a candidate holds one frame per input frame"
    )]
    FrameCount { input: usize, candidate: usize },
    #[error("frame {frame} is beyond the motions' last frame {last}")]
    FrameOutOfRange { frame: usize, last: usize },
}

/// Running sums for an RMS and a maximum.
#[derive(Default)]
struct Accumulator {
    sum_of_squares: f64,
    count: usize,
    max: f64,
    max_frame: usize,
    max_bone: usize,
}

impl Accumulator {
    fn add(&mut self, value: f64, frame: usize, bone: usize) {
        self.sum_of_squares += value * value;
        self.count += 1;
        if value > self.max || self.count == 1 {
            self.max = value;
            self.max_frame = frame;
            self.max_bone = bone;
        }
    }

    fn rms(&self) -> f64 {
        if self.count == 0 {
            0.0
        } else {
            (self.sum_of_squares / self.count as f64).sqrt()
        }
    }

    fn spread(&self, bone_name: Option<&str>) -> Spread {
        Spread {
            rms: self.rms(),
            max: self.max,
            max_frame: self.max_frame,
            max_bone: bone_name.map(str::to_string),
        }
    }
}

/// Measures `candidate` against `input` (both on `skeleton`) over `frames`
/// (0-based, each counted as often as it is given).
///
/// # Panics
/// If a motion does not have the skeleton's bones.
pub fn measure(
    skeleton: &Skeleton,
    input: &Motion,
    candidate: &Motion,
    frames: impl IntoIterator<Item = usize>,
) -> Result<Measurement, MeasureError> {
    assert_eq!(input.bone_count(), skeleton.bone_count());
    assert_eq!(candidate.bone_count(), skeleton.bone_count());
    if input.frame_count() != candidate.frame_count() {
        return Err(MeasureError::FrameCount {
            input: input.frame_count(),
            candidate: candidate.frame_count(),
        });
    }
    let kinematics = Kinematics::new(skeleton);
    let centimetres = skeleton.units.centimetres_per_unit();
    let moving: Vec<usize> = (0..skeleton.bone_count())
        .filter(|&bone| skeleton.bone(bone).has_dofs())
        .collect();
    let mut angle = Accumulator::default();
    let mut per_bone: Vec<Accumulator> = moving.iter().map(|_| Accumulator::default()).collect();
    let mut position = Accumulator::default();
    let mut root = Accumulator::default();
    let (mut worst_frame, mut worst_distance) = (0, f64::NEG_INFINITY);
    let (mut placements_input, mut placements_candidate) = (Vec::new(), Vec::new());
    let mut measured = 0;
    let mut frame_max_cm = vec![0.0f32; input.frame_count()];
    for frame in frames {
        if frame >= input.frame_count() {
            return Err(MeasureError::FrameOutOfRange {
                frame,
                last: input.frame_count().saturating_sub(1),
            });
        }
        measured += 1;
        let (a, b) = (input.pose(frame), candidate.pose(frame));
        for (slot, &bone) in moving.iter().enumerate() {
            let degrees = rotation_angle_between(a.rotation_quat(bone), b.rotation_quat(bone));
            angle.add(degrees, frame, bone);
            per_bone[slot].add(degrees, frame, bone);
        }
        kinematics.solve_into(a, &mut placements_input);
        kinematics.solve_into(b, &mut placements_candidate);
        let mut frame_worst = 0.0f64;
        for (bone, (p, q)) in placements_input
            .iter()
            .zip(&placements_candidate)
            .enumerate()
        {
            let distance = (p.end - q.end).length() * centimetres;
            position.add(distance, frame, bone);
            frame_worst = frame_worst.max(distance);
        }
        frame_max_cm[frame] = frame_worst as f32;
        if frame_worst > worst_distance {
            (worst_frame, worst_distance) = (frame, frame_worst);
        }
        root.add(
            (a.root_translation() - b.root_translation()).length() * centimetres,
            frame,
            0,
        );
    }
    let mut bones: Vec<BoneError> = moving
        .iter()
        .zip(&per_bone)
        .map(|(&bone, sums)| BoneError {
            bone: skeleton.bone(bone).name.clone(),
            rms_degrees: sums.rms(),
            max_degrees: sums.max,
            max_frame: sums.max_frame,
        })
        .collect();
    bones.sort_by(|x, y| y.rms_degrees.total_cmp(&x.rms_degrees));
    let name = |bone: usize| skeleton.bone(bone).name.as_str();
    Ok(Measurement {
        frames: measured,
        joint_angle_degrees: angle.spread(Some(name(angle.max_bone))),
        bones,
        joint_position_cm: position.spread(Some(&skeleton.point_name(position.max_bone))),
        root_position_cm: root.spread(None),
        worst_frame,
        frame_max_cm,
    })
}

/// Compares `interpolated` with `input` over the interpolated frames of `keys`.
///
/// # Panics
/// If the motions do not match the skeleton or the schedule.
pub fn error_figures(
    skeleton: &Skeleton,
    motion_name: &str,
    input: &Motion,
    interpolated: &Motion,
    keys: &Keyframes,
    scheme: Candidate,
    schedule: Schedule,
) -> ErrorFigures {
    let frames = keys.interpolated_frames().map(|point| point.frame);
    let measured = measure(skeleton, input, interpolated, frames)
        .expect("a scheme's result has the input's frames");
    ErrorFigures {
        motion: motion_name.to_string(),
        scheme,
        schedule: Some(schedule),
        keyframes: keys.frames().to_vec(),
        measured,
    }
}
