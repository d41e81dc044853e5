//! The joint-position error of a segment under a candidate schedule,
//! computed without building whole motions: each segment is interpolated on
//! the window of keys it depends on (its two keys and the scheme's reach
//! either side, which gives exactly the values of the whole curve), posed by
//! forward kinematics from rotation matrices, and compared with the input's
//! joint positions.

use glam::{DMat3, DQuat, DVec3};

use crate::interpolation::euler::LinearCurve;
use crate::interpolation::{
    ChannelCurve, KeySpacing, RotationRule, Scheme, SchemeInfo, SegmentPoint,
};
use crate::kinematics::{BonePlacement, Kinematics};
use crate::motion::Motion;
use crate::skeleton::{ROOT, Skeleton};

/// A frame's joint-position error: every point (each ASF bone's end point,
/// the root's being the root position; each BVH joint and End Site) against
/// the input's, in centimetres.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameError {
    /// Sum over the joints of the squared distance, cm².
    pub squared: f64,
    /// The largest distance, cm.
    pub max: f64,
}

/// What every segment evaluation reads: the input, posed once.
pub struct Problem<'a> {
    pub skeleton: &'a Skeleton,
    pub motion: &'a Motion,
    pub scheme: Scheme,
    info: &'static SchemeInfo,
    kinematics: Kinematics,
    centimetres: f64,
    /// Bones that have dofs (the others never turn).
    moving: Vec<usize>,
    /// Input point positions, frame-major (`frame * points + point`).
    input_positions: Vec<DVec3>,
    /// Input rotations as quaternions, frame-major over `moving` (quaternion
    /// schemes only).
    input_rotations: Vec<DQuat>,
    /// Where the exact search counts the first keys it has done, if anywhere.
    pub progress: Option<indicatif::ProgressBar>,
}

