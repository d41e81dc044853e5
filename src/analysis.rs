//! Error figures: how far an interpolated motion is from its input over the
//! interpolated (non-key) frames — the joint-angle error as the geodesic
//! angle between rotations, the joint-position error through forward
//! kinematics, and the root-position error, in degrees and centimetres.
//! Computing only: the report presents these numbers.

use serde::Serialize;

use crate::interpolation::{Keyframes, Scheme};
use crate::kinematics::Kinematics;
use crate::motion::Motion;
use crate::rotation::euler_angle_between;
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

/// How far one scheme's result is from the input.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ErrorFigures {
    pub motion: String,
    pub scheme: Scheme,
    /// N.
    pub dropped: usize,
    /// Frames the figures are over (the interpolated ones).
    pub frames: usize,
    /// Geodesic angle between interpolated and input rotation, degrees, over
    /// every bone with dofs (root included) and every interpolated frame.
    pub joint_angle_degrees: Spread,
    /// Per bone with dofs, worst RMS first.
    pub bones: Vec<BoneError>,
    /// Distance between interpolated and input joint positions, cm, over
    /// every joint and every interpolated frame.
    pub joint_position_cm: Spread,
    /// Distance between interpolated and input root positions, cm.
    pub root_position_cm: Spread,
    /// The frame whose largest joint-position error is the largest: the
    /// moment where the interpolated pose is visibly furthest off.
    pub worst_frame: usize,
    /// For every frame of the motion, its largest joint-position error, cm
    /// (0 at keyframes): the curve the report draws beside a video. Left out
    /// of `summary.json` (it is as long as the motion).
    #[serde(skip)]
    pub frame_max_cm: Vec<f32>,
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
    scheme: Scheme,
    dropped: usize,
) -> ErrorFigures {
    assert_eq!(input.frame_count(), interpolated.frame_count());
    let kinematics = Kinematics::new(skeleton);
    let centimetres = skeleton.units.centimetres_per_unit();
    let moving: Vec<usize> = (0..skeleton.bone_count())
        .filter(|&bone| skeleton.bone(bone).has_dofs())
        .collect();
    let mut angle = Accumulator::default();
    let mut per_bone: Vec<Accumulator> = moving.iter().map(|_| Accumulator::default()).collect();
    let mut position = Accumulator::default();
    let mut root = Accumulator::default();
    let (mut worst_frame, mut worst_distance) = (keys.frames()[0], f64::NEG_INFINITY);
    let (mut placements_input, mut placements_result) = (Vec::new(), Vec::new());
    let mut frames = 0;
    let mut frame_max_cm = vec![0.0f32; input.frame_count()];
    for point in keys.interpolated_frames() {
        let frame = point.frame;
        frames += 1;
        let (a, b) = (input.pose(frame), interpolated.pose(frame));
        for (slot, &bone) in moving.iter().enumerate() {
            let degrees = euler_angle_between(a.rotation(bone), b.rotation(bone));
            angle.add(degrees, frame, bone);
            per_bone[slot].add(degrees, frame, bone);
        }
        kinematics.solve_into(a, &mut placements_input);
        kinematics.solve_into(b, &mut placements_result);
        let mut frame_worst = 0.0f64;
        for (bone, (p, q)) in placements_input.iter().zip(&placements_result).enumerate() {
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
    ErrorFigures {
        motion: motion_name.to_string(),
        scheme,
        dropped,
        frames,
        joint_angle_degrees: angle.spread(Some(name(angle.max_bone))),
        bones,
        joint_position_cm: position.spread(Some(name(position.max_bone))),
        root_position_cm: root.spread(None),
        worst_frame,
        frame_max_cm,
    }
}