impl<'a> Problem<'a> {
    pub fn new(skeleton: &'a Skeleton, motion: &'a Motion, scheme: Scheme) -> Problem<'a> {
        let kinematics = Kinematics::new(skeleton);
        let bones = motion.bone_count();
        let mut input_positions =
            Vec::with_capacity(motion.frame_count() * kinematics.point_count());
        let mut placements = Vec::new();
        for frame in 0..motion.frame_count() {
            kinematics.solve_into(motion.pose(frame), &mut placements);
            input_positions.extend(placements.iter().map(|placement| placement.end));
        }
        let moving: Vec<usize> = (0..bones)
            .filter(|&bone| skeleton.bone(bone).has_dofs())
            .collect();
        let input_rotations = if scheme.uses_quaternions() {
            (0..motion.frame_count())
                .flat_map(|frame| {
                    moving
                        .iter()
                        .map(move |&bone| motion.pose(frame).rotation_quat(bone))
                })
                .collect()
        } else {
            Vec::new()
        };
        Problem {
            skeleton,
            motion,
            scheme,
            info: scheme.info(),
            kinematics,
            centimetres: skeleton.units.centimetres_per_unit(),
            moving,
            input_positions,
            input_rotations,
            progress: None,
        }
    }

    pub fn frame_count(&self) -> usize {
        self.motion.frame_count()
    }

    /// The errors of the frames strictly inside segment `segment` of `keys`
    /// (increasing key frames), in frame order.
    pub fn segment_errors(&self, keys: &[usize], segment: usize) -> Vec<FrameError> {
        let (start, end) = (keys[segment], keys[segment + 1]);
        if end - start < 2 {
            return Vec::new();
        }
        let reach = self.scheme.reach();
        let first = segment.saturating_sub(reach);
        let last = (segment + 1 + reach).min(keys.len() - 1);
        let frames: Vec<usize> = (start + 1..end).collect();
        self.window_errors(&keys[first..=last], segment - first, &frames)
    }

    /// The errors of `frames` (strictly between `start` and `end`) when
    /// `start` and `end` are consecutive keys and the scheme's segments depend
    /// on their two keys alone (reach 0, see [`Scheme::reach`]): what exact
    /// selection evaluates.
    pub fn pair_errors(&self, start: usize, end: usize, frames: &[usize]) -> Vec<FrameError> {
        debug_assert_eq!(self.scheme.reach(), 0);
        self.window_errors(&[start, end], 0, frames)
    }

    /// The root point's position at `frame` in centimetres (the root is one
    /// of the joints every frame's error measures).
    pub fn root_point_cm(&self, frame: usize) -> DVec3 {
        let points = self.input_positions.len() / self.motion.frame_count();
        self.input_positions[frame * points + ROOT] * self.centimetres
    }

    /// Whether the root point is the root translation (a BVH root, or an ASF
    /// root of no length) and that is interpolated linearly between keys.
    pub fn linear_root(&self) -> bool {
        let at_translation = self.skeleton.is_bvh() || self.skeleton.bone(ROOT).length == 0.0;
        self.info.translation.curve == LinearCurve::NAME && at_translation
    }

    /// The errors of `frames` inside segment `segment` of the key `window`
    /// (the segment's two keys and the scheme's reach either side).
    fn window_errors(&self, window: &[usize], segment: usize, frames: &[usize]) -> Vec<FrameError> {
        let (start, end) = (window[segment], window[segment + 1]);
        let spacing = KeySpacing::at_frames(window);
        let span = (end - start) as f64;
        let points: Vec<SegmentPoint> = frames
            .iter()
            .map(|&frame| SegmentPoint {
                frame,
                segment,
                t: (frame - start) as f64 / span,
            })
            .collect();
        let translations = self.translations(window, &spacing, &points);
        let rotations = self.rotations(window, &spacing, &points);
        let moving_count = self.moving.len();
        let mut placements = Vec::with_capacity(self.motion.bone_count());
        let mut local = vec![DMat3::IDENTITY; self.motion.bone_count()];
        points
            .iter()
            .enumerate()
            .map(|(index, point)| {
                for (slot, &bone) in self.moving.iter().enumerate() {
                    local[bone] = rotations[index * moving_count + slot];
                }
                let translated = &translations[index * self.motion.translation_count()..];
                self.kinematics.solve_rotations_into(
                    |slot| translated[slot],
                    |bone| local[bone],
                    &mut placements,
                );
                self.compare(point.frame, &placements)
            })
            .collect()
    }

    /// Every translated joint's translation at each point, point-major.
    fn translations(
        &self,
        window: &[usize],
        spacing: &KeySpacing,
        points: &[SegmentPoint],
    ) -> Vec<DVec3> {
        let slots = self.motion.translation_count();
        let mut result = vec![DVec3::ZERO; points.len() * slots];
        let mut values = Vec::with_capacity(points.len());
        for channel in 0..self.motion.translation_channels() {
            let keys = self.channel_keys(window, channel);
            self.info
                .translation
                .evaluate(&keys, spacing, points, &mut values);
            for (index, &value) in values.iter().enumerate() {
                result[index * slots + channel / 3][channel % 3] = value;
            }
        }
        result
    }

    /// Each moving bone's rotation matrix `M_b` at each point, point-major.
    fn rotations(
        &self,
        window: &[usize],
        spacing: &KeySpacing,
        points: &[SegmentPoint],
    ) -> Vec<DMat3> {
        let moving_count = self.moving.len();
        let mut result = vec![DMat3::IDENTITY; points.len() * moving_count];
        match self.info.rotations {
            RotationRule::EulerChannels(rule) => {
                let mut eulers = vec![DVec3::ZERO; points.len()];
                let mut values = Vec::with_capacity(points.len());
                for (slot, &bone) in self.moving.iter().enumerate() {
                    let order = self.motion.layout().joint(bone).order;
                    for axis in 0..3 {
                        let keys =
                            self.channel_keys(window, self.motion.rotation_channel(bone) + axis);
                        rule.evaluate(&keys, spacing, points, &mut values);
                        for (euler, &value) in eulers.iter_mut().zip(&values) {
                            euler[axis] = value;
                        }
                    }
                    for (index, euler) in eulers.iter().enumerate() {
                        result[index * moving_count + slot] = order.matrix(*euler);
                    }
                }
            }
            RotationRule::Quaternions(rule) => {
                let mut quaternions = Vec::with_capacity(points.len());
                for slot in 0..moving_count {
                    let keys: Vec<DQuat> = window
                        .iter()
                        .map(|&frame| self.input_rotations[frame * moving_count + slot])
                        .collect();
                    rule.evaluate(&keys, spacing, points, &mut quaternions);
                    for (index, quaternion) in quaternions.iter().enumerate() {
                        result[index * moving_count + slot] = DMat3::from_quat(*quaternion);
                    }
                }
            }
        }
        result
    }

    fn channel_keys(&self, window: &[usize], channel: usize) -> Vec<f64> {
        window
            .iter()
            .map(|&frame| self.motion.channel(frame, channel))
            .collect()
    }

    /// The frame's error, from its interpolated placements.
    fn compare(&self, frame: usize, placements: &[BonePlacement]) -> FrameError {
        let points = placements.len();
        let input = &self.input_positions[frame * points..(frame + 1) * points];
        let mut error = FrameError::default();
        for (placement, expected) in placements.iter().zip(input) {
            let distance = (placement.end - *expected).length() * self.centimetres;
            error.squared += distance * distance;
            error.max = error.max.max(distance);
        }
        error
    }

    /// Points per frame (for RMS over points and frames).
    pub fn joints_per_frame(&self) -> usize {
        self.kinematics.point_count()
    }
}
